"""The CLI side of issue 8's review tools: `sculpt -v` names the light-choice mode
("auto" scores the field as it is now, "brightest" the aligned highlight), and
`render --aov field_lines` (EXR layer, or the overlay drawn into a PNG) with its
--field-spacing option and clean failures."""

import json

from cli_support import assert_clean_failure, run
from gltf_fixtures import quad_arrays, write_gltf
from test_sculpt import grid_arrays

METAL = {
    "name": "metal",
    "pbrMetallicRoughness": {
        "baseColorFactor": [0.9, 0.9, 0.9, 1],
        "metallicFactor": 1.0,
        "roughnessFactor": 0.3,
    },
    "extensions": {"KHR_materials_anisotropy": {"anisotropyStrength": 0.8}},
}


def brushed_quad(tmp_path):
    return write_gltf(
        tmp_path / "quad.gltf",
        *quad_arrays(),
        material=METAL,
        extensions_used=["KHR_materials_anisotropy"],
    )


def brushed_grid(tmp_path):
    """test_sculpt's 24 × 24 grid (enough vertices for a footprint), brushed metal."""
    return write_gltf(
        tmp_path / "grid.gltf",
        *grid_arrays(),
        material=METAL,
        extensions_used=["KHR_materials_anisotropy"],
    )


def test_sculpt_verbose_names_the_light_choice_mode(exe, tmp_path):
    scene = brushed_grid(tmp_path)
    for mode, explanation in (
        ("auto", "with the field as it is now"),
        ("auto_each", "with the field as it is now"),
        ("brightest", "with the region aligned to it"),
    ):
        strokes = tmp_path / f"{mode}.json"
        strokes.write_text(
            json.dumps(
                {
                    "microsculpt_strokes": 1,
                    "views": [
                        {
                            "name": "front",
                            "camera": "cam",
                            "width": 64,
                            "height": 48,
                            "strokes": [
                                {
                                    "tool": "highlight",
                                    "light": mode,
                                    "radius": 6,
                                    "points": [[32, 24]],
                                }
                            ],
                        }
                    ],
                }
            )
        )
        out = tmp_path / f"{mode}.gltf"
        r = run(
            exe,
            "sculpt",
            scene,
            "--strokes",
            strokes,
            "--light",
            "point:1,1,3",
            "--light",
            "dir:-1,0.5,1:2,2,2",
            "-o",
            out,
            "-v",
        )
        assert r.returncode == 0, r.stderr
        line = next(l for l in r.stdout.splitlines() if l.startswith("view 0 'front'"))
        assert f"light {mode} -> light " in line and "runner-up light" in line, line
        assert "scores: " in r.stdout and explanation in r.stdout, r.stdout
        assert "candidate 1: light 1" in r.stdout, r.stdout


def test_brightest_is_refused_for_tools_without_a_light(exe, tmp_path):
    scene = brushed_quad(tmp_path)
    strokes = tmp_path / "bad.json"
    strokes.write_text(
        json.dumps(
            {
                "microsculpt_strokes": 1,
                "views": [
                    {
                        "camera": "cam",
                        "width": 64,
                        "height": 48,
                        "strokes": [{"tool": "smooth", "light": "brightest", "points": [[32, 24]]}],
                    }
                ],
            }
        )
    )
    out = tmp_path / "out.gltf"
    r = run(exe, "sculpt", scene, "--strokes", strokes, "--light", "point:1,1,3", "-o", out)
    assert_clean_failure(r, out, "views[0].strokes[0].light: does not apply to tool 'smooth'")


def test_render_field_lines_png_and_exr(exe, tmp_path):
    scene = brushed_quad(tmp_path)
    for name in ("fl.png", "fl.exr"):
        out = tmp_path / name
        r = run(
            exe,
            "render",
            scene,
            "--res",
            "64x48",
            "--spp",
            "1",
            "--aov",
            "field_lines",
            "--field-spacing",
            "8",
            "--light",
            "point:1,1,3",
            "-o",
            out,
        )
        assert r.returncode == 0, r.stderr
        assert out.stat().st_size > 0


def test_render_field_lines_bad_input(exe, tmp_path):
    scene = brushed_quad(tmp_path)
    out = tmp_path / "o.png"
    r = run(
        exe,
        "render",
        scene,
        "--res",
        "16x12",
        "--spp",
        "1",
        "--aov",
        "field_lines,albedo",
        "-o",
        out,
    )
    assert_clean_failure(r, out, "only field_lines alone can be drawn into a PNG/JPEG")
    out = tmp_path / "o.exr"
    r = run(
        exe,
        "render",
        scene,
        "--res",
        "16x12",
        "--spp",
        "1",
        "--aov",
        "field_lines",
        "--field-spacing",
        "1",
        "-o",
        out,
    )
    assert_clean_failure(r, out, "field spacing 1 is out of range (2..4096 pixels)")
    r = run(exe, "render", scene, "--res", "16x12", "--aov", "field_line", "-o", out)
    assert_clean_failure(r, out, "field_lines")
