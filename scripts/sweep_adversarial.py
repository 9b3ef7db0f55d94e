"""The adversarial sweep of issue 20 (reliability): a measurement program, not a test. It
owns the generation of the sweep's cases (seeded, deterministic), running each one and the
classification of what happened; the building blocks of the inputs (PNG, JPEG, PFM, HDR
and glTF/GLB writers) and the bad-input corpus itself are tests/bad_input/make_corpus.py's,
imported, not copied.

Usage:
    python3 scripts/sweep_adversarial.py EXE OUTDIR [--jobs 2] [--seed 20] [--timeout 60]
        [--family NAME ...] [--keep]

Families (one row each in the table): baseline (the valid inputs every mutation starts
from: must exit 0), corpus (make_corpus.make_cases()), gltf_json (structured mutations of
every numeric/index field of a small textured, lit scene: -1, 0, 1, ±1e308, 2^31, 2^64, a
wrong type, missing; indices out of range), gltf_bin (byte flips, truncations, out-of-range
indices and NaN/Inf floats in its .bin), glb (flips, truncations, header and chunk length
fields, chunk types), images (PNG/JPEG/EXR/HDR textures and PNG/JPEG stroke masks:
truncations, flips, absurd declared sizes), envmaps (.hdr/.exr/.pfm: truncations, NaN/Inf
and huge texels, huge declared sizes), strokes (every field of a valid stroke file: wrong
type, negative, huge, missing, unknown tool, empty points, 1e5 points), cli (absurd option
values for render, sculpt, bake, info, demo, serve) and onto_inputs (every output option of
render, sculpt and bake aimed at each of the command's inputs, spelled as a relative path,
through `..`, through a symbolic link and through a hard link; and exported side files —
a .bin, a texture, a UDIM tile — that would land on an input).

Each case runs `EXE <args>` in its own folder OUTDIR/cases/<case> (inputs in in/ and links/,
outputs aimed at out/, cwd = the case folder), with RLIMIT_AS = 3 GiB, no core files and a
time limit. Recorded per case: exit code, signal, time-out, input files changed (sha256
of every file and link target outside out/, before and after), files left (anything in out/
after a failure, any new file outside out/, any *.tmp anywhere), the stderr shape (exit 1:
exactly one `microsculpt:` error line, other lines only `microsculpt: warning:`; exit 2:
one usage line, optionally CLI11's "Run with --help" line; exit 0: only warnings; never
sanitizer, libpng, OIIO or `terminate` noise, no line over 1000 characters) and, for cases
marked hostile (input that DESIGN §4/§5/§8 says must be refused or repaired with a warning:
out-of-range indices and counts, non-finite or absurd values, truncated data, invalid
options, outputs onto inputs), whether it was accepted silently (exit 0 without a
`microsculpt: warning:` line). Random byte flips are not marked hostile (many are benign).
A case with a known expected exit code (baseline 0, the corpus's own) also records a
mismatch.

Prints the table (family -> cases, exit 0/1/2, crashes, time-outs, inputs changed, files
left, silently accepted, bad stderr, wrong exit), then every offending case with its args
and the last line of its stderr; writes OUTDIR/results.json (every case's record and the
table). Exits 1 when any case crashed, timed out, changed an input, left a file, printed a
bad stderr, was accepted silently or (baseline/corpus) exited with the wrong code.
Case folders are removed after a clean run unless --keep (offending ones are kept).
"""

import argparse
import concurrent.futures
import hashlib
import json
import os
import pathlib
import random
import re
import resource
import shutil
import struct
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "bad_input"))
import make_corpus as mc  # noqa: E402

MEMORY_LIMIT = 3 << 30
MISSING = object()  # a field deleted instead of set
WARNING = "microsculpt: warning:"
NOISE = re.compile(
    r"AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|runtime error:|libpng|"
    r"terminate called|Assertion .* failed|Segmentation fault|OpenImageIO|\bOIIO\b|"
    r"double free|stack smashing|Aborted",
    re.I,
)
USAGE_TAIL = "Run with --help for more information."

# ---- the valid inputs every family starts from ------------------------------------------

VIEW_W, VIEW_H = 32, 24


def base_gltf(texture="tex.png"):
    """make_corpus's quad with a texture, an anisotropic material, camera 'cam' and a
    KHR_lights_punctual point light on node 'lamp'."""
    g = mc.Gltf().with_texture(texture)
    mat = g.doc["materials"][0]
    mat["pbrMetallicRoughness"].update(metallicFactor=0.5, roughnessFactor=0.4)
    mat["extensions"] = {
        "KHR_materials_anisotropy": {"anisotropyStrength": 0.6, "anisotropyRotation": 0.3}
    }
    g.doc["extensionsUsed"] = ["KHR_lights_punctual", "KHR_materials_anisotropy"]
    g.doc["extensions"] = {
        "KHR_lights_punctual": {
            "lights": [{"type": "point", "intensity": 20.0, "color": [1, 1, 1]}]
        }
    }
    g.doc["nodes"].append(
        {
            "name": "lamp",
            "translation": [0, 1, 3],
            "extensions": {"KHR_lights_punctual": {"light": 0}},
        }
    )
    g.doc["scenes"][0]["nodes"].append(2)
    g.doc["nodes"][0].update(translation=[0, 0, 0], scale=[1, 1, 1], rotation=[0, 0, 0, 1])
    g.doc["cameras"][0]["perspective"].update(zfar=100.0, aspectRatio=VIEW_W / VIEW_H)
    return g


def scene_files(g, name="scene", bin_name="scene.bin"):
    return {
        f"in/{name}.gltf": g.gltf_text(embed=False, uri=bin_name),
        f"in/{bin_name}": bytes(g.blob),
    }


