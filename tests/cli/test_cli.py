"""End-to-end tests of `microsculpt`: exit codes, one-line errors naming the file, and no
output file left behind when a command fails (DESIGN §8)."""

import math
import os
import pathlib
import platform
import re
import struct
import subprocess

import pytest
from cli_support import assert_clean_failure, run
from exr_reader import read_exr
from gltf_fixtures import quad_arrays, write_gltf


def test_render_quad_png_and_exr(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    out = tmp_path / "quad.png"
    r = run(
        exe,
        "render",
        scene,
        "--res",
        "32x24",
        "--spp",
        "4",
        "--light",
        "dir:0,0,1",
        "-o",
        out,
        "--stats",
    )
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
    r = run(exe, "render", scene, "--res", "16x16", "--spp", "1", "--light", "dir:0,0,1", "-o", out)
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
    for args in (
        ["--res", "0x10"],
        ["--res", "banana"],
        ["--spp", "0"],
        ["--crop", "5,5,2,2"],
        ["--light", "laser:1,2,3"],
        ["--camera", "nosuch"],
        ["--aov", "albedo"],
    ):
        r = run(exe, "render", scene, *args, "-o", out)
        assert r.returncode == 1, (args, r.stderr)
        assert not out.exists()


def test_info(exe, tmp_path):
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    r = run(exe, "info", scene)
    assert r.returncode == 0, r.stderr
    assert "quad" in r.stdout and "4 vertices" in r.stdout and "cam" in r.stdout


def test_info_lists_area_lights_with_power(exe, tmp_path):
    # A 2×2 quad of radiance 0.5 × 4 (emissive strength): power π · 4 · 2 (one-sided).
    material = {
        "emissiveFactor": [0.5, 0.5, 0.5],
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}},
    }
    scene = write_gltf(
        tmp_path / "softbox.gltf",
        *quad_arrays(),
        material=material,
        extensions_used=["KHR_materials_emissive_strength"],
    )
    r = run(exe, "info", scene)
    assert r.returncode == 0, r.stderr
    line = [l for l in r.stdout.splitlines() if "area light" in l]
    assert len(line) == 1, r.stdout
    assert "2 emissive triangles" in line[0]
    power = float(line[0].split("power")[1])
    assert abs(power - math.pi * 4 * 2) < 1e-3 * power
    plain = run(exe, "info", write_gltf(tmp_path / "quad.gltf", *quad_arrays()))
    assert "area light" not in plain.stdout


def test_crop_matches_full_frame(exe, tmp_path):
    """Every pixel (and channel) of a crop equals the same pixel of the full frame, bit for
    bit, and the crop file has the window's size."""
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    full, crop = tmp_path / "full.exr", tmp_path / "crop.exr"
    common = [
        "--res",
        "40x30",
        "--spp",
        "4",
        "--light",
        "point:0.5,0.5,2:3,3,3",
        "--aov",
        "normal,uv,depth",
    ]
    assert run(exe, "render", scene, *common, "-o", full).returncode == 0
    r = run(exe, "render", scene, *common, "--crop", "8,4,30,20", "-o", crop)
    assert r.returncode == 0, r.stderr
    fw, fh, fv = read_exr(full)
    cw, ch, cv = read_exr(crop)
    assert (fw, fh, cw, ch) == (40, 30, 22, 16)
    assert sorted(fv) == sorted(cv)
    lit = 0
    for name in fv:
        for y in range(ch):
            for x in range(cw):
                assert cv[name][y * cw + x] == fv[name][(y + 4) * fw + x + 8], (name, x, y)
        lit += sum(1 for v in cv[name] if v > 0)
    assert lit > 0  # the window is not empty


def test_demo(exe, tmp_path):
    r = run(exe, "demo", "-o", tmp_path / "demo", "--spp", "2", "--res", "64x36")
    assert r.returncode == 0, r.stderr
    for name in (
        "scene/demo.gltf",
        "scene/demo.bin",
        "scene/studio.exr",
        "render.png",
        "render.exr",
    ):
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
    env = write_pfm(
        tmp_path / "nan_env.pfm",
        8,
        4,
        lambda x, y: (math.nan, 0, 0) if (x, y) == (3, 1) else (1, 1, 1),
    )
    out = tmp_path / "o.exr"
    r = run(exe, "render", scene, "--env", env, "-o", out)
    assert_clean_failure(r, out, "nan_env.pfm")
    assert "not finite" in r.stderr


def test_black_environment_renders_black(exe, tmp_path):
    """A black environment and no lights: every beauty value is exactly 0; the same scene
    under a white environment is not black (so the check can fail)."""
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    sums = {}
    for name, value in [("black", 0.0), ("white", 1.0)]:
        env = write_pfm(tmp_path / f"{name}.pfm", 8, 4, lambda x, y, v=value: (v, v, v))
        out = tmp_path / f"{name}.exr"
        r = run(exe, "render", scene, "--env", env, "--res", "16x16", "--spp", "4", "-o", out)
        assert r.returncode == 0, r.stderr
        w, h, v = read_exr(out)
        assert (w, h) == (16, 16)
        beauty = v["R"] + v["G"] + v["B"]
        assert len(beauty) == 3 * 256
        sums[name] = (max(beauty), min(beauty))
    assert sums["black"] == (0.0, 0.0), sums
    assert sums["white"][1] > 0.1, sums


