"""Regression tests of issue 10 through the executable: bounded --threads in every
command, declared sizes checked against the memory budget before allocation, outputs that
never overwrite inputs, exports that other tools accept (no "zfar": 0) and multi-file
outputs that appear together or not at all."""

import json

import pytest
from cli_support import assert_clean_failure, run
from gltf_fixtures import write_gltf
from test_sculpt import GOOD, grid_arrays, strokes_doc, write_png_grey


def grid_scene(tmp_path, name="grid.gltf"):
    return write_gltf(tmp_path / name, *grid_arrays(8))


def stroke_file(tmp_path):
    path = tmp_path / "strokes.json"
    path.write_text(json.dumps(strokes_doc(GOOD)))
    return path


def one_error_line(result):
    errors = [
        l
        for l in result.stderr.splitlines()
        if l.startswith("microsculpt:") or "Error" in l or "error" in l
    ]
    return errors


@pytest.mark.parametrize("value", ["-1", "100000", "1025"])
def test_threads_is_bounded_in_every_command(exe, tmp_path, value):
    scene = grid_scene(tmp_path)
    strokes = stroke_file(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    commands = [
        ["render", scene, "--res", "8x8", "-o", out / "r.png"],
        ["bake", scene, "--size", "8", "-o", out / "t.png"],
        ["sculpt", scene, "--strokes", strokes, "-o", out / "s.gltf"],
        ["bench", "render", "--res", "8", "--spp", "1"],
        ["bench", "bake", "--bake-size", "8"],
        ["bench", "brush"],
        ["demo", out / "demo"],
    ]
    for cmd in commands:
        r = run(exe, *cmd, "--threads", value)
        assert r.returncode == 2, (cmd, r.returncode, r.stdout, r.stderr)
        assert "--threads" in r.stderr and value in r.stderr, (cmd, r.stderr)
        assert "1024" in r.stderr, (cmd, r.stderr)
    assert list(out.iterdir()) == []


def test_render_resolution_is_checked_against_the_memory_budget(exe, tmp_path):
    scene = grid_scene(tmp_path)
    out = tmp_path / "o.exr"
    r = run(exe, "render", scene, "--res", "32768x32768", "-o", out)
    assert_clean_failure(r, out, "--res 32768x32768")
    assert "memory budget" in r.stderr


def test_bake_size_is_checked_against_the_memory_budget(exe, tmp_path):
    scene = grid_scene(tmp_path)
    out = tmp_path / "t.exr"
    r = run(exe, "bake", scene, "--size", "32768", "-o", out)
    assert_clean_failure(r, out, "--size 32768")
    assert "memory budget" in r.stderr


def test_lookat_far_from_the_origin_is_refused(exe, tmp_path):
    scene = grid_scene(tmp_path)
    out = tmp_path / "o.png"
    for lookat in ["3e38,0,0:0,0,0", "3e38,3e38,3e38:-3e38,-3e38,-3e38", "1e16,0,0:0,0,0"]:
        r = run(exe, "render", scene, "--res", "8x8", "--lookat", lookat, "-o", out)
        assert_clean_failure(r, out, "--lookat")


def test_camera_node_with_scale_zero_is_an_error_naming_the_file(exe, tmp_path):
    scene = grid_scene(tmp_path)
    doc = json.loads(scene.read_text())
    doc["nodes"][1]["scale"] = [0, 0, 0]
    scene.write_text(json.dumps(doc))
    out = tmp_path / "o.png"
    r = run(exe, "render", scene, "--res", "8x8", "-o", out)
    assert_clean_failure(r, out, "grid.gltf: camera 'cam'")


def test_scene_path_that_is_a_directory(exe, tmp_path):
    d = tmp_path / "scene.gltf"
    d.mkdir()
    out = tmp_path / "o.png"
    r = run(exe, "render", d, "-o", out)
    assert_clean_failure(r, out, "scene.gltf: is a directory")


def test_outputs_never_overwrite_inputs(exe, tmp_path):
    scene = grid_scene(tmp_path)
    strokes = stroke_file(tmp_path)
    env = tmp_path / "env.png"
    write_png_grey(env, 8, 4, 128)
    mask = write_png_grey(tmp_path / "mask.png", 64, 48, 255)
    masked = tmp_path / "masked.json"
    masked.write_text(json.dumps(strokes_doc([{"tool": "erase", "mask": str(mask)}])))
    before = {p: p.read_bytes() for p in [scene, strokes, env, mask, masked]}
    cases = [
        (["render", scene, "--env", env, "--res", "8x8", "-o", env], "env.png"),
        (["sculpt", scene, "--strokes", strokes, "-o", scene], "grid.gltf"),
        (
            [
                "sculpt",
                scene,
                "--strokes",
                strokes,
                "--env",
                env,
                "-o",
                tmp_path / "s.gltf",
                "--render",
                env,
            ],
            "env.png",
        ),
        (
            ["sculpt", scene, "--strokes", masked, "-o", tmp_path / "s.gltf", "--render", mask],
            "mask.png",
        ),
        (["bake", scene, "--size", "8", "-o", env, "--env", env], "env.png"),
        (["bake", scene, "--size", "8", "-o", tmp_path / "t.png", "--gltf", scene], "grid.gltf"),
    ]
    for cmd, needle in cases:
        r = run(exe, *cmd)
        assert r.returncode == 1, (cmd, r.stdout, r.stderr)
        assert "is an input of this command" in r.stderr and needle in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    for p, data in before.items():
        assert p.read_bytes() == data, p
    assert not (tmp_path / "s.gltf").exists() and not (tmp_path / "t.png").exists()


def test_outputs_never_overwrite_the_scene_s_own_files(exe, tmp_path):
    """Every output against every file the command reads, resolved: the scene's buffer and
    images (Scene::files), a mask given relative to the stroke file through '..', and the
    same files reached through '..', a symbolic link and a hard link. Each case is refused
    by the overwrite guard (its message names the output and the input), every input keeps
    its bytes and no output appears."""
    import os

    (tmp_path / "tex").mkdir()
    (tmp_path / "sub").mkdir()
    base = write_png_grey(tmp_path / "tex" / "base.png", 4, 4, 200)
    tile = write_png_grey(tmp_path / "t.1001.png", 4, 4, 100)
    mat = {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}
    images = {
        "images": [{"uri": "tex/base.png"}, {"uri": "t.1001.png"}],
        "textures": [{"source": 0}, {"source": 1}],
    }
    scene = write_gltf(tmp_path / "s.gltf", *grid_arrays(8), material=mat, images=images)
    buffer = tmp_path / "s.bin"  # what `sculpt -o s.gltf` / `bake --gltf` would write
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    strokes = stroke_file(tmp_path)
    mask = write_png_grey(tmp_path / "mask.png", 64, 48, 255)
    masked = tmp_path / "sub" / "masked.json"
    masked.write_text(json.dumps(strokes_doc([{"tool": "erase", "mask": "../mask.png"}])))
    os.symlink(base, tmp_path / "link.png")
    os.link(base, tmp_path / "hard.png")
    inputs = [scene, buffer, base, tile, strokes, mask, masked]
    before = {p: p.read_bytes() for p in inputs}
    spelled = tmp_path / "sub" / ".." / "tex" / "base.png"
    out_gltf = elsewhere / "o.gltf"
    cases = [
        (["render", scene, "--res", "8x8", "-o", base], "base.png"),
        (["render", scene, "--res", "8x8", "-o", spelled], "base.png"),
        (["render", scene, "--res", "8x8", "-o", tmp_path / "link.png"], "link.png"),
        (["bake", scene, "--size", "8", "-o", tmp_path / "hard.png"], "hard.png"),
        (["bake", scene, "--size", "8", "--udim", "-o", tmp_path / "t.png"], "t.1001.png"),
        (
            ["bake", scene, "--size", "8", "-o", elsewhere / "m.png", "--gltf", scene],
            "s.gltf",
        ),
        (
            ["sculpt", scene, "--strokes", strokes, "-o", out_gltf, "--render", spelled],
            "base.png",
        ),
        (
            ["sculpt", scene, "--strokes", masked, "-o", out_gltf, "--render", mask],
            "mask.png",
        ),
    ]
    for cmd, needle in cases:
        r = run(exe, *cmd)
        assert r.returncode == 1, (cmd, r.stdout, r.stderr)
        assert "is an input of this command" in r.stderr and needle in r.stderr, (cmd, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    for p, data in before.items():
        assert p.read_bytes() == data, p
    assert not (tmp_path / "t.png").exists() and not (tmp_path / "t.1001.png.tmp").exists()
    assert sorted(os.listdir(elsewhere)) == [], os.listdir(elsewhere)


def test_an_export_never_writes_over_the_scene_s_buffer(exe, tmp_path):
    """`sculpt -o` into the scene's folder under a new name whose .bin is the scene's own
    buffer: the export's side file is checked too (GltfExportOptions::protect)."""
    scene = write_gltf(tmp_path / "a.gltf", *grid_arrays(8))
    doc = json.loads(scene.read_text())
    (tmp_path / "a.bin").rename(tmp_path / "b.bin")
    doc["buffers"][0]["uri"] = "b.bin"
    scene.write_text(json.dumps(doc))
    strokes = stroke_file(tmp_path)
    before = {p: p.read_bytes() for p in [scene, tmp_path / "b.bin", strokes]}
    out = tmp_path / "b.gltf"  # writes b.bin
    r = run(exe, "sculpt", scene, "--strokes", strokes, "--light", "point:0,1,3", "-o", out)
    assert r.returncode == 1, r.stderr
    assert "b.bin: the output is an input of this command" in r.stderr, r.stderr
    for p, data in before.items():
        assert p.read_bytes() == data, p
    assert not out.exists()


def test_export_of_a_camera_without_zfar_has_no_zfar(exe, tmp_path):
    scene = grid_scene(tmp_path)
    doc = json.loads(scene.read_text())
    assert "zfar" not in doc["cameras"][0]["perspective"]
    strokes = stroke_file(tmp_path)
    out = tmp_path / "o.gltf"
    r = run(exe, "sculpt", scene, "--strokes", strokes, "--light", "point:0,1,3", "-o", out)
    assert r.returncode == 0, r.stderr
    cam = json.loads(out.read_text())["cameras"][0]["perspective"]
    assert "zfar" not in cam, cam
    assert cam["yfov"] == pytest.approx(0.7)
    # A camera with a finite zfar keeps it.
    doc["cameras"][0]["perspective"]["zfar"] = 50
    scene.write_text(json.dumps(doc))
    r = run(exe, "sculpt", scene, "--strokes", strokes, "--light", "point:0,1,3", "-o", out)
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["cameras"][0]["perspective"]["zfar"] == 50


def test_sculpt_output_is_all_or_nothing(exe, tmp_path):
    """The .gltf target is a directory: neither the .bin nor the textures appear."""
    scene = grid_scene(tmp_path)
    strokes = stroke_file(tmp_path)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "s.gltf").mkdir()
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        strokes,
        "--light",
        "point:0,1,3",
        "-o",
        out_dir / "s.gltf",
    )
    assert r.returncode == 1, (r.stdout, r.stderr)
    assert "s.gltf" in r.stderr
    assert sorted(p.name for p in out_dir.iterdir()) == ["s.gltf"], list(out_dir.iterdir())


