"""The direction-field payload of a glTF written by microsculpt, read without microsculpt:
the bytes of every _MICROSCULPT_DIRECTION / _MICROSCULPT_STRENGTH accessor and of every
KHR_materials_anisotropy texture image. Two exports with equal payloads hold the same
field bits."""

import base64
import json
import pathlib


def _buffer(doc, folder, index):
    uri = doc["buffers"][index]["uri"]
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    return (folder / uri).read_bytes()


def _accessor_bytes(doc, folder, index):
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    data = _buffer(doc, folder, view["buffer"])
    size = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]] * 4  # float
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    stride = view.get("byteStride", size)
    return b"".join(
        data[start + i * stride : start + i * stride + size] for i in range(acc["count"])
    )


def _image_bytes(doc, folder, index):
    image = doc["images"][index]
    if "uri" in image:
        return (folder / image["uri"]).read_bytes()
    view = doc["bufferViews"][image["bufferView"]]
    data = _buffer(doc, folder, view["buffer"])
    start = view.get("byteOffset", 0)
    return data[start : start + view["byteLength"]]


def field_payload(gltf_path):
    """{name: bytes} of the field data; at least one entry for an edited export."""
    path = pathlib.Path(gltf_path)
    doc = json.loads(path.read_text())
    out = {}
    for mi, mesh in enumerate(doc.get("meshes", [])):
        for pi, prim in enumerate(mesh["primitives"]):
            for attr in ("_MICROSCULPT_DIRECTION", "_MICROSCULPT_STRENGTH"):
                if attr in prim["attributes"]:
                    out[f"mesh{mi}.{pi}.{attr}"] = _accessor_bytes(
                        doc, path.parent, prim["attributes"][attr]
                    )
    for mi, mat in enumerate(doc.get("materials", [])):
        aniso = mat.get("extensions", {}).get("KHR_materials_anisotropy", {})
        if "anisotropyTexture" in aniso:
            tex = doc["textures"][aniso["anisotropyTexture"]["index"]]
            out[f"material{mi}.anisotropyTexture"] = _image_bytes(doc, path.parent, tex["source"])
    return out
