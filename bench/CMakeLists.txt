# microsculpt_bench: the benchmark programs behind `microsculpt bench [render|brush|bake|
# all]`. They print figures and ratios against baselines measured in the same run; the
# CLI only parses options and calls them (include/bench/bench.h). Embree stays inside
# tracer/ (tracer/src/embree_scene.cpp; the bench reaches it through tracer/ray_benchmark.h).
add_library(microsculpt_bench STATIC
  include/bench/bench.h
  bench_common.h
  bench_bake.cpp
  bench_brush.cpp
  bench_common.cpp
  bench_lanes.cpp
  bench_render.cpp)
target_include_directories(microsculpt_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(microsculpt_bench PUBLIC microsculpt_tracer PRIVATE microsculpt_warnings)
# The benchmarks look for ../shared/data beside the source tree when run from elsewhere.
target_compile_definitions(microsculpt_bench PRIVATE MICROSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
