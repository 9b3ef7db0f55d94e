"""Cycles side of the peer benchmark (scripts/bench_peers.py), run inside Blender:
  blender -b --debug-cycles --verbose 2 --python bench_peers_cycles.py -- SETTINGS.json
SETTINGS holds gltf, env (a lat-long image or null), res, threads, bounces, eye, fov and
jobs, a list of {spp, seed, out}. The glTF is imported with bpy.ops.microsculpt.import_gltf
(the add-on enabled in the user's preferences, as tests/blender does); the camera is made
here from eye/fov (glTF Y-up turned into Blender's Z-up: (x, y, z) -> (x, -z, y)), looking
at the origin with vertical field of view fov. Each job is one F12 render on the CPU,
written as a scene-linear EXR. Cycles' sampling pattern is left at its default; what the
script sets, and why, is in the settings below. Cycles' own render-scheduler report
(printed by --debug-cycles, one per render) gives the path-tracing wall time that
bench_peers.py reads; this script prints MICROSCULPT_CYCLES <json> per job with the
pattern it rendered with. A failed import prints MICROSCULPT_IMPORT_FAILED and exits 3."""

import json
import math
import sys

import bpy
import mathutils

settings = json.load(open(sys.argv[sys.argv.index("--") + 1]))

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
if "FINISHED" not in bpy.ops.microsculpt.import_gltf(filepath=settings["gltf"]):
    print("MICROSCULPT_IMPORT_FAILED")
    sys.exit(3)

scene = bpy.context.scene
x, y, z = settings["eye"]
cam_data = bpy.data.cameras.new("bench")
cam_data.sensor_fit = "VERTICAL"
cam_data.angle_y = math.radians(settings["fov"])
cam = bpy.data.objects.new("bench", cam_data)
cam.location = (x, -z, y)
cam.rotation_euler = (-mathutils.Vector(cam.location)).to_track_quat("-Z", "Y").to_euler()
scene.collection.objects.link(cam)
scene.camera = cam

world = bpy.data.worlds.new("bench")
world.use_nodes = True
nodes, links = world.node_tree.nodes, world.node_tree.links
background = nodes["Background"]
if settings["env"]:
    # microsculpt's (and Mitsuba's) lat-long map: u = atan2(x, -z) / 2π, v = acos(y) / π
    # in glTF axes; Blender's equirectangular lookup of the same direction is a quarter
    # turn away in u, so the lookup vector is turned +90° about Blender's Z first (a
    # background-only render, 120° field of view, then matches microsculpt's: means equal
    # to 1e-5, mean absolute difference 3e-4). Linear interpolation as microsculpt's
    # bilinear lookup.
    tex = nodes.new("ShaderNodeTexEnvironment")
    tex.image = bpy.data.images.load(settings["env"])
    tex.interpolation = "Linear"
    tex.projection = "EQUIRECTANGULAR"
    mapping = nodes.new("ShaderNodeMapping")
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.pi / 2)
    coord = nodes.new("ShaderNodeTexCoord")
    links.new(coord.outputs["Generated"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    links.new(tex.outputs["Color"], background.inputs["Color"])
    background.inputs["Strength"].default_value = 1.0
else:
    background.inputs["Strength"].default_value = 0.0
scene.world = world

scene.render.engine = "CYCLES"
cy = scene.cycles
cy.device = "CPU"
cy.use_adaptive_sampling = False  # a fixed spp, as the other tools
cy.use_denoising = False
# Path length: microsculpt's max_depth 8 vertices after the camera (Mitsuba max_depth 9)
# is 7 bounces after the first hit in Cycles' counting; every per-type limit raised to it
# (Cycles' default glossy limit is 4).
b = settings["bounces"]
cy.max_bounces = b
for attr in ("diffuse_bounces", "glossy_bounces", "transmission_bounces", "volume_bounces"):
    setattr(cy, attr, b)
cy.transparent_max_bounces = b
# No bias the others do not have: no clamping (indirect defaults to 10), no glossy blur
# (Filter Glossy defaults to 1.0), caustics on, no light-sample termination threshold
# (defaults to 0.01). Russian roulette stays Cycles' own, as each tool keeps its own.
cy.sample_clamp_direct = 0.0
cy.sample_clamp_indirect = 0.0
cy.blur_glossy = 0.0
cy.caustics_reflective = True
cy.caustics_refractive = True
cy.light_sampling_threshold = 0.0
cy.filter_type = "BOX"  # microsculpt's and Mitsuba's box pixel filter, one pixel wide
cy.filter_width = 1.0
cy.film_exposure = 1.0
scene.render.film_transparent = False
scene.render.resolution_x = scene.render.resolution_y = settings["res"]
scene.render.resolution_percentage = 100
scene.render.threads_mode = "FIXED"
scene.render.threads = settings["threads"]
scene.view_settings.view_transform = "Standard"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.image_settings.exr_codec = "ZIP"

for job in settings["jobs"]:
    cy.samples = job["spp"]
    cy.seed = job["seed"]
    scene.render.filepath = job["out"]
    bpy.ops.render.render(write_still=True)
    print(
        "MICROSCULPT_CYCLES " + json.dumps(dict(job, pattern=cy.sampling_pattern)),
        flush=True,
    )
