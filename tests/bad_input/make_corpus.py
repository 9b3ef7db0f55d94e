"""The bad-input corpus (issue 10): small malformed scenes, images, stroke files and absurd
CLI values, generated into a folder, one case per entry of the manifest this script
returns (and writes as manifest.json).

Every case is run by tests/cli/test_bad_input.py: `microsculpt <args>` with the inputs in
<root>/<case>/in and outputs aimed at <root>/<case>/out; it must exit with `exit` (1 for bad
input, 2 for a usage error), print exactly one error line containing `needle` (the file or
option it names, and the problem), leave <root>/<case>/out empty, and stay within the
memory and time budgets of the runner.

Usage: python3 make_corpus.py DIR   (writes DIR/<case>/... and DIR/manifest.json)
"""

import base64
import copy
import json
import pathlib
import struct
import sys
import zlib

FLOAT, U8, U16, U32 = 5126, 5121, 5123, 5125


# ---- building blocks ------------------------------------------------------------------


def png_bytes(width, height, value=128, declared=None):
    """An 8-bit grey PNG; `declared` = (w, h) written in IHDR instead of the real size."""
    raw = b"".join(b"\x00" + bytes([value]) * width for _ in range(height))

    def chunk(kind, data):
        return (
            struct.pack(">I", len(data))
            + kind
            + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
        )

    w, h = declared or (width, height)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


def jpeg_header(width, height):
    """The start of a baseline JPEG declaring width x height (no image data)."""
    sof = struct.pack(">BHHB", 8, height, width, 1) + bytes([1, 0x11, 0])
    return b"\xff\xd8" + b"\xff\xc0" + struct.pack(">H", len(sof) + 2) + sof + b"\xff\xd9"


def pfm_bytes(width, height, values):
    """A little-endian RGB PFM (OIIO reads it) with the given floats (row-major RGB)."""
    head = b"PF\n%d %d\n-1.0\n" % (width, height)
    return head + struct.pack("<%df" % len(values), *values)


def hdr_header(width, height):
    """A Radiance .hdr header declaring width x height texels, and no pixels."""
    return b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (height, width)


def hdr_bytes(width, height, rgbe):
    """An uncompressed Radiance .hdr with every texel = rgbe (4 bytes)."""
    return hdr_header(width, height) + bytes(rgbe) * (width * height)


