"""The scenes of the Blender agreement tests: a UV sphere with a glTF sun light and camera,
written as glTF by the tests' own writer (tests/cli/gltf_fixtures.py), then sculpted by
the package (a highlight stroke) and saved, as an artist's asset would be."""

import json
import math
import pathlib
import struct
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "cli"))
from gltf_fixtures import GltfBuffer  # noqa: E402

SIZE = 128  # the test renders' width and height


def uv_sphere(rings=48, segments=96, mirrored=False):
    """(positions, normals, uvs, indices) of a unit sphere; u along +φ (along −φ when
    mirrored: the UV chart's handedness flips, glTF's bitangent sign w = −1), v from the
    top."""
    p, n, uv, idx = [], [], [], []
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(segments + 1):
            ph = 2 * math.pi * j / segments
            d = (math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph))
            p.append(d)
            n.append(d)
            uv.append((1 - j / segments if mirrored else j / segments, i / rings))
    w = segments + 1
    for i in range(rings):
        for j in range(segments):
            a, b = i * w + j, (i + 1) * w + j
            if i > 0:
                idx += [a, b, a + 1]
            if i < rings - 1:
                idx += [a + 1, b, b + 1]
    return p, n, uv, idx


def _quat_z_to(d):
    """The unit quaternion (x, y, z, w) turning +Z onto the unit vector d."""
    z = (0.0, 0.0, 1.0)
    axis = (z[1] * d[2] - z[2] * d[1], z[2] * d[0] - z[0] * d[2], z[0] * d[1] - z[1] * d[0])
    c = d[2]
    s = math.sqrt(max(0.0, (1 + c) / 2))
    k = 1 / (2 * s) if s > 1e-9 else 0.0
    return [axis[0] * k, axis[1] * k, axis[2] * k, s]


def write_sphere(
    path,
    toward_light=(-0.5, 0.6, 1.0),
    roughness=0.35,
    strength=0.7,
    irradiance=3.0,
    mirrored=False,
):
    """A metal sphere (KHR_materials_anisotropy strength, no texture), a camera 'cam' on +Z
    and a directional light 'sun' shining from `toward_light`."""
    path = pathlib.Path(path)
    p, n, uv, idx = uv_sphere(mirrored=mirrored)
    buf = GltfBuffer()
    attributes = {
        "POSITION": buf.add(p, "fff", "VEC3", 5126, 34962, True),
        "NORMAL": buf.add(n, "fff", "VEC3", 5126, 34962),
        "TEXCOORD_0": buf.add(uv, "ff", "VEC2", 5126, 34962),
    }
    prim = {
        "attributes": attributes,
        "indices": buf.add(idx, "I", "SCALAR", 5125, 34963),
        "material": 0,
        "mode": 4,
    }
    l = math.sqrt(sum(c * c for c in toward_light))
    d = [c / l for c in toward_light]
    doc = {
        "asset": {"version": "2.0", "generator": "microsculpt blender tests"},
        "extensionsUsed": ["KHR_materials_anisotropy", "KHR_lights_punctual"],
        "extensions": {
            "KHR_lights_punctual": {
                "lights": [
                    {
                        "name": "sun",
                        "type": "directional",
                        "intensity": irradiance,
                        "color": [1, 1, 1],
                    }
                ]
            }
        },
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"mesh": 0, "name": "sphere"},
            {"camera": 0, "name": "cam", "translation": [0, 0, 3.6]},
            {
                "name": "sun",
                "rotation": _quat_z_to(d),
                "extensions": {"KHR_lights_punctual": {"light": 0}},
            },
        ],
        "cameras": [
            {
                "type": "perspective",
                "name": "cam",
                "perspective": {"yfov": 0.62, "aspectRatio": 1.0, "znear": 0.01},
            }
        ],
        "meshes": [{"name": "sphere", "primitives": [prim]}],
        "materials": [
            {
                "name": "brushed",
                "pbrMetallicRoughness": {
                    "baseColorFactor": [0.9, 0.85, 0.8, 1],
                    "metallicFactor": 1.0,
                    "roughnessFactor": roughness,
                },
                "extensions": {"KHR_materials_anisotropy": {"anisotropyStrength": strength}},
            }
        ],
        "accessors": buf.accessors,
        "bufferViews": buf.views,
    }
    doc["buffers"] = buf.buffers(path)
    path.write_text(json.dumps(doc, indent=1))
    return path


