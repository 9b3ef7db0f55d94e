"""Writes small glTF files for the CLI tests (valid and deliberately broken)."""
import base64
import json
import math
import pathlib
import struct


def quad_arrays():
    positions = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    normals = [(0, 0, 1)] * 4
    uvs = [(0, 1), (1, 1), (1, 0), (0, 0)]
    indices = [0, 1, 2, 0, 2, 3]
    return positions, normals, uvs, indices


def write_gltf(path, positions, normals=None, uvs=None, indices=None, embed=False,
               material=None, extensions_used=None, images=None):
    """Writes a one-primitive glTF with a perspective camera; returns the path."""
    path = pathlib.Path(path)
    blob = bytearray()
    views, accessors, attributes = [], [], {}

    def add(data, fmt, count, typ, ctype, target, minmax=False):
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        for v in data:
            blob.extend(struct.pack("<" + fmt, *(v if isinstance(v, tuple) else (v,))))
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off,
                      "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": ctype, "count": count,
               "type": typ}
        if minmax:
            acc["min"] = [min(v[i] for v in data) for i in range(3)]
            acc["max"] = [max(v[i] for v in data) for i in range(3)]
        accessors.append(acc)
        return len(accessors) - 1

    attributes["POSITION"] = add(positions, "fff", len(positions), "VEC3", 5126, 34962, True)
    if normals is not None:
        attributes["NORMAL"] = add(normals, "fff", len(normals), "VEC3", 5126, 34962)
    if uvs is not None:
        attributes["TEXCOORD_0"] = add(uvs, "ff", len(uvs), "VEC2", 5126, 34962)
    prim = {"attributes": attributes, "mode": 4}
    if indices is not None:
        prim["indices"] = add(indices, "I", len(indices), "SCALAR", 5125, 34963)
    if material is not None:
        prim["material"] = 0
    doc = {
        "asset": {"version": "2.0", "generator": "microsculpt tests"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 4], "name": "cam"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.01}}],
        "meshes": [{"name": "quad", "primitives": [prim]}],
        "accessors": accessors,
        "bufferViews": views,
    }
    if material is not None:
        doc["materials"] = [material]
    if extensions_used:
        doc["extensionsUsed"] = extensions_used
    if images:
        doc.update(images)
    if embed:
        doc["buffers"] = [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                           + base64.b64encode(bytes(blob)).decode()}]
    else:
        bin_path = path.with_suffix(".bin")
        bin_path.write_bytes(bytes(blob))
        doc["buffers"] = [{"byteLength": len(blob), "uri": bin_path.name}]
    path.write_text(json.dumps(doc, indent=1))
    return path