class Gltf:
    """A one-quad glTF (POSITION, NORMAL, TEXCOORD_0, u32 indices) with camera 'cam' at
    z = 4; attributes and documents are edited by the cases before writing."""

    def __init__(self):
        self.blob = bytearray()
        self.doc = {
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": [0, 1]}],
            "nodes": [
                {"mesh": 0, "name": "quad"},
                {"camera": 0, "translation": [0, 0, 4], "name": "cam"},
            ],
            "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.01}}],
            "meshes": [{"name": "quad", "primitives": [{"attributes": {}, "mode": 4}]}],
            "accessors": [],
            "bufferViews": [],
        }
        prim = self.doc["meshes"][0]["primitives"][0]
        pos = [-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0]
        prim["attributes"]["POSITION"] = self.add("f", pos, "VEC3", FLOAT)
        prim["attributes"]["NORMAL"] = self.add("f", [0, 0, 1] * 4, "VEC3", FLOAT)
        prim["attributes"]["TEXCOORD_0"] = self.add("f", [0, 1, 1, 1, 1, 0, 0, 0], "VEC2", FLOAT)
        prim["indices"] = self.add("I", [0, 1, 2, 0, 2, 3], "SCALAR", U32)

    def add(self, fmt, values, typ, ctype):
        while len(self.blob) % 4:
            self.blob.append(0)
        off = len(self.blob)
        self.blob += struct.pack("<%d%s" % (len(values), fmt), *values)
        self.doc["bufferViews"].append(
            {"buffer": 0, "byteOffset": off, "byteLength": len(self.blob) - off}
        )
        n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[typ]
        self.doc["accessors"].append(
            {
                "bufferView": len(self.doc["bufferViews"]) - 1,
                "componentType": ctype,
                "count": len(values) // n,
                "type": typ,
            }
        )
        return len(self.doc["accessors"]) - 1

    @property
    def prim(self):
        return self.doc["meshes"][0]["primitives"][0]

    def set_float(self, accessor, element, component, value):
        """Overwrites one float of an accessor in the blob (NaN/Inf go where JSON cannot)."""
        acc = self.doc["accessors"][accessor]
        view = self.doc["bufferViews"][acc["bufferView"]]
        n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
        at = view["byteOffset"] + 4 * (element * n + component)
        self.blob[at : at + 4] = struct.pack("<f", value)

    def with_texture(self, uri):
        self.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        self.prim["material"] = 0
        self.doc["textures"] = [{"source": 0}]
        self.doc["images"] = [{"uri": uri}]
        return self

    def gltf_text(self, embed=True, uri="scene.bin"):
        doc = copy.deepcopy(self.doc)
        data = bytes(self.blob)
        doc["buffers"] = [
            {
                "byteLength": len(data),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()
                if embed
                else uri,
            }
        ]
        return json.dumps(doc)

    def glb(self):
        doc = copy.deepcopy(self.doc)
        data = bytes(self.blob)
        while len(data) % 4:
            data += b"\0"
        doc["buffers"] = [{"byteLength": len(data)}]
        js = json.dumps(doc).encode()
        while len(js) % 4:
            js += b" "
        total = 12 + 8 + len(js) + 8 + len(data)
        return (
            b"glTF"
            + struct.pack("<II", 2, total)
            + struct.pack("<I", len(js))
            + b"JSON"
            + js
            + struct.pack("<I", len(data))
            + b"BIN\0"
            + data
        )


# ---- the cases ------------------------------------------------------------------------

CASES = []


def case(name, files, args, needle, exit_code=1, known_gap=None):
    """files: {relative path: bytes | str | None (a directory)}; args: the command line
    after `microsculpt`, with {in} and {out} for the case's input and output folders.
    known_gap: why the case does not pass yet (the runner marks it xfail, strict)."""
    CASES.append(
        {
            "name": name,
            "files": files,
            "args": args,
            "needle": needle,
            "exit": exit_code,
            "known_gap": known_gap,
        }
    )


RENDER = ["render", "{in}/scene.gltf", "--res", "8x8", "--spp", "1", "-o", "{out}/o.png"]
RENDER_GLB = ["render", "{in}/scene.glb", "--res", "8x8", "--spp", "1", "-o", "{out}/o.png"]


def scene_case(name, edit, needle, embed=True, extra=None):
    g = Gltf()
    edit(g)
    files = {"scene.gltf": g.gltf_text(embed=embed)}
    if not embed:
        files["scene.bin"] = bytes(g.blob)
    files.update(extra or {})
    case(name, files, RENDER, needle)


def acc(i, **kv):
    return lambda g: g.doc["accessors"][i].update(kv)


def view(i, **kv):
    return lambda g: g.doc["bufferViews"][i].update(kv)


def seq(*fns):
    def run(g):
        for f in fns:
            f(g)

    return run