def base_strokes(mask="mask.png"):
    pts = [[10, 10], [16, 12, 0.8], [22, 12]]
    return {
        "microsculpt_strokes": 1,
        "views": [
            {
                "name": "front",
                "camera": "cam",
                "width": VIEW_W,
                "height": VIEW_H,
                "strokes": [
                    {
                        "tool": "highlight",
                        "light": 0,
                        "radius": 4,
                        "hardness": 0.5,
                        "strength": 1.0,
                        "spacing": 0.25,
                        "points": pts,
                    },
                    {"tool": "comb", "radius": 3, "points": [[8, 16], [24, 16]]},
                    {"tool": "smooth", "radius": 3, "points": [[16, 12]]},
                    {"tool": "erase", "mask": mask},
                    {"tool": "strength", "value": 0.5, "radius": 3, "points": [[12, 12]]},
                    {"tool": "align_all", "light": 0},
                    {
                        "tool": "suppress",
                        "light": {"direction": [0, 1, 0.2]},
                        "radius": 3,
                        "points": [[14, 10]],
                    },
                ],
            },
            {
                "name": "side",
                "camera": {"eye": [1, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0], "yfov_deg": 40},
                "width": VIEW_W,
                "height": VIEW_H,
                "strokes": [
                    {"tool": "highlight", "light": "auto", "radius": 3, "points": [[16, 12]]}
                ],
            },
        ],
    }


def grey_texels(width, height):
    """Row-major RGB floats (make_corpus.exr_bytes's layout) of a faintly varying grey."""
    return [c for i in range(width * height) for c in (0.2 + 0.01 * (i % 7), 0.3, 0.4)]


class Base:
    """The valid inputs (bytes), built once; JPEGs come from rendering the base scene."""

    def __init__(self, exe, work):
        g = base_gltf()
        self.gltf = g
        self.tex_png = mc.png_bytes(8, 8, 150)
        self.mask_png = mc.png_bytes(VIEW_W, VIEW_H, 200)
        self.env_hdr = mc.hdr_bytes(8, 4, [128, 128, 128, 129])
        self.env_exr = mc.exr_bytes(8, 4, grey_texels(8, 4))
        self.env_pfm = mc.pfm_bytes(4, 2, [0.5] * 24)
        self.strokes = base_strokes()
        work.mkdir(parents=True, exist_ok=True)
        for rel, data in self.files().items():
            p = work / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data if isinstance(data, bytes) else data.encode())
        jpgs = {}
        for name, res in (("tex.jpg", "8x8"), ("mask.jpg", f"{VIEW_W}x{VIEW_H}")):
            out = work / name
            r = subprocess.run(
                [exe, "render", "in/scene.gltf", "--res", res, "--spp", "1", "-o", str(out)],
                cwd=work,
                capture_output=True,
                text=True,
                timeout=120,
            )
            if r.returncode != 0:
                sys.exit(f"sweep: cannot render the base {name}: {r.stderr.strip()}")
            jpgs[name] = out.read_bytes()
        self.tex_jpg, self.mask_jpg = jpgs["tex.jpg"], jpgs["mask.jpg"]
        self.tex_hdr = mc.hdr_bytes(8, 8, [100, 110, 120, 128])

    def files(self, strokes=None, gltf=None, extra=None):
        """The standard input folder: scene, buffer, texture, mask, env maps, stroke file;
        `extra` files added or replaced."""
        f = scene_files(gltf or self.gltf)
        f.update(
            {
                "in/tex.png": self.tex_png,
                "in/mask.png": self.mask_png,
                "in/env.hdr": self.env_hdr,
                "in/strokes.json": json.dumps(strokes or self.strokes, indent=1),
            }
        )
        f.update(extra or {})
        return f


RENDER = ["render", "in/scene.gltf", "--env", "in/env.hdr", "--res", "8x8", "--spp", "1"]
SCULPT = ["sculpt", "in/scene.gltf", "--strokes", "in/strokes.json", "--field", "texture:64"]
BAKE = ["bake", "in/scene.gltf", "--size", "16"]
INFO = ["info", "in/scene.gltf"]
COMMANDS = {
    "render": RENDER + ["-o", "out/o.png"],
    "sculpt": SCULPT + ["-o", "out/s.gltf"],
    "bake": BAKE + ["-o", "out/t.png", "--gltf", "out/b.gltf"],
    "info": INFO,
}


# ---- the cases ---------------------------------------------------------------------------


class Cases:
    def __init__(self):
        self.list = []

    def add(self, family, name, files, args, hostile, expect=None, note=""):
        self.list.append(
            {
                "family": family,
                "name": name,
                "files": files,
                "args": args,
                "hostile": hostile,
                "expect": expect,
                "note": note,
            }
        )


def baseline(cs, b):
    for cmd, args in COMMANDS.items():
        cs.add("baseline", cmd, b.files(), args, False, expect=0)
    cs.add(
        "baseline",
        "render_exr_env",
        b.files(extra={"in/env.exr": b.env_exr}),
        RENDER[:3] + ["in/env.exr"] + RENDER[4:] + ["-o", "out/o.exr"],
        False,
        expect=0,
    )
    cs.add(
        "baseline",
        "render_pfm_env",
        b.files(extra={"in/env.pfm": b.env_pfm}),
        RENDER[:3] + ["in/env.pfm"] + RENDER[4:] + ["-o", "out/o.png"],
        False,
        expect=0,
    )
    for ext in ("jpg", "hdr"):  # (tinygltf decodes PNG, JPEG and HDR textures)
        g = base_gltf(f"tex.{ext}")
        files = b.files(gltf=g, extra={f"in/tex.{ext}": getattr(b, f"tex_{ext}")})
        cs.add("baseline", f"texture_{ext}", files, COMMANDS["render"], False, expect=0)
    cs.add(
        "baseline",
        "mask_jpg",
        b.files(strokes=base_strokes("mask.jpg"), extra={"in/mask.jpg": b.mask_jpg}),
        COMMANDS["sculpt"],
        False,
        expect=0,
    )
    cs.add(
        "baseline",
        "glb",
        {"in/scene.glb": b.gltf.glb(), "in/tex.png": b.tex_png},
        ["render", "in/scene.glb", "--res", "8x8", "--spp", "1", "-o", "out/o.png"],
        False,
        expect=0,
    )
    cs.add(
        "baseline",
        "sculpt_render",
        b.files(),
        COMMANDS["sculpt"] + ["--render", "out/r.png"],
        False,
        expect=0,
    )


def corpus(cs):
    for c in mc.make_cases():
        files = {"in/" + rel: data for rel, data in c["files"].items()}
        args = [a.replace("{in}", "in").replace("{out}", "out") for a in c["args"]]
        expect = None if c["known_gap"] else c["exit"]
        cs.add("corpus", c["name"], files, args, True, expect=expect, note=c["needle"])


