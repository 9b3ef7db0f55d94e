"""microsculpt_blender: the Blender add-on (DESIGN §8) on the installed Python package.
Owns the operators bpy.ops.microsculpt.{import_gltf, sculpt, bake, serve, stop_editor}
and the 3D view's sidebar panel (with the editor's URL while one runs); the work is in
importer.py (glTF + anisotropy wiring), sculpting.py (strokes and bakes through the
package) and editor.py (`microsculpt serve` as a child process). Conventions: an
operator reports a bad input with self.report({'ERROR'}, message) — the package's or
the file's own message — returns {'CANCELLED'} and leaves the scene as it was.
`python -m microsculpt.blender install` writes package_path.txt beside this file: the
folder holding the `microsculpt` package, which is imported from there when the add-on
loads."""

import pathlib
import sys

import bpy

bl_info = {
    "name": "microsculpt",
    "author": "microsculpt",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > microsculpt",
    "description": "Import microsculpt's anisotropic glTF for Cycles; sculpt highlights; bake",
    "category": "Import-Export",
}

_HERE = pathlib.Path(__file__).resolve().parent


def _add_package_path():
    """Makes `import microsculpt` give the recorded package. Its folder goes to the end of
    sys.path (a venv's site-packages must not shadow Blender's own numpy), and the package
    is loaded from there by path, so that another microsculpt on sys.path cannot win."""
    record = _HERE / "package_path.txt"
    if not record.is_file() or "microsculpt" in sys.modules:
        return
    folder = record.read_text().strip()
    init = pathlib.Path(folder) / "microsculpt" / "__init__.py"
    if not init.is_file():
        return
    if folder not in sys.path:
        sys.path.append(folder)
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "microsculpt", init, submodule_search_locations=[str(init.parent)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["microsculpt"] = module
    try:
        spec.loader.exec_module(module)
    except Exception:
        del sys.modules["microsculpt"]  # reported when an operator needs it


_add_package_path()

from . import editor, importer, sculpting  # noqa: E402 (after the package path)


def _report_warnings(op, warnings):
    for w in warnings:
        op.report({"WARNING"}, w)


class MICROSCULPT_OT_import_gltf(bpy.types.Operator):
    """Import a glTF with Blender's importer and wire KHR_materials_anisotropy for Cycles"""

    bl_idname = "microsculpt.import_gltf"
    bl_label = "Import microsculpt glTF"
    bl_options = {"REGISTER", "UNDO"}

    filepath: bpy.props.StringProperty(subtype="FILE_PATH")
    filter_glob: bpy.props.StringProperty(default="*.gltf;*.glb", options={"HIDDEN"})

    def execute(self, context):
        try:
            warnings = importer.import_gltf(self.filepath)
        except importer.GltfInputError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        _report_warnings(self, warnings)
        context.scene["microsculpt_source"] = bpy.path.abspath(self.filepath)
        return {"FINISHED"}

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


class MICROSCULPT_OT_sculpt(bpy.types.Operator):
    """Replay a microsculpt stroke file on the scene and update its anisotropy maps"""

    bl_idname = "microsculpt.sculpt"
    bl_label = "Sculpt from strokes"
    bl_options = {"REGISTER", "UNDO"}

    strokes: bpy.props.StringProperty(name="Strokes", subtype="FILE_PATH")
    bake_size: bpy.props.IntProperty(name="Map size", default=1024, min=16, max=16384)

    def execute(self, context):
        try:
            warnings = sculpting.sculpt(context, self.strokes, self.bake_size)
        except sculpting.SculptError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        _report_warnings(self, warnings)
        return {"FINISHED"}


class MICROSCULPT_OT_bake(bpy.types.Operator):
    """Bake the selected mesh's tangent map (microsculpt bake)"""

    bl_idname = "microsculpt.bake"
    bl_label = "Bake tangent map"

    size: bpy.props.IntProperty(name="Size", default=1024, min=16, max=16384)
    encoding: bpy.props.EnumProperty(
        name="Encoding",
        items=[
            ("khr", "KHR", "KHR_materials_anisotropy texture"),
            ("rotation", "Rotation", "angle as a grey value"),
            ("object", "Object", "object-space direction"),
        ],
        default="khr",
    )
    filepath: bpy.props.StringProperty(name="Output", subtype="FILE_PATH")

    def execute(self, context):
        try:
            path = sculpting.bake(context, self.size, self.encoding, self.filepath)
        except sculpting.SculptError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, f"baked {path}")
        return {"FINISHED"}


class MICROSCULPT_OT_serve(bpy.types.Operator):
    """Open the imported glTF in microsculpt's browser editor (microsculpt serve)"""

    bl_idname = "microsculpt.serve"
    bl_label = "Start the editor"

    executable: bpy.props.StringProperty(name="microsculpt", subtype="FILE_PATH")
    output: bpy.props.StringProperty(name="Output folder", subtype="DIR_PATH")

    def execute(self, context):
        source = context.scene.get("microsculpt_source", "")
        try:
            url = editor.start(source, self.executable, bpy.path.abspath(self.output))
        except editor.EditorError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        context.scene["microsculpt_editor_url"] = url
        self.report({"INFO"}, f"editor at {url}")
        return {"FINISHED"}


class MICROSCULPT_OT_stop_editor(bpy.types.Operator):
    """Stop the editor started from Blender"""

    bl_idname = "microsculpt.stop_editor"
    bl_label = "Stop the editor"

    def execute(self, context):
        editor.stop()
        context.scene.pop("microsculpt_editor_url", None)
        return {"FINISHED"}


class MICROSCULPT_PT_panel(bpy.types.Panel):
    bl_label = "microsculpt"
    bl_idname = "MICROSCULPT_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "microsculpt"

    def draw(self, context):
        col = self.layout.column()
        col.operator(MICROSCULPT_OT_import_gltf.bl_idname, icon="IMPORT")
        col.operator(MICROSCULPT_OT_sculpt.bl_idname, icon="BRUSH_DATA")
        col.operator(MICROSCULPT_OT_bake.bl_idname, icon="TEXTURE")
        source = context.scene.get("microsculpt_source")
        if source:
            col.label(text=f"Source: {pathlib.Path(source).name}")
        url = context.scene.get("microsculpt_editor_url") if editor.running() else None
        if url:
            col.label(text="Editor:")
            col.label(text=url)
            col.operator("wm.url_open", text="Open in browser", icon="URL").url = url
            col.operator(MICROSCULPT_OT_stop_editor.bl_idname, icon="CANCEL")
        else:
            col.operator(MICROSCULPT_OT_serve.bl_idname, icon="WORLD")


_CLASSES = (
    MICROSCULPT_OT_import_gltf,
    MICROSCULPT_OT_sculpt,
    MICROSCULPT_OT_bake,
    MICROSCULPT_OT_serve,
    MICROSCULPT_OT_stop_editor,
    MICROSCULPT_PT_panel,
)


def register():
    for cls in _CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    editor.stop()
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)
