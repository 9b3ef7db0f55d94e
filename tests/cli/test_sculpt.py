"""End-to-end tests of `microsculpt sculpt` (issue 3): a replay writes a glTF that `info`,
`render` and a second `sculpt` read back; bad input exits 1 with one line naming the file
and leaves no output; the demo's embedded stroke file is scenes/demo/strokes.json."""

import json
import math
import struct
import zlib

import pytest
from cli_support import assert_clean_failure_in, run
from gltf_fixtures import write_gltf


def write_png_grey(path, width, height, value):
    """An 8-bit greyscale PNG filled with `value` (0..255)."""
    raw = b"".join(b"\x00" + bytes([value]) * width for _ in range(height))

    def chunk(kind, data):
        return (
            struct.pack(">I", len(data))
            + kind
            + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
        )

    png = (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )
    path.write_bytes(png)
    return path


def grid_arrays(n=24):
    """An n × n grid of quads over [−1, 1]² in the z = 0 plane, facing +Z (the fixture
    camera 'cam' at z = 4 looks at it): enough vertices for brush footprints."""
    positions, normals, uvs, indices = [], [], [], []
    for i in range(n + 1):
        for j in range(n + 1):
            positions.append((-1 + 2 * j / n, 1 - 2 * i / n, 0.0))
            normals.append((0.0, 0.0, 1.0))
            uvs.append((j / n, i / n))
    for i in range(n):
        for j in range(n):
            a, b = i * (n + 1) + j, i * (n + 1) + j + 1
            c, d = a + n + 1, b + n + 1
            indices += [a, c, b, b, c, d]
    return positions, normals, uvs, indices


def quad_scene(tmp_path):
    """The grid with the fixture's camera 'cam' at z = 4."""
    return write_gltf(tmp_path / "grid.gltf", *grid_arrays())


def strokes_doc(strokes, camera="cam", width=64, height=48):
    return {
        "microsculpt_strokes": 1,
        "views": [
            {
                "name": "front",
                "camera": camera,
                "width": width,
                "height": height,
                "strokes": strokes,
            }
        ],
    }


GOOD = [
    {"tool": "highlight", "light": 0, "radius": 6, "points": [[20, 20], [44, 28]]},
    {"tool": "comb", "radius": 5, "points": [[10, 40], [50, 40]]},
    {"tool": "highlight", "light": "auto", "radius": 4, "points": [[32, 24]]},
]


def test_sculpt_writes_a_scene_that_reloads(exe, tmp_path):
    scene = quad_scene(tmp_path)
    strokes = tmp_path / "strokes.json"
    strokes.write_text(json.dumps(strokes_doc(GOOD)))
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "sculpted.gltf"
    png = out_dir / "sculpted.png"
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        strokes,
        "--light",
        "point:0,1,3",
        "-o",
        out,
        "--render",
        png,
        "--spp",
        "2",
        "--field",
        "vertex",
    )
    assert r.returncode == 0, r.stderr
    lines = [l for l in r.stdout.splitlines() if l.startswith("view 0 'front' stroke")]
    assert len(lines) == 3, r.stdout
    for line in lines:
        assert " stamp" in line and "vertices touched" in line, line
        assert " 0 vertices touched" not in line, line
    assert "light 0 'point:0,1,3' (point)" in lines[0], lines[0]
    assert "light auto -> light 0" in lines[2] and "no runner-up" in lines[2], lines[2]
    assert out.exists() and png.exists()
    info = run(exe, "info", out)
    assert info.returncode == 0, info.stderr
    assert "microsculpt_attribute" in info.stdout, info.stdout
    # A second sculpt starts from the saved field; render reads it too.
    out2 = out_dir / "again.glb"
    r = run(
        exe,
        "sculpt",
        out,
        "--strokes",
        strokes,
        "--light",
        "point:0,1,3",
        "-o",
        out2,
        "-v",
        "--field",
        "vertex",
    )
    assert r.returncode == 0, r.stderr
    assert "1 light candidate:" in r.stdout and "candidate 0: light 0" in r.stdout, r.stdout
    assert out2.exists()
    r = run(
        exe,
        "render",
        out2,
        "--res",
        "16x12",
        "--spp",
        "1",
        "--light",
        "point:0,1,3",
        "-o",
        out_dir / "again.png",
    )
    assert r.returncode == 0, r.stderr


