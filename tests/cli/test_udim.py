"""End-to-end tests of UDIM texture fields through the CLI: `info` shows the tiles of a
mesh whose uvs span two UDIM tiles, `sculpt -o` writes one 16-bit KHR texture per tile
(`name.<UDIM>.png`, listed in the anisotropyTexture's extras) that a stroke on one side
changes for its own tile only, the output reloads with its tiles, and `bake --udim`
re-encodes each tile's texels (values compared after decoding the PNGs with the suites'
own decoder, tests/support/png_reader.py)."""

import json
import math

from cli_support import assert_clean_failure_in, run
from gltf_fixtures import write_gltf
from png_reader import decode_png  # tests/support: the suites' own PNG decoder
from test_sculpt import grid_arrays, strokes_doc


def udim_grid(tmp_path, n=8):
    """The fixture grid (facing the camera 'cam') with u running 0-2: x < 0 lies in tile
    1001, x > 0 in tile 1002 (n even: no triangle straddles u = 1)."""
    positions, normals, uvs, indices = grid_arrays(n)
    return write_gltf(
        tmp_path / "udim.gltf", positions, normals, [(2.0 * u, v) for u, v in uvs], indices
    )


# Screen x > 32 of the 64 × 48 view is the grid's x > 0 half (tile 1002).
RIGHT = [{"tool": "highlight", "light": 0, "radius": 4, "points": [[40, 18], [50, 30]]}]
RIGHT_COMB = [{"tool": "comb", "radius": 4, "points": [[40, 30], [50, 18]]}]
LEFT = [{"tool": "highlight", "light": 0, "radius": 4, "points": [[14, 18], [24, 30]]}]


def sculpt(exe, tmp_path, scene, name, strokes, *extra):
    path = tmp_path / (name + ".json")
    path.write_text(json.dumps(strokes_doc(strokes)))
    out = tmp_path / (name + ".gltf")
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        path,
        "--light",
        "point:0,1,3",
        "-o",
        out,
        "--field",
        "texture:32",
        *extra,
    )
    assert r.returncode == 0, r.stderr
    return out


def tile(tmp_path, name, udim):
    """The texels of a sculpted tile as rows of [r, g, b] in [0, 1]."""
    png = decode_png(tmp_path / f"{name}_anisotropy_0.{udim}.png")
    assert (png.width, png.height, png.depth, png.channels) == (32, 32, 16, 3)
    return png.normalised().tolist()


def line_angle(a, b):
    x = (2 * a[0] - 1, 2 * a[1] - 1)
    y = (2 * b[0] - 1, 2 * b[1] - 1)
    return math.degrees(math.atan2(abs(x[0] * y[1] - x[1] * y[0]), abs(x[0] * y[0] + x[1] * y[1])))


