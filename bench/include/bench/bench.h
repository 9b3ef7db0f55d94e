// bench/bench.h — the benchmarks behind `microsculpt bench [render|brush|bake|lanes|all]`.
//
// Each prints its figures to stdout and returns the process exit code (0). Speed is
// reported as ratios against a baseline measured in the same run (the machine is shared
// and noisy): tracer vs raw Embree on the same BVH, scaling against the smallest case,
// Sobol vs independent sampling efficiency. threads = 0 means all cores.
//   render  the path tracer (bench_render.cpp): rays/s and the ratio to raw Embree on the
//           demo scene and a ~1M-triangle sphere, Monte Carlo efficiency, and scaling of
//           time with pixels, spp, triangles (100k → 1M → 4M) and threads (1 → 2)
//   brush   the brush engine (bench_brush.cpp): stamps/s per scene case, the cost of one
//           "auto" light choice, and the curve tool's solve time against its band size on a
//           vertex and a texture field
//   bake    the tangent-map baker (bench_bake.cpp): texels/s on a big sphere and the demo
//           disc
//   lanes   the batch kernels (bench_lanes.cpp): ns per query of the BSDF sample, the BSDF
//           eval and the environment lookup, scalar against each SIMD width (util/simd.h)
#pragma once

#include <string>

namespace microsculpt::bench {

struct RenderBenchOptions {
    int res = 256;  ///< image side for throughput
    int spp = 64;
    int ref_spp = 1024;  ///< reference for the efficiency figures
    int eff_res = 96;    ///< image side for the efficiency figures
    int threads = 0;
    int sphere_rings = 500;      ///< 4·rings² triangles: 500 ≈ 1M
    std::string env_path;        ///< environment of the big sphere ("" = the shared studio map)
    bool scaling = true;         ///< also print the scaling section
    std::string scene = "both";  ///< "demo", "sphere" or "both" (profiling one scene)
};
int run_render_bench(const RenderBenchOptions &o);

struct BrushBenchOptions {
    int threads = 0;
    std::string env_path;  ///< environment for the auto choice ("" = shared studio map)
};
int run_brush_bench(const BrushBenchOptions &o);

struct BakeBenchOptions {
    int size = 4096;
    int supersample = 2;
    int threads = 0;
    int rings = 500;
    int repeats = 2;
};
int run_bake_bench(const BakeBenchOptions &o);

struct LanesBenchOptions {
    int queries = 4096;    ///< per batch call
    int rounds = 15;       ///< alternated rounds; the median and the best are printed
    std::string env_path;  ///< the map of the lookups ("" = shared studio map, else synthetic)
};
int run_lanes_bench(const LanesBenchOptions &o);

}  // namespace microsculpt::bench
