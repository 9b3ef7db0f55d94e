// bench/bench_bake.cpp — `microsculpt bench bake`: the tangent-map baker's throughput
// (texels/s and samples/s, best of `repeats`) on a UV sphere (~1M triangles at 500 rings)
// and on the demo scene's disc.
#include <algorithm>
#include <cstdio>

#include "bench/bench.h"
#include "bench_common.h"
#include "edit/tangent_map.h"
#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "util/error.h"
#include "util/limits.h"

namespace microsculpt::bench {

namespace {

void bake_one(const char *label, const Scene &scene, int mesh, const BakeBenchOptions &a) {
    BakeOptions o;
    o.size = a.size;
    o.supersample = a.supersample;
    o.encoding = TangentEncoding::Khr;
    o.threads = a.threads;
    double best = 1e30;
    BakeResult r;
    for (int i = 0; i < std::max(1, a.repeats); ++i) {
        auto t0 = Clock::now();
        r = bake_tangent_map(scene, mesh, o);
        best = std::min(best, seconds_since(t0));
    }
    const double texels = double(a.size) * double(a.size);
    std::printf(
        "  %s: %zu triangles, %dx%d khr, supersample %d: %.3f s wall (best of %d), "
        "%.1f Mtexels/s, %.1f Msamples/s, %llu texels covered, %llu padded\n",
        label, scene.meshes[size_t(mesh)].triangle_count(), a.size, a.size, a.supersample, best,
        std::max(1, a.repeats), texels / best * 1e-6, double(r.samples) / best * 1e-6,
        (unsigned long long)r.covered_texels, (unsigned long long)r.padded_texels);
}

}  // namespace

int run_bake_bench(const BakeBenchOptions &a) {
    if (a.size < 1 || a.size > kMaxImageSide)
        throw Error("bench bake: --bake-size must be in 1.." + std::to_string(kMaxImageSide));
    const int threads = effective_threads(a.threads);
    std::printf("bake benchmark: %d thread%s\n", threads, threads == 1 ? "" : "s");
    Scene big = make_anisotropic_sphere_scene(a.rings);
    char label[96];
    std::snprintf(label, sizeof label, "UV sphere (%d rings)", a.rings);
    bake_one(label, big, 0, a);
    big = Scene();

    ScratchDir scratch("bake");
    DemoScenePaths paths = write_demo_scene(scratch.path().string());
    Scene demo = load_gltf(paths.gltf);
    bake_one("demo disc", demo, find_mesh(demo, "disc"), a);
    return 0;
}

}  // namespace microsculpt::bench
