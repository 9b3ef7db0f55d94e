"""Run inside Blender (blender -b --python render_cycles.py -- GLTF OUT.exr WIDTH HEIGHT
SPP BOUNCES): empties the startup scene, imports GLTF with bpy.ops.microsculpt.import_gltf
(the add-on enabled from the user's preferences) and renders it in Cycles on the CPU as
microsculpt renders — black world, box pixel filter, fixed seed, no denoising, scene-linear
EXR — then writes OUT.exr. A failed import prints MICROSCULPT_IMPORT_FAILED and exits 3."""

import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1 :]
gltf, out = args[0], args[1]
width, height, spp, bounces = (int(a) for a in args[2:6])

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
result = bpy.ops.microsculpt.import_gltf(filepath=gltf)
if "FINISHED" not in result:
    print("MICROSCULPT_IMPORT_FAILED")
    sys.exit(3)

scene = bpy.context.scene
scene.camera = [o for o in scene.objects if o.type == "CAMERA"][0]
world = bpy.data.worlds.new("black")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.world = world

scene.render.engine = "CYCLES"
cy = scene.cycles
cy.device = "CPU"
cy.samples = spp
cy.use_adaptive_sampling = False
cy.use_denoising = False
cy.seed = 1
cy.max_bounces = bounces  # microsculpt's max_depth − 1
cy.sample_clamp_direct = 0.0
cy.sample_clamp_indirect = 0.0
cy.caustics_reflective = True
cy.filter_type = "BOX"
cy.filter_width = 1.0
scene.render.resolution_x = width
scene.render.resolution_y = height
scene.render.resolution_percentage = 100
scene.render.threads_mode = "FIXED"
scene.render.threads = 2
scene.view_settings.view_transform = "Standard"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.image_settings.exr_codec = "ZIP"
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
print("MICROSCULPT_RENDERED", out)