def test_bake_gltf_output_is_all_or_nothing(exe, tmp_path):
    scene = grid_scene(tmp_path)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "b.bin").mkdir()  # the export's .bin cannot be written
    r = run(
        exe, "bake", scene, "--size", "8", "-o", out_dir / "t.png", "--gltf", out_dir / "b.gltf"
    )
    assert r.returncode == 1, (r.stdout, r.stderr)
    assert "b.bin" in r.stderr, r.stderr
    assert sorted(p.name for p in out_dir.iterdir()) == ["b.bin"], list(out_dir.iterdir())


def test_exports_of_every_shared_sample_and_a_camera_without_zfar_validate(
    exe, tmp_path, shared_data
):
    """The Khronos glTF Validator reports 0 errors on the re-export (bake --gltf, .gltf and
    .glb) of every shared sample, and on a sculpted scene whose camera has no zfar (was
    VALUE_NOT_IN_RANGE /cameras/0/perspective/zfar)."""
    from test_bake import require_validator, validate

    require_validator()
    samples = sorted(p for p in (shared_data / "gltf").rglob("*") if p.suffix in (".gltf", ".glb"))
    assert len(samples) >= 5, samples
    for src in samples:
        for ext in (".gltf", ".glb"):
            out = tmp_path / f"{src.stem}{ext}"
            r = run(
                exe, "bake", src, "--size", 16, "-o", tmp_path / f"{src.stem}.png", "--gltf", out
            )
            assert r.returncode == 0, (src, r.stderr)
            validate(out)
    scene = grid_scene(tmp_path)
    out = tmp_path / "sculpted.gltf"
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        stroke_file(tmp_path),
        "--light",
        "point:0,1,3",
        "-o",
        out,
    )
    assert r.returncode == 0, r.stderr
    assert "zfar" not in json.loads(out.read_text())["cameras"][0]["perspective"]
    validate(out)