def test_points_outside_the_image_are_clipped(exe, tmp_path):
    scene = quad_scene(tmp_path)
    strokes = tmp_path / "strokes.json"
    strokes.write_text(
        json.dumps(strokes_doc([{"tool": "erase", "points": [[-100, -100], [-50, 400], [1e6, 3]]}]))
    )
    out = tmp_path / "o.gltf"
    r = run(exe, "sculpt", scene, "--strokes", strokes, "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.exists()


def bad_cases(tmp_path):
    """(name, stroke-file text, text the one error line must contain)."""
    ok = {"tool": "highlight", "light": 0, "points": [[20, 20]]}
    write_png_grey(tmp_path / "small_mask.png", 32, 24, 255)
    mask_path = str(tmp_path / "small_mask.png")
    return [
        ("malformed", '{"microsculpt_strokes": 1, "views": [', "malformed JSON"),
        (
            "unknown_tool",
            json.dumps(strokes_doc([ok, {"tool": "blur", "points": [[1, 1]]}])),
            "views[0].strokes[1].tool: unknown tool 'blur'",
        ),
        (
            "unknown_key",
            json.dumps(strokes_doc([{**ok, "radios": 3}])),
            "views[0].strokes[0].radios: unknown key",
        ),
        (
            "light_index",
            json.dumps(strokes_doc([{**ok, "light": 4}])),
            "views[0].strokes[0].light: index 4 out of range (the scene has 1 light)",
        ),
        (
            "nan_point",
            json.dumps(strokes_doc([{**ok, "points": [[1, math.nan]]}])),
            "malformed JSON at line 1",
        ),
        (
            "radius",
            json.dumps(strokes_doc([ok, ok, ok, {**ok, "radius": 0}])),
            "views[0].strokes[3].radius: must be > 0",
        ),
        (
            "mask_size",
            json.dumps(strokes_doc([{"tool": "erase", "mask": mask_path}])),
            "small_mask.png is 32x24 but the view is 64x48",
        ),
        (
            "camera",
            json.dumps(strokes_doc([ok], camera="side")),
            "views[0].camera: no camera named 'side'",
        ),
    ]


def test_bad_input_exits_1_and_writes_nothing(exe, tmp_path):
    scene = quad_scene(tmp_path)
    for name, text, needle in bad_cases(tmp_path):
        strokes = tmp_path / f"{name}.json"
        strokes.write_text(text)
        out_dir = tmp_path / f"out_{name}"
        out_dir.mkdir()
        r = run(
            exe,
            "sculpt",
            scene,
            "--strokes",
            strokes,
            "--light",
            "point:0,1,3",
            "-o",
            out_dir / "o.gltf",
            "--render",
            out_dir / "o.png",
        )
        assert_clean_failure_in(r, out_dir, needle)
        assert f"{name}.json" in r.stderr, r.stderr


def test_bad_paths_and_usage(exe, tmp_path):
    scene = quad_scene(tmp_path)
    strokes = tmp_path / "strokes.json"
    strokes.write_text(json.dumps(strokes_doc(GOOD)))
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    r = run(exe, "sculpt", scene, "--strokes", tmp_path / "nope.json", "-o", out_dir / "o.gltf")
    assert_clean_failure_in(r, out_dir, "nope.json: cannot open stroke file")
    r = run(exe, "sculpt", scene, "--strokes", strokes, "-o", out_dir / "o.obj")
    assert_clean_failure_in(r, out_dir, "unsupported scene format '.obj'")
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        strokes,
        "-o",
        out_dir / "o.gltf",
        "--render",
        out_dir / "missing" / "o.png",
    )
    assert_clean_failure_in(r, out_dir, "does not exist")
    r = run(exe, "sculpt", tmp_path / "nope.gltf", "--strokes", strokes, "-o", out_dir / "o.gltf")
    assert_clean_failure_in(r, out_dir, "nope.gltf")
    # No light for "auto" and no environment.
    r = run(exe, "sculpt", scene, "--strokes", strokes, "-o", out_dir / "o.gltf")
    assert_clean_failure_in(r, out_dir, "views[0].strokes[0].light: index 0 out of range")
    assert run(exe, "sculpt", scene, "-o", out_dir / "o.gltf").returncode == 2
    assert run(exe, "sculpt", "--strokes", strokes, "-o", out_dir / "o.gltf").returncode == 2


def test_demo_embeds_the_scene_stroke_file(exe, tmp_path):
    out = tmp_path / "demo"
    r = run(exe, "demo", "-o", out, "--spp", "1", "--res", "64x36")
    assert r.returncode == 0, r.stderr
    for name in (
        "before.png",
        "render.png",
        "render.exr",
        "before_after.png",
        "review.png",
        "sculpted.gltf",
        "strokes.json",
    ):
        assert (out / name).exists(), name
    # Imported here, not at the top: tests/python imports this module (grid_arrays) with
    # only tests/cli on sys.path, and exe_fixture is in tests/support (conftest adds it).
    from exe_fixture import ROOT

    embedded = json.loads((out / "strokes.json").read_text())
    source = json.loads((ROOT / "scenes" / "demo" / "strokes.json").read_text())
    assert embedded == source
    # The demo meshes are edited as texture fields (DESIGN §3 default): every stroke edits
    # texels.
    assert r.stdout.count("texels touched") == len(source["views"][0]["strokes"])
    # The side-by-side image is twice as wide as one render (PNG IHDR width, height).
    header = (out / "before_after.png").read_bytes()[16:24]
    assert struct.unpack(">II", header) == (128, 36)


