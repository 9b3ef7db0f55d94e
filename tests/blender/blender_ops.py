"""Run inside Blender (blender -b --python blender_ops.py -- MODE ARGS...) by the tests;
prints one line 'MICROSCULPT_RESULT <json>' per check. Modes:
  probe                       is the add-on enabled from the user's preferences, and its
                              operators and panel registered?
  import PATH...              bpy.ops.microsculpt.import_gltf on each PATH: the result, the
                              error reported and the scene's datablock counts before/after
  sculpt GLTF STROKES SIZE    import GLTF (its camera made the active one), then
                              bpy.ops.microsculpt.sculpt(strokes=STROKES, bake_size=SIZE):
                              the result, error, baked maps, wired images
  bake GLTF SIZE OUT          import GLTF, select its mesh, bpy.ops.microsculpt.bake(size=SIZE,
                              filepath=OUT); then the same with nothing selected
  serve GLTF EXE OUT          bpy.ops.microsculpt.serve before any import (must fail), then
                              import GLTF and start it (executable=EXE, output=OUT): the URL
                              the panel shows, the editor's /api/state through it, and
                              whether stop_editor ended the process"""

import json
import sys

import addon_utils
import bpy

MARK = "MICROSCULPT_RESULT "
args = sys.argv[sys.argv.index("--") + 1 :]
mode = args[0]


def emit(value):
    print(MARK + json.dumps(value), flush=True)


def counts():
    return {n: len(getattr(bpy.data, n)) for n in ("objects", "materials", "images", "meshes")}


def call(op, **kwargs):
    """(result set, error message): an operator's reported ERROR is a RuntimeError."""
    try:
        return sorted(op(**kwargs)), None
    except RuntimeError as e:
        return ["CANCELLED"], str(e)


def wired_images():
    out = {}
    for m in bpy.data.materials:
        if m.use_nodes:
            for n in m.node_tree.nodes:
                if n.name == "microsculpt:anisotropy texture" and n.image is not None:
                    out[m.name] = n.image.name
    return out


if mode == "probe":
    default, loaded = addon_utils.check("microsculpt_blender")
    import microsculpt  # through the add-on's recorded path: Blender gets no PYTHONPATH

    emit(
        {
            "package": microsculpt.__file__,
            "enabled": bool(default and loaded),
            "operators": [
                hasattr(bpy.ops.microsculpt, n) for n in ("import_gltf", "sculpt", "bake")
            ],
            "panel": hasattr(bpy.types, "MICROSCULPT_PT_panel"),
        }
    )
elif mode == "import":
    for path in args[1:]:
        before = counts()
        result, error = call(bpy.ops.microsculpt.import_gltf, filepath=path)
        emit({"path": path, "result": result, "error": error, "before": before, "after": counts()})
elif mode == "sculpt":
    gltf, strokes, size = args[1], args[2], int(args[3])
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    result, error = call(bpy.ops.microsculpt.import_gltf, filepath=gltf)
    bpy.context.scene.camera = [o for o in bpy.data.objects if o.type == "CAMERA"][0]
    before_images = wired_images()
    before = counts()
    result, error = call(bpy.ops.microsculpt.sculpt, strokes=strokes, bake_size=size)
    scene = bpy.context.scene
    emit(
        {
            "result": result,
            "error": error,
            "before": before,
            "after": counts(),
            "baked": json.loads(scene.get("microsculpt_baked", "[]")),
            "source": scene.get("microsculpt_source"),
            "images_before": before_images,
            "images_after": wired_images(),
        }
    )
elif mode == "bake":
    gltf, size, out = args[1], int(args[2]), args[3]
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    call(bpy.ops.microsculpt.import_gltf, filepath=gltf)
    mesh = [o for o in bpy.data.objects if o.type == "MESH"][0]
    bpy.context.view_layer.objects.active = mesh
    result, error = call(bpy.ops.microsculpt.bake, size=size, encoding="khr", filepath=out)
    emit({"result": result, "error": error})
    bpy.context.view_layer.objects.active = None
    result, error = call(bpy.ops.microsculpt.bake, size=size, encoding="khr", filepath=out)
    emit({"result": result, "error": error})
elif mode == "serve":
    import urllib.parse
    import urllib.request

    gltf, exe, out = args[1], args[2], args[3]
    addon = sys.modules["microsculpt_blender"]
    bpy.context.scene.pop("microsculpt_source", None)
    result, error = call(bpy.ops.microsculpt.serve, executable=exe, output=out)
    emit({"result": result, "error": error})
    call(bpy.ops.microsculpt.import_gltf, filepath=gltf)
    result, error = call(bpy.ops.microsculpt.serve, executable=exe, output=out)
    url = bpy.context.scene.get("microsculpt_editor_url")
    state = None
    if url:
        token = urllib.parse.parse_qs(urllib.parse.urlparse(url).query)["token"][0]
        req = urllib.request.Request(
            urllib.parse.urljoin(url, "/api/state"), headers={"X-Microsculpt-Token": token}
        )
        with urllib.request.urlopen(req, timeout=60) as resp:
            state = {"status": resp.status, "keys": sorted(json.loads(resp.read()))}
    proc = addon.editor._process
    stop_result, _ = call(bpy.ops.microsculpt.stop_editor)
    emit(
        {
            "result": result,
            "error": error,
            "url": url,
            "state": state,
            "stopped": stop_result,
            "exit_code": proc.poll() if proc else None,
            "url_after_stop": bpy.context.scene.get("microsculpt_editor_url"),
        }
    )
