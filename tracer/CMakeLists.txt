# microsculpt_tracer: the prepared scene (world geometry, Embree BVH, emissive triangles;
# core's SceneQueries), the path tracer, the one tile loop (render), the field overlay and
# the raw-Embree benchmark baseline. src/embree_scene.cpp is the only file that includes
# Embree. Other targets see only include/tracer/; src/ (sources and private headers,
# included by bare name) is seen by the tracer's own tests alone, through
# microsculpt_tracer_internals.
add_library(microsculpt_tracer STATIC
  include/tracer/prepared_scene.h
  include/tracer/ray_benchmark.h
  include/tracer/render.h
  include/tracer/render_options.h
  src/embree_scene.cpp
  src/embree_scene.h
  src/field_lines.cpp
  src/field_lines.h
  src/integrator.cpp
  src/integrator.h
  src/prepared_scene.cpp
  src/prepared_scene_impl.h
  src/ray_benchmark.cpp
  src/render.cpp
  src/render_options.cpp)
target_include_directories(microsculpt_tracer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(microsculpt_tracer
  PUBLIC microsculpt_core TBB::tbb Threads::Threads
  PRIVATE microsculpt_warnings embree)

# The tracer's unit tests (tests/tracer/) also reach its private headers: the Embree
# wrapper's ray guard and known-triangle hits are tested on EmbreeScene itself.
add_library(microsculpt_tracer_internals INTERFACE)
target_include_directories(microsculpt_tracer_internals
  INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(microsculpt_tracer_internals INTERFACE microsculpt_tracer)
