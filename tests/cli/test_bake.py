"""End-to-end tests of `microsculpt bake` (DESIGN §6, §8): the tangent map in every format
and encoding, UDIM tiles, the glTF export beside it, the Khronos glTF Validator on that
export, and the bad-input cases (exit 1, one line, no partial file)."""

import json
import math
import os
import pathlib
import shutil
import struct
import subprocess
import tempfile

import pytest
from cli_support import assert_clean_failure, run, run_unprivileged
from gltf_fixtures import GltfBuffer, quad_arrays, write_gltf

HERE = pathlib.Path(__file__).resolve().parent
VALIDATOR = HERE / "node_modules_root" / "node_modules" / "gltf-validator" / "package.json"


def png_size(path):
    """(width, height, bit depth, colour type) from a PNG's IHDR."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h, depth, ctype = struct.unpack(">IIBB", data[16:26])
    return w, h, depth, ctype


ANISO = {
    "name": "brushed",
    "pbrMetallicRoughness": {"metallicFactor": 1, "roughnessFactor": 0.3},
    "extensions": {
        "KHR_materials_anisotropy": {"anisotropyStrength": 0.7, "anisotropyRotation": 0.3}
    },
}


def aniso_quad(path, uvs=None):
    pos, nrm, uv, idx = quad_arrays()
    return write_gltf(
        path,
        pos,
        nrm,
        uvs if uvs is not None else uv,
        idx,
        material=ANISO,
        extensions_used=["KHR_materials_anisotropy"],
    )


def grid_with_field(path, n=8, udim=False):
    """An n×n grid in the XY plane with UVs, normals and a microsculpt field
    (_MICROSCULPT_DIRECTION turning across the grid, _MICROSCULPT_STRENGTH), so the
    export writes the field attributes and a baked KHR texture."""
    path = pathlib.Path(path)
    pos, nrm, uv, dirs, strength, idx = [], [], [], [], [], []
    for j in range(n + 1):
        for i in range(n + 1):
            x, y = 2 * i / n - 1, 2 * j / n - 1
            pos.append((x, y, 0.0))
            nrm.append((0.0, 0.0, 1.0))
            u = i / n * (2 if udim else 1)
            uv.append((u, 1 - j / n))
            a = 1.2 * x + 0.4 * y
            dirs.append((math.cos(a), math.sin(a), 0.0))
            strength.append(0.3 + 0.6 * (i / n))
    for j in range(n):
        for i in range(n):
            a, b = j * (n + 1) + i, j * (n + 1) + i + 1
            c, d = a + n + 1, b + n + 1
            idx += [a, b, d, a, d, c]
    buf = GltfBuffer()
    attrs = {
        "POSITION": buf.add(pos, "fff", "VEC3", 5126, 34962, True),
        "NORMAL": buf.add(nrm, "fff", "VEC3", 5126, 34962),
        "TEXCOORD_0": buf.add(uv, "ff", "VEC2", 5126, 34962),
        "_MICROSCULPT_DIRECTION": buf.add(dirs, "fff", "VEC3", 5126, 34962),
        "_MICROSCULPT_STRENGTH": buf.add(strength, "f", "SCALAR", 5126, 34962),
    }
    prim = {
        "attributes": attrs,
        "indices": buf.add(idx, "I", "SCALAR", 5125, 34963),
        "material": 0,
        "mode": 4,
    }
    doc = {
        "asset": {"version": "2.0", "generator": "microsculpt tests"},
        "extensionsUsed": ["KHR_materials_anisotropy"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"name": "grid", "primitives": [prim]}],
        "materials": [ANISO],
        "accessors": buf.accessors,
        "bufferViews": buf.views,
        "buffers": buf.buffers(path),
    }
    path.write_text(json.dumps(doc))
    return path


def test_bake_png_and_exr_all_encodings(exe, tmp_path):
    scene = aniso_quad(tmp_path / "quad.gltf")
    for enc, channels in (("khr", 2), ("rotation", 0), ("object", 2)):
        out = tmp_path / f"{enc}.png"
        r = run(exe, "bake", scene, "--size", 32, "--encoding", enc, "-o", out)
        assert r.returncode == 0, r.stderr
        assert png_size(out) == (32, 32, 16, channels)
        assert "baked mesh 'quad/0'" in r.stdout
    out = tmp_path / "map.exr"
    r = run(
        exe, "bake", scene, "--size", 16, "--grooves", "--padding", 2, "--supersample", 3, "-o", out
    )
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:4] == b"\x76\x2f\x31\x01"  # OpenEXR magic
    r = run(exe, "bake", scene, "--size", 16, "--png-bits", 8, "-o", tmp_path / "m8.png")
    assert r.returncode == 0, r.stderr
    assert png_size(tmp_path / "m8.png") == (16, 16, 8, 2)


def test_bake_udim_two_tiles(exe, tmp_path):
    pos, nrm, uv, idx = quad_arrays()
    wide = [(2 * u, v) for (u, v) in uv]
    scene = aniso_quad(tmp_path / "wide.gltf", uvs=wide)
    out = tmp_path / "tiles.png"
    r = run(exe, "bake", scene, "--size", 16, "--udim", "-o", out)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "tiles.1001.png").exists()
    assert (tmp_path / "tiles.1002.png").exists()
    assert not out.exists()


def test_bake_writes_gltf_beside(exe, tmp_path):
    scene = grid_with_field(tmp_path / "grid.gltf")
    outdir = tmp_path / "out"
    outdir.mkdir()
    r = run(
        exe,
        "bake",
        scene,
        "--size",
        32,
        "-o",
        outdir / "grid_aniso.png",
        "--gltf",
        outdir / "grid.gltf",
    )
    assert r.returncode == 0, r.stderr
    doc = json.loads((outdir / "grid.gltf").read_text())
    assert "KHR_materials_anisotropy" in doc["extensionsUsed"]
    attrs = doc["meshes"][0]["primitives"][0]["attributes"]
    assert {"TANGENT", "_MICROSCULPT_DIRECTION", "_MICROSCULPT_STRENGTH"} <= set(attrs)
    ext = doc["materials"][0]["extensions"]["KHR_materials_anisotropy"]
    assert ext["anisotropyStrength"] == pytest.approx(0.7)
    assert ext["anisotropyRotation"] == pytest.approx(0.3)
    image = doc["images"][doc["textures"][ext["anisotropyTexture"]["index"]]["source"]]
    assert (outdir / image["uri"]).exists()
    assert (outdir / "grid.bin").exists()
    # The export loads back.
    r = run(exe, "info", outdir / "grid.gltf")
    assert r.returncode == 0, r.stderr
    assert "MicrosculptAttribute" in r.stdout or "microsculpt" in r.stdout.lower()


def test_bake_bad_input(exe, tmp_path):
    out = tmp_path / "o.png"
    pos, nrm, uv, idx = quad_arrays()
    no_uv = write_gltf(tmp_path / "nouv.gltf", pos, nrm, None, idx)
    assert_clean_failure(run(exe, "bake", no_uv, "-o", out), out, "TEXCOORD_0")
    scene = aniso_quad(tmp_path / "quad.gltf")
    r = run(exe, "bake", scene, "--mesh", "teapot", "-o", out)
    assert_clean_failure(r, out, "teapot")
    assert "quad/0" in r.stderr  # the names that exist are listed
    assert_clean_failure(run(exe, "bake", scene, "--size", 0, "-o", out), out, "--size")
    assert_clean_failure(run(exe, "bake", scene, "--size", 32769, "-o", out), out, "--size")
    missing = tmp_path / "no" / "such" / "dir" / "o.png"
    assert_clean_failure(run(exe, "bake", scene, "-o", missing), missing, str(missing.parent))
    assert_clean_failure(run(exe, "bake", scene, "--encoding", "normal", "-o", out), out, "normal")
    assert_clean_failure(
        run(exe, "bake", scene, "-o", tmp_path / "o.tga"), tmp_path / "o.tga", "o.tga"
    )
    gl = tmp_path / "nodir" / "x.gltf"
    assert_clean_failure(run(exe, "bake", scene, "-o", out, "--gltf", gl), out, "nodir")
    assert not any(
        p.suffix in (".png", ".exr", ".gltf", ".bin") and p.name.startswith("o")
        for p in tmp_path.iterdir()
    )


def test_bake_into_unwritable_directory(exe):
    """A folder the user may not write: one error naming the output, nothing written. As
    root (CI) the bake runs as nobody, so the inputs live in a folder others can read."""
    base = pathlib.Path(tempfile.mkdtemp(prefix="microsculpt_unwritable_"))
    try:
        base.chmod(0o755)
        scene = aniso_quad(base / "quad.gltf")
        ro = base / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        before = sorted(p.name for p in base.iterdir())
        for name in ("o.png", "o.exr"):
            r = run_unprivileged(exe, "bake", scene, "-o", ro / name, probe_dir=ro)
            assert_clean_failure(r, ro / name, name)
            assert list(ro.iterdir()) == []
        assert sorted(p.name for p in base.iterdir()) == before
    finally:
        if (base / "ro").exists():
            (base / "ro").chmod(0o755)
        shutil.rmtree(base, ignore_errors=True)


def require_validator():
    """Skips without node/npm or the package, unless MICROSCULPT_REQUIRE_SHARED=1 (CI)."""
    problem = None
    if shutil.which("node") is None:
        problem = "node is not installed"
    elif not VALIDATOR.exists():
        problem = f"gltf-validator is not installed in {VALIDATOR.parents[2]} (scripts/setup.sh)"
    if problem:
        if os.environ.get("MICROSCULPT_REQUIRE_SHARED") == "1":
            pytest.fail(problem + " (required: MICROSCULPT_REQUIRE_SHARED=1)")
        pytest.skip(problem)


def validate(path):
    r = subprocess.run(
        ["node", str(HERE / "validate_gltf.js"), str(path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    print(r.stdout, r.stderr)
    assert r.returncode == 0, r.stdout + r.stderr
    assert " 0 errors" in r.stdout
    return r.stdout


def test_export_passes_gltf_validator(exe, tmp_path):
    require_validator()
    scene = grid_with_field(tmp_path / "grid.gltf")
    for name in ("export.gltf", "export.glb"):
        r = run(
            exe, "bake", scene, "--size", 32, "-o", tmp_path / "t.png", "--gltf", tmp_path / name
        )
        assert r.returncode == 0, r.stderr
        validate(tmp_path / name)


def test_khronos_reexport_passes_gltf_validator(exe, tmp_path, shared_data):
    require_validator()
    for sample in ("AnisotropyRotationTest", "AnisotropyDiscTest"):
        src = shared_data / "gltf" / sample / f"{sample}.glb"
        out = tmp_path / f"{sample}.gltf"
        r = run(exe, "bake", src, "--size", 16, "-o", tmp_path / "t.png", "--gltf", out)
        assert r.returncode == 0, r.stderr
        validate(out)
