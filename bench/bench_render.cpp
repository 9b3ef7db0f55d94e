// bench/bench_render.cpp — `microsculpt bench render`: the path tracer's throughput and
// Monte Carlo efficiency, and how its time scales.
//
// Scenes: the demo scene under its procedural studio map, and a ~1M-triangle anisotropic
// UV sphere under the studio map of ../shared/data/env (or the procedural one when that
// file is absent). For each it prints
//   - samples/s and Mrays/s of the path tracer (all rays: camera, bounce, shadow),
//   - raw Embree Mrays/s (tracer/ray_benchmark.h): plain single-ray intersect1 calls on the
//     same BVH for the same kind of rays (the camera rays and one cosine-sampled bounce of
//     each), on the same
//     number of threads, measured in the same run (best of three trials of >= 0.3 s, each
//     right after one of the tracer's three runs), and the ratio tracer / raw (the
//     tracer's rate counts tracing time only, not the BVH build, and is its best run),
//     with the spread of the three run / trial pairs,
//   - the same for raw Embree through the tracer's own stream calls (the Streams mode of
//     tracer/ray_benchmark.h: camera rays pixel-major in coherent packets, bounces
//     incoherent): the ceiling of the tracer's Embree use, where the single-ray figure is
//     the plain one,
//   - the path tracer's time per stage in its best run (RenderStats::stage_seconds: camera
//     rays, intersection, lookups, shading, BSDF batches, shadow rays, ...) as shares,
//   - Monte Carlo efficiency 1 / (relative MSE × seconds) of Sobol and independent
//     sampling against a high-spp Sobol reference of the same scene, and their ratio.
// Scaling (tracing time only, the sphere scene, 16 spp unless varied): pixels (128² →
// 256²: ideally 4×), spp (16 → 64: ideally 4×), triangles (100k → 1M → 4M at equal
// pixels: ideally near-logarithmic, a few tens of percent per decade) and threads (1 → 2:
// ideally 2× faster).
#include <cstdio>

#include "bench/bench.h"
#include "bench_common.h"
#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "tracer/ray_benchmark.h"
#include "tracer/render.h"

namespace microsculpt::bench {

namespace {

double rel_mse(const Image &img, const Image &ref) {
    double sum = 0;
    size_t n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                double r = ref.at(x, y, c), v = img.at(x, y, c);
                sum += (v - r) * (v - r) / (r * r + 1e-2);
                ++n;
            }
    return sum / double(n);
}

/// One raw-Embree baseline over the alternated runs: its best trial and the spread of the
/// per-pair ratios tracer / baseline.
struct BaselineTrials {
    double best = 0, pair_min = 1e30, pair_max = 0;
    void add(double tracer_rate, double trial) {
        best = std::max(best, trial);
        pair_min = std::min(pair_min, tracer_rate / trial);
        pair_max = std::max(pair_max, tracer_rate / trial);
    }
};

std::string describe(const RenderStats &s) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "rays %llu (camera %llu, bounce %llu, shadow %llu), %.3f s build + %.3f s "
                  "tracing",
                  (unsigned long long)s.rays(), (unsigned long long)s.camera_rays,
                  (unsigned long long)s.bounce_rays, (unsigned long long)s.shadow_rays,
                  s.build_seconds, s.trace_seconds());
    return buf;
}

void bench_scene(const char *label, const Scene &scene, const Camera &cam,
                 const RenderBenchOptions &a) {
    RenderOptions o;
    o.width = o.height = a.res;
    o.spp = a.spp;
    o.threads = a.threads;
    // The tracer's runs and raw Embree's trials alternate (run, trial, run, trial, ...),
    // so that a slow spell of the shared machine falls on both; the figure is the best
    // run against the best trial (the least disturbed of each; the images are identical),
    // and the spread of the per-pair ratios is printed beside it.
    const int threads = effective_threads(a.threads);
    const PreparedScene prepared(scene, a.threads);
    RawRayBaseline raw_embree(prepared, cam, a.res, threads);
    RawRayBaseline raw_streams(prepared, cam, a.res, threads, RawRayBaseline::Mode::Streams);
    RenderResult r;
    BaselineTrials raw, streams;
    for (int run = 0; run < 3; ++run) {
        RenderResult again = render(scene, cam, o);
        const double rate = again.stats.rays() / again.stats.trace_seconds() * 1e-6;
        raw.add(rate, raw_embree.trial());
        streams.add(rate, raw_streams.trial());
        if (run == 0 || again.stats.trace_seconds() < r.stats.trace_seconds()) r = std::move(again);
    }
    const double trace_s = r.stats.trace_seconds();
    const double tracer_mrays = r.stats.rays() / trace_s * 1e-6;
    std::printf("%s: %dx%d, %d spp, %d threads\n", label, a.res, a.res, a.spp, threads);
    std::printf("  path tracer   %.3f Msamples/s, %.2f Mrays/s (%s, best of 3 runs)\n",
                r.stats.samples / trace_s * 1e-6, tracer_mrays, describe(r.stats).c_str());
    std::printf(
        "  raw Embree    %.2f Mrays/s (rtcIntersect1 on the same BVH, camera + "
        "one cosine bounce, %d threads, best of 3 trials, each after a tracer run)\n",
        raw.best, threads);
    std::printf(
        "  ratio tracer / raw Embree: %.3f (best / best; the 3 run-trial pairs "
        "%.3f-%.3f)\n",
        tracer_mrays / raw.best, raw.pair_min, raw.pair_max);
    std::printf(
        "  raw streams   %.2f Mrays/s (the tracer's own Embree calls: %d jittered camera rays "
        "per pixel, pixel-major, coherent stream; bounces incoherent; best of 3 trials)\n",
        streams.best, RawRayBaseline::kStreamSamplesPerPixel);
    std::printf(
        "  ratio tracer / raw streams: %.3f (best / best; the 3 run-trial pairs %.3f-%.3f)\n",
        tracer_mrays / streams.best, streams.pair_min, streams.pair_max);
    std::printf("  stages of the best run (thread time summed over the tiles):\n%s",
                format_stage_table(r.stats, "    ").c_str());

    // Monte Carlo efficiency against a high-spp reference.
    RenderOptions e = o;
    e.width = e.height = a.eff_res;
    e.spp = a.ref_spp;
    e.seed = 1234;
    RenderResult ref = render(scene, cam, e);
    double eff[2] = {0, 0};
    const SamplerKind kinds[2] = {SamplerKind::Sobol, SamplerKind::Independent};
    for (int k = 0; k < 2; ++k) {
        e.spp = a.spp;
        e.seed = 0;
        e.sampler = kinds[k];
        RenderResult t = render(scene, cam, e);
        double mse = rel_mse(t.beauty, ref.beauty);
        eff[k] = 1.0 / (mse * t.stats.trace_seconds());
        std::printf("  efficiency %-11s relMSE %.3e, %.3f s, 1/(relMSE*s) = %.1f\n",
                    k == 0 ? "sobol" : "independent", mse, t.stats.trace_seconds(), eff[k]);
    }
    std::printf("  efficiency ratio sobol / independent: %.2f (reference %d spp at %dx%d)\n",
                eff[0] / eff[1], a.ref_spp, a.eff_res, a.eff_res);
}

