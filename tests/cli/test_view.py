"""Display views of PNG/JPEG outputs (`--view`, `--ocio`, `--ocio-view`; DESIGN §8,
docs/color.md). The oracle is the same render written as EXR (scene-linear, untouched by
views) read by tests/cli/exr_reader.py, pushed through closed forms written here: the sRGB
curve for `standard`, v^(1/2.2) for the ExponentTransform view of a config the test writes;
PNGs are decoded by tests/support/png_reader.py."""

import os
import subprocess

import numpy as np
from cli_support import assert_clean_failure, assert_one_error, run
from exr_reader import read_exr
from gltf_fixtures import quad_arrays, write_gltf
from ocio_configs import CONFIG  # tests/support: a display with Gamma and Half views
from png_reader import read_png

RENDER = ["--res", "24x18", "--spp", "2", "--seed", "7", "--light", "point:0.6,0.4,0.3:5,4,3"]


def scene_and_linear(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    exr = tmp_path / "linear.exr"
    r = run(exe, "render", scene, *RENDER, "-o", exr)
    assert r.returncode == 0, r.stderr
    linear = beauty(exr)
    assert linear.max() > 1.2 and linear.min() < 0.3, "the ramp must span the clip point"
    return scene, linear


def beauty(exr):
    """The (H, W, 3) float64 R, G, B of an EXR (tests/cli/exr_reader.py)."""
    w, h, v = read_exr(exr)
    return np.stack([np.asarray(v[c], dtype=np.float64).reshape(h, w) for c in "RGB"], axis=2)


def render_png(exe, scene, out, *extra, env=None):
    cmd = [str(exe), "render", str(scene), *RENDER, *map(str, extra), "-o", str(out)]
    r = subprocess.run(
        cmd, capture_output=True, text=True, timeout=600, env={**os.environ, **(env or {})}
    )
    assert r.returncode == 0, r.stderr
    return read_png(out)[..., :3].astype(np.int64)


def codes(display):
    return np.round(np.clip(display, 0, 1) * 255).astype(np.int64)


def srgb(v):
    v = np.maximum(v, 0)
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)


def test_standard_is_the_default_and_the_srgb_curve(exe, tmp_path):
    scene, linear = scene_and_linear(exe, tmp_path)
    default = tmp_path / "default.png"
    standard = tmp_path / "standard.png"
    got = render_png(exe, scene, default, "--exposure", "0.5")
    render_png(exe, scene, standard, "--exposure", "0.5", "--view", "standard")
    assert default.read_bytes() == standard.read_bytes()
    want = codes(srgb(linear * 2**0.5))
    assert np.abs(got - want).max() <= 1, np.abs(got - want).max()
    assert (got == 255).any(), "some pixels must clip"


def test_ocio_view_follows_the_configs_transform(exe, tmp_path):
    scene, linear = scene_and_linear(exe, tmp_path)
    config = tmp_path / "config.ocio"
    config.write_text(CONFIG)
    out = tmp_path / "gamma.png"
    got = render_png(exe, scene, out, "--exposure", "1", "--ocio", config, "--ocio-view", "Gamma")
    want = codes(np.maximum(linear * 2, 0) ** (1 / 2.2))
    assert np.abs(got - want).max() <= 1, np.abs(got - want).max()
    half = render_png(exe, scene, tmp_path / "half.png", "--ocio", config, "--ocio-view", "Half")
    assert np.abs(half - codes(0.5 * linear)).max() <= 1
    # --ocio-view alone takes the config from $OCIO: the same bytes.
    env_out = tmp_path / "env.png"
    render_png(
        exe, scene, env_out, "--exposure", "1", "--ocio-view", "Gamma", env={"OCIO": str(config)}
    )
    assert env_out.read_bytes() == out.read_bytes()


def test_filmic_and_agx_are_monotone_and_unclipped(exe, tmp_path):
    scene, linear = scene_and_linear(exe, tmp_path)
    standard = render_png(exe, scene, tmp_path / "s.png")
    for view in ("filmic", "agx"):
        got = render_png(exe, scene, tmp_path / f"{view}.png", "--view", view)
        assert not np.array_equal(got, standard), view
        # Per channel, a brighter scene-linear value never shows darker (grey pixels only
        # for agx, whose matrices mix channels).
        grey = np.ptp(linear, axis=2) < 1e-6 if view == "agx" else np.ones(linear.shape[:2], bool)
        for c in range(3):
            v, k = linear[..., c][grey], got[..., c][grey]
            order = np.argsort(v, kind="stable")
            assert (np.diff(k[order]) >= 0).all(), (view, c)
        # The brightest pixel clips under standard but not under filmic's +6.5 stops.
        if view == "filmic":
            brightest = np.unravel_index(np.argmax(linear.sum(axis=2)), linear.shape[:2])
            assert (standard[brightest] == 255).all()
            assert (got[brightest] < 255).any()


def test_bad_view_options(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    out = tmp_path / "o.png"
    missing = tmp_path / "no_such.ocio"
    assert_clean_failure(
        run(exe, "render", scene, *RENDER, "--ocio", missing, "-o", out), out, str(missing)
    )
    config = tmp_path / "config.ocio"
    config.write_text(CONFIG)
    r = run(exe, "render", scene, *RENDER, "--ocio", config, "--ocio-view", "Filmic", "-o", out)
    assert_clean_failure(r, out, '"Filmic"')
    assert "views: Gamma, Half" in r.stderr
    assert_clean_failure(
        run(exe, "render", scene, *RENDER, "--view", "aces", "-o", out), out, "'aces'"
    )
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        tmp_path / "s.json",
        "-o",
        tmp_path / "o.gltf",
        "--view",
        "aces",
    )
    assert_one_error(r, "'aces'")
    demo = tmp_path / "demo"
    r = run(exe, "demo", "-o", demo, "--ocio", missing)
    assert_one_error(r, str(missing))
    assert not demo.exists()


def test_exr_output_ignores_the_view(exe, tmp_path):
    scene, linear = scene_and_linear(exe, tmp_path)
    exr = tmp_path / "agx.exr"
    r = run(exe, "render", scene, *RENDER, "--view", "agx", "-o", exr)
    assert r.returncode == 0, r.stderr
    assert np.array_equal(beauty(exr), linear)
