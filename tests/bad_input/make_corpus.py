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


def jpeg_header(width, height, scan=False):
    """The start of a baseline JPEG declaring width x height (no image data); scan: with a
    quantization table, a start-of-scan segment and two bytes of scan data, so that its
    markers are whole and libjpeg reads its header."""
    sof = struct.pack(">BHHB", 8, height, width, 1) + bytes([1, 0x11, 0])
    dqt = b"\xff\xdb" + struct.pack(">HB", 67, 0) + bytes([1] * 64)
    sos = b"\xff\xda" + struct.pack(">HB", 8, 1) + bytes([1, 0, 0, 63, 0]) + b"\0\0"
    return (
        b"\xff\xd8"
        + (dqt if scan else b"")
        + b"\xff\xc0"
        + struct.pack(">H", len(sof) + 2)
        + sof
        + (sos if scan else b"")
        + b"\xff\xd9"
    )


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


def exr_bytes(width, height, rgb, declared=None):
    """An uncompressed scanline OpenEXR of FLOAT channels B, G, R (rgb: row-major RGB
    floats), written from the OpenEXR file layout: header, line offset table, one
    scanline per block; declared = (w, h) written in the data window instead."""

    def attr(name, kind, value):
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value

    chlist = b"".join(c + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in (b"B", b"G", b"R"))
    dw, dh = declared or (width, height)
    box = struct.pack("<iiii", 0, 0, dw - 1, dh - 1)
    header = (
        b"\x76\x2f\x31\x01"
        + struct.pack("<I", 2)
        + attr("channels", "chlist", chlist + b"\0")
        + attr("compression", "compression", b"\0")
        + attr("dataWindow", "box2i", box)
        + attr("displayWindow", "box2i", box)
        + attr("lineOrder", "lineOrder", b"\0")
        + attr("pixelAspectRatio", "float", struct.pack("<f", 1.0))
        + attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
        + attr("screenWindowWidth", "float", struct.pack("<f", 1.0))
        + b"\0"
    )
    blocks = []
    for y in range(height):
        row = rgb[3 * width * y : 3 * width * (y + 1)]
        data = b"".join(
            struct.pack("<%df" % width, *row[c::3])
            for c in (2, 1, 0)  # B, G, R
        )
        blocks.append(struct.pack("<ii", y, len(data)) + data)
    at = len(header) + 8 * height
    table = b""
    for b in blocks:
        table += struct.pack("<Q", at)
        at += len(b)
    return header + table + b"".join(blocks)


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


def case(name, files, args, names, needle, exit_code=1, known_gap=None):
    """files: {relative path: bytes | str | None (a directory)}; args: the command line
    after `microsculpt`, with {in} and {out} for the case's input and output folders.
    names: the file or option the error line names; needle: a fragment of the message of
    the one check meant to refuse the case (not merely a file name: the runner's
    test_needles_name_a_check holds every case to that).
    known_gap: why the case does not pass yet (the runner marks it xfail, strict)."""
    CASES.append(
        {
            "name": name,
            "files": files,
            "args": args,
            "names": names,
            "needle": needle,
            "exit": exit_code,
            "known_gap": known_gap,
        }
    )


RENDER = ["render", "{in}/scene.gltf", "--res", "8x8", "--spp", "1", "-o", "{out}/o.png"]
RENDER_GLB = ["render", "{in}/scene.glb", "--res", "8x8", "--spp", "1", "-o", "{out}/o.png"]
INFO = ["info", "{in}/scene.gltf"]
SERVE = ["serve", "{in}/scene.gltf", "-o", "{out}/session"]
BAKE = ["bake", "{in}/scene.gltf", "--size", "8", "-o", "{out}/t.png"]


def scene_case(name, edit, needle, embed=True, extra=None, args=RENDER):
    g = Gltf()
    edit(g)
    files = {"scene.gltf": g.gltf_text(embed=embed)}
    if not embed:
        files["scene.bin"] = bytes(g.blob)
    files.update(extra or {})
    case(name, files, args, "scene.gltf", needle)


def acc(i, **kv):
    return lambda g: g.doc["accessors"][i].update(kv)


def view(i, **kv):
    return lambda g: g.doc["bufferViews"][i].update(kv)


def seq(*fns):
    def run(g):
        for f in fns:
            f(g)

    return run


def set_index(g, at, value):
    """Overwrites index `at` of the quad's u32 index accessor in the blob."""
    off = g.doc["bufferViews"][3]["byteOffset"] + 4 * at
    g.blob[off : off + 4] = struct.pack("<I", value)


def anisotropic(g, tiles=None, uvs=None):
    """Gives the quad an anisotropic material whose anisotropyTexture is texture 0 (and
    texture 1 when two tiles are listed), with microsculpt's UDIM extras `tiles` (the raw
    value of the microsculpt_udim key) when given; uvs replaces TEXCOORD_0."""
    ext = {"anisotropyStrength": 0.5, "anisotropyTexture": {"index": 0}}
    if tiles is not None:
        ext["anisotropyTexture"]["extras"] = {"microsculpt_udim": tiles}
    g.doc["extensionsUsed"] = ["KHR_materials_anisotropy"]
    g.doc["materials"] = [{"extensions": {"KHR_materials_anisotropy": ext}}]
    g.prim["material"] = 0
    g.doc["images"] = [{"uri": "a0.png"}, {"uri": "a1.png"}]
    g.doc["textures"] = [{"source": 0}, {"source": 1}]
    if uvs is not None:
        set_uvs(g, uvs)


