# microsculpt_scene: meshes and their welded topology, materials, camera, punctual and area lights,
# the environment map, the scene model and its world-space geometry, the ray-query
# interface the tracer implements, procedural and demo scenes.
microsculpt_add_family(scene
  PUBLIC_HEADERS
  include/scene/area_light.h
  include/scene/camera.h
  include/scene/demo_scene.h
  include/scene/envmap.h
  include/scene/field_state.h
  include/scene/lights.h
  include/scene/material.h
  include/scene/mesh.h
  include/scene/mesh_topology.h
  include/scene/procedural.h
  include/scene/scene.h
  include/scene/scene_queries.h
  include/scene/world_geometry.h
  PRIVATE_HEADERS
  src/envmap_fit.h
  src/envmap_lanes.h
  SOURCES
  src/area_light.cpp
  src/camera.cpp
  src/demo_scene.cpp
  src/envmap.cpp
  src/envmap_batch.cpp
  src/field_state.cpp
  src/lights.cpp
  src/mesh.cpp
  src/mesh_topology.cpp
  src/procedural.cpp
  src/scene.cpp
  src/world_geometry.cpp
  DEPENDS microsculpt_field
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json
)
# The 8-lane environment lookups (x86-64 only; chosen at run time, core/CMakeLists.txt).
microsculpt_avx2_sources(scene DISPATCH src/envmap_batch.cpp AVX2 src/envmap_batch_avx2.cpp)
