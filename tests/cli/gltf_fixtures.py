"""Writes small glTF files for the CLI tests (valid and deliberately broken)."""

import base64
import json
import pathlib
import struct


def quad_arrays():
    positions = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    normals = [(0, 0, 1)] * 4
    uvs = [(0, 1), (1, 1), (1, 0), (0, 0)]
    indices = [0, 1, 2, 0, 2, 3]
    return positions, normals, uvs, indices


class GltfBuffer:
    """One glTF binary buffer with its bufferViews and accessors, as the test scenes build
    it: add() appends tightly packed little-endian data (each view 4-byte aligned) with a
    bufferView and an accessor over it, and returns the accessor's index."""

    def __init__(self):
        self.blob = bytearray()
        self.views = []
        self.accessors = []

    def add(self, data, fmt, typ, ctype, target, minmax=False):
        """`data`: a list of tuples (or scalars) packed with struct format `fmt` each;
        `typ`, `ctype`: the accessor's type and componentType; `target`: the bufferView's;
        `minmax`: write the accessor's min/max (3 components, as POSITION needs)."""
        blob = self.blob
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        for v in data:
            blob.extend(struct.pack("<" + fmt, *(v if isinstance(v, tuple) else (v,))))
        self.views.append(
            {"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off, "target": target}
        )
        acc = {
            "bufferView": len(self.views) - 1,
            "componentType": ctype,
            "count": len(data),
            "type": typ,
        }
        if minmax:
            acc["min"] = [min(v[i] for v in data) for i in range(3)]
            acc["max"] = [max(v[i] for v in data) for i in range(3)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def buffers(self, path, embed=False):
        """The document's "buffers": the blob as a base64 data URI (`embed`), or written to
        <path without suffix>.bin beside the glTF at `path` and referenced by name."""
        if embed:
            return [
                {
                    "byteLength": len(self.blob),
                    "uri": "data:application/octet-stream;base64,"
                    + base64.b64encode(bytes(self.blob)).decode(),
                }
            ]
        bin_path = pathlib.Path(path).with_suffix(".bin")
        bin_path.write_bytes(bytes(self.blob))
        return [{"byteLength": len(self.blob), "uri": bin_path.name}]


def write_gltf(
    path,
    positions,
    normals=None,
    uvs=None,
    indices=None,
    embed=False,
    material=None,
    extensions_used=None,
    images=None,
):
    """Writes a one-primitive glTF with a perspective camera; returns the path."""
    path = pathlib.Path(path)
    buf = GltfBuffer()
    attributes = {}
    attributes["POSITION"] = buf.add(positions, "fff", "VEC3", 5126, 34962, True)
    if normals is not None:
        attributes["NORMAL"] = buf.add(normals, "fff", "VEC3", 5126, 34962)
    if uvs is not None:
        attributes["TEXCOORD_0"] = buf.add(uvs, "ff", "VEC2", 5126, 34962)
    prim = {"attributes": attributes, "mode": 4}
    if indices is not None:
        prim["indices"] = buf.add(indices, "I", "SCALAR", 5125, 34963)
    if material is not None:
        prim["material"] = 0
    doc = {
        "asset": {"version": "2.0", "generator": "microsculpt tests"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 4], "name": "cam"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.01}}],
        "meshes": [{"name": "quad", "primitives": [prim]}],
        "accessors": buf.accessors,
        "bufferViews": buf.views,
    }
    if material is not None:
        doc["materials"] = [material]
    if extensions_used:
        doc["extensionsUsed"] = extensions_used
    if images:
        doc.update(images)
    doc["buffers"] = buf.buffers(path, embed)
    path.write_text(json.dumps(doc, indent=1))
    return path
