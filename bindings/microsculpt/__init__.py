"""microsculpt: sculpt anisotropic highlights by editing a mesh's direction field.

Load a glTF scene, render it, replay stroke files on its direction field, bake the field
to tangent maps and save the scene back as glTF — the library behind the `microsculpt`
command line, with the same names and defaults (DESIGN §8)::

    import microsculpt as ms

    scene = ms.Scene.load("model.gltf")
    scene.environment = ms.Environment("studio.hdr", rotation_deg=30)
    before = ms.render(scene, width=256, height=256, spp=16)
    report = ms.apply_strokes(scene, "strokes.json")
    after = ms.render(scene, width=256, height=256, spp=16)
    tangent_map = ms.bake(scene, scene.meshes[0], size=1024, encoding="khr")
    scene.save("out/model.gltf")

Images and vertex data are float32 numpy arrays: (H, W, C) for images, (N, 3) for
positions, normals and the groove direction field. Errors of the library raise
`microsculpt.Error` (a RuntimeError) with the library's message; bad arguments raise
ValueError or TypeError. Long calls release the GIL.

Scale-out (DESIGN §9, needs `pip install microsculpt[dask]`): `microsculpt.dask.render`
renders crop tiles on a Dask cluster; `python -m microsculpt.batch` sculpts and bakes many
assets, one task each. Both are imported on first use (`ms.dask`), so the core package needs
nothing but numpy.
"""

from ._core import (
    MAX_DEPTH,
    MAX_IMAGE_SIDE,
    MAX_SPP,
    MAX_THREADS,
    Camera,
    CameraList,
    Environment,
    Error,
    Light,
    LightList,
    Material,
    MaterialList,
    Mesh,
    MeshList,
    MicrosculptWarning,
    PreparedScene,
    Scene,
    __version__,
    aov_names,
    apply_strokes,
    bake,
    frame_bounds,
    parse_light_spec,
    read_image,
    render,
    run_asset_job,
    write_demo_scene,
    write_exr,
    write_image,
    write_tangent_map,
)

# Report the public names as living in the package, not in the native module.
for _obj in (
    Camera,
    CameraList,
    Environment,
    Error,
    Light,
    LightList,
    Material,
    MaterialList,
    Mesh,
    MeshList,
    MicrosculptWarning,
    PreparedScene,
    Scene,
):
    _obj.__module__ = __name__
del _obj


def __getattr__(name):
    """The optional submodules (dask, batch) are imported on first access."""
    if name in ("dask", "batch"):
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "MAX_DEPTH",
    "MAX_IMAGE_SIDE",
    "MAX_SPP",
    "MAX_THREADS",
    "Camera",
    "CameraList",
    "Environment",
    "Error",
    "Light",
    "LightList",
    "Material",
    "MaterialList",
    "Mesh",
    "MeshList",
    "MicrosculptWarning",
    "PreparedScene",
    "Scene",
    "__version__",
    "aov_names",
    "apply_strokes",
    "bake",
    "frame_bounds",
    "parse_light_spec",
    "read_image",
    "render",
    "run_asset_job",
    "write_demo_scene",
    "write_exr",
    "write_image",
    "write_tangent_map",
]
