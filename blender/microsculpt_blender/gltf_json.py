"""Reading a glTF file's JSON and its images without Blender's importer: the add-on needs
the parts Blender 3.4's importer drops (KHR_materials_anisotropy and the image its texture
points at). Conventions: paths are pathlib.Path; a problem raises GltfInputError with one
message naming the file; nothing here touches bpy, so the mapping is testable outside
Blender."""

import base64
import json
import pathlib
import struct

GLB_MAGIC = 0x46546C67
GLB_JSON = 0x4E4F534A
GLB_BIN = 0x004E4942
ANISOTROPY = "KHR_materials_anisotropy"


class GltfInputError(ValueError):
    """A glTF the add-on cannot use; the message names the file and the problem."""


def read_document(path):
    """(json dict, glb binary chunk or None) of a .gltf or .glb file."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise GltfInputError(f"{path}: no such file")
    data = path.read_bytes()
    if len(data) >= 12 and struct.unpack_from("<I", data, 0)[0] == GLB_MAGIC:
        offset, doc, binary = 12, None, None
        while offset + 8 <= len(data):
            length, kind = struct.unpack_from("<II", data, offset)
            chunk = data[offset + 8 : offset + 8 + length]
            if kind == GLB_JSON and doc is None:
                doc = _parse_json(path, chunk)
            elif kind == GLB_BIN and binary is None:
                binary = chunk
            offset += 8 + length
        if doc is None:
            raise GltfInputError(f"{path}: a .glb without a JSON chunk")
        return doc, binary
    return _parse_json(path, data), None


def _parse_json(path, data):
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise GltfInputError(f"{path}: not a glTF file ({e})") from None
    if not isinstance(doc, dict):
        raise GltfInputError(f"{path}: not a glTF file (the JSON is not an object)")
    return doc


def anisotropic_materials(doc):
    """{material index: its KHR_materials_anisotropy dict} of the document's materials."""
    found = {}
    for i, m in enumerate(doc.get("materials", [])):
        ext = (m.get("extensions") or {}).get(ANISOTROPY)
        if isinstance(ext, dict):
            found[i] = ext
    return found


def image_bytes(path, doc, binary, texture_index):
    """(bytes, suggested file suffix) of the image a texture index names."""
    path = pathlib.Path(path)
    try:
        texture = doc["textures"][texture_index]
        source = texture.get("source")
        if source is None:
            ext = texture.get("extensions") or {}
            for value in ext.values():
                if isinstance(value, dict) and "source" in value:
                    source = value["source"]
        image = doc["images"][source]
    except (KeyError, IndexError, TypeError):
        raise GltfInputError(f"{path}: texture {texture_index} names no image") from None
    mime = image.get("mimeType", "")
    suffix = ".jpg" if "jpeg" in mime else ".png"
    if "uri" in image:
        uri = image["uri"]
        if uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            suffix = ".jpg" if "jpeg" in head else ".png"
            return base64.b64decode(payload), suffix
        from urllib.parse import unquote

        file = path.parent / unquote(uri)
        if not file.is_file():
            raise GltfInputError(f"{path}: image {source} ({file}) is missing")
        return file.read_bytes(), file.suffix or suffix
    view = doc["bufferViews"][image["bufferView"]]
    buffer = doc["buffers"][view.get("buffer", 0)]
    if "uri" in buffer:
        uri = buffer["uri"]
        if uri.startswith("data:"):
            blob = base64.b64decode(uri.partition(",")[2])
        else:
            blob = (path.parent / uri).read_bytes()
    else:
        blob = binary or b""
    start = view.get("byteOffset", 0)
    return blob[start : start + view["byteLength"]], suffix


def lights(doc):
    """The KHR_lights_punctual lights of the document (a list of dicts)."""
    ext = (doc.get("extensions") or {}).get("KHR_lights_punctual") or {}
    return list(ext.get("lights", []))