def test_texture_field_by_default_and_on_request(exe, tmp_path):
    """The grid's UVs do not overlap: by default its field lives in a 1024² texture (info
    says so), the strokes edit texels, and the output reloads as a texture field through
    its KHR texture; --field texture:256 picks the size, --field vertex the vertices."""
    scene = quad_scene(tmp_path)
    info = run(exe, "info", scene)
    assert info.returncode == 0, info.stderr
    assert "field: texture 1024x1024 (non-overlapping uvs)" in info.stdout, info.stdout
    strokes = tmp_path / "strokes.json"
    strokes.write_text(json.dumps(strokes_doc(GOOD)))
    out = tmp_path / "tex.gltf"
    r = run(exe, "sculpt", scene, "--strokes", strokes, "--light", "point:0,1,3", "-o", out)
    assert r.returncode == 0, r.stderr
    lines = [l for l in r.stdout.splitlines() if l.startswith("view 0 'front' stroke")]
    assert len(lines) == 3 and all("texels touched" in l and "vertices" not in l for l in lines), (
        r.stdout
    )
    back = run(exe, "info", out)
    assert "field from khr_anisotropy" in back.stdout, back.stdout
    assert "field: texture 1024x1024 (KHR anisotropy texture)" in back.stdout, back.stdout
    doc = json.loads(out.read_text())
    assert "KHR_materials_anisotropy" in doc["extensionsUsed"]
    assert "_MICROSCULPT_DIRECTION" not in doc["meshes"][0]["primitives"][0]["attributes"]
    assert "TANGENT" in doc["meshes"][0]["primitives"][0]["attributes"]
    small = tmp_path / "small.gltf"
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        strokes,
        "--light",
        "point:0,1,3",
        "-o",
        small,
        "--field",
        "texture:256",
    )
    assert r.returncode == 0, r.stderr
    assert "field: texture 256x256" in run(exe, "info", small).stdout
    vert = tmp_path / "vert.gltf"
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        strokes,
        "--light",
        "point:0,1,3",
        "-o",
        vert,
        "--field",
        "vertex",
    )
    assert r.returncode == 0 and "texels" not in r.stdout, r.stdout
    assert "microsculpt_attribute" in run(exe, "info", vert).stdout


@pytest.mark.parametrize(
    "field, needle",
    [
        ("texture:0", "--field: texture size '0' must be an integer in 1..16384"),
        ("texture:65536", "--field: texture size '65536' must be"),
        ("texture:abc", "--field: texture size 'abc'"),
        ("pixels", "--field: unknown field kind 'pixels'"),
    ],
)
def test_bad_field_option(exe, tmp_path, field, needle):
    scene = quad_scene(tmp_path)
    strokes = tmp_path / "strokes.json"
    strokes.write_text(json.dumps(strokes_doc(GOOD)))
    out = tmp_path / "out" / "x.gltf"
    out.parent.mkdir()
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        strokes,
        "--light",
        "point:0,1,3",
        "-o",
        out,
        "--field",
        field,
    )
    assert_clean_failure_in(r, out.parent, needle)


def test_texture_field_needs_uvs(exe, tmp_path):
    positions, normals, _, indices = grid_arrays(4)
    scene = write_gltf(tmp_path / "nouv.gltf", positions, normals, None, indices)
    strokes = tmp_path / "strokes.json"
    strokes.write_text(json.dumps(strokes_doc(GOOD)))
    out = tmp_path / "out" / "x.gltf"
    out.parent.mkdir()
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        strokes,
        "--light",
        "point:0,1,3",
        "-o",
        out,
        "--field",
        "texture",
    )
    assert_clean_failure_in(r, out.parent, "has no TEXCOORD_0 (UVs); a texture field needs them")
    # Without --field the mesh simply keeps a vertex field.
    info = run(exe, "info", scene)
    assert "field: vertex, 25 vertices (no TEXCOORD_0)" in info.stdout, info.stdout


def test_non_udim_spread_and_overlapping_uvs_keep_a_vertex_field(exe, tmp_path):
    positions, normals, uvs, indices = grid_arrays(4)
    # The left half of the grid left of u = 0: several tiles, not all of them UDIM tiles
    # (UDIM layouts themselves get a texture field per tile: tests/cli/test_udim.py).
    spread = [(u * 2.0 - 1.0, v) for u, v in uvs]
    info = run(
        exe, "info", write_gltf(tmp_path / "spread.gltf", positions, normals, spread, indices)
    )
    assert (
        "field: vertex, 25 vertices (uvs span several tiles, some outside the UDIM range)"
    ) in info.stdout, info.stdout
    # Every quad mapped onto the whole uv square: the charts overlap.
    stacked = [((j % 2) * 1.0, (i % 2) * 1.0) for i in range(5) for j in range(5)]
    info = run(
        exe, "info", write_gltf(tmp_path / "stack.gltf", positions, normals, stacked, indices)
    )
    assert "field: vertex, 25 vertices (overlapping uvs" in info.stdout, info.stdout
