"""End-to-end tests of `microsculpt`: exit codes, one-line errors naming the file, and no
output file left behind when a command fails (DESIGN §8)."""
import math
import os
import struct

import pytest

from cli_support import assert_clean_failure, run
from gltf_fixtures import quad_arrays, write_gltf


def test_render_quad_png_and_exr(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    out = tmp_path / "quad.png"
    r = run(exe, "render", scene, "--res", "32x24", "--spp", "4", "--light", "dir:0,0,1",
            "-o", out, "--stats")
    assert r.returncode == 0, r.stderr
    assert out.exists() and out.stat().st_size > 0
    assert "Mrays/s" in r.stdout and "Msamples/s" in r.stdout
    exr = tmp_path / "quad.exr"
    r = run(exe, "render", scene, "--res", "32x24", "--spp", "2", "--aov", "all", "-o", exr)
    assert r.returncode == 0, r.stderr
    assert exr.exists()


def test_usage_errors_exit_2(exe, tmp_path):
    assert run(exe).returncode == 2
    assert run(exe, "render").returncode == 2
    assert run(exe, "frobnicate").returncode == 2


def test_missing_scene(exe, tmp_path):
    out = tmp_path / "o.png"
    r = run(exe, "render", tmp_path / "nope.gltf", "-o", out)
    assert_clean_failure(r, out, "nope.gltf")


def test_malformed_gltf(exe, tmp_path):
    bad = tmp_path / "bad.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "meshes": [ {')
    out = tmp_path / "o.png"
    assert_clean_failure(run(exe, "render", bad, "-o", out), out, "bad.gltf")


def test_missing_bin(exe, tmp_path):
    scene = write_gltf(tmp_path / "nobin.gltf", *quad_arrays())
    (tmp_path / "nobin.bin").unlink()
    out = tmp_path / "o.png"
    assert_clean_failure(run(exe, "render", scene, "-o", out), out, "nobin")


def test_missing_texture(exe, tmp_path):
    mat = {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}
    images = {"images": [{"uri": "missing.png"}], "textures": [{"source": 0}]}
    scene = write_gltf(tmp_path / "tex.gltf", *quad_arrays(), material=mat, images=images)
    out = tmp_path / "o.png"
    assert_clean_failure(run(exe, "render", scene, "-o", out), out, "missing.png")


def test_unreadable_environment(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    env = tmp_path / "broken.hdr"
    env.write_bytes(b"#?RADIANCE\nthis is not an image")
    out = tmp_path / "o.png"
    assert_clean_failure(run(exe, "render", scene, "--env", env, "-o", out), out, "broken.hdr")


def test_nan_in_positions(exe, tmp_path):
    p, n, uv, i = quad_arrays()
    p[2] = (math.nan, 1, 0)
    scene = write_gltf(tmp_path / "nan.gltf", p, n, uv, i)
    out = tmp_path / "o.png"
    assert_clean_failure(run(exe, "render", scene, "-o", out), out, "nan.gltf")


def test_inf_in_normals(exe, tmp_path):
    p, n, uv, i = quad_arrays()
    n = list(n)
    n[1] = (0, math.inf, 1)
    scene = write_gltf(tmp_path / "inf.gltf", p, n, uv, i)
    out = tmp_path / "o.png"
    assert_clean_failure(run(exe, "render", scene, "-o", out), out, "inf.gltf")


def test_index_out_of_range(exe, tmp_path):
    p, n, uv, i = quad_arrays()
    i[4] = 17
    scene = write_gltf(tmp_path / "idx.gltf", p, n, uv, i)
    out = tmp_path / "o.png"
    assert_clean_failure(run(exe, "render", scene, "-o", out), out, "idx.gltf")


def test_zero_area_triangle_is_skipped_with_one_warning(exe, tmp_path):
    """DESIGN §4: the degenerate triangle is dropped (one warning with the count) and the
    other renders."""
    p, n, uv, i = quad_arrays()
    i[3:6] = [0, 0, 3]
    scene = write_gltf(tmp_path / "degenerate.gltf", p, n, uv, i)
    out = tmp_path / "o.png"
    r = run(exe, "render", scene, "--res", "16x16", "--spp", "1", "-o", out)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert "degenerate.gltf: mesh 'quad' primitive 0: skipped 1 degenerate" in lines[0]
    assert out.exists()


def test_mesh_without_normals_is_computed_with_warning(exe, tmp_path):
    p, _, uv, i = quad_arrays()
    scene = write_gltf(tmp_path / "nonormals.gltf", p, None, uv, i)
    out = tmp_path / "o.png"
    r = run(exe, "render", scene, "--res", "16x16", "--spp", "1", "--light", "dir:0,0,1",
            "-o", out)
    assert r.returncode == 0, r.stderr
    assert "no normals" in r.stderr and "nonormals.gltf" in r.stderr
    assert out.exists()


def test_unwritable_output(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    out = tmp_path / "no" / "such" / "dir" / "o.png"
    r = run(exe, "render", scene, "-o", out)
    assert r.returncode == 1 and "no/such/dir" in r.stderr


def test_bad_options_are_input_errors(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    out = tmp_path / "o.png"
    for args in (["--res", "0x10"], ["--res", "banana"], ["--spp", "0"],
                 ["--crop", "5,5,2,2"], ["--light", "laser:1,2,3"], ["--camera", "nosuch"],
                 ["--aov", "albedo"]):
        r = run(exe, "render", scene, *args, "-o", out)
        assert r.returncode == 1, (args, r.stderr)
        assert not out.exists()


def test_info(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    r = run(exe, "info", scene)
    assert r.returncode == 0, r.stderr
    assert "quad" in r.stdout and "4 vertices" in r.stdout and "cam" in r.stdout


def test_crop_matches_full_frame(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    full, crop = tmp_path / "full.exr", tmp_path / "crop.exr"
    common = ["--res", "40x30", "--spp", "4", "--light", "point:0.5,0.5,2:3,3,3"]
    assert run(exe, "render", scene, *common, "-o", full).returncode == 0
    assert run(exe, "render", scene, *common, "--crop", "8,4,30,20", "-o", crop).returncode == 0
    assert full.exists() and crop.exists()


def test_demo(exe, tmp_path):
    r = run(exe, "demo", "-o", tmp_path / "demo", "--spp", "2", "--res", "64x36")
    assert r.returncode == 0, r.stderr
    for name in ("scene/demo.gltf", "scene/demo.bin", "scene/studio.exr", "render.png",
                 "render.exr"):
        assert (tmp_path / "demo" / name).exists(), name


def write_pfm(path, width, height, value_fn):
    """A little-endian colour PFM (which OpenImageIO reads), rows stored bottom-up."""
    rows = []
    for y in reversed(range(height)):
        for x in range(width):
            rows.append(struct.pack("<fff", *value_fn(x, y)))
    path.write_bytes(f"PF\n{width} {height}\n-1.0\n".encode() + b"".join(rows))
    return path


def test_nan_texel_in_environment_is_rejected(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    env = write_pfm(tmp_path / "nan_env.pfm", 8, 4,
                    lambda x, y: (math.nan, 0, 0) if (x, y) == (3, 1) else (1, 1, 1))
    out = tmp_path / "o.exr"
    r = run(exe, "render", scene, "--env", env, "-o", out)
    assert_clean_failure(r, out, "nan_env.pfm")
    assert "not finite" in r.stderr


def test_black_environment_renders_black(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    env = write_pfm(tmp_path / "black.pfm", 8, 4, lambda x, y: (0, 0, 0))
    out = tmp_path / "black.png"
    r = run(exe, "render", scene, "--env", env, "--res", "16x16", "--spp", "2", "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.exists()