# Field kinds of the glTF document and which values are hostile for each (DESIGN §4: data
# that cannot be read, out-of-range references, non-finite/absurd numbers are errors;
# points and lines are skipped with a warning). 0 and 1 as indices are valid references
# unless the array is that short; offsets of 0 or 1 are readable.
VALUES = [-1, 0, 1, 1e308, -1e308, 2**31, 2**64, "x", MISSING]


def hostile_value(kind, v, n=None, required=False):
    if v is MISSING:
        return required
    if kind == "index":
        return v == "x" or not (0 <= v < n) or isinstance(v, float)
    if kind in ("count", "length"):
        return True
    if kind == "offset":
        return v == "x" or v < 0 or v > 1
    if kind == "stride":
        return v != 0
    if kind in ("enum", "string"):
        return True
    if kind == "mode":
        return v not in (2, 3, 4, 5, 6)  # 0 points, 1 lines: skipped with a warning
    if v == "x":
        return required
    if kind == "float":
        return abs(v) > 1e38
    if kind == "unit":  # [0, 1]
        return not (0 <= v <= 1)
    if kind == "positive":
        return not (0 < v < 1e38)
    if kind == "yfov":
        return not (0 < v < 3.14159)
    if kind == "nonneg":
        return not (0 <= v < 1e38)
    raise ValueError(kind)


def gltf_fields(doc):
    """(path, kind, array length for indices, required) of the document's fields."""
    f = []
    for i in range(len(doc["accessors"])):
        f += [
            (("accessors", i, "bufferView"), "index", len(doc["bufferViews"]), False),
            (("accessors", i, "byteOffset"), "offset", None, False),
            (("accessors", i, "componentType"), "enum", None, True),
            (("accessors", i, "count"), "count", None, True),
            (("accessors", i, "type"), "string", None, True),
        ]
    for i in range(len(doc["bufferViews"])):
        f += [
            (("bufferViews", i, "buffer"), "index", 1, True),
            (("bufferViews", i, "byteOffset"), "offset", None, False),
            (("bufferViews", i, "byteLength"), "length", None, True),
            (("bufferViews", i, "byteStride"), "stride", None, False),
        ]
    f += [(("buffers", 0, "byteLength"), "length", None, True)]
    f += [(("buffers", 0, "uri"), "string", None, True)]
    pbr = ("materials", 0, "pbrMetallicRoughness")
    an = ("materials", 0, "extensions", "KHR_materials_anisotropy")
    f += [
        (pbr + ("metallicFactor",), "unit", None, False),
        (pbr + ("roughnessFactor",), "unit", None, False),
        (pbr + ("baseColorTexture", "index"), "index", 1, True),
        (an + ("anisotropyStrength",), "unit", None, False),
        (an + ("anisotropyRotation",), "float", None, False),
        (("textures", 0, "source"), "index", 1, False),
    ]
    prim = ("meshes", 0, "primitives", 0)
    n_acc = len(doc["accessors"])
    f += [
        (prim + ("indices",), "index", n_acc, False),
        (prim + ("material",), "index", 1, False),
        (prim + ("mode",), "mode", None, False),
        (prim + ("attributes", "POSITION"), "index", n_acc, True),
        (prim + ("attributes", "NORMAL"), "index", n_acc, False),
        (prim + ("attributes", "TEXCOORD_0"), "index", n_acc, False),
    ]
    f += [
        (("nodes", 0, "mesh"), "index", 1, False),
        (("nodes", 1, "camera"), "index", 1, False),
        (("nodes", 2, "extensions", "KHR_lights_punctual", "light"), "index", 1, True),
    ]
    for n in range(3):
        for k in range(3):
            f.append((("nodes", n, "translation", k), "float", None, False))
    for k in range(3):
        f.append((("nodes", 0, "scale", k), "float", None, False))
    for k in range(4):
        f.append((("nodes", 0, "rotation", k), "float", None, False))
    cam = ("cameras", 0, "perspective")
    f += [
        (cam + ("yfov",), "yfov", None, True),
        (cam + ("znear",), "positive", None, True),
        (cam + ("zfar",), "positive", None, False),
        (cam + ("aspectRatio",), "positive", None, False),
    ]
    light = ("extensions", "KHR_lights_punctual", "lights", 0)
    f += [
        (light + ("intensity",), "nonneg", None, False),
        (light + ("type",), "string", None, True),
    ]
    for k in range(3):
        f.append((light + ("color", k), "unit", None, False))
    f += [(("scene",), "index", 1, False)]
    for k in range(3):
        f.append((("scenes", 0, "nodes", k), "index", 3, False))
    f += [(("asset", "version"), "string", None, True)]
    return f


def set_path(doc, path, value):
    node = doc
    for p in path[:-1]:
        node = node[p]
    last = path[-1]
    if value is MISSING:
        if isinstance(node, list):
            del node[last]
        else:
            node.pop(last, None)
    else:
        node[last] = value


def gltf_json(cs, b, rng):
    """One value of VALUES per field (seeded), each scene run by one of the commands."""
    g0 = base_gltf()
    text0 = json.loads(g0.gltf_text(embed=False, uri="scene.bin"))
    cmds = ["render", "info", "bake", "sculpt"]
    for i, (path, kind, n, required) in enumerate(gltf_fields(text0)):
        for v in rng.sample(VALUES, 1):
            if kind == "string" and isinstance(v, str):
                v = "nonsense"
            doc = json.loads(json.dumps(text0))
            set_path(doc, path, v)
            label = "missing" if v is MISSING else repr(v)
            cmd = cmds[(i + len(cs.list)) % len(cmds)]
            files = b.files()
            files["in/scene.gltf"] = json.dumps(doc)
            name = ".".join(str(p) for p in path) + "=" + label
            cs.add("gltf_json", name, files, COMMANDS[cmd], hostile_value(kind, v, n, required))