/// Tracing seconds of a render (the best of `runs`, two by default, to damp a noisy
/// machine).
double trace_time(const Scene &scene, const Camera &cam, int res, int spp, int threads,
                  RenderStats *stats = nullptr, int runs = 2) {
    RenderOptions o;
    o.width = o.height = res;
    o.spp = spp;
    o.threads = threads;
    double best = 1e30;
    for (int k = 0; k < runs; ++k) {
        RenderResult r = render(scene, cam, o);
        if (r.stats.trace_seconds() < best) {
            best = r.stats.trace_seconds();
            if (stats) *stats = r.stats;
        }
    }
    return best;
}

void bench_scaling(const Scene &sphere, const std::shared_ptr<const EnvironmentMap> &env,
                   const Camera &cam, const RenderBenchOptions &a) {
    const int threads = effective_threads(a.threads);
    std::printf("scaling (UV sphere under the same map, tracing time, best of 2, %d threads)\n",
                threads);
    const double t128 = trace_time(sphere, cam, 128, 16, a.threads);
    const double t256 = trace_time(sphere, cam, 256, 16, a.threads);
    std::printf("  pixels     128² %.3f s, 256² %.3f s: %.2fx time for 4x pixels\n", t128, t256,
                t256 / t128);
    const double t64 = trace_time(sphere, cam, 128, 64, a.threads);
    std::printf("  spp        16 %.3f s, 64 %.3f s: %.2fx time for 4x spp\n", t128, t64,
                t64 / t128);
    const int rings[3] = {158, 500, 1000};
    double base = 0;
    for (int i = 0; i < 3; ++i) {
        Scene s = make_anisotropic_sphere_scene(rings[i]);
        s.environment = env;
        RenderStats st;
        const double t = trace_time(s, cam, 128, 16, a.threads, &st);
        if (i == 0) base = t / double(st.rays());
        const double per_ray = t / double(st.rays());
        std::printf(
            "  triangles  %8zu: %.3f s, %.2f Mrays/s, %.2fx the time per ray of 100k "
            "(BVH build %.2f s)\n",
            s.meshes[0].triangle_count(), t, st.rays() / t * 1e-6, per_ray / base,
            st.build_seconds);
    }
    if (threads >= 2) {
        // One- and two-thread runs alternate (1, 2, 1, 2, 1, 2; the best of each), so that a
        // busy spell of the machine does not fall on one side only.
        double t1 = 1e30, t2 = 1e30;
        for (int k = 0; k < 3; ++k) {
            t1 = std::min(t1, trace_time(sphere, cam, 128, 32, 1, nullptr, 1));
            t2 = std::min(t2, trace_time(sphere, cam, 128, 32, 2, nullptr, 1));
        }
        std::printf(
            "  threads    1: %.3f s, 2: %.3f s: %.2fx faster on 2 threads (best of 3 "
            "alternated runs each)\n",
            t1, t2, t1 / t2);
    } else {
        std::printf("  threads    (one core only: no thread scaling figure)\n");
    }
}

}  // namespace

int run_render_bench(const RenderBenchOptions &a) {
    ScratchDir scratch("render");
    DemoScenePaths paths = write_demo_scene(scratch.path().string());
    Scene demo = load_gltf(paths.gltf);
    demo.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(paths.environment));
    Bounds3f b = demo.bounds();
    Camera demo_cam = demo.cameras.empty() ? frame_bounds(b.min, b.max) : demo.cameras.front();
    if (a.scene != "sphere") bench_scene("demo scene", demo, demo_cam, a);
    if (a.scene == "demo") return 0;

    Scene big = make_anisotropic_sphere_scene(a.sphere_rings);
    std::string env = a.env_path.empty() ? shared_studio_map() : a.env_path;
    if (env.empty()) env = paths.environment;
    big.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(env));
    Camera cam = Camera::look_at(Vec3f(0, 0.6f, 3.2f), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
    char label[128];
    std::snprintf(label, sizeof label, "UV sphere %zu triangles under %s",
                  big.meshes[0].triangle_count(), env.c_str());
    bench_scene(label, big, cam, a);
    if (a.scaling && a.scene == "both") bench_scaling(big, big.environment, cam, a);
    return 0;
}

}  // namespace microsculpt::bench
