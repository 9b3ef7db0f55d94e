"""bpy.ops.microsculpt.sculpt and .bake: strokes and tangent-map bakes through the installed
Python package, the same calls as `microsculpt sculpt` + `bake` (ms.run_asset_job writes
their files byte for byte). Conventions: the scene's glTF is the file last imported or
sculpted (scene["microsculpt_source"]), else an export of the Blender scene; a view without
a camera gets the active camera (Blender's Z-up turned into glTF's Y-up); every failure is
a SculptError carrying the package's message, raised before Blender's data changes."""

import json
import math
import pathlib
import tempfile

import bpy

from . import gltf_json, importer


class SculptError(RuntimeError):
    """A sculpt or bake that could not run; the message is the package's or the file's."""


def _package():
    try:
        import microsculpt
    except ImportError as e:
        raise SculptError(
            f"the microsculpt package does not import in Blender's Python ({e}); "
            "run `python -m microsculpt.blender install` with the package's Python"
        ) from None
    return microsculpt


def _to_gltf(v):
    """Blender world (Z up) → glTF world (Y up), as Blender's glTF exporter converts."""
    return [v[0], v[2], -v[1]]


def active_camera_view(scene):
    """The scene camera as a stroke file's camera object, or None."""
    cam = scene.camera
    if cam is None or cam.data.type != "PERSP":
        return None
    m = cam.matrix_world
    eye = m.translation
    forward = m.to_3x3().col[2] * -1.0
    up = m.to_3x3().col[1]
    aspect = scene.render.resolution_x / max(scene.render.resolution_y, 1)
    yfov = cam.data.angle_y
    if cam.data.sensor_fit == "HORIZONTAL" or (cam.data.sensor_fit == "AUTO" and aspect >= 1):
        yfov = 2 * math.atan(math.tan(cam.data.angle_x / 2) / aspect)
    return {
        "eye": _to_gltf(eye),
        "target": _to_gltf(eye + forward),
        "up": _to_gltf(up),
        "yfov_deg": math.degrees(yfov),
    }


def _source_scene(context, workdir):
    source = context.scene.get("microsculpt_source")
    if source and pathlib.Path(source).is_file():
        return pathlib.Path(source)
    out = pathlib.Path(workdir) / "scene.gltf"
    result = bpy.ops.export_scene.gltf(
        filepath=str(out), export_format="GLTF_SEPARATE", export_cameras=True, export_lights=True
    )
    if "FINISHED" not in result:
        raise SculptError("Blender's glTF exporter failed on this scene")
    return out


def prepared_strokes(context, strokes, workdir):
    """The stroke file's path, or a copy in workdir with the active camera filled in for
    views without one (mask paths made absolute so they still resolve)."""
    path = pathlib.Path(bpy.path.abspath(str(strokes)))
    if not path.is_file():
        raise SculptError(f"{path}: no such file")
    try:
        doc = json.loads(path.read_text())
        views = doc["views"]
        missing = [v for v in views if isinstance(v, dict) and "camera" not in v]
    except (ValueError, KeyError, TypeError):
        return path  # the package reports what is wrong with it
    if not missing:
        return path
    camera = active_camera_view(context.scene)
    if camera is None:
        raise SculptError(f"{path}: a view has no camera and the scene has no active camera")
    for v in missing:
        v["camera"] = camera
    for v in views:
        for s in v.get("strokes", []) if isinstance(v, dict) else []:
            if isinstance(s, dict) and isinstance(s.get("mask"), str):
                s["mask"] = str(path.parent / s["mask"])
    out = pathlib.Path(workdir) / path.name
    out.write_text(json.dumps(doc))
    return out


def _output_dir():
    if bpy.data.filepath:
        d = pathlib.Path(bpy.path.abspath("//microsculpt"))
    else:
        d = pathlib.Path(tempfile.mkdtemp(prefix="microsculpt_"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def rewire_from(path):
    """Wires the scene's materials from a sculpted glTF's anisotropy (its own textures)."""
    doc, binary = gltf_json.read_document(path)
    by_index = {
        i: importer._blender_materials(doc, i, list(bpy.data.materials))
        for i in gltf_json.anisotropic_materials(doc)
    }
    with tempfile.TemporaryDirectory() as tmpdir:
        return importer.wire_materials(path, doc, binary, by_index, tmpdir)


def sculpt(context, strokes, bake_size=1024):
    """Replays `strokes` on the scene's glTF, bakes each edited mesh (bake_size > 0) and
    rewires the materials from the result. Returns warnings."""
    ms = _package()
    out_dir = _output_dir()
    with tempfile.TemporaryDirectory() as workdir:
        source = _source_scene(context, workdir)
        stroke_file = prepared_strokes(context, strokes, workdir)
        output = out_dir / (source.stem + ".sculpted.gltf")
        job = ms.run_asset_job(
            str(source), str(output), str(stroke_file), bake_size=bake_size, encoding="khr"
        )
    if job.get("error"):
        raise SculptError(job["error"])
    warnings = rewire_from(output)
    context.scene["microsculpt_source"] = str(output)
    context.scene["microsculpt_baked"] = json.dumps(job.get("baked", []))
    return warnings


def bake(context, size, encoding, filepath=""):
    """Bakes the active object's mesh from the scene's glTF; returns the written path."""
    ms = _package()
    obj = context.active_object
    if obj is None or obj.type != "MESH":
        raise SculptError("select a mesh to bake")
    source = context.scene.get("microsculpt_source")
    if not source or not pathlib.Path(source).is_file():
        raise SculptError("no microsculpt glTF in this scene: import or sculpt one first")
    try:
        scene = ms.Scene.load(source)
        names = scene.meshes.names()
        base = obj.data.name.rpartition(".")[0] if "." in obj.data.name else obj.data.name
        # microsculpt names a primitive MESH/INDEX; Blender merges a glTF mesh's
        # primitives into one mesh named MESH (.001 on a clash): its first primitive.
        mesh = next(
            (n for n in names if n in (obj.data.name, base) or n.split("/")[0] == base), None
        )
        if mesh is None:
            raise SculptError(f"{source}: no mesh named '{obj.data.name}' (has {names})")
        image = ms.bake(scene, mesh, size=size, encoding=encoding)
        out = filepath or str(pathlib.Path(source).with_suffix("")) + f".{mesh}.tangent.png"
        ms.write_tangent_map(bpy.path.abspath(out), image)
    except ms.Error as e:
        raise SculptError(str(e)) from None
    return out