def sphere_strokes(ms, scene):
    """A highlight stroke across the sphere's upper half, in the camera's own view."""
    cam = scene.cameras["cam"]
    pts = []
    for k in range(7):
        a = -0.9 + 1.8 * k / 6
        x, y, _ = cam.project((0.55 * math.sin(a), 0.35 + 0.25 * math.cos(a), 0.8), SIZE, SIZE)
        pts.append([x, y])
    return {
        "microsculpt_strokes": 1,
        "views": [
            {
                "name": "cam",
                "camera": "cam",
                "width": SIZE,
                "height": SIZE,
                "strokes": [
                    {
                        "tool": "highlight",
                        "light": 0,
                        "radius": 10,
                        "hardness": 0.5,
                        "strength": 1.0,
                        "points": pts,
                    }
                ],
            }
        ],
    }


def sculpted_sphere(ms, folder, mirrored=False):
    """Writes sphere.gltf and its sculpted sphere.sculpted.gltf (+ strokes.json) in folder;
    returns the sculpted file's path."""
    folder = pathlib.Path(folder)
    src = write_sphere(folder / "sphere.gltf", mirrored=mirrored)
    scene = ms.Scene.load(src)
    doc = sphere_strokes(ms, scene)
    (folder / "strokes.json").write_text(json.dumps(doc))
    ms.apply_strokes(scene, doc, field="texture", field_size=256)
    out = folder / "sphere.sculpted.gltf"
    scene.save(out, texture_size=256)
    return out


def read_glb(path):
    """(JSON dict, BIN chunk bytes) of a .glb (the tests' own reader)."""
    data = pathlib.Path(path).read_bytes()
    assert data[:4] == b"glTF", path
    offset, doc, binary = 12, None, None
    while offset + 8 <= len(data):
        length, kind = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8 : offset + 8 + length]
        if kind == 0x4E4F534A:
            doc = json.loads(chunk)
        elif kind == 0x004E4942:
            binary = chunk
        offset += 8 + length
    return doc, binary


SHARED_VIEWS = {
    # name: (render width, height, camera eye, yfov, point light position, intensity W/sr)
    "AnisotropyRotationTest": (192, 96, (0.56, -0.53, 11.0), 0.62, (0.56, 1.5, 9.0), 60.0),
    "AnisotropyDiscTest": (192, 96, (-0.53, 1.38, 8.0), 0.40, (-0.53, 2.5, 6.0), 40.0),
}


def with_camera_and_light(glb, out, name):
    """Copies a shared .glb as .gltf + .bin into out's folder, adding a camera looking down
    −Z from SHARED_VIEWS' eye and a point light (a JSON edit: the buffers stay as they are,
    so both renderers read the asset itself). Returns (path, width, height)."""
    w, h, eye, yfov, light_pos, intensity = SHARED_VIEWS[name]
    doc, binary = read_glb(glb)
    out = pathlib.Path(out)
    bin_path = out.with_suffix(".bin")
    bin_path.write_bytes(binary)
    doc["buffers"][0]["uri"] = bin_path.name
    nodes = doc.setdefault("nodes", [])
    nodes.append({"name": "cam", "camera": len(doc.get("cameras", [])), "translation": eye})
    doc.setdefault("cameras", []).append(
        {
            "type": "perspective",
            "name": "cam",
            "perspective": {"yfov": yfov, "aspectRatio": w / h, "znear": 0.05},
        }
    )
    ext = doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
    ext["lights"].append({"name": "lamp", "type": "point", "intensity": intensity})
    nodes.append(
        {
            "name": "lamp",
            "translation": light_pos,
            "extensions": {"KHR_lights_punctual": {"light": len(ext["lights"]) - 1}},
        }
    )
    root = doc["scenes"][doc.get("scene", 0)]["nodes"]
    root += [len(nodes) - 2, len(nodes) - 1]
    used = doc.setdefault("extensionsUsed", [])
    if "KHR_lights_punctual" not in used:
        used.append("KHR_lights_punctual")
    out.write_text(json.dumps(doc))
    return out, w, h
