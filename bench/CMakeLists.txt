# microsculpt_bench: the benchmark programs behind `microsculpt bench [render|brush|bake|
# all]`. They print figures and ratios against baselines measured in the same run; the
# CLI only parses options and calls them. Embree stays behind tracer/embree_scene.h.
file(GLOB MICROSCULPT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(microsculpt_bench STATIC ${MICROSCULPT_BENCH_SOURCES})
target_link_libraries(microsculpt_bench PUBLIC microsculpt_tracer PRIVATE microsculpt_warnings)
# The benchmarks look for ../shared/data beside the source tree when run from elsewhere.
target_compile_definitions(microsculpt_bench PRIVATE MICROSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