def test_udim_info_sculpt_reload_and_bake(exe, tmp_path):
    scene = udim_grid(tmp_path)
    info = run(exe, "info", scene)
    assert info.returncode == 0, info.stderr
    assert (
        "field: texture 1024x1024 ×2 tiles (1001,1002) (non-overlapping uvs in each UDIM tile)"
    ) in info.stdout, info.stdout

    # Each run writes its tiles under its name; tile() reads them back.
    right = sculpt(exe, tmp_path, scene, "right", RIGHT)
    sculpt(exe, tmp_path, scene, "left", LEFT)
    sculpt(exe, tmp_path, scene, "comb", RIGHT_COMB)
    # A stroke on the right half changes tile 1002 only: the untouched tile 1001 is the
    # same texel for texel in both right-half runs, tile 1002 differs; strokes on
    # different halves differ in both tiles.
    assert tile(tmp_path, "right", 1001) == tile(tmp_path, "comb", 1001)
    # Absolute values, not only comparisons through the same decoder (a decoder reading
    # 16-bit samples in the wrong byte order passes those): the untouched tile 1001 holds
    # the loaded field: grooves along the uv tangent T at full strength, so the stretch
    # direction t = n × T = B, (0, 1) in the tangent frame, which the KHR encoding stores
    # as (0.5, 1, 1) on every covered texel (0.5 is 32768 / 65535 in 16 bits).
    covered = [t for row in tile(tmp_path, "right", 1001) for t in row if t[2] > 0.5]
    assert len(covered) > 500, len(covered)
    assert all(abs(r - 0.5) <= 1 / 65535 and g == 1 and b == 1 for r, g, b in covered), sorted(
        covered
    )[:3]
    assert tile(tmp_path, "right", 1002) != tile(tmp_path, "comb", 1002)
    assert tile(tmp_path, "right", 1001) != tile(tmp_path, "left", 1001)
    assert tile(tmp_path, "right", 1002) != tile(tmp_path, "left", 1002)

    # The glTF: the KHR texture is tile 1001, the extras list both tiles' textures.
    doc = json.loads(right.read_text())
    aniso = doc["materials"][0]["extensions"]["KHR_materials_anisotropy"]["anisotropyTexture"]
    tiles = aniso["extras"]["microsculpt_udim"]
    assert [t["udim"] for t in tiles] == [1001, 1002]
    assert aniso["index"] == tiles[0]["index"]
    uris = [doc["images"][doc["textures"][t["index"]]["source"]]["uri"] for t in tiles]
    assert uris == ["right_anisotropy_0.1001.png", "right_anisotropy_0.1002.png"]

    back = run(exe, "info", right)
    assert back.returncode == 0, back.stderr
    assert "field: texture 32x32 ×2 tiles (1001,1002) (KHR anisotropy texture)" in back.stdout, (
        back.stdout
    )

    # bake --udim re-encodes each tile's texels: at the field's own size every covered
    # texel holds the sculpt output's line (16-bit precision), up to its sign.
    out = tmp_path / "baked.png"
    r = run(exe, "bake", right, "--udim", "--size", 32, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "2 tiles" in r.stdout, r.stdout
    for udim in (1001, 1002):
        png = decode_png(tmp_path / f"baked.{udim}.png")
        assert (png.width, png.height, png.channels) == (32, 32, 3)
        baked = png.normalised().tolist()
        src = tile(tmp_path, "right", udim)
        angles = [
            line_angle(src[y][x], baked[y][x])
            for y in range(32)
            for x in range(32)
            if src[y][x][2] > 0.5
        ]
        assert len(angles) > 500, len(angles)
        angles.sort()
        assert angles[len(angles) // 2] < 0.05, (udim, angles[len(angles) // 2], angles[-1])
        assert angles[int(0.95 * len(angles))] < 0.5, (udim, angles[int(0.95 * len(angles))])

    # Without --udim the two tiles have no single-texture form: one clear error.
    outdir = tmp_path / "none"
    outdir.mkdir()
    assert_clean_failure_in(
        run(exe, "bake", right, "--size", 32, "-o", outdir / "t.png"), outdir, "bake with --udim"
    )


def test_udim_sculpt_with_vertex_field_keeps_vertices(exe, tmp_path):
    """--field vertex on the UDIM grid: no tiles, the field on the vertices as before."""
    scene = udim_grid(tmp_path)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(strokes_doc(RIGHT)))
    out = tmp_path / "v.gltf"
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        path,
        "--light",
        "point:0,1,3",
        "-o",
        out,
        "--field",
        "vertex",
    )
    assert r.returncode == 0, r.stderr
    assert "texels" not in r.stdout
    assert not list(tmp_path.glob("v_anisotropy_0.10*.png"))
    assert "microsculpt_attribute" in run(exe, "info", out).stdout


def test_udim_triangles_across_a_tile_border_are_counted_and_warned_once(exe, tmp_path):
    """An odd grid (5 columns over u 0-2): its middle column spans u 0.8-1.2, so its 10
    triangles cross the border of tiles 1001 and 1002. `info` counts them (and does not
    take them for overlapping charts); `sculpt` warns once, naming the mesh."""
    scene = udim_grid(tmp_path, n=5)
    info = run(exe, "info", scene)
    assert info.returncode == 0, info.stderr
    assert (
        "field: texture 1024x1024 ×2 tiles (1001,1002) (non-overlapping uvs in each UDIM tile)"
    ) in info.stdout, info.stdout
    assert "uv: 10 triangle(s) cross a UDIM tile border" in info.stdout, info.stdout
    path = tmp_path / "s.json"
    path.write_text(json.dumps(strokes_doc(RIGHT)))
    r = run(
        exe,
        "sculpt",
        scene,
        "--strokes",
        path,
        "--light",
        "point:0,1,3",
        "-o",
        tmp_path / "odd.gltf",
        "--field",
        "texture:32",
    )
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("cross a UDIM tile border") == 1, r.stderr
    assert "10 triangle(s)" in r.stderr, r.stderr
    # The even grid of the other tests: no such line, no such warning.
    even = run(exe, "info", udim_grid(tmp_path))
    assert "cross a UDIM tile border" not in even.stdout, even.stdout