def gltf_bin(cs, b, rng):
    g = b.gltf
    blob = bytes(g.blob)
    for at in (0, 1, len(blob) // 4, len(blob) // 2, len(blob) - 4, len(blob) - 1):
        files = b.files()
        files["in/scene.bin"] = blob[:at]
        cs.add("gltf_bin", f"truncated_at_{at}", files, COMMANDS["render"], True)
    files = b.files()
    files["in/scene.bin"] = blob + b"\0" * 16
    cs.add("gltf_bin", "longer_than_declared", files, COMMANDS["render"], False)
    for _ in range(16):
        at = rng.randrange(len(blob))
        x = rng.randrange(1, 256)
        m = bytearray(blob)
        m[at] ^= x
        files = b.files()
        files["in/scene.bin"] = bytes(m)
        cs.add(
            "gltf_bin",
            f"flip_{at}_x{x:02x}",
            files,
            COMMANDS[rng.choice(["render", "sculpt"])],
            False,
        )
    idx_view = g.doc["bufferViews"][g.doc["accessors"][3]["bufferView"]]
    for k, v in [(0, 4), (2, 77), (4, 0xFFFFFFFF), (5, 2**31), (1, 6), (3, 0x10000)]:
        m = bytearray(blob)
        struct.pack_into("<I", m, idx_view["byteOffset"] + 4 * k, v)
        files = b.files()
        files["in/scene.bin"] = bytes(m)
        cmd = rng.choice(["render", "sculpt", "bake", "info"])
        cs.add("gltf_bin", f"index{k}={v}", files, COMMANDS[cmd], True)
    for acc_i, attr in [(0, "position"), (1, "normal"), (2, "texcoord")]:
        for v in (float("nan"), float("-inf")):
            gm = base_gltf()
            n = {0: 3, 1: 3, 2: 2}[acc_i]
            gm.set_float(acc_i, rng.randrange(4), rng.randrange(n), v)
            files = b.files()
            files["in/scene.bin"] = bytes(gm.blob)
            cmd = rng.choice(["render", "sculpt", "bake"])
            cs.add("gltf_bin", f"{v}_in_{attr}", files, COMMANDS[cmd], True)


def glb(cs, b, rng):
    data = b.gltf.glb()
    json_len = struct.unpack_from("<I", data, 12)[0]
    bin_at = 20 + json_len
    bin_len = struct.unpack_from("<I", data, bin_at)[0]
    args = ["render", "in/scene.glb", "--res", "8x8", "--spp", "1", "-o", "out/o.png"]

    def add(name, d, hostile):
        cs.add("glb", name, {"in/scene.glb": d, "in/tex.png": b.tex_png}, args, hostile)

    def patched(at, fmt, value):
        m = bytearray(data)
        struct.pack_into(fmt, m, at, value)
        return bytes(m)

    for at in (
        0,
        4,
        11,
        12,
        19,
        20,
        bin_at - 1,
        bin_at,
        bin_at + 8,
        bin_at + 8 + bin_len // 2,
        len(data) - 1,
    ):
        add(f"truncated_at_{at}", data[:at], True)
    for v in (0, 11, len(data) - 1, len(data) + 1, 0xFFFFFFFF):
        add(f"total_length={v}", patched(8, "<I", v), True)
    for v in (0, 1, json_len - 4, json_len + 4, 2**31, 0xFFFFFFFF):
        add(f"json_chunk_length={v}", patched(12, "<I", v), True)
    for v in (0, 4, bin_len - 4, bin_len + 4, 0xFFFFFFFF):
        add(f"bin_chunk_length={v}", patched(bin_at, "<I", v), True)
    add("json_chunk_type", patched(16, "4s", b"JSOX"), True)
    add("bin_chunk_type", patched(bin_at + 4, "4s", b"BIX\0"), True)
    add("trailing_bytes", data + b"\0" * 8, True)
    for _ in range(14):
        at = rng.randrange(len(data))
        x = rng.randrange(1, 256)
        m = bytearray(data)
        m[at] ^= x
        add(f"flip_{at}_x{x:02x}", bytes(m), False)


def truncations(data):
    n = len(data)
    return sorted({0, 8, n // 4, n // 2, (9 * n) // 10})


def png_declared(w, h):
    """A valid 8x8 PNG whose IHDR claims w x h (the IHDR CRC recomputed)."""
    import zlib

    m = bytearray(mc.png_bytes(8, 8, 150))
    struct.pack_into(">II", m, 16, w, h)
    struct.pack_into(">I", m, 29, zlib.crc32(bytes(m[12:29])) & 0xFFFFFFFF)
    return bytes(m)


def images(cs, b, rng):
    """Textures (render) and stroke masks (sculpt)."""
    sources = {
        ("texture", "png"): b.tex_png,
        ("texture", "jpg"): b.tex_jpg,
        ("texture", "hdr"): b.tex_hdr,
        ("mask", "png"): b.mask_png,
        ("mask", "jpg"): b.mask_jpg,
    }

    def add(role, ext, name, data, hostile):
        if role == "texture":
            files = b.files(gltf=base_gltf(f"tex.{ext}"))
            files[f"in/tex.{ext}"] = data
            args = COMMANDS[rng.choice(["render", "bake"])]
        else:
            files = b.files(strokes=base_strokes(f"mask.{ext}"))
            files[f"in/mask.{ext}"] = data
            args = COMMANDS["sculpt"]
        cs.add("images", f"{role}_{ext}_{name}", files, args, hostile)

    for (role, ext), data in sources.items():
        for at in truncations(data):
            add(role, ext, f"truncated_at_{at}", data[:at], True)
        for _ in range(3):
            at = rng.randrange(len(data))
            x = rng.randrange(1, 256)
            m = bytearray(data)
            m[at] ^= x
            add(role, ext, f"flip_{at}_x{x:02x}", bytes(m), False)
    for role in ("texture", "mask"):
        for w, h in [(100000, 100000), (0, 0), (2**31 - 1, 1), (1, 2**31 - 1), (16, 16)]:
            add(role, "png", f"declares_{w}x{h}", png_declared(w, h), True)
        for w, h in [(65535, 65535), (0, 0)]:
            add(role, "jpg", f"declares_{w}x{h}", mc.jpeg_header(w, h), True)
    for w, h in [(100000, 100000), (0, 1)]:
        add("texture", "hdr", f"declares_{w}x{h}", mc.hdr_header(w, h) + b"\x80" * 64, True)


def envmaps(cs, b, rng):
    def add(ext, name, data, hostile):
        files = b.files()
        files[f"in/env.{ext}"] = data
        args = ["render", "in/scene.gltf", "--env", f"in/env.{ext}", "--res", "8x8", "--spp", "1"]
        args += ["-o", "out/o.png"]
        cs.add("envmaps", f"{ext}_{name}", files, args, hostile)

    sources = {"hdr": b.env_hdr, "exr": b.env_exr, "pfm": b.env_pfm}
    for ext, data in sources.items():
        for at in truncations(data):
            add(ext, f"truncated_at_{at}", data[:at], True)
        for _ in range(2):
            at = rng.randrange(len(data))
            x = rng.randrange(1, 256)
            m = bytearray(data)
            m[at] ^= x
            add(ext, f"flip_{at}_x{x:02x}", bytes(m), False)
    for label, v in [
        ("nan", float("nan")),
        ("inf", float("inf")),
        ("-inf", float("-inf")),
        ("1e30", 1e30),
    ]:
        vals = [0.5] * 24
        vals[rng.randrange(24)] = v
        add("pfm", f"texel_{label}", mc.pfm_bytes(4, 2, vals), True)
        tex = grey_texels(8, 4)
        k = rng.randrange(8 * 4)
        tex[3 * k : 3 * k + 3] = [v, 0.3, 0.4]
        add("exr", f"texel_{label}", mc.exr_bytes(8, 4, tex), True)
    add("pfm", "texel_negative", mc.pfm_bytes(4, 2, [0.5] * 23 + [-2.0]), True)
    add(
        "hdr",
        "texel_exponent_255",
        mc.hdr_header(8, 4) + bytes([128, 128, 128, 129]) * 31 + bytes([200, 1, 1, 255]),
        True,
    )
    add("hdr", "declares_100000x100000", mc.hdr_header(100000, 100000) + b"\x80" * 64, True)
    add("pfm", "declares_100000x100000", b"PF\n100000 100000\n-1.0\n" + b"\0" * 96, True)
    add("pfm", "declares_-4x2", b"PF\n-4 2\n-1.0\n" + b"\0" * 96, True)
    add("pfm", "declares_0x2", b"PF\n0 2\n-1.0\n", True)
    huge = mc.exr_bytes(8, 4, grey_texels(8, 4), (100000, 100000))
    add("exr", "declares_100000x100000", huge, True)


def strokes(cs, b, rng):
    """Every field of the base stroke file mutated; sculpt replays it."""
    base = b.strokes
    stroke_vals = {
        "tool": [("paint", True), (7, True), (MISSING, True)],
        "light": [
            (-1, True),
            (99, True),
            ("x", True),
            (1e308, True),
            ({"direction": [0, 0, 0]}, True),
            (MISSING, False),
        ],
        "radius": [(-1, True), (0, True), (1e308, True), ("x", True), (MISSING, False)],
        "hardness": [(-1, True), (2, True), (1e308, True), ("x", True), (MISSING, False)],
        "strength": [(-1, True), (2, True), (1e308, True), ("x", True), (MISSING, False)],
        "spacing": [(-1, True), (0, True), (1e308, True), ("x", True), (MISSING, False)],
        "points": [
            ([], True),
            ("x", True),
            (MISSING, True),
            ([[1e308, 2]], True),
            ([[1]], True),
            ([[1, 2, -1]], True),
            ([[1, 2, 5]], True),
            ([[1, 2, 0.5, 7]], True),
            ([[i % VIEW_W, 5] for i in range(100000)], False),
            ([[i % VIEW_W, 5] for i in range(100001)], True),
        ],
        "mask": [("nomask.png", True), (7, True), ("strokes.json", True), ("", True)],
        "value": [(-1, True), (1e308, True), ("x", True), (MISSING, False)],
        "foo": [(1, True)],
    }
    cases = []
    for si, s in enumerate(base["views"][0]["strokes"]):
        for key, vals in stroke_vals.items():
            if key not in s and key != "foo":
                continue
            for v, hostile in vals:
                if isinstance(v, list) and len(v) > 1000 and si != 0:
                    continue  # the 1e5-point strokes on the first stroke only
                cases.append((("views", 0, "strokes", si, key), v, hostile))
    view_vals = {
        "width": [
            (0, True),
            (-1, True),
            (1e308, True),
            ("x", True),
            (MISSING, True),
            (32769, True),
        ],
        "height": [(0, True), (1e308, True), (MISSING, True)],
        "camera": [
            ("nocam", True),
            (7, True),
            (MISSING, True),
            ({"eye": [0, 0, 0], "target": [0, 0, 0]}, True),
            ({"eye": [0, 0, 4], "target": [0, 0, 0], "yfov_deg": 0}, True),
            ({"eye": [0, 0, 4], "target": [0, 0, 0], "yfov_deg": 180}, True),
            ({"eye": [1e308, 0, 4], "target": [0, 0, 0]}, True),
            ({"eye": [0, 0, 4], "target": [0, 0, 0], "up": [0, 0, 1]}, True),
        ],
        "name": [(7, True), (MISSING, False)],
        "strokes": [("x", True), (MISSING, True), ([], False)],
    }
    for key, vals in view_vals.items():
        for v, hostile in vals:
            cases.append((("views", rng.randrange(2), key), v, hostile))
    for v, hostile in [(2, True), ("1", True), (MISSING, True), (1e308, True)]:
        cases.append((("microsculpt_strokes",), v, hostile))
    for v, hostile in [("x", True), (MISSING, True), ([], False)]:
        cases.append((("views",), v, hostile))
    # Every benign mutation and 60 of the hostile ones (seeded), in the order above.
    hostile_at = [i for i, c in enumerate(cases) if c[2]]
    picked = set(rng.sample(hostile_at, min(len(hostile_at), 60)))
    chosen = [c for i, c in enumerate(cases) if not c[2] or i in picked]
    for path, v, hostile in chosen:
        doc = json.loads(json.dumps(base))
        set_path(doc, path, v)
        if isinstance(v, list) and len(v) > 1000:
            label = f"{len(v)}_points"
        else:
            label = "missing" if v is MISSING else json.dumps(v)
        name = ".".join(str(p) for p in path) + "=" + label
        cs.add("strokes", name[:120], b.files(strokes=doc), COMMANDS["sculpt"], hostile)
    text = json.dumps(base).replace("[10, 10]", "[1e999, 10]")
    cs.add(
        "strokes",
        "point_1e999",
        b.files(strokes=None, extra={"in/strokes.json": text}),
        COMMANDS["sculpt"],
        True,
    )
    cs.add(
        "strokes",
        "truncated_json",
        b.files(extra={"in/strokes.json": json.dumps(base)[:200]}),
        COMMANDS["sculpt"],
        True,
    )
    cs.add(
        "strokes",
        "not_utf8",
        b.files(extra={"in/strokes.json": b"\xff\xfe{"}),
        COMMANDS["sculpt"],
        True,
    )


def cli(cs, b):
    out_png = ["-o", "out/o.png"]
    render_bad = {
        "--spp": ["0", "-1", "2147483648", "1e308", "nan", "x", str((1 << 20) + 1)],
        "--res": ["-8x8", "8x-8", "99999999999x8", "8x8x8", "1e3x8", "8x", "x8", "32769x1"],
        "--max-depth": ["0", "-1", "1025", "2147483648", "x"],
        "--seed": ["-1", "4294967296", "x"],
        "--threads": ["1025", "1e308", "x"],
        "--crop": ["-1,0,4,4", "0,0,9,9", "4,4,2,2", "0,0,0,0", "a,b,c,d", "1,2,3"],
        "--aov": ["bogus", "albedo,,normal"],
        "--sampler": ["bogus"],
        "--env-strategy": ["bogus"],
        "--exposure": ["nan", "inf", "1e308"],
        "--field-spacing": ["0", "1", "-1", "4097", "2147483648"],
        "--camera": ["nosuch"],
        "--lookat": ["0,0,4", "0,0,4:0,0,4", "0,0,4:0,0,0:1", "1e39,0,0:0,0,0"],
        "--up": ["0,0,0", "0,0,1e39"],
        "--fov": ["180", "-1", "nan"],
        "--env-rotate": ["nan", "inf", "1e308"],
        "--env-intensity": ["-1", "nan", "inf", "1e308"],
        "--light": [
            "point:nan,0,0",
            "point:1e39,0,0",
            "dir:0,0,0",
            "bogus:1",
            "point:0,0,0:-1,1,1",
            "spot:0,2,0:0,-1,0:40,20",
            "spot:0,2,0:0,0,0:10,20",
            "point:0,1,2:1e39,1,1",
        ],
        "--env": ["in/nothere.hdr", "in"],
    }
    for opt, vals in render_bad.items():
        for v in vals:
            extra = ["--lookat", "0,0,4:0,0,0"] if opt in ("--up", "--fov") else []
            cs.add("cli", f"render {opt} {v}", b.files(), RENDER + extra + [opt, v] + out_png, True)
    for v in ("out/o.bmp", "out/missing/o.png", "out", ""):
        cs.add("cli", f"render -o {v}", b.files(), RENDER + ["-o", v], True)
    cs.add(
        "cli", "render --aov albedo png", b.files(), RENDER + ["--aov", "albedo"] + out_png, True
    )
    sculpt_bad = {
        "--field": [
            "bogus",
            "texture:0",
            "texture:-1",
            "texture:16385",
            "texture:1e308",
            "texture:x",
            "vertex:5",
        ],
        "--spp": ["0", "-1", str((1 << 20) + 1)],
        "--max-depth": ["0", "-1", "1025"],
        "--exposure": ["nan", "inf"],
        "--threads": ["-1"],
    }
    for opt, vals in sculpt_bad.items():
        for v in vals:
            args = ["sculpt", "in/scene.gltf", "--strokes", "in/strokes.json", opt, v]
            if opt != "--field":
                args += ["--field", "texture:64"]
            args += ["-o", "out/s.gltf", "--render", "out/r.png"]
            cs.add("cli", f"sculpt {opt} {v}", b.files(), args, True)
    for v in ("out/s.obj", "out/missing/s.gltf"):
        cs.add("cli", f"sculpt -o {v}", b.files(), SCULPT + ["-o", v], True)
    cs.add(
        "cli",
        "sculpt --render out/r.bmp",
        b.files(),
        COMMANDS["sculpt"] + ["--render", "out/r.bmp"],
        True,
    )
    bake_bad = {
        "--size": ["0", "-1", "32769", "x", "1e308"],
        "--encoding": ["bogus", "", "KHR"],
        "--padding": ["-1", "251", "x"],
        "--supersample": ["0", "17", "-1"],
        "--png-bits": ["0", "7", "32"],
        "--exr-type": ["bogus"],
        "--mesh": ["nosuch", "quad/7"],
        "--udim": ["5"],
        "--threads": ["-1", "100000"],
    }
    for opt, vals in bake_bad.items():
        for v in vals:
            args = ["bake", "in/scene.gltf", opt, v]
            if opt != "--size":
                args += ["--size", "16"]
            cs.add("cli", f"bake {opt} {v}", b.files(), args + ["-o", "out/t.png"], True)
    for o, g in (("out/t.bmp", None), ("out/t.png", "out/b.obj"), ("out/missing/t.png", None)):
        cs.add(
            "cli",
            f"bake -o {o} --gltf {g}",
            b.files(),
            BAKE + ["-o", o] + (["--gltf", g] if g else []),
            True,
        )
    for args in (
        ["info"],
        ["info", "in/nothere.gltf"],
        ["info", "in"],
        ["info", "in/scene.gltf", "extra"],
        ["info", "in/scene.gltf", "--bogus"],
        ["bogus"],
        [],
    ):
        cs.add("cli", " ".join(args) or "(no args)", b.files(), args, True)
    for opt, v in [
        ("--res", "0x0"),
        ("--spp", "0"),
        ("--spp", "-1"),
        ("--threads", "-1"),
        ("--exposure", "nan"),
        ("--res", "32769x2"),
    ]:
        cs.add("cli", f"demo {opt} {v}", {}, ["demo", "-o", "out/demo", opt, v], True)
    for opt, v in [
        ("--port", "-1"),
        ("--port", "65536"),
        ("--port", "x"),
        ("--spp", "0"),
        ("--spp", "65537"),
        ("--res", "0x0"),
        ("--max-depth", "0"),
        ("--field-spacing", "1"),
        ("--exposure", "nan"),
        ("--host", ""),
        ("--field", "texture:0"),
    ]:
        args = ["serve", "in/scene.gltf", "-o", "out/srv", opt, v]
        cs.add("cli", f"serve {opt} {v!r}", b.files(), args, True)


def onto_inputs(cs, b):
    """Each output option aimed at each input, four spellings; side files onto inputs."""
    inputs = {
        "scene": "scene.gltf",
        "bin": "scene.bin",
        "tex": "tex.png",
        "env": "env.hdr",
        "mask": "mask.png",
        "strokes": "strokes.json",
    }
    outputs = [
        ("render", "-o", ".png", RENDER, ["scene", "bin", "tex", "env"], []),
        ("sculpt", "-o", ".gltf", SCULPT + ["--env", "in/env.hdr"], list(inputs), []),
        (
            "sculpt",
            "--render",
            ".png",
            SCULPT + ["--env", "in/env.hdr"],
            list(inputs),
            ["-o", "out/s.gltf"],
        ),
        ("bake", "-o", ".png", BAKE + ["--env", "in/env.hdr"], ["scene", "bin", "tex", "env"], []),
        (
            "bake",
            "--gltf",
            ".gltf",
            BAKE + ["--env", "in/env.hdr"],
            ["scene", "bin", "tex", "env"],
            ["-o", "out/t.png"],
        ),
    ]
    for cmd, opt, ext, args, targets, rest in outputs:
        for t in targets:
            name = inputs[t]
            spellings = {
                "relative": (f"in/{name}", {}),
                "dotdot": (f"out/../in/{name}", {}),
                "symlink": (f"links/{t}{ext}", {f"links/{t}{ext}": ("symlink", f"../in/{name}")}),
                "hardlink": (f"links/{t}{ext}", {f"links/{t}{ext}": ("hardlink", f"in/{name}")}),
            }
            for how, (path, extra) in spellings.items():
                files = b.files(extra=extra)
                cs.add(
                    "onto_inputs",
                    f"{cmd} {opt} {how} {name}",
                    files,
                    args + rest + [opt, path],
                    True,
                )
    # Side files of the export onto inputs: the .bin of in/b.gltf is the scene's buffer; the
    # texture s_anisotropy_0.png of in/s.gltf is the scene's texture; bake --udim's tile.
    # Refusing and writing the side file under another name are both right: these are not
    # marked hostile, what they measure is that the input stays as it was.
    g = base_gltf()
    files = b.files()
    del files["in/scene.gltf"], files["in/scene.bin"]
    files.update(scene_files(g, name="a", bin_name="b.bin"))
    sc = ["sculpt", "in/a.gltf", "--strokes", "in/strokes.json", "--field", "texture:64"]
    cs.add(
        "onto_inputs",
        "sculpt -o in/b.gltf (its .bin is the scene's)",
        files,
        sc + ["-o", "in/b.gltf"],
        False,
    )
    cs.add(
        "onto_inputs",
        "bake --gltf in/b.gltf (its .bin is the scene's)",
        files,
        ["bake", "in/a.gltf", "--size", "16", "-o", "out/t.png", "--gltf", "in/b.gltf"],
        False,
    )
    g = base_gltf("s_anisotropy_0.png")
    files = b.files(gltf=g, extra={"in/s_anisotropy_0.png": b.tex_png})
    cs.add(
        "onto_inputs",
        "sculpt -o in/s.gltf (its texture is the scene's)",
        files,
        SCULPT + ["-o", "in/s.gltf"],
        False,
    )
    cs.add(
        "onto_inputs",
        "bake --gltf in/s.gltf (its texture is the scene's)",
        files,
        BAKE + ["-o", "out/t.png", "--gltf", "in/s.gltf"],
        False,
    )
    g = base_gltf("t.1001.png")
    files = b.files(gltf=g, extra={"in/t.1001.png": b.tex_png})
    cs.add(
        "onto_inputs",
        "bake --udim -o in/t.png (its tile is the texture)",
        files,
        BAKE + ["--udim", "-o", "in/t.png"],
        False,
    )


FAMILIES = {
    "baseline": lambda cs, b, rng: baseline(cs, b),
    "corpus": lambda cs, b, rng: corpus(cs),
    "gltf_json": gltf_json,
    "gltf_bin": gltf_bin,
    "glb": glb,
    "images": images,
    "envmaps": envmaps,
    "strokes": strokes,
    "cli": lambda cs, b, rng: cli(cs, b),
    "onto_inputs": lambda cs, b, rng: onto_inputs(cs, b),
}


def make_cases(b, seed, families):
    cs = Cases()
    for fam, gen in FAMILIES.items():
        if fam in families:
            gen(cs, b, random.Random(f"{seed}:{fam}"))
    return cs.list


# ---- running and classifying -------------------------------------------------------------


def write_files(d, files):
    links = []
    for rel, data in files.items():
        p = d / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        if data is None:
            p.mkdir(exist_ok=True)
        elif isinstance(data, tuple):
            links.append((p, data))
        else:
            p.write_bytes(data if isinstance(data, bytes) else data.encode())
    for p, (kind, target) in links:
        if kind == "symlink":
            os.symlink(target, p)
        else:
            os.link(d / target, p)


def snapshot(d):
    """{relative path: digest} of everything under d (symlinks by their target)."""
    snap = {}
    for dirpath, dirnames, filenames in os.walk(d):
        for name in dirnames + filenames:
            p = pathlib.Path(dirpath) / name
            rel = str(p.relative_to(d))
            if p.is_symlink():
                snap[rel] = "link:" + os.readlink(p)
            elif p.is_dir():
                snap[rel] = "dir"
            else:
                h = hashlib.sha256()
                with open(p, "rb") as f:
                    for chunk in iter(lambda: f.read(1 << 20), b""):
                        h.update(chunk)
                snap[rel] = h.hexdigest()
    return snap


def limit_child():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def stderr_problem(code, stderr):
    lines = [l for l in stderr.splitlines() if l.strip()]
    for l in lines:
        if NOISE.search(l) and not l.startswith("microsculpt:"):  # a library's own line
            return "noise: " + l[:200]
        if len(l) > 1000:
            return "line of %d characters" % len(l)
    errors = [l for l in lines if not l.startswith(WARNING)]
    if code == 0:
        return "stray stderr: " + errors[0][:200] if errors else None
    if code == 1:
        if len(errors) != 1 or not errors[0].startswith("microsculpt:"):
            return "%d error lines, expected one 'microsculpt:' line" % len(errors)
        return None
    if code == 2:
        body = [l for l in errors if l != USAGE_TAIL]
        if len(body) != 1:
            return "%d usage lines, expected one" % len(body)
        return None
    return None


def run_case(exe, d, case, timeout):
    if d.exists():
        shutil.rmtree(d)
    (d / "in").mkdir(parents=True)
    (d / "out").mkdir()
    write_files(d, case["files"])
    before = snapshot(d)
    t0 = time.monotonic()
    rec = {k: case[k] for k in ("family", "name", "args", "hostile", "expect", "note")}
    try:
        r = subprocess.run(
            [exe, *case["args"]],
            cwd=d,
            capture_output=True,
            timeout=timeout,
            preexec_fn=limit_child,
            stdin=subprocess.DEVNULL,
        )
        code, stderr, timed_out = r.returncode, r.stderr.decode(errors="replace"), False
    except subprocess.TimeoutExpired as e:
        code, timed_out = None, True
        stderr = (e.stderr or b"").decode(errors="replace")
    rec["seconds"] = round(time.monotonic() - t0, 3)
    after = snapshot(d)
    lines = [l for l in stderr.splitlines() if l.strip()]
    rec["exit"] = code
    rec["signal"] = -code if code is not None and code < 0 else None
    rec["timeout"] = timed_out
    rec["stderr_last"] = lines[-1][:300] if lines else ""
    rec["warned"] = any(l.startswith(WARNING) for l in lines)
    changed = [p for p, h in before.items() if not p.startswith("out/") and after.get(p) != h]
    left = []
    if code != 0:  # a failure leaves nothing: no output, no side file anywhere
        left = [p for p in after if p not in before or p.startswith("out/")]
    left += [p for p in after if p.endswith(".tmp") or ".tmp." in p.rsplit("/", 1)[-1]]
    rec["changed"] = sorted(set(changed))
    rec["left"] = sorted(set(left))
    rec["bad_stderr"] = None if timed_out or rec["signal"] else stderr_problem(code, stderr)
    rec["silent"] = bool(case["hostile"] and code == 0 and not rec["warned"])
    rec["wrong_exit"] = case["expect"] is not None and code != case["expect"]
    rec["offending"] = bool(
        rec["signal"]
        or timed_out
        or rec["changed"]
        or rec["left"]
        or rec["bad_stderr"]
        or rec["silent"]
        or rec["wrong_exit"]
        or (code is not None and code > 2)
    )
    return rec


COLUMNS = [
    "cases",
    "exit0",
    "exit1",
    "exit2",
    "crash",
    "timeout",
    "changed",
    "left",
    "silent",
    "stderr",
    "wrong_exit",
]


def table(records):
    rows = {}
    for r in records:
        row = rows.setdefault(r["family"], dict.fromkeys(COLUMNS, 0))
        total = rows.setdefault("total", dict.fromkeys(COLUMNS, 0))
        for t in (row, total):
            t["cases"] += 1
            if r["exit"] in (0, 1, 2):
                t["exit%d" % r["exit"]] += 1
            t["crash"] += bool(r["signal"]) or (r["exit"] is not None and r["exit"] > 2)
            t["timeout"] += r["timeout"]
            t["changed"] += bool(r["changed"])
            t["left"] += bool(r["left"])
            t["silent"] += r["silent"]
            t["stderr"] += bool(r["bad_stderr"])
            t["wrong_exit"] += r["wrong_exit"]
    total = rows.pop("total", dict.fromkeys(COLUMNS, 0))
    rows["total"] = total
    return rows


def print_table(rows):
    print("%-12s" % "family" + "".join("%11s" % c for c in COLUMNS))
    for fam, row in rows.items():
        print("%-12s" % fam + "".join("%11d" % row[c] for c in COLUMNS))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("exe")
    ap.add_argument("outdir")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--family", action="append", choices=list(FAMILIES), help="only these")
    ap.add_argument("--keep", action="store_true", help="keep every case folder")
    a = ap.parse_args()
    exe = str(pathlib.Path(a.exe).resolve())
    out = pathlib.Path(a.outdir).resolve()
    if (out / "cases").exists():
        shutil.rmtree(out / "cases")
    b = Base(exe, out / "base")
    cases = make_cases(b, a.seed, a.family or list(FAMILIES))
    names = [f"{i:04d}" for i in range(len(cases))]
    print(
        f"sweep: {len(cases)} cases, {a.jobs} jobs, seed {a.seed}, time limit {a.timeout:g} s",
        flush=True,
    )
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        records = list(
            pool.map(
                lambda ic: run_case(exe, out / "cases" / ic[0], ic[1], a.timeout), zip(names, cases)
            )
        )
    elapsed = time.monotonic() - t0
    for n, r in zip(names, records):
        r["folder"] = f"cases/{n}"
        if not r["offending"] and not a.keep:
            shutil.rmtree(out / "cases" / n, ignore_errors=True)
    rows = table(records)
    print_table(rows)
    offenders = [r for r in records if r["offending"]]
    print(f"\n{len(records)} cases in {elapsed:.0f} s; {len(offenders)} offending")
    for r in offenders:
        what = [
            k
            for k in ("signal", "timeout", "changed", "left", "bad_stderr", "silent", "wrong_exit")
            if r[k]
        ]
        print(f"- [{r['family']}] {r['name']} ({r['folder']}): exit {r['exit']}, {', '.join(what)}")
        print(f"    args: {' '.join(r['args'])}")
        if r["changed"] or r["left"]:
            print(f"    changed {r['changed']} left {r['left']}")
        if r["bad_stderr"]:
            print(f"    stderr: {r['bad_stderr']}")
        print(f"    last stderr line: {r['stderr_last']}")
    (out / "results.json").write_text(
        json.dumps({"seed": a.seed, "seconds": elapsed, "table": rows, "cases": records}, indent=1)
    )
    return 1 if offenders else 0


if __name__ == "__main__":
    sys.exit(main())
