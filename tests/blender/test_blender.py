"""The Blender add-on end to end (issue 23): installed by `python -m microsculpt.blender
install` into a temporary HOME, driven in headless Blender 3.4. Cycles renders of imported
scenes are compared with microsculpt's own render of the same file (agreement.py's figures:
mean within 10%, median block error ≤ 10% after normalising by the means, highlight
centroid within 1.5 px); sculpt from Blender gives the CLI's bytes; bad input is reported
with the CLI's message and leaves the scene as it was."""

import json
import pathlib
import re
import subprocess
import sys

import agreement
import pytest
from conftest import HERE, blender_env, install, run_blender

import scenes

RENDER = HERE / "render_cycles.py"
OPS = HERE / "blender_ops.py"
ADDON_SOURCE = HERE.parents[1] / "blender" / "microsculpt_blender"
SPP = 128


def cycles_render(blender, home, gltf, out, width, height, bounces):
    proc, _ = run_blender(blender, home, RENDER, gltf, out, width, height, SPP, bounces)
    assert proc.returncode == 0 and "MICROSCULPT_RENDERED" in proc.stdout, proc.stdout[-3000:]


def check_agreement(ms, cycles_exr, scene_path, width, height, max_depth):
    a = ms.read_image(cycles_exr)[..., :3]
    b = ms.render(
        ms.Scene.load(scene_path),
        camera="cam",
        width=width,
        height=height,
        spp=SPP,
        max_depth=max_depth,
        seed=1,
    )
    f = agreement.figures(a, b)
    print(json.dumps(f))
    assert abs(f["mean_ratio"] - 1) <= 0.10, f
    assert f["block_median"] <= 0.10, f
    assert f["centroid_distance"] <= 1.5, f
    return f


def test_install_puts_the_addon_under_home_and_enables_it(ms, blender, blender_home):
    addons = blender_home / ".config" / "blender" / "3.4" / "scripts" / "addons"
    target = addons / "microsculpt_blender"
    for src in ADDON_SOURCE.glob("*.py"):
        assert (target / src.name).read_bytes() == src.read_bytes(), src.name
    recorded = (target / "package_path.txt").read_text().strip()
    assert pathlib.Path(recorded) == pathlib.Path(ms.__file__).resolve().parents[1]
    proc, results = run_blender(blender, blender_home, OPS, "probe")
    expected = {"package": ms.__file__, "enabled": True, "operators": [True] * 3, "panel": True}
    assert results == [expected], proc.stderr


def test_install_refuses_a_missing_blender_and_another_python(blender, tmp_path):
    proc = install(tmp_path, "--blender", str(tmp_path / "no-blender"))
    assert proc.returncode == 1 and "no such Blender executable" in proc.stderr, proc.stderr
    fake = tmp_path / "fake-blender"
    fake.write_text(
        '#!/bin/sh\necho \'MICROSCULPT_PROBE {"addons": "'
        + str(tmp_path / "addons")
        + '", "python": [3, 99], "version": "9.9"}\'\n'
    )
    fake.chmod(0o755)
    proc = install(tmp_path, "--blender", str(fake))
    assert proc.returncode == 1, proc.stderr
    assert "Blender 9.9 runs Python 3.99" in proc.stderr
    assert "built for Python {}.{}".format(*sys.version_info[:2]) in proc.stderr
    assert not (tmp_path / "addons").exists()