def make_cases():
    # Counts, offsets and strides past buffers.
    scene_case("accessor_count_past_view", acc(0, count=1000), "scene.gltf: mesh 'quad'")
    scene_case("accessor_offset_past_view", acc(0, byteOffset=4096), "read past the end")
    scene_case("view_offset_past_buffer", view(0, byteOffset=1 << 20), "past the end of buffer")
    scene_case("view_length_past_buffer", view(1, byteLength=1 << 24), "past the end of buffer")
    scene_case("stride_overflow", view(0, byteStride=252), "scene.gltf")
    scene_case("stride_huge", seq(view(0, byteStride=1 << 31), acc(0, count=1 << 30)), "scene.gltf")
    scene_case("stride_smaller_than_element", view(0, byteStride=4), "byteStride 4 is smaller")
    scene_case("accessor_count_4g", acc(3, count=4294967295), "scene.gltf")

    def unbacked_huge(g):
        del g.doc["accessors"][0]["bufferView"]
        g.doc["accessors"][0]["count"] = 1 << 40

    scene_case("accessor_no_view_huge_count", unbacked_huge, "too many elements")
    scene_case(
        "index_out_of_range",
        lambda g: g.blob.__setitem__(
            slice(
                g.doc["bufferViews"][3]["byteOffset"] + 8,
                g.doc["bufferViews"][3]["byteOffset"] + 12,
            ),
            struct.pack("<I", 77),
        ),
        "index 77 out of range",
    )
    scene_case("indices_are_floats", acc(3, componentType=FLOAT), "must be SCALAR unsigned")
    scene_case(
        "accessor_missing", lambda g: g.prim.update(indices=42), "indices accessor out of bounds"
    )
    scene_case("component_type_bogus", acc(0, componentType=1234), "scene.gltf")
    scene_case("attribute_count_mismatch", acc(1, count=3), "has 3 elements but POSITION has 4")

    # Sparse accessors.
    def sparse(indices, count=1, values_view=0, indices_view=3):
        def run(g):
            g.add("I", indices, "SCALAR", U32)
            g.doc["accessors"].pop()  # keep only the view
            g.doc["accessors"][0]["sparse"] = {
                "count": count,
                "indices": {
                    "bufferView": len(g.doc["bufferViews"]) - 1
                    if indices_view == 3
                    else indices_view,
                    "componentType": U32,
                },
                "values": {"bufferView": values_view},
            }

        return run

    scene_case("sparse_index_out_of_range", sparse([9]), "sparse index 9 out of range")
    scene_case("sparse_count_past_views", sparse([0], count=100000), "scene.gltf")
    scene_case("sparse_indices_view_missing", sparse([0], indices_view=99), "bufferView 99")
    scene_case("sparse_values_view_missing", sparse([0], values_view=99), "bufferView 99")

    # Hierarchy.
    scene_case(
        "node_cycle",
        lambda g: (
            g.doc["nodes"][0].update(children=[2]) or g.doc["nodes"].append({"children": [0]})
        ),
        "appears twice in the hierarchy",
    )
    scene_case("node_self_child", lambda g: g.doc["nodes"][0].update(children=[0]), "appears twice")

    def cycle_without_scene(g):
        # No scene: the roots are the nodes nobody lists as a child; nodes 0 and 2 list each
        # other, so no root reaches them (this loaded as an empty scene, exit 0).
        g.doc.pop("scene", None)
        g.doc.pop("scenes", None)
        g.doc["nodes"][0].update(children=[2])
        g.doc["nodes"].append({"children": [0]})

    scene_case("node_cycle_without_scene", cycle_without_scene, "is in or below a cycle")
    scene_case(
        "node_out_of_range",
        lambda g: g.doc["scenes"][0].update(nodes=[0, 1, 7]),
        "node 7 out of range",
    )
    scene_case(
        "mesh_out_of_range", lambda g: g.doc["nodes"][0].update(mesh=5), "mesh 5 out of range"
    )

    def chain(g):
        n = 10**6
        g.doc["nodes"] = [{"children": [i + 1]} for i in range(n - 1)] + [{"mesh": 0}]
        g.doc["scenes"] = [{"nodes": [0]}]

    scene_case("node_chain_1e6", chain, "deeper than 1024 levels")
    scene_case(
        "default_scene_out_of_range",
        lambda g: g.doc.update(scene=3),
        "default scene 3 out of range",
    )

    # NaN / Inf wherever numbers go.
    for attr, acc_i, comp in [("POSITION", 0, 1), ("NORMAL", 1, 2), ("TEXCOORD_0", 2, 0)]:
        for label, v in [("nan", float("nan")), ("inf", float("inf"))]:
            scene_case(
                f"{label}_in_{attr.lower()}",
                lambda g, a=acc_i, c=comp, v=v: g.set_float(a, 2, c, v),
                f"attribute {attr}: non-finite value",
            )

    def tangent_inf(g):
        g.prim["attributes"]["TANGENT"] = g.add("f", [1, 0, 0, 1] * 4, "VEC4", FLOAT)
        g.set_float(g.prim["attributes"]["TANGENT"], 1, 3, float("-inf"))

    scene_case("inf_in_tangent", tangent_inf, "attribute TANGENT: non-finite value")
    scene_case(
        "translation_1e999",
        lambda g: g.doc["nodes"][0].update(translation=[float("inf"), 0, 0]),
        "scene.gltf",
    )
    scene_case(
        "matrix_1e308",
        lambda g: g.doc["nodes"][0].update(
            matrix=[1e308, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        ),
        "matrix value 1e+308",
    )
    scene_case(
        "scale_1e39", lambda g: g.doc["nodes"][0].update(scale=[1e39, 1, 1]), "scale value 1e+39"
    )
    scene_case(
        "rotation_1e300",
        lambda g: g.doc["nodes"][0].update(rotation=[1e300, 0, 0, 1]),
        "rotation value 1e+300",
    )
    scene_case(
        "camera_scale_0", lambda g: g.doc["nodes"][1].update(scale=[0, 0, 0]), "camera 'cam'"
    )
    scene_case(
        "camera_singular_matrix",
        lambda g: g.doc["nodes"][1].update(matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 4, 1]),
        "camera 'cam'",
    )
    scene_case(
        "camera_far_away",
        lambda g: g.doc["nodes"][1].update(translation=[0, 0, 1e30]),
        "camera 'cam'",
    )
    scene_case(
        "camera_yfov_4",
        lambda g: g.doc["cameras"][0]["perspective"].update(yfov=4.0),
        "field of view",
    )
    scene_case(
        "camera_yfov_1e300",
        lambda g: g.doc["cameras"][0]["perspective"].update(yfov=1e300),
        "camera 'cam'",
    )

    def light(**kv):
        def run(g):
            g.doc["extensionsUsed"] = ["KHR_lights_punctual"]
            g.doc["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "point", **kv}]}}
            g.doc["nodes"][0]["extensions"] = {"KHR_lights_punctual": {"light": 0}}

        return run

    scene_case("light_intensity_1e300", light(intensity=1e300), "light 0: value 1e+300")
    scene_case("light_color_1e39", light(color=[1e39, 1, 1]), "light 0: value 1e+39")
    scene_case(
        "light_index_out_of_range",
        lambda g: (
            light()(g) or g.doc["nodes"][0]["extensions"]["KHR_lights_punctual"].update(light=4)
        ),
        "light 4 out of range",
    )

    # Buffers and data URIs.
    def buffer_uri(uri):
        return {"scene.gltf": Gltf().gltf_text(embed=False, uri=uri)}

    case(
        "data_uri_bad_base64",
        buffer_uri("data:application/octet-stream;base64,@@@@!!"),
        RENDER,
        "scene.gltf",
    )
    case("data_uri_wrong_mime", buffer_uri("data:text/plain;base64,AAAA"), RENDER, "scene.gltf")
    case(
        "data_uri_short",
        buffer_uri("data:application/octet-stream;base64,AAAA"),
        RENDER,
        "scene.gltf",
    )
    case(
        "data_uri_no_comma",
        buffer_uri("data:application/octet-stream;base64"),
        RENDER,
        "scene.gltf",
    )
    case("buffer_missing", buffer_uri("nothere.bin"), RENDER, "nothere.bin")
    d = buffer_uri("bindir")
    d["bindir"] = None
    case("buffer_is_directory", d, RENDER, "bindir")

    # Images.
    def tex(uri, data):
        return {"scene.gltf": Gltf().with_texture(uri).gltf_text(), uri: data}

    case("image_not_an_image", tex("tex.png", b"this is not a PNG at all"), RENDER, "tex.png")
    case(
        "image_png_claims_1e5",
        tex("big.png", png_bytes(1, 1, declared=(100000, 100000))),
        RENDER,
        "big.png",
    )
    case("image_jpeg_claims_65535", tex("big.jpg", jpeg_header(65535, 65535)), RENDER, "big.jpg")
    case("image_truncated_png", tex("cut.png", png_bytes(16, 16)[:60]), RENDER, "cut.png")
    case(
        "image_missing",
        {"scene.gltf": Gltf().with_texture("gone.png").gltf_text()},
        RENDER,
        "gone.png",
    )
    case("image_is_directory", tex("imgdir.png", None), RENDER, "imgdir.png")
    case(
        "image_data_uri_garbage",
        {
            "scene.gltf": Gltf()
            .with_texture("data:image/png;base64," + base64.b64encode(b"garbage").decode())
            .gltf_text()
        },
        RENDER,
        "scene.gltf",
    )
    scene_case(
        "texture_source_out_of_range",
        lambda g: g.with_texture("x.png") and g.doc["textures"][0].update(source=9),
        "scene.gltf",
        extra={"x.png": png_bytes(2, 2)},
    )
    scene_case(
        "material_out_of_range", lambda g: g.prim.update(material=3), "material 3 out of range"
    )

    # Documents and containers.
    scene_case(
        "asset_version_1",
        lambda g: g.doc["asset"].update(version="1.0"),
        "asset.version '1.0' is not supported",
    )
    scene_case(
        "required_extension",
        lambda g: g.doc.update(extensionsRequired=["KHR_draco_mesh_compression"]),
        "required extensions not supported",
    )
    case("json_truncated", {"scene.gltf": Gltf().gltf_text()[:200]}, RENDER, "scene.gltf")
    case("json_empty", {"scene.gltf": ""}, RENDER, "scene.gltf")
    case(
        "json_nested_200k",
        {
            "scene.gltf": Gltf().gltf_text()[:-1]
            + ', "extras": '
            + "[" * 200000
            + "]" * 200000
            + "}"
        },
        RENDER,
        "JSON nested deeper than 128 levels",
    )
    case("json_not_utf8", {"scene.gltf": b"\xff\xfe{\x00"}, RENDER, "scene.gltf")
    glb = Gltf().glb()
    json_len = struct.unpack_from("<I", glb, 12)[0]
    bin_at = 20 + json_len

    def patched(at, value):
        b = bytearray(glb)
        struct.pack_into("<I", b, at, value)
        return bytes(b)

    case("glb_version_1", {"scene.glb": patched(4, 1)}, RENDER_GLB, "GLB version 1")
    case(
        "glb_bin_chunk_plus_8",
        {"scene.glb": patched(bin_at, len(glb) - bin_at)},
        RENDER_GLB,
        "runs past the end of the file",
    )
    case(
        "glb_json_chunk_too_long",
        {"scene.glb": patched(12, len(glb))},
        RENDER_GLB,
        "GLB JSON chunk length",
    )
    case(
        "glb_length_past_file",
        {"scene.glb": patched(8, len(glb) + 64)},
        RENDER_GLB,
        "GLB header declares",
    )
    case("glb_truncated", {"scene.glb": glb[: len(glb) - 20]}, RENDER_GLB, "scene.glb")
    case("glb_bad_magic", {"scene.glb": b"gltf" + glb[4:]}, RENDER_GLB, "not a GLB file")
    case("scene_is_directory", {"scene.gltf": None}, RENDER, "scene.gltf: is a directory")
    case("scene_missing", {}, RENDER, "scene.gltf: no such file")

    # Environment maps.
    quad = Gltf().gltf_text()
    env = [
        "render",
        "{in}/scene.gltf",
        "--env",
        "{in}/env",
        "--res",
        "8x8",
        "--spp",
        "1",
        "-o",
        "{out}/o.png",
    ]

    def env_case(name, ext, data, needle):
        args = [a.replace("{in}/env", "{in}/env" + ext) for a in env]
        case(name, {"scene.gltf": quad, "env" + ext: data}, args, needle)

    env_case("env_not_an_image", ".hdr", b"#?RADIANCE\ngarbage", "env.hdr")
    env_case("env_claims_65536x32768", ".hdr", hdr_header(65536, 32768), "env.hdr")
    env_case(
        "env_texel_flt_max",
        ".hdr",
        hdr_bytes(4, 2, [255, 255, 255, 255]),
        "env.hdr: texel (0, 0) exceeds 1e20",
    )
    env_case("env_texel_nan", ".pfm", pfm_bytes(2, 1, [1, 1, 1, float("nan"), 0, 0]), "env.pfm")
    env_case("env_texel_inf", ".pfm", pfm_bytes(2, 1, [1, 1, 1, float("inf"), 0, 0]), "env.pfm")
    env_case(
        "env_texel_negative",
        ".pfm",
        pfm_bytes(2, 1, [1, 1, 1, -1, 0, 0]),
        "env.pfm: texel (1, 0) is negative",
    )
    env_case("env_is_directory", ".exr", None, "env.exr: is a directory")
    env_case("env_missing", ".exr", "", "env.exr")
    CASES[-1]["files"].pop("env.exr")

    # Absurd CLI values.
    def cli_case(name, args, needle, exit_code=1):
        case(name, {"scene.gltf": quad}, args, needle, exit_code)

    base = ["render", "{in}/scene.gltf", "-o", "{out}/o.png"]
    cli_case("res_zero", base + ["--res", "0x0"], "--res 0x0")
    cli_case("res_32768", base + ["--res", "32768x32768"], "memory budget")
    cli_case("res_garbage", base + ["--res", "axb"], "--res")
    cli_case("lookat_3e38", base + ["--lookat", "3e38,0,0:0,0,0"], "--lookat")
    cli_case("lookat_nan", base + ["--lookat", "nan,0,0:0,0,0"], "--lookat")
    cli_case("fov_zero", base + ["--lookat", "0,0,4:0,0,0", "--fov", "0"], "--fov")
    cli_case("env_intensity_negative", base + ["--env-intensity", "-1"], "--env-intensity")
    cli_case("threads_100000", base + ["--threads", "100000"], "--threads", 2)
    cli_case("threads_negative", base + ["--threads", "-1"], "--threads", 2)
    cli_case(
        "bake_size_32768",
        ["bake", "{in}/scene.gltf", "--size", "32768", "-o", "{out}/t.exr"],
        "memory budget",
    )
    cli_case(
        "bake_threads_negative",
        ["bake", "{in}/scene.gltf", "--threads", "-1", "-o", "{out}/t.exr"],
        "--threads",
        2,
    )
    cli_case(
        "output_is_input",
        ["render", "{in}/scene.gltf", "--env", "{in}/scene.gltf", "-o", "{in}/scene.gltf"],
        "scene.gltf",
    )

    # Stroke files.
    def strokes(name, doc, needle, extra=None, known_gap=None):
        files = {
            "scene.gltf": quad,
            "strokes.json": doc if isinstance(doc, (str, bytes)) else json.dumps(doc),
        }
        files.update(extra or {})
        case(
            name,
            files,
            [
                "sculpt",
                "{in}/scene.gltf",
                "--strokes",
                "{in}/strokes.json",
                "--light",
                "point:0,1,3",
                "-o",
                "{out}/s.gltf",
            ],
            needle,
            known_gap=known_gap,
        )

    def view_doc(strokes_list, **kv):
        v = {"name": "front", "camera": "cam", "width": 32, "height": 24, "strokes": strokes_list}
        v.update(kv)
        return {"microsculpt_strokes": 1, "views": [v]}

    ok = {"tool": "highlight", "light": 0, "points": [[10, 10]]}
    # Radius 1e5 and spacing 0.01 (a stamp every 1000 px) over 400 points 2000 px apart:
    # ~800 stamps, each over all of a 1024² texture field (this took about a minute).
    wide = {
        "tool": "comb",
        "radius": 1e5,
        "spacing": 0.01,
        "points": [[0 if i % 2 else 2000, 12] for i in range(400)],
    }
    case(
        "strokes_work_budget",
        {"scene.gltf": quad, "strokes.json": json.dumps(view_doc([wide]))},
        [
            "sculpt",
            "{in}/scene.gltf",
            "--strokes",
            "{in}/strokes.json",
            "--field",
            "texture:1024",
            "-o",
            "{out}/s.gltf",
        ],
        "strokes.json: views[0].strokes[0]: the stroke would visit about",
    )
    strokes("strokes_radius_string", view_doc([{**ok, "radius": "big"}]), "strokes.json")
    strokes("strokes_points_not_array", view_doc([{**ok, "points": 7}]), "strokes.json")
    strokes(
        "strokes_point_inf",
        json.dumps(view_doc([{**ok, "points": [[1, 2]]}])).replace("[[1, 2]]", "[[1e999, 2]]"),
        "strokes.json",
    )
    strokes(
        "strokes_1e6_points",
        view_doc([{**ok, "points": [[i % 32, 5] for i in range(10**6)]}]),
        "strokes.json: views[0].strokes[0].points: 1000000 points is more than the 100000",
    )
    strokes(
        "strokes_mask_missing", view_doc([{"tool": "erase", "mask": "nomask.png"}]), "nomask.png"
    )
    strokes(
        "strokes_mask_directory",
        view_doc([{"tool": "erase", "mask": "maskdir.png"}]),
        "maskdir.png",
        {"maskdir.png": None},
    )
    strokes(
        "strokes_mask_not_image",
        view_doc([{"tool": "erase", "mask": "m.png"}]),
        "m.png",
        {"m.png": b"not an image"},
    )
    strokes(
        "strokes_mask_claims_huge",
        view_doc([{"tool": "erase", "mask": "m.png"}]),
        "m.png",
        {"m.png": png_bytes(1, 1, declared=(65536, 32768))},
    )
    strokes("strokes_version_2", {"microsculpt_strokes": 2, "views": []}, "strokes.json")
    strokes("strokes_view_width_huge", view_doc([ok], width=10**9, height=10**9), "strokes.json")
    strokes("strokes_not_json", "{{{", "strokes.json")
    strokes(
        "strokes_lookat_far",
        view_doc([ok], camera={"eye": [3e38, 0, 0], "target": [0, 0, 0]}),
        "strokes.json",
    )
    case(
        "strokes_is_directory",
        {"scene.gltf": quad, "strokes.json": None},
        ["sculpt", "{in}/scene.gltf", "--strokes", "{in}/strokes.json", "-o", "{out}/s.gltf"],
        "strokes.json",
    )
    return CASES


def write_corpus(root):
    """Writes every case under root and returns the manifest (a list of cases without
    their file contents)."""
    root = pathlib.Path(root)
    manifest = []
    for c in make_cases() if not CASES else CASES:
        d = root / c["name"]
        (d / "in").mkdir(parents=True, exist_ok=True)
        (d / "out").mkdir(exist_ok=True)
        for rel, data in c["files"].items():
            p = d / "in" / rel
            if data is None:
                p.mkdir(exist_ok=True)
            elif isinstance(data, str):
                p.write_text(data)
            else:
                p.write_bytes(data)
        manifest.append({k: c[k] for k in ("name", "args", "needle", "exit", "known_gap")})
    (root / "manifest.json").write_text(json.dumps(manifest, indent=1))
    return manifest


if __name__ == "__main__":
    m = write_corpus(sys.argv[1] if len(sys.argv) > 1 else "bad_input_corpus")
    print(f"{len(m)} cases")