def set_uvs(g, uvs):
    """Overwrites the quad's four TEXCOORD_0 values."""
    a = g.doc["accessors"][g.prim["attributes"]["TEXCOORD_0"]]
    off = g.doc["bufferViews"][a["bufferView"]]["byteOffset"]
    g.blob[off : off + 32] = struct.pack("<8f", *uvs)


ANISO_IMAGES = {"a0.png": png_bytes(4, 4, 200), "a1.png": png_bytes(4, 4, 60)}
# The quad's uvs moved to UDIM tiles 1001 and 1002 (u in [0, 2)).
TWO_TILE_UVS = [0.1, 0.9, 1.9, 0.9, 1.9, 0.1, 0.1, 0.1]


def emissive(factor=None, strength=None):
    def run(g):
        m = {}
        if factor is not None:
            m["emissiveFactor"] = factor
        if strength is not None:
            g.doc["extensionsUsed"] = ["KHR_materials_emissive_strength"]
            m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
        g.doc["materials"] = [m]
        g.prim["material"] = 0

    return run


def make_cases():
    # Counts, offsets and strides past buffers.
    scene_case(
        "accessor_count_past_view",
        acc(0, count=1000),
        "attribute POSITION: 1000 elements of 12 bytes (stride 12) at offset 0 read past "
        "the end of bufferView 0",
    )
    scene_case(
        "accessor_offset_past_view",
        acc(0, byteOffset=4096),
        "at offset 4096 read past the end of bufferView 0",
    )
    scene_case(
        "view_offset_past_buffer",
        view(0, byteOffset=1 << 20),
        "bufferView 0 (offset 1048576, length 48) lies past the end of buffer 0",
    )
    scene_case(
        "view_length_past_buffer",
        view(1, byteLength=1 << 24),
        "bufferView 1 (offset 48, length 16777216) lies past the end of buffer 0",
    )
    scene_case(
        "stride_overflow",
        view(0, byteStride=252),
        "(stride 252) at offset 0 read past the end of bufferView 0",
    )
    # A byteStride past 252 (glTF allows 4..252): the schema check on the JSON
    # (gltf_schema_types.cpp) refuses it before tinygltf parses the document.
    scene_case(
        "stride_huge",
        seq(view(0, byteStride=1 << 31), acc(0, count=1 << 30)),
        "bufferViews[0].byteStride is 2147483648, outside 4..252",
    )
    # The largest stride tinygltf lets through times 2^30 elements: the accessor bounds
    # arithmetic (64-bit) refuses it.
    scene_case(
        "stride_252_count_1g",
        seq(view(0, byteStride=252), acc(0, count=1 << 30)),
        "1073741824 elements of 12 bytes (stride 252) at offset 0 read past the end",
    )
    scene_case(
        "stride_smaller_than_element",
        view(0, byteStride=4),
        "bufferView 0 byteStride 4 is smaller than the element size 12",
    )
    scene_case(
        "accessor_count_4g",
        acc(3, count=4294967295),
        "indices: 4294967295 elements of 4 bytes (stride 4) at offset 0 read past the end",
    )

    def unbacked_huge(g):
        del g.doc["accessors"][0]["bufferView"]
        g.doc["accessors"][0]["count"] = 1 << 40

    scene_case(
        "accessor_no_view_huge_count",
        unbacked_huge,
        "accessor 0 without bufferView has too many elements (1099511627776)",
    )
    scene_case(
        "index_out_of_range",
        lambda g: set_index(g, 2, 77),
        "primitive 0: index 77 out of range (4 vertices)",
    )
    scene_case(
        "indices_are_floats",
        acc(3, componentType=FLOAT),
        "indices: accessor 3 must be SCALAR unsigned byte/short/int",
    )
    scene_case(
        "accessor_missing",
        lambda g: g.prim.update(indices=42),
        "primitive indices accessor out of bounds",  # tinygltf's
    )
    scene_case(
        "component_type_bogus",
        acc(0, componentType=1234),
        "Invalid `componentType` in accessor. Got 1234",  # tinygltf's
    )
    scene_case(
        "attribute_count_mismatch",
        acc(1, count=3),
        "attribute NORMAL has 3 elements but POSITION has 4",
    )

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

    scene_case(
        "sparse_index_out_of_range",
        sparse([9]),
        "attribute POSITION: sparse index 9 out of range (4 elements)",
    )
    scene_case(
        "sparse_count_past_views",
        sparse([0], count=100000),
        "(sparse indices): 100000 elements of 4 bytes (stride 4) at offset 0 read past the end",
    )
    scene_case(
        "sparse_indices_view_missing",
        sparse([0], indices_view=99),
        "(sparse indices): bufferView 99 out of range",
    )
    scene_case(
        "sparse_values_view_missing",
        sparse([0], values_view=99),
        "(sparse values): bufferView 99 out of range",
    )

    # Hierarchy.
    twice = "node 0 appears twice in the hierarchy (a cycle or a shared child)"
    scene_case(
        "node_cycle",
        lambda g: (
            g.doc["nodes"][0].update(children=[2]) or g.doc["nodes"].append({"children": [0]})
        ),
        twice,
    )
    scene_case("node_self_child", lambda g: g.doc["nodes"][0].update(children=[0]), twice)

    def cycle_without_scene(g):
        # No scene: the roots are the nodes nobody lists as a child; nodes 0 and 2 list each
        # other, so no root reaches them (this loaded as an empty scene, exit 0).
        g.doc.pop("scene", None)
        g.doc.pop("scenes", None)
        g.doc["nodes"][0].update(children=[2])
        g.doc["nodes"].append({"children": [0]})

    scene_case(
        "node_cycle_without_scene",
        cycle_without_scene,
        "node 0 is in or below a cycle of the node hierarchy",
    )
    scene_case(
        "node_out_of_range",
        lambda g: g.doc["scenes"][0].update(nodes=[0, 1, 7]),
        "node 7 out of range (2 nodes)",
    )
    scene_case(
        "mesh_out_of_range",
        lambda g: g.doc["nodes"][0].update(mesh=5),
        "node 0: mesh 5 out of range (1 meshes)",
    )

    def chain(g):
        n = 10**6
        g.doc["nodes"] = [{"children": [i + 1]} for i in range(n - 1)] + [{"mesh": 0}]
        g.doc["scenes"] = [{"nodes": [0]}]

    scene_case("node_chain_1e6", chain, "node 1024: the node hierarchy is deeper than 1024 levels")
    scene_case(
        "default_scene_out_of_range",
        lambda g: g.doc.update(scene=3),
        "default scene 3 out of range (1 scenes)",
    )

    # NaN / Inf wherever numbers go.
    for attr, acc_i, comp in [("POSITION", 0, 1), ("NORMAL", 1, 2), ("TEXCOORD_0", 2, 0)]:
        for label, v in [("nan", float("nan")), ("inf", float("inf"))]:
            scene_case(
                f"{label}_in_{attr.lower()}",
                lambda g, a=acc_i, c=comp, v=v: g.set_float(a, 2, c, v),
                f"attribute {attr}: non-finite value ({'NaN' if label == 'nan' else 'Inf'}) "
                "at vertex 2",
            )

    def tangent_inf(g):
        g.prim["attributes"]["TANGENT"] = g.add("f", [1, 0, 0, 1] * 4, "VEC4", FLOAT)
        g.set_float(g.prim["attributes"]["TANGENT"], 1, 3, float("-inf"))

    scene_case(
        "inf_in_tangent", tangent_inf, "attribute TANGENT: non-finite value (Inf) at vertex 1"
    )
    # JSON has no Inf, and a number past the double range (1e999) is a parse error: the
    # largest value that reaches the node check is a double past the float range.
    scene_case(
        "translation_1e39",
        lambda g: g.doc["nodes"][0].update(translation=[1e39, 0, 0]),
        "node 0: translation value 1e+39 is not a finite float",
    )
    g = Gltf()
    g.doc["nodes"][0]["translation"] = [7, 0, 0]
    case(
        "translation_1e999",
        {
            "scene.gltf": g.gltf_text().replace(
                '"translation": [7, 0, 0]', '"translation": [1e999, 0, 0]'
            )
        },
        RENDER,
        "scene.gltf",
        "number overflow parsing '1e999'",  # nlohmann's, inside tinygltf
    )

    def composed_overflow(g):
        # Each translation is a finite float; their sum (the world transform) is not.
        g.doc["nodes"][0]["translation"] = [3e38, 0, 0]
        g.doc["nodes"].append({"translation": [3e38, 0, 0], "children": [0]})
        g.doc["scenes"][0]["nodes"] = [2, 1]

    scene_case("transform_composition_overflow", composed_overflow, "node 0: non-finite transform")
    scene_case(
        "matrix_1e308",
        lambda g: g.doc["nodes"][0].update(
            matrix=[1e308, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        ),
        "node 0: matrix value 1e+308 is not a finite float",
    )
    scene_case(
        "scale_1e39",
        lambda g: g.doc["nodes"][0].update(scale=[1e39, 1, 1]),
        "node 0: scale value 1e+39 is not a finite float",
    )
    scene_case(
        "rotation_1e300",
        lambda g: g.doc["nodes"][0].update(rotation=[1e300, 0, 0, 1]),
        "node 0: rotation value 1e+300 is not a finite float",
    )
    scene_case(
        "camera_scale_0",
        lambda g: g.doc["nodes"][1].update(scale=[0, 0, 0]),
        "camera 'cam' (node 1): eye, target and up must be finite",
    )
    scene_case(
        "camera_singular_matrix",
        lambda g: g.doc["nodes"][1].update(matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 4, 1]),
        "camera 'cam' (node 1): eye, target and up must be finite",
    )
    scene_case(
        "camera_far_away",
        lambda g: g.doc["nodes"][1].update(translation=[0, 0, 1e30]),
        "camera 'cam' (node 1): eye and target must lie within +-1e+15 of the origin",
    )
    scene_case(
        "camera_yfov_4",
        lambda g: g.doc["cameras"][0]["perspective"].update(yfov=4.0),
        "camera 'cam' (node 1): vertical field of view 4 rad is not in (0, pi)",
    )
    scene_case(
        "camera_yfov_1e300",
        lambda g: g.doc["cameras"][0]["perspective"].update(yfov=1e300),
        "vertical field of view 3.40282e+38 rad is not in (0, pi)",
    )

    def light(**kv):
        def run(g):
            g.doc["extensionsUsed"] = ["KHR_lights_punctual"]
            g.doc["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "point", **kv}]}}
            g.doc["nodes"][0]["extensions"] = {"KHR_lights_punctual": {"light": 0}}

        return run

    scene_case(
        "light_intensity_1e300",
        light(intensity=1e300),
        "light 0: value 1e+300 is not a finite float",
    )
    scene_case(
        "light_color_1e39", light(color=[1e39, 1, 1]), "light 0: value 1e+39 is not a finite float"
    )
    scene_case(
        "light_index_out_of_range",
        lambda g: (
            light()(g) or g.doc["nodes"][0]["extensions"]["KHR_lights_punctual"].update(light=4)
        ),
        "node 0: light 4 out of range (1 lights)",
    )

    # Emissive materials (an emissive triangle is a light: the same limits as a light's).
    scene_case(
        "emissive_factor_1e39",
        emissive(factor=[1e39, 1, 1]),
        "material 0: emissive value 1e+39 is not a finite float",
    )
    scene_case(
        "emissive_factor_negative",
        emissive(factor=[1, -2, 1]),
        "material 0: emissive value -2 is negative",
    )
    scene_case(
        "emissive_strength_1e300",
        emissive(factor=[1, 1, 1], strength=1e300),
        "material 0: emissive value 1e+300 is not a finite float",
    )
    scene_case(
        "emissive_strength_negative",
        emissive(factor=[1, 1, 1], strength=-5),
        "material 0: emissive value -5 is negative",
    )
    scene_case(
        "emissive_product_overflow",
        emissive(factor=[1e30, 1e30, 1e30], strength=1e30),
        "material 0: emissiveFactor 1e+30 times emissiveStrength 1e+30 is not a finite float",
    )

    # UDIM extras of an anisotropyTexture (microsculpt_udim: [{"udim", "index"}, ...]).
    def udim_case(name, tiles, needle, args=RENDER):
        scene_case(name, lambda g: anisotropic(g, tiles), needle, extra=ANISO_IMAGES, args=args)

    lst = "anisotropyTexture extras.microsculpt_udim"
    udim_case("udim_extras_not_array", 5, f"{lst} must be an array of 1 to 999 tiles")
    # (An empty list, [], reaches no check: tinygltf drops empty arrays from extras, and
    # the texture loads as a plain KHR anisotropy texture.)
    udim_case(
        "udim_tile_index_fraction",
        [{"udim": 1001, "index": 0.5}],
        f"{lst} index is not a valid index",
    )
    udim_case(
        "udim_extras_1000_tiles",
        [{"udim": 1001 + k, "index": 0} for k in range(1000)],
        f"{lst} must be an array of 1 to 999 tiles",
    )
    udim_case("udim_tile_not_object", [3], f"{lst}[0] is not an object")
    after = "is not a UDIM number in 1001-2000 after the previous tile"
    udim_case("udim_tile_1000", [{"udim": 1000, "index": 0}], f"{lst}: tile 1000 {after}")
    udim_case("udim_tile_2001", [{"udim": 2001, "index": 0}], f"{lst}: tile 2001 {after}")
    udim_case(
        "udim_tile_duplicate",
        [{"udim": 1001, "index": 0}, {"udim": 1001, "index": 1}],
        f"{lst}: tile 1001 {after}",
    )
    udim_case(
        "udim_tile_descending",
        [{"udim": 1002, "index": 0}, {"udim": 1001, "index": 1}],
        f"{lst}: tile 1001 {after}",
    )
    udim_case("udim_tile_no_index", [{"udim": 1001}], f"{lst}: tile 1001 has no texture index")
    udim_case(
        "udim_tile_index_out_of_range",
        [{"udim": 1001, "index": 9}],
        "texture 9 out of range (2 textures)",
    )
    udim_case(
        "udim_tile_udim_string",
        [{"udim": "1001", "index": 0}],
        f"{lst} udim is not a valid index",
    )

    # Buffers and data URIs (the refusals of tinygltf's buffer loading).
    def buffer_uri(uri):
        return {"scene.gltf": Gltf().gltf_text(embed=False, uri=uri)}

    case(
        "data_uri_bad_base64",
        buffer_uri("data:application/octet-stream;base64,@@@@!!"),
        RENDER,
        "scene.gltf",
        "Failed to decode 'uri' : data:application/octet-stream;base64,@@@@!! in Buffer",
    )
    case(
        "data_uri_wrong_mime",
        buffer_uri("data:text/plain;base64,AAAA"),
        RENDER,
        "scene.gltf",
        "Failed to decode 'uri' : data:text/plain;base64,AAAA in Buffer",
    )
    case(
        "data_uri_short",
        buffer_uri("data:application/octet-stream;base64,AAAA"),
        RENDER,
        "scene.gltf",
        "Failed to decode 'uri' : data:application/octet-stream;base64,AAAA in Buffer",
    )
    case(
        "data_uri_no_comma",
        buffer_uri("data:application/octet-stream;base64"),
        RENDER,
        "scene.gltf",
        "File not found : data:application/octet-stream;base64",
    )
    case(
        "buffer_missing",
        buffer_uri("nothere.bin"),
        RENDER,
        "nothere.bin",
        "File not found : nothere.bin",
    )
    d = buffer_uri("bindir")
    d["bindir"] = None
    case("buffer_is_directory", d, RENDER, "bindir", "bindir: is a directory, not a file")

    # Images.
    def tex(uri, data):
        return {"scene.gltf": Gltf().with_texture(uri).gltf_text(), uri: data}

    case(
        "image_not_an_image",
        tex("tex.png", b"this is not a PNG at all"),
        RENDER,
        "tex.png",
        "Unknown image format. STB cannot decode image data for image[0]",
    )
    case(
        "image_png_claims_1e5",
        tex("big.png", png_bytes(1, 1, declared=(100000, 100000))),
        RENDER,
        "big.png",
        "image[0] of 100000x100000 texels needs 228881 MiB, more than the 4096 MiB memory budget",
    )
    case(
        "image_jpeg_claims_65535",
        tex("big.jpg", jpeg_header(65535, 65535)),
        RENDER,
        "big.jpg",
        "image[0] of 65535x65535 texels needs 98301 MiB, more than the 4096 MiB memory budget",
    )
    case(
        "image_truncated_png",
        tex("cut.png", png_bytes(16, 16)[:60]),
        RENDER,
        "cut.png",
        "image[0]: truncated PNG (it ends before its IEND chunk)",
    )
    case(
        "image_missing",
        {"scene.gltf": Gltf().with_texture("gone.png").gltf_text()},
        RENDER,
        "gone.png",
        "image 0 ('gone.png') could not be loaded: File not found : gone.png",
    )
    case(
        "image_is_directory",
        tex("imgdir.png", None),
        RENDER,
        "imgdir.png",
        "imgdir.png: is a directory, not a file",
    )
    case(
        "image_data_uri_garbage",
        {
            "scene.gltf": Gltf()
            .with_texture("data:image/png;base64," + base64.b64encode(b"garbage").decode())
            .gltf_text()
        },
        RENDER,
        "scene.gltf",
        "Unknown image format. STB cannot decode image data for image[0]",
    )
    scene_case(
        "texture_source_out_of_range",
        lambda g: g.with_texture("x.png") and g.doc["textures"][0].update(source=9),
        "texture 0: image 9 out of range",
        extra={"x.png": png_bytes(2, 2)},
    )
    scene_case(
        "material_out_of_range",
        lambda g: g.prim.update(material=3),
        "primitive 0: material 3 out of range (0 materials)",
    )

    # Documents and containers.
    scene_case(
        "asset_version_1",
        lambda g: g.doc["asset"].update(version="1.0"),
        "glTF asset.version '1.0' is not supported; only glTF 2.0",
    )
    scene_case(
        "required_extension",
        lambda g: g.doc.update(extensionsRequired=["KHR_draco_mesh_compression"]),
        "required extensions not supported: KHR_draco_mesh_compression",
    )
    case(
        "json_truncated",
        {"scene.gltf": Gltf().gltf_text()[:200]},
        RENDER,
        "scene.gltf",
        "syntax error while parsing value - invalid string: missing closing quote",
    )
    case("json_empty", {"scene.gltf": ""}, RENDER, "scene.gltf", "JSON string too short.")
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
        "scene.gltf",
        "JSON nested deeper than 128 levels",
    )
    case(
        "json_not_utf8",
        {"scene.gltf": b"\xff\xfe{\x00"},
        RENDER,
        "scene.gltf",
        "parse error at line 1, column 1: syntax error while parsing value - invalid literal",
    )
    glb = Gltf().glb()
    json_len = struct.unpack_from("<I", glb, 12)[0]
    bin_at = 20 + json_len

    def patched(at, value):
        b = bytearray(glb)
        struct.pack_into("<I", b, at, value)
        return bytes(b)

    def glb_case(name, data, needle):
        case(name, {"scene.glb": data}, RENDER_GLB, "scene.glb", needle)

    glb_case("glb_version_1", patched(4, 1), "GLB version 1 (glTF 1.0) is not supported")
    glb_case(
        "glb_bin_chunk_plus_8",
        patched(bin_at, len(glb) - bin_at),
        f"GLB chunk at byte {bin_at} (length {len(glb) - bin_at}) runs past the end of the file "
        f"({len(glb)} bytes)",
    )
    glb_case(
        "glb_json_chunk_too_long",
        patched(12, len(glb)),
        f"GLB JSON chunk length {len(glb)} runs past the end of the file ({len(glb)} bytes)",
    )
    glb_case(
        "glb_length_past_file",
        patched(8, len(glb) + 64),
        f"GLB header declares {len(glb) + 64} bytes but the file has {len(glb)}",
    )
    glb_case(
        "glb_truncated",
        glb[: len(glb) - 20],
        f"GLB header declares {len(glb)} bytes but the file has {len(glb) - 20}",
    )
    glb_case("glb_bad_magic", b"gltf" + glb[4:], "not a GLB file (no 'glTF' magic)")
    case(
        "scene_is_directory",
        {"scene.gltf": None},
        RENDER,
        "scene.gltf",
        "scene.gltf: is a directory, not a file",
    )
    case("scene_missing", {}, RENDER, "scene.gltf", "scene.gltf: no such file")

    # `info` loads the scene as every command does: the same checks refuse it.
    g = Gltf()
    g.set_float(0, 1, 0, float("nan"))
    case(
        "info_nan_in_position",
        {"scene.gltf": g.gltf_text()},
        INFO,
        "scene.gltf",
        "attribute POSITION: non-finite value (NaN) at vertex 1",
    )
    case(
        "info_glb_bad_magic",
        {"scene.glb": b"gltf" + glb[4:]},
        ["info", "{in}/scene.glb"],
        "scene.glb",
        "not a GLB file (no 'glTF' magic)",
    )
    udim_case(
        "info_udim_tile_duplicate",
        [{"udim": 1001, "index": 0}, {"udim": 1001, "index": 1}],
        f"{lst}: tile 1001 {after}",
        args=INFO,
    )
    case("info_scene_missing", {}, INFO, "scene.gltf", "scene.gltf: no such file")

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
        case(name, {"scene.gltf": quad, "env" + ext: data}, args, "env" + ext, needle)

    env_case(
        "env_not_an_image", ".hdr", b"#?RADIANCE\ngarbage", "cannot read image: RGBE read error"
    )
    env_case(
        "env_claims_65536x32768",
        ".hdr",
        hdr_header(65536, 32768),
        "image of 65536x32768 texels needs 49152 MiB, more than the 4096 MiB memory budget",
    )
    env_case(
        "env_texel_flt_max",
        ".hdr",
        hdr_bytes(4, 2, [255, 255, 255, 255]),
        "texel (0, 0) exceeds 1e20, the largest radiance accepted",
    )
    # Non-finite texels are refused where every image is read (util/image_io.cpp), before
    # the environment map's own texel checks (scene/envmap.cpp) see them.
    env_case(
        "env_texel_nan",
        ".pfm",
        pfm_bytes(2, 1, [1, 1, 1, float("nan"), 0, 0]),
        "pixel (1, 0) is not finite",
    )
    env_case(
        "env_texel_inf",
        ".pfm",
        pfm_bytes(2, 1, [1, 1, 1, float("inf"), 0, 0]),
        "pixel (1, 0) is not finite",
    )
    env_case(
        "env_texel_negative",
        ".pfm",
        pfm_bytes(2, 1, [1, 1, 1, -1, 0, 0]),
        "texel (1, 0) is negative",
    )
    env_case("env_is_directory", ".exr", None, "env.exr: is a directory, not an image")
    env_case("env_missing", ".exr", "", "env.exr: no such file")
    CASES[-1]["files"].pop("env.exr")
    # OpenEXR and JPEG environment maps.
    good_exr = exr_bytes(4, 2, [0.5] * 24)
    env_case("env_exr_truncated", ".exr", good_exr[: len(good_exr) - 40], "cannot read image")
    env_case("env_exr_not_exr", ".exr", b"\x76\x2f\x31\x01" + b"\0" * 60, "cannot read image")
    env_case(
        "env_exr_texel_nan",
        ".exr",
        exr_bytes(4, 2, [0.5] * 6 + [float("nan")] + [0.5] * 17),
        "pixel (2, 0) is not finite",
    )
    env_case(
        "env_exr_texel_inf",
        ".exr",
        exr_bytes(4, 2, [0.5] * 15 + [float("-inf")] + [0.5] * 8),
        "pixel (1, 1) is not finite",
    )
    env_case(
        "env_exr_texel_negative",
        ".exr",
        exr_bytes(4, 2, [0.5] * 21 + [-3] + [0.5] * 2),
        "texel (3, 1) is negative",
    )
    env_case(
        "env_exr_texel_1e30",
        ".exr",
        exr_bytes(4, 2, [1e30] + [0.5] * 23),
        "texel (0, 0) exceeds 1e20, the largest radiance accepted",
    )
    # (libjpeg itself refuses sides past 65500.)
    env_case(
        "env_jpeg_claims_60000",
        ".jpg",
        jpeg_header(60000, 60000, scan=True),
        "image size 60000x60000 is too large (at most 65536 per side and 2^31 pixels)",
    )
    env_case(
        "env_jpeg_claims_40000",
        ".jpg",
        jpeg_header(40000, 40000, scan=True),
        "image of 40000x40000 texels needs 12207 MiB, more than the 4096 MiB memory budget",
    )
    env_case(
        "env_jpeg_truncated",
        ".jpg",
        jpeg_header(8, 8)[:12],
        "truncated JPEG (a segment of 11 bytes runs past the end of the file)",
    )

    # Absurd CLI values.
    def cli_case(name, args, names, needle, exit_code=1, files=None):
        case(name, files or {"scene.gltf": quad}, args, names, needle, exit_code)

    base = ["render", "{in}/scene.gltf", "-o", "{out}/o.png"]
    cli_case("res_zero", base + ["--res", "0x0"], "--res 0x0", "each side must be in 1..32768")
    cli_case(
        "res_32768",
        base + ["--res", "32768x32768"],
        "--res 32768x32768",
        "a 32768x32768 image needs 32768 MiB, more than the 4096 MiB memory budget",
    )
    cli_case(
        "res_garbage", base + ["--res", "axb"], "--res", "expected WxH (e.g. 640x480), got 'axb'"
    )
    cli_case(
        "lookat_3e38",
        base + ["--lookat", "3e38,0,0:0,0,0"],
        "--lookat 3e38,0,0:0,0,0",
        "eye and target must lie within +-1e+15 of the origin",
    )
    cli_case(
        "lookat_nan",
        base + ["--lookat", "nan,0,0:0,0,0"],
        "--lookat eye",
        "'nan,0,0' is not three finite numbers",
    )
    cli_case(
        "fov_zero",
        base + ["--lookat", "0,0,4:0,0,0", "--fov", "0"],
        "--fov",
        "must be in (0, 180)",
    )
    cli_case(
        "env_intensity_negative",
        base + ["--env-intensity", "-1"],
        "--env-intensity",
        "must be finite and >= 0",
    )
    cli_case(
        "threads_100000",
        base + ["--threads", "100000"],
        "--threads",
        "Value 100000 not in range 0 to 1024",
        2,
    )
    cli_case(
        "threads_negative", base + ["--threads", "-1"], "--threads", "Value -1 not in range", 2
    )
    cli_case(
        "bake_size_32768",
        ["bake", "{in}/scene.gltf", "--size", "32768", "-o", "{out}/t.exr"],
        "--size 32768",
        "a 32768x32768 image needs 32768 MiB, more than the 4096 MiB memory budget",
    )
    cli_case(
        "bake_threads_negative",
        ["bake", "{in}/scene.gltf", "--threads", "-1", "-o", "{out}/t.exr"],
        "--threads",
        "Value -1 not in range 0 to 1024",
        2,
    )
    overwrite = "the output is an input of this command"
    cli_case(
        "output_is_input",
        ["render", "{in}/scene.gltf", "--env", "{in}/env.exr", "-o", "{in}/env.exr"],
        "env.exr",
        overwrite,
        files={"scene.gltf": quad, "env.exr": good_exr},
    )
    # An output that is one of the files the scene reads (its texture), found after the load.
    cli_case(
        "output_is_scene_texture",
        ["render", "{in}/scene.gltf", "--res", "8x8", "--spp", "1", "-o", "{in}/tex.png"],
        "tex.png",
        overwrite,
        files={
            "scene.gltf": Gltf().with_texture("tex.png").gltf_text(),
            "tex.png": png_bytes(2, 2),
        },
    )

    # bake --gltf: the scene written with the map.
    cli_case(
        "bake_gltf_wrong_extension",
        BAKE + ["--gltf", "{out}/s.obj"],
        "s.obj",
        "the scene is written as .gltf or .glb",
    )
    cli_case(
        "bake_gltf_onto_scene",
        BAKE + ["--gltf", "{in}/scene.gltf"],
        "scene.gltf",
        overwrite,
    )
    cli_case(
        "bake_gltf_onto_buffer",
        BAKE + ["--gltf", "{in}/scene.glb"],
        "scene.glb",
        overwrite,
        files={
            "scene.gltf": Gltf().gltf_text(embed=False, uri="scene.glb"),
            "scene.glb": bytes(Gltf().blob),
        },
    )
    cli_case(
        "bake_gltf_folder_missing",
        BAKE + ["--gltf", "{out}/nodir/s.gltf"],
        "s.gltf",
        "cannot write: directory",
    )
    cli_case(
        "bake_map_onto_gltf",
        ["bake", "{in}/scene.gltf", "--size", "8", "-o", "{in}/t.png", "--gltf", "{in}/t.png"],
        "t.png",
        "the scene is written as .gltf or .glb",
    )

    # bake --udim: one map per UDIM tile of the uvs.
    def udim_uvs(uvs):
        # No material: the field is on the vertices, baked triangle by triangle onto the
        # tile of each triangle's uvs (a texture field is copied tile by tile instead).
        g = Gltf()
        set_uvs(g, uvs)
        return {"scene.gltf": g.gltf_text()}

    range_msg = "outside the UDIM range 1001-2000 (u in [0,10), 1-v in [0,100))"
    cli_case(
        "bake_udim_u_12",
        BAKE + ["--udim"],
        "mesh 'quad/0': triangle 0",
        range_msg,
        files=udim_uvs([12.1, 0.9, 12.9, 0.9, 12.9, 0.1, 12.1, 0.1]),
    )
    cli_case(
        "bake_udim_v_below_100",
        BAKE + ["--udim"],
        "mesh 'quad/0': triangle 0",
        range_msg,
        files=udim_uvs([0.1, -150.1, 0.9, -150.1, 0.9, -150.9, 0.1, -150.9]),
    )
    cli_case(
        "bake_udim_u_negative",
        BAKE + ["--udim"],
        "mesh 'quad/0': triangle 0",
        range_msg,
        files=udim_uvs([-0.9, 0.9, -0.1, 0.9, -0.1, 0.1, -0.9, 0.1]),
    )
    # A tile map onto one of the scene's images: a.1001.png is texture 0.
    g = Gltf()
    anisotropic(g, uvs=TWO_TILE_UVS)
    files = {"scene.gltf": g.gltf_text().replace('"a0.png"', '"a.1001.png"'), **ANISO_IMAGES}
    files["a.1001.png"] = files.pop("a0.png")
    cli_case(
        "bake_udim_tile_onto_texture",
        ["bake", "{in}/scene.gltf", "--size", "8", "--udim", "-o", "{in}/a.png"],
        "a.1001.png",
        overwrite,
        files=files,
    )
    # A texture field of two UDIM tiles (from the extras) cannot bake into one map.
    g = Gltf()
    anisotropic(g, [{"udim": 1001, "index": 0}, {"udim": 1002, "index": 1}], TWO_TILE_UVS)
    cli_case(
        "bake_udim_tiles_without_udim",
        BAKE,
        "mesh 'quad/0'",
        "its texture field has 2 UDIM tiles (1001,1002); one wrapped texture cannot hold them "
        "(bake with --udim)",
        files={"scene.gltf": g.gltf_text(), **ANISO_IMAGES},
    )

    # serve start-up: every refusal comes before the server listens (exit 1, no folder).
    bad = Gltf()
    bad.set_float(0, 3, 2, float("inf"))
    cli_case(
        "serve_bad_scene",
        SERVE,
        "scene.gltf",
        "attribute POSITION: non-finite value (Inf) at vertex 3",
        files={"scene.gltf": bad.gltf_text()},
    )
    cli_case(
        "serve_output_is_a_file",
        [a if a != "{out}/session" else "{in}/file.txt" for a in SERVE],
        "file.txt",
        "exists and is not a directory",
        files={"scene.gltf": quad, "file.txt": "not a folder"},
    )
    cli_case("serve_port_70000", SERVE + ["--port", "70000"], "--port", "must be in 0..65535")
    cli_case("serve_spp_0", SERVE + ["--spp", "0"], "--spp", "must be in 1..65536")
    cli_case("serve_exposure_nan", SERVE + ["--exposure", "nan"], "--exposure", "must be finite")
    cli_case(
        "serve_field_bogus",
        SERVE + ["--field", "bogus"],
        "--field",
        "unknown field kind 'bogus' (expected vertex, texture or texture:SIZE)",
    )
    cli_case(
        "serve_res_huge",
        SERVE + ["--res", "32768x32768"],
        "--res 32768x32768",
        "more than the 4096 MiB memory budget",
    )
    cli_case("serve_host_empty", SERVE + ["--host", ""], "--host", "must not be empty")
    cli_case(
        "serve_host_unlistenable",
        SERVE + ["--host", "256.1.1.1"],
        "256.1.1.1",
        "serve: cannot listen on",
    )
    cli_case(
        "serve_env_negative_texel",
        SERVE + ["--env", "{in}/env.pfm"],
        "env.pfm",
        "texel (1, 0) is negative",
        files={"scene.gltf": quad, "env.pfm": pfm_bytes(2, 1, [1, 1, 1, -1, 0, 0])},
    )

    # Stroke files.
    def strokes(name, doc, needle, extra=None, known_gap=None, names="strokes.json"):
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
            names,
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
        "strokes.json",
        "views[0].strokes[0]: the stroke would visit about",
    )
    strokes(
        "strokes_radius_string",
        view_doc([{**ok, "radius": "big"}]),
        "views[0].strokes[0].radius: must be a number, got a string",
    )
    strokes(
        "strokes_radius_1e39",
        view_doc([{**ok, "radius": 1e39}]),
        "views[0].strokes[0].radius: must be <= 100000",
    )
    strokes(
        "strokes_points_not_array",
        view_doc([{**ok, "points": 7}]),
        "views[0].strokes[0].points: must be an array of points, got a number",
    )
    # 1e39 is a double but not a float: the point's finiteness check.
    strokes(
        "strokes_point_1e39",
        view_doc([{**ok, "points": [[1e39, 2]]}]),
        "views[0].strokes[0].points[0]: must be finite",
    )
    # 1e999 is past the double range: the JSON parser refuses it (no value is infinite).
    strokes(
        "strokes_point_1e999",
        json.dumps(view_doc([{**ok, "points": [[1, 2]]}])).replace("[[1, 2]]", "[[1e999, 2]]"),
        "malformed JSON: number overflow parsing '1e999'",
    )
    strokes(
        "strokes_1e6_points",
        view_doc([{**ok, "points": [[i % 32, 5] for i in range(10**6)]}]),
        "views[0].strokes[0].points: 1000000 points is more than the 100000",
    )
    strokes(
        "strokes_mask_missing",
        view_doc([{"tool": "erase", "mask": "nomask.png"}]),
        "nomask.png: no such file",
        names="views[0].strokes[0].mask",
    )
    strokes(
        "strokes_mask_directory",
        view_doc([{"tool": "erase", "mask": "maskdir.png"}]),
        "maskdir.png: is a directory, not an image",
        {"maskdir.png": None},
    )
    strokes(
        "strokes_mask_not_image",
        view_doc([{"tool": "erase", "mask": "m.png"}]),
        "m.png: cannot read image: Not a PNG file",
        {"m.png": b"not an image"},
    )
    strokes(
        "strokes_mask_claims_huge",
        view_doc([{"tool": "erase", "mask": "m.png"}]),
        # The PNG structure check counts the image rows the data holds (util/src/
        # image_check.cpp) before anything is allocated: one row of 32768 is there.
        "m.png: truncated PNG (its image data ends in row 1 of 32768)",
        {"m.png": png_bytes(1, 1, declared=(65536, 32768))},
    )
    strokes(
        "strokes_version_2",
        {"microsculpt_strokes": 2, "views": []},
        "microsculpt_strokes: unsupported version 2 (this build reads version 1)",
    )
    strokes(
        "strokes_view_width_huge",
        view_doc([ok], width=10**9, height=10**9),
        "views[0].width: must be in 1..32768, got 1000000000",
    )
    strokes(
        "strokes_not_json",
        "{{{",
        "malformed JSON at line 1, column 2: syntax error while parsing object key",
    )
    strokes(
        "strokes_lookat_far",
        view_doc([ok], camera={"eye": [3e38, 0, 0], "target": [0, 0, 0]}),
        "views[0].camera: eye and target must lie within +-1e+15 of the origin",
    )
    case(
        "strokes_is_directory",
        {"scene.gltf": quad, "strokes.json": None},
        ["sculpt", "{in}/scene.gltf", "--strokes", "{in}/strokes.json", "-o", "{out}/s.gltf"],
        "strokes.json",
        "strokes.json: is a directory, not a stroke file",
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
        manifest.append({k: c[k] for k in ("name", "args", "names", "needle", "exit", "known_gap")})
    (root / "manifest.json").write_text(json.dumps(manifest, indent=1))
    return manifest


if __name__ == "__main__":
    m = write_corpus(sys.argv[1] if len(sys.argv) > 1 else "bad_input_corpus")
    print(f"{len(m)} cases")