def test_uninstall_removes_the_addon(blender, tmp_path):
    assert install(tmp_path, "--blender", blender).returncode == 0
    target = tmp_path / ".config" / "blender" / "3.4" / "scripts" / "addons" / "microsculpt_blender"
    assert (target / "__init__.py").is_file()
    proc = subprocess.run(
        [sys.executable, "-m", "microsculpt.blender", "uninstall", "--blender", blender],
        capture_output=True,
        text=True,
        env=blender_env(tmp_path, keep_pythonpath=True),
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert not target.exists()


@pytest.mark.parametrize("mirrored", [False, True], ids=["uv", "mirrored_uv"])
def test_sculpted_sphere_cycles_agrees_with_microsculpt(
    ms, blender, blender_home, tmp_path, mirrored
):
    gltf = scenes.sculpted_sphere(ms, tmp_path, mirrored=mirrored)
    out = tmp_path / "cycles.exr"
    cycles_render(blender, blender_home, gltf, out, scenes.SIZE, scenes.SIZE, 7)
    check_agreement(ms, out, gltf, scenes.SIZE, scenes.SIZE, 8)


@pytest.mark.parametrize("name", ["AnisotropyRotationTest", "AnisotropyDiscTest"])
def test_khronos_sample_cycles_agrees_with_microsculpt(
    ms, blender, blender_home, shared_data, tmp_path, name
):
    glb = shared_data / "gltf" / name / f"{name}.glb"
    gltf, w, h = scenes.with_camera_and_light(glb, tmp_path / f"{name}.gltf", name)
    out = tmp_path / "cycles.exr"
    # Direct light only: the comparison is of the lobe and its mapping (Cycles' and
    # microsculpt's glossy interreflections between these sharp metals are mostly noise).
    cycles_render(blender, blender_home, gltf, out, w, h, 0)
    check_agreement(ms, out, gltf, w, h, 1)


def test_bad_input_is_reported_and_leaves_the_scene_unchanged(ms, blender, blender_home, tmp_path):
    plain = scenes.write_sphere(tmp_path / "plain.gltf")
    doc = json.loads(plain.read_text())
    del doc["materials"][0]["extensions"]
    doc["extensionsUsed"].remove("KHR_materials_anisotropy")
    plain.write_text(json.dumps(doc))
    missing = tmp_path / "missing.gltf"
    proc, results = run_blender(blender, blender_home, OPS, "import", missing, plain)
    assert len(results) == 2, proc.stdout[-3000:]
    for r, message in zip(
        results, [f"{missing}: no such file", f"{plain}: no material uses KHR_materials_anisotropy"]
    ):
        assert r["result"] == ["CANCELLED"], r
        assert message in r["error"], r
        assert r["after"] == r["before"], r


def test_sculpt_from_blender_writes_the_cli_bytes(ms, exe, blender, blender_home, tmp_path):
    src = scenes.write_sphere(tmp_path / "sphere.gltf")
    strokes = tmp_path / "strokes.json"
    strokes.write_text(json.dumps(scenes.sphere_strokes(ms, ms.Scene.load(src))))
    proc, results = run_blender(blender, blender_home, OPS, "sculpt", src, strokes, 256)
    assert len(results) == 1, proc.stdout[-3000:]
    r = results[0]
    assert r["result"] == ["FINISHED"] and r["error"] is None, r
    assert r["images_before"] == {} and list(r["images_after"]) == ["brushed"], r
    out = pathlib.Path(r["source"])
    assert [b["mesh"] for b in r["baked"]] == ["sphere/0"], r
    baked = out.parent / r["baked"][0]["path"]
    cli_gltf, cli_png = tmp_path / "cli.gltf", tmp_path / "cli.png"
    run = [exe, "sculpt", src, "--strokes", strokes, "-o", cli_gltf]
    assert subprocess.run(list(map(str, run)), capture_output=True).returncode == 0
    run = [exe, "bake", cli_gltf, "--mesh", "sphere/0", "--size", "256", "-o", cli_png]
    assert subprocess.run(list(map(str, run)), capture_output=True).returncode == 0
    assert baked.read_bytes() == cli_png.read_bytes()


def test_a_bad_stroke_file_reports_the_cli_message(ms, exe, blender, blender_home, tmp_path):
    src = scenes.write_sphere(tmp_path / "sphere.gltf")
    strokes = tmp_path / "bad.json"
    doc = scenes.sphere_strokes(ms, ms.Scene.load(src))
    doc["views"][0]["strokes"][0]["tool"] = "bogus"
    strokes.write_text(json.dumps(doc))
    cli = subprocess.run(
        [exe, "sculpt", str(src), "--strokes", str(strokes), "-o", str(tmp_path / "x.gltf")],
        capture_output=True,
        text=True,
    )
    assert cli.returncode == 1
    message = cli.stderr.strip().removeprefix("microsculpt: ")
    proc, results = run_blender(blender, blender_home, OPS, "sculpt", src, strokes, 64)
    r = results[0]
    assert r["result"] == ["CANCELLED"] and message in r["error"], (message, r)
    assert r["after"] == r["before"] and r["images_after"] == r["images_before"] == {}, r


def test_a_view_without_camera_is_sculpted_from_the_active_camera(
    ms, exe, blender, blender_home, tmp_path
):
    """The active camera (the imported 'cam', through Blender's Z-up and back) stands in for
    a view's missing camera: the map matches the CLI's with camera 'cam' up to float noise,
    and differs from the unsculpted map."""
    src = scenes.write_sphere(tmp_path / "sphere.gltf")
    doc = scenes.sphere_strokes(ms, ms.Scene.load(src))
    (tmp_path / "with.json").write_text(json.dumps(doc))
    del doc["views"][0]["camera"]
    (tmp_path / "without.json").write_text(json.dumps(doc))
    proc, results = run_blender(
        blender, blender_home, OPS, "sculpt", src, tmp_path / "without.json", 256
    )
    assert results and results[0]["result"] == ["FINISHED"], proc.stdout[-3000:]
    baked = pathlib.Path(results[0]["source"]).parent / results[0]["baked"][0]["path"]
    cli_gltf, cli_png = tmp_path / "cli.gltf", tmp_path / "cli.png"
    for run in (
        [exe, "sculpt", src, "--strokes", tmp_path / "with.json", "-o", cli_gltf],
        [exe, "bake", cli_gltf, "--mesh", "sphere/0", "--size", "256", "-o", cli_png],
        [exe, "bake", src, "--mesh", "sphere/0", "--size", "256", "-o", tmp_path / "plain.png"],
    ):
        assert subprocess.run(list(map(str, run)), capture_output=True).returncode == 0
    a, b = ms.read_image(baked), ms.read_image(cli_png)
    plain = ms.read_image(tmp_path / "plain.png")
    diff, sculpted = abs(a - b).mean(), abs(b - plain).mean()
    print(json.dumps({"active_vs_cli": float(diff), "cli_vs_unsculpted": float(sculpted)}))
    assert sculpted > 0.001
    assert diff < 0.01 * sculpted


def test_bake_of_the_active_mesh_writes_the_cli_bytes(ms, exe, blender, blender_home, tmp_path):
    gltf = scenes.sculpted_sphere(ms, tmp_path)
    out, cli_png = tmp_path / "blender.png", tmp_path / "cli.png"
    proc, results = run_blender(blender, blender_home, OPS, "bake", gltf, 128, out)
    assert len(results) == 2, proc.stdout[-3000:]
    assert results[0] == {"result": ["FINISHED"], "error": None}
    assert results[1]["result"] == ["CANCELLED"] and "select a mesh" in results[1]["error"]
    run = [exe, "bake", gltf, "--mesh", "sphere/0", "--size", "128", "-o", cli_png]
    assert subprocess.run(list(map(str, run)), capture_output=True).returncode == 0
    assert out.read_bytes() == cli_png.read_bytes()


def test_the_editor_starts_from_blender_and_the_panel_has_its_url(
    ms, exe, blender, blender_home, tmp_path
):
    src = scenes.write_sphere(tmp_path / "sphere.gltf")
    out = tmp_path / "edits"
    proc, results = run_blender(blender, blender_home, OPS, "serve", src, exe, out)
    assert len(results) == 2, proc.stdout[-3000:]
    before_import, started = results
    assert before_import["result"] == ["CANCELLED"], before_import
    assert "no such file (import a glTF first)" in before_import["error"], before_import
    assert started["result"] == ["FINISHED"] and started["error"] is None, started
    assert re.fullmatch(r"http://127\.0\.0\.1:\d+/\?token=[0-9a-f]{32}", started["url"]), started
    # The editor answered through that URL's token: it serves the imported scene.
    assert started["state"]["status"] == 200 and "strokes" in started["state"]["keys"], started
    # stop_editor ended the process and took the URL off the panel.
    assert started["exit_code"] is not None and started["url_after_stop"] is None, started