def test_every_aov_layer_holds_the_expected_values(exe, tmp_path):
    """The unit quad z = 0 (normal +Z, uv = ((x + 1)/2, (1 − y)/2)) seen by the fixture's
    camera at z = 4 (yfov 0.7): every AOV layer read back and compared with the analytic
    value at interior pixels, and with the miss value at the corners."""
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    out = tmp_path / "aov.exr"
    W = H = 32
    r = run(
        exe,
        "render",
        scene,
        "--res",
        f"{W}x{H}",
        "--spp",
        "16",
        "--aov",
        "all",
        "--light",
        "dir:0,0,1",
        "-o",
        out,
    )
    assert r.returncode == 0, r.stderr
    w, h, v = read_exr(out)
    assert (w, h) == (W, H)
    expected = {
        "R",
        "G",
        "B",
        "specular.R",
        "specular.G",
        "specular.B",
        "depth.Y",
        "id.U",
        "id.V",
        "uv.U",
        "uv.V",
    } | {f"{a}.{c}" for a in ("albedo", "normal", "direction") for c in "RGB"}
    expected |= {f"field_lines.{c}" for c in "RGBA"}  # the review overlay (issue 8)
    assert set(v) == expected, sorted(v)
    tan_half = math.tan(0.35)
    checked = 0
    for py in range(H):
        for px in range(W):
            i = py * W + px
            sx = (2 * (px + 0.5) / W - 1) * tan_half
            sy = (1 - 2 * (py + 0.5) / H) * tan_half
            x, y = 4 * sx, 4 * sy
            margin = 4 * 2 * tan_half / W  # one pixel at z = 0
            if max(abs(x), abs(y)) > 1 + margin:  # a miss for every sample
                assert v["id.U"][i] == -1 and v["id.V"][i] == -1, (px, py)
                assert v["depth.Y"][i] == 0 and v["normal.B"][i] == 0, (px, py)
                assert v["albedo.R"][i] == 0 and v["uv.U"][i] == 0, (px, py)
                continue
            if max(abs(x), abs(y)) > 1 - margin:
                continue  # partly covered
            checked += 1
            assert v["id.U"][i] == 0, (px, py)
            if abs(x - y) > margin:  # triangle 0 = (0,1,2) lies below the diagonal y = x
                assert v["id.V"][i] == (0 if y < x else 1), (px, py, x, y)
            assert v["depth.Y"][i] == pytest.approx(
                4 * math.sqrt(sx * sx + sy * sy + 1), abs=2e-3
            ), (px, py)
            assert v["uv.U"][i] == pytest.approx((x + 1) / 2, abs=0.01), (px, py)
            assert v["uv.V"][i] == pytest.approx((1 - y) / 2, abs=0.01), (px, py)
            n = (v["normal.R"][i], v["normal.G"][i], v["normal.B"][i])
            assert n == pytest.approx((0, 0, 1), abs=1e-5), (px, py)
            d = (v["direction.R"][i], v["direction.G"][i], v["direction.B"][i])
            assert math.hypot(*d) == pytest.approx(1, abs=1e-4) and abs(d[2]) < 1e-4, d
            # The field with no other source is ∂p/∂u: +X on this quad.
            assert abs(d[0]) == pytest.approx(1, abs=1e-4), d
            albedo = (v["albedo.R"][i], v["albedo.G"][i], v["albedo.B"][i])
            assert albedo == pytest.approx((1, 1, 1), abs=1e-5), albedo  # default material
            for c in "RGB":
                assert 0 <= v[f"specular.{c}"][i] <= v[c][i] + 1e-6, (px, py, c)
            assert v["R"][i] > 0, (px, py)  # lit by the directional light
    assert checked > 150, checked


def test_version_and_bench_argument(exe):
    r = run(exe, "--version")
    assert r.returncode == 0, r.stderr
    name, version = r.stdout.split()
    assert name == "microsculpt" and all(p.isdigit() for p in version.split(".")), r.stdout
    bad = run(exe, "bench", "renders")
    assert bad.returncode == 1
    assert "render, brush, bake, lanes or all" in bad.stderr
    # The three old commands are gone: one `bench` replaces them.
    for old in ("bench-brush", "bench-bake"):
        assert run(exe, old).returncode == 2


def test_simd_override_keeps_image_bits(exe, tmp_path):
    """MICROSCULPT_SIMD=sse2 forces the batch kernels' 4-lane SSE2 path (util/simd.h), which
    `--stats` names; the default is AVX2's 8 lanes where the CPU has them (read here from
    /proc/cpuinfo). The two give the same image bits: BSDF samples and evaluations on the
    quad, environment lookups of the rays that miss it."""
    scene = write_gltf(tmp_path / "quad.gltf", *quad_arrays())
    env = write_pfm(tmp_path / "sky.pfm", 32, 16, lambda x, y: (0.2 + x / 8, 0.5, 1.0 + y / 4))
    base_env = {k: v for k, v in os.environ.items() if k != "MICROSCULPT_SIMD"}
    images, lanes = {}, {}
    for name, extra in [("default", {}), ("sse2", {"MICROSCULPT_SIMD": "sse2"})]:
        out = tmp_path / f"{name}.exr"
        r = subprocess.run(
            [exe, "render", str(scene), "--env", str(env), "--light", "dir:0.3,0.2,1"]
            + ["--res", "24x20", "--spp", "8", "-o", str(out), "--stats"],
            capture_output=True,
            text=True,
            timeout=600,
            env={**base_env, **extra},
        )
        assert r.returncode == 0, r.stderr
        lanes[name] = re.search(r"(\w+) lanes", r.stdout).group(1)
        images[name] = out.read_bytes()
    cpuinfo = pathlib.Path("/proc/cpuinfo")
    flags = cpuinfo.read_text().split() if cpuinfo.exists() else []
    x86 = platform.machine() in ("x86_64", "AMD64")
    assert lanes["sse2"] == ("sse2" if x86 else "scalar")
    assert lanes["default"] == ("avx2" if "avx2" in flags else lanes["sse2"])
    assert images["default"] == images["sse2"]
