# microsculpt_tracer: the Embree scene (embree_scene.cpp is the only file that includes
# Embree), the path tracer, AOV renders and the tile scheduler.
file(GLOB MICROSCULPT_TRACER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT MICROSCULPT_TRACER_SOURCES)
  return()
endif()
add_library(microsculpt_tracer STATIC ${MICROSCULPT_TRACER_SOURCES})
target_link_libraries(microsculpt_tracer
  PUBLIC microsculpt_core TBB::tbb Threads::Threads
  PRIVATE microsculpt_warnings embree)
