"""Review tools from Python (issue 8): the "brightest" light choice in stroke dicts, and
the field_lines AOV of render() — its RGBA overlay equals the CLI's EXR layer bit for bit,
and `microsculpt render --aov field_lines` with a PNG writes the beauty with the overlay
composited over it."""

import numpy as np
import pytest
from test_py_strokes import assert_same_fields

# Warnings are errors here: an expected one is asserted with pytest.warns.
pytestmark = pytest.mark.filterwarnings("error")

W, H = 64, 48


def test_brightest_in_a_stroke_dict(ms, demo, stroke_doc):
    doc = stroke_doc(demo)
    doc["views"][0]["strokes"][1]["light"] = "brightest"
    other = demo.copy()
    rep = ms.apply_strokes(demo, doc)
    s = rep["strokes"][1]
    assert s["light_kind"] == "brightest"
    assert len(s["scores"]) == len(rep["candidates"]) and s["score"] == max(s["scores"])
    assert s["light"] == s["scores"].index(max(s["scores"]))
    assert "light brightest -> " in s["summary"], s["summary"]
    # The same strokes from a file give the same field.
    rep2 = ms.apply_strokes(other, doc)
    assert_same_fields(demo, other)
    assert rep2["strokes"][1]["scores"] == s["scores"]
    # "auto" scores the field as it is now: other numbers than "brightest".
    doc["views"][0]["strokes"][1]["light"] = "auto"
    auto = ms.apply_strokes(demo.copy(), doc)["strokes"][1]
    assert auto["light_kind"] == "auto" and auto["scores"] != s["scores"]
    doc["views"][0]["strokes"][1]["light"] = "brighter"
    with pytest.raises(ms.Error, match=r"\"auto\", \"auto_each\" or \"brightest\""):
        ms.apply_strokes(demo, doc)


@pytest.fixture
def brushed_quad(ms, quad):
    """The quad with a uniform groove field at 30° in its plane."""
    a = np.radians(30.0)
    quad.meshes[0].direction = np.tile(np.array([[np.cos(a), np.sin(a), 0]], np.float32), (4, 1))
    return quad


def srgb_codes(linear):
    x = np.clip(linear, 0, 1)
    s = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.round(s * 255).astype(int)


def test_field_lines_aov_equals_cli(ms, brushed_quad, run_cli, tmp_path):
    # The CLI and Python read the same file (the export leaves the light out: --light).
    scene_path = tmp_path / "brushed.gltf"
    brushed_quad.save(scene_path)
    scene = ms.Scene.load(scene_path)
    scene.lights = [ms.Light.point((1.0, 1.0, 2.0), (20.0, 20.0, 20.0))]
    r = ms.render(scene, width=W, height=H, spp=2, aovs=["field_lines"], field_spacing=8)
    fl = r["field_lines"]
    assert fl.shape == (H, W, 4) and fl.dtype == np.float32
    assert (fl[..., 3] > 0).mean() > 0.05
    assert np.all(fl[..., :3] <= fl[..., 3:] + 1e-6)  # premultiplied

    exr = tmp_path / "fl.exr"
    run_cli(
        "render",
        scene_path,
        "--light",
        "point:1,1,2:20,20,20",
        "--res",
        f"{W}x{H}",
        "--spp",
        2,
        "--aov",
        "field_lines",
        "--field-spacing",
        8,
        "-o",
        exr,
    )
    assert np.array_equal(ms.read_image(exr, layer="field_lines"), fl)
    assert np.array_equal(ms.read_image(exr), r["beauty"])

    png = tmp_path / "fl.png"
    run_cli(
        "render",
        scene_path,
        "--light",
        "point:1,1,2:20,20,20",
        "--res",
        f"{W}x{H}",
        "--spp",
        2,
        "--aov",
        "field_lines",
        "--field-spacing",
        8,
        "--exposure",
        -1,
        "-o",
        png,
    )
    beauty = np.clip(r["beauty"] * 0.5, 0, 1)
    want = fl[..., :3] + (1 - fl[..., 3:]) * beauty
    got = np.round(ms.read_image(png)[..., :3] * 255).astype(int)  # the 8-bit sRGB codes
    diff = np.abs(got - srgb_codes(want))
    assert diff.max() <= 1, diff.max()
    # Where a line's core is drawn the PNG is brighter than the plain beauty.
    core = fl[..., 0] > 0.9
    assert core.sum() > 20
    assert (got[core].mean(axis=1) > srgb_codes(beauty)[core].mean(axis=1)).mean() > 0.9


def test_field_spacing_changes_the_grid_and_bad_values_raise(ms, brushed_quad):
    # Σ core coverage ≈ segments × length (0.8 · spacing): halving the spacing gives about
    # four times the segments.
    segments = []
    for spacing in (6, 12):
        fl = ms.render(
            brushed_quad, width=96, height=72, spp=1, aovs=["field_lines"], field_spacing=spacing
        )["field_lines"]
        segments.append(float(fl[..., 0].sum()) / (0.8 * spacing))
    assert segments[0] > 2.5 * segments[1] > 0, segments
    assert "field_lines" in ms.aov_names()
    for bad in (0, 1, 5000):
        with pytest.raises(ValueError, match="field_spacing"):
            ms.render(brushed_quad, width=W, height=H, aovs=["field_lines"], field_spacing=bad)
