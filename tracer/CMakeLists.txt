# microsculpt_tracer: the Embree scene (src/embree_scene.cpp is the only file that includes
# Embree), the path tracer, AOV renders and the tile scheduler. Other targets see only
# include/tracer/.
add_library(microsculpt_tracer STATIC
  include/tracer/brush_view.h
  include/tracer/embree_scene.h
  include/tracer/field_lines.h
  include/tracer/integrator.h
  include/tracer/render.h
  src/brush_view.cpp
  src/embree_scene.cpp
  src/field_lines.cpp
  src/integrator.cpp
  src/render.cpp)
target_include_directories(microsculpt_tracer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(microsculpt_tracer
  PUBLIC microsculpt_core TBB::tbb Threads::Threads
  PRIVATE microsculpt_warnings embree)
