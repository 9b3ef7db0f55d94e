"""bpy.ops.microsculpt.import_gltf's work: Blender's own glTF import, then what it leaves out
for microsculpt's look — KHR_materials_anisotropy on each Principled BSDF (anisotropy.py),
punctual lights as microsculpt reads them (cameras: the importer's yfov, vertical fit).
Conventions: a bad input raises GltfInputError before the scene changes; a failure during
the import removes what it had added, so the scene is left as it was.

Light units (DESIGN §4): microsculpt reads a glTF intensity as radiometric as it stands —
a directional light's lux as irradiance in W/m², a point or spot light's candela as W/sr.
Blender's sun strength is irradiance (W/m²) and a point/spot light's power P (W) radiates
P/(4π) W/sr, so sun = intensity and P = 4π·intensity: the importer's 'COMPAT' mode. Lights
are made sharp (zero radius and angle) as microsculpt's are."""

import pathlib
import tempfile

import bpy

from . import anisotropy, gltf_json
from .gltf_json import GltfInputError

_COLLECTIONS = ("objects", "meshes", "materials", "images", "lights", "cameras", "node_groups")


def _snapshot():
    return {name: set(getattr(bpy.data, name)[:]) for name in _COLLECTIONS}


def remove_added(before):
    """Deletes every datablock created since `before` (a _snapshot)."""
    for name in _COLLECTIONS:
        coll = getattr(bpy.data, name)
        for item in [i for i in coll[:] if i not in before[name]]:
            coll.remove(item)


def _blender_materials(doc, index, new_materials):
    """The materials Blender's importer made for glTF material `index` (one per vertex-color
    variant): named after the glTF material, or Material_<index> without a name."""
    name = doc["materials"][index].get("name") or f"Material_{index}"
    found = []
    for m in new_materials:
        base, dot, suffix = m.name.rpartition(".")
        if m.name == name or (dot and base == name and suffix.isdigit()):
            found.append(m)
    return found


def _uv_map_name(tex_coord):
    return "UVMap" if tex_coord == 0 else "UVMap.%03d" % tex_coord


def _load_image(path, doc, binary, texture_index, tmpdir):
    data, suffix = gltf_json.image_bytes(path, doc, binary, texture_index)
    file = pathlib.Path(tmpdir) / f"anisotropy_{texture_index}{suffix}"
    file.write_bytes(data)
    image = bpy.data.images.load(str(file))
    image.name = f"microsculpt anisotropy {texture_index}"
    image.pack()
    image.colorspace_settings.name = "Non-Color"
    return image


def make_lights_sharp(new_objects):
    """Lights as microsculpt renders them: delta lights (zero radius, zero sun angle); their
    'COMPAT' units are set by the importer. (Cameras need nothing: the importer keeps the
    glTF's yfov with a vertical sensor fit.)"""
    for obj in new_objects:
        if obj.type == "LIGHT":
            light = obj.data
            if light.type == "SUN":
                light.angle = 0.0
            else:
                light.shadow_soft_size = 0.0


def wire_materials(path, doc, binary, materials_by_index, tmpdir):
    """Wires each anisotropic glTF material into the Blender materials given for its index."""
    warnings = []
    images = {}
    for index, ext in gltf_json.anisotropic_materials(doc).items():
        targets = materials_by_index.get(index, [])
        if not targets:
            warnings.append(f"{path}: material {index} was not imported by Blender")
            continue
        image, uv_map = None, "UVMap"
        tex = ext.get("anisotropyTexture")
        if isinstance(tex, dict) and "index" in tex:
            if tex["index"] not in images:
                images[tex["index"]] = _load_image(path, doc, binary, tex["index"], tmpdir)
            image = images[tex["index"]]
            uv_map = _uv_map_name(int(tex.get("texCoord", 0)))
            if "KHR_texture_transform" in (tex.get("extensions") or {}):
                warnings.append(f"{path}: material {index}: KHR_texture_transform ignored")
        for m in targets:
            meshes = {o.data for o in bpy.data.objects if o.type == "MESH"}
            mirrored = False
            for mesh in meshes:
                if m.name in mesh.materials:
                    mirrored |= anisotropy.add_bitangent_sign(mesh, "UVMap")
            warnings += anisotropy.wire(
                m, ext, image, uv_map=uv_map, tangent_map="UVMap", mirrored=mirrored
            )
    return warnings


def numpy_compat():
    """Debian 12's Blender 3.4 glTF importer uses np.bool, which numpy 1.24 (Debian's
    python3-numpy) removed: give it back as the builtin it aliased."""
    import numpy

    if "bool" not in numpy.__dict__:
        numpy.bool = bool


def import_gltf(filepath):
    """Imports the file into the current scene; returns the warnings. Raises GltfInputError
    (the scene unchanged) for a file it cannot use."""
    path = pathlib.Path(bpy.path.abspath(str(filepath)))
    doc, binary = gltf_json.read_document(path)
    if not gltf_json.anisotropic_materials(doc):
        raise GltfInputError(f"{path}: no material uses KHR_materials_anisotropy")
    before = _snapshot()
    numpy_compat()
    try:
        result = bpy.ops.import_scene.gltf(filepath=str(path), convert_lighting_mode="COMPAT")
        if "FINISHED" not in result:
            raise GltfInputError(f"{path}: Blender's glTF importer failed")
        new_materials = [m for m in bpy.data.materials if m not in before["materials"]]
        indices = gltf_json.anisotropic_materials(doc)
        by_index = {i: _blender_materials(doc, i, new_materials) for i in indices}
        with tempfile.TemporaryDirectory() as tmpdir:
            warnings = wire_materials(path, doc, binary, by_index, tmpdir)
        new_objects = [o for o in bpy.data.objects if o not in before["objects"]]
        make_lights_sharp(new_objects)
    except GltfInputError:
        remove_added(before)
        raise
    except Exception as e:  # Blender's importer raises whatever it meets
        remove_added(before)
        raise GltfInputError(f"{path}: {e}") from None
    return warnings
