"""`microsculpt bake` of a texture field at its own size and encoding is a re-encode
(docs/conventions.md, Baking): a quad whose UV island covers the middle of its 16x16 KHR
anisotropy texture, whose texels all hold distinct values, bakes back to every texel of that
texture, also after `sculpt -o` (except the texels the stroke touched); another size
resamples (the texels outside the island are no longer the asset's)."""

import base64
import json
import math
import re
import struct
import zlib

from cli_support import run
from exr_reader import read_exr
from gltf_fixtures import quad_arrays, write_gltf

SIZE = 16


def distinct_texels():
    """Row-major 8-bit RGB texels, all different, none the neutral (128, 128, 0)."""
    out = []
    for i in range(SIZE * SIZE):
        out.append(((i * 37) % 256, (i * 91 + 17) % 256, (i * 7) % 251 + 4))
    return out


def png_data_uri(texels):
    raw = b"".join(
        b"\0" + bytes(c for t in texels[y * SIZE : (y + 1) * SIZE] for c in t) for y in range(SIZE)
    )

    def chunk(tag, body):
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body))

    png = (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", SIZE, SIZE, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )
    return "data:image/png;base64," + base64.b64encode(png).decode()


def island_asset(path, texels):
    pos, nrm, uv, idx = quad_arrays()
    island = [(0.25 + 0.5 * u, 0.25 + 0.5 * v) for u, v in uv]
    material = {
        "name": "brushed",
        "pbrMetallicRoughness": {"metallicFactor": 1, "roughnessFactor": 0.3},
        "extensions": {
            "KHR_materials_anisotropy": {
                "anisotropyStrength": 1.0,
                "anisotropyRotation": 0.0,
                "anisotropyTexture": {"index": 0},
            }
        },
    }
    images = {"images": [{"uri": png_data_uri(texels)}], "textures": [{"source": 0}]}
    return write_gltf(
        path,
        pos,
        nrm,
        island,
        idx,
        material=material,
        extensions_used=["KHR_materials_anisotropy"],
        images=images,
    )


def baked_texels(exe, scene, out, size=SIZE, *extra):
    r = run(exe, "bake", scene, "--size", str(size), "--exr-type", "float", *extra, "-o", out)
    assert r.returncode == 0, r.stderr
    w, h, ch = read_exr(out)
    assert (w, h) == (size, size)
    return list(zip(ch["R"], ch["G"], ch["B"]))


def same(a, b):
    """Texels equal to float precision (far below 8 bits: 1/255 = 0.004)."""
    return all(abs(x - y) < 1e-6 for x, y in zip(a, b))


def kept(a, b):
    """The same KHR texel once decoded: direction lines within 0.01 deg (RG's length does
    not count: a viewer normalises it), strength within 1e-6."""
    da = math.atan2(2 * a[1] - 1, 2 * a[0] - 1)
    db = math.atan2(2 * b[1] - 1, 2 * b[0] - 1)
    turn = abs(da - db) % math.pi
    return min(turn, math.pi - turn) < math.radians(0.01) and abs(a[2] - b[2]) < 1e-6


def test_bake_at_its_own_size_keeps_every_texel(exe, tmp_path):
    texels = distinct_texels()
    want = [tuple(c / 255 for c in t) for t in texels]
    scene = island_asset(tmp_path / "asset.gltf", texels)
    got = baked_texels(exe, scene, tmp_path / "own.exr")
    n_kept = sum(kept(a, b) for a, b in zip(got, want))
    assert n_kept == SIZE * SIZE, f"{n_kept} of {SIZE * SIZE} texels kept"
    assert all(same(a, b) for a, b in zip(got, want)), "copied as they are, RG length too"

    # Twice the size resamples: without padding, the texels outside the island (texels 0..6
    # of 32 on each side) are the neutral texel, not the asset's.
    big = baked_texels(exe, scene, tmp_path / "big.exr", 2 * SIZE, "--padding", "0")
    assert same(big[0], (0.5, 0.5, 0.0))


def test_bake_of_the_sculpted_asset_keeps_the_untouched_texels(exe, tmp_path):
    texels = distinct_texels()
    want = [tuple(c / 255 for c in t) for t in texels]
    scene = island_asset(tmp_path / "asset.gltf", texels)
    strokes = {
        "microsculpt_strokes": 1,
        "views": [
            {
                "name": "front",
                "camera": "cam",
                "width": 64,
                "height": 64,
                "strokes": [
                    {
                        "tool": "highlight",
                        "light": {"direction": [0.6, 0.5, 1.0]},
                        "radius": 4,
                        "points": [[30, 30], [34, 32]],
                    }
                ],
            }
        ],
    }
    (tmp_path / "st.json").write_text(json.dumps(strokes))
    out = tmp_path / "edited.gltf"
    r = run(exe, "sculpt", scene, "--strokes", tmp_path / "st.json", "-o", out)
    assert r.returncode == 0, r.stderr
    touched = sum(int(n) for n in re.findall(r"(\d+) texels touched", r.stdout + r.stderr))
    assert 0 < touched < SIZE * SIZE // 4
    got = baked_texels(exe, out, tmp_path / "edited.exr")
    n_kept = sum(kept(a, b) for a, b in zip(got, want))
    assert n_kept >= SIZE * SIZE - touched, f"{n_kept} kept, {touched} touched"
    assert n_kept < SIZE * SIZE, "the stroke changed some texels"
