"""`ms.write_image(..., view=, ocio=, ocio_view=)`: the CLI's display views from Python
(docs/color.md). Oracles are closed forms written here: the sRGB code of 0.18 for agx's
mid-grey, 0.5 for filmic's, v^(1/2.2) for an OpenColorIO ExponentTransform view; PNGs are
decoded by tests/support/png_reader.py."""

import sys
from pathlib import Path

import microsculpt as ms
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "support"))
from ocio_configs import CONFIG  # noqa: E402
from png_reader import read_png  # noqa: E402


def grey_ramp():
    return np.repeat(np.linspace(0, 3, 64, dtype=np.float32)[None, :, None], 3, axis=2)


def test_views_from_python(tmp_path):
    img = grey_ramp()
    ms.write_image(tmp_path / "default.png", img)
    ms.write_image(tmp_path / "standard.png", img, view="standard")
    assert (tmp_path / "default.png").read_bytes() == (tmp_path / "standard.png").read_bytes()
    mid = np.full((1, 1, 3), 0.18, np.float32)
    ms.write_image(tmp_path / "agx.png", mid, view="agx")
    ms.write_image(tmp_path / "filmic.png", mid, view="filmic")
    srgb_of_grey = 1.055 * 0.18 ** (1 / 2.4) - 0.055  # 0.4614
    assert (read_png(tmp_path / "agx.png") == round(srgb_of_grey * 255)).all()
    assert (read_png(tmp_path / "filmic.png") == 128).all()  # 0.5 · 255 rounds to 128
    config = tmp_path / "config.ocio"
    config.write_text(CONFIG)
    ms.write_image(tmp_path / "gamma.png", img, exposure=-1, ocio=str(config), ocio_view="Gamma")
    want = np.round(np.clip((img[..., 0] / 2) ** (1 / 2.2), 0, 1) * 255)
    assert np.abs(read_png(tmp_path / "gamma.png")[..., 0] - want).max() <= 1


def test_bad_views_from_python(tmp_path):
    with pytest.raises(RuntimeError, match="'aces'"):
        ms.write_image(tmp_path / "x.png", grey_ramp(), view="aces")
    with pytest.raises(RuntimeError, match="no_such.ocio"):
        ms.write_image(tmp_path / "x.png", grey_ramp(), ocio=str(tmp_path / "no_such.ocio"))
    assert not list(tmp_path.iterdir())
