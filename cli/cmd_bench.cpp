// cli/cmd_bench.cpp — `microsculpt bench`: throughput and Monte Carlo efficiency figures.
//
// Scenes: the demo scene under its procedural studio map, and a ~1M-triangle anisotropic
// UV sphere under the studio map of ../shared/data/env (or the procedural one when that
// file is absent). For each it prints
//   - samples/s and Mrays/s of the path tracer (all rays: camera, bounce, shadow),
//   - raw Embree Mrays/s: plain single-ray intersect1 calls on the same BVH for the same
//     kind of rays (the camera rays and one cosine-sampled bounce of each), on the same
//     number of threads, measured in the same run, and the ratio tracer / raw (the
//     tracer's rate counts tracing time only, not the BVH build),
//   - Monte Carlo efficiency 1 / (relative MSE × seconds) of Sobol and independent
//     sampling against a high-spp Sobol reference of the same scene, and their ratio.
// Figures are ratios against baselines of the same run because machines are noisy.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "cli/commands.h"
#include "core/demo_scene.h"
#include "core/error.h"
#include "core/gltf_io.h"
#include "core/procedural.h"
#include "core/rng.h"
#include "core/sampling.h"
#include "tracer/embree_scene.h"

namespace microsculpt::cli {

namespace {

struct BenchArgs {
    int res = 256;
    int spp = 64;
    int ref_spp = 1024;
    int eff_res = 96;
    int threads = 0;
    int sphere_rings = 500;
    std::string env_path;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Raw Embree rate on the scene: camera rays, then one cosine bounce per hit, traced with
/// plain intersect1 calls, `threads` at a time (TBB over blocks of rays, as the tracer).
double raw_embree_mrays(const Scene &scene, const Camera &cam, int res, int threads) {
    std::vector<InstanceGeometry> geom = build_world_geometry(scene);
    EmbreeScene bvh(scene, geom);
    std::vector<RayQuery> rays;
    rays.reserve(size_t(res) * res * 2);
    PCG32 rng(7);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            Ray r = cam.generate_ray(Vec2f(x + 0.5f, y + 0.5f), res, res);
            RayQuery q;
            q.o = r.o;
            q.d = r.d;
            rays.push_back(q);
        }
    // Make the bounce rays with the scene itself so they are realistic.
    size_t n_cam = rays.size();
    for (size_t i = 0; i < n_cam; ++i) {
        RayQuery q = rays[i];
        bvh.intersect1(q);
        if (!q.hit()) continue;
        SurfaceInteraction si;
        compute_interaction(scene, geom[q.instance], q.primitive, q.b1, q.b2, q.d, &si);
        Frame f = Frame::from_z(si.ng);
        RayQuery b;
        b.d = f.to_world(sample_cosine_hemisphere(rng.next_2d()));
        b.o = offset_ray_origin(si.p, si.ng, b.d);
        rays.push_back(b);
    }
    // Several passes for a stable figure.
    const int passes = 4;
    tbb::task_arena arena(threads);
    auto t0 = std::chrono::steady_clock::now();
    arena.execute([&] {
        for (int p = 0; p < passes; ++p)
            tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096),
                              [&](const tbb::blocked_range<size_t> &r) {
                                  for (size_t i = r.begin(); i != r.end(); ++i) {
                                      RayQuery q = rays[i];
                                      bvh.intersect1(q);
                                  }
                              });
    });
    double secs = seconds_since(t0);
    return double(rays.size()) * passes / secs * 1e-6;
}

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

void bench_scene(const char *label, const Scene &scene, const Camera &cam, const BenchArgs &a) {
    RenderOptions o;
    o.width = o.height = a.res;
    o.spp = a.spp;
    o.threads = a.threads;
    RenderResult r = render(scene, cam, o);
    int threads = a.threads > 0 ? a.threads : tbb::info::default_concurrency();
    double trace_s = r.stats.trace_seconds();
    double tracer_mrays = r.stats.rays() / trace_s * 1e-6;
    double raw = raw_embree_mrays(scene, cam, a.res, threads);
    std::printf("%s: %dx%d, %d spp, %d threads\n", label, a.res, a.res, a.spp, threads);
    std::printf("  path tracer   %.3f Msamples/s, %.2f Mrays/s (%s)\n",
                r.stats.samples / trace_s * 1e-6, tracer_mrays, format_stats(r.stats).c_str());
    std::printf("  raw Embree    %.2f Mrays/s (rtcIntersect1 on the same BVH, camera + "
                "one cosine bounce, %d threads)\n",
                raw, threads);
    std::printf("  ratio tracer / raw Embree: %.3f\n", tracer_mrays / raw);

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

int run_bench(const BenchArgs &a) {
    std::filesystem::path tmp =
        std::filesystem::temp_directory_path() / ("microsculpt-bench-" + std::to_string(getpid()));
    DemoScenePaths paths = write_demo_scene(tmp.string());
    Scene demo = load_gltf(paths.gltf);
    demo.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(paths.environment));
    Camera demo_cam = choose_camera(demo, CameraOptions{});
    bench_scene("demo scene", demo, demo_cam, a);

    Scene big = make_anisotropic_sphere_scene(a.sphere_rings);
    std::string env = a.env_path;
    if (env.empty()) {
        // The studio map of ../shared/data, found beside the working directory or the
        // source tree; the procedural studio map otherwise.
        const std::filesystem::path rel = "shared/data/env/studio_small_03_1k.hdr";
        for (const std::filesystem::path &base :
             {std::filesystem::path(".."), std::filesystem::path(MICROSCULPT_SOURCE_DIR) / ".."})
            if (env.empty() && std::filesystem::exists(base / rel)) env = (base / rel).string();
        if (env.empty()) env = paths.environment;
    }
    big.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(env));
    Camera cam = Camera::look_at(Vec3f(0, 0.6f, 3.2f), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
    char label[128];
    std::snprintf(label, sizeof label, "UV sphere %zu triangles under %s",
                  big.meshes[0].triangle_count(), env.c_str());
    bench_scene(label, big, cam, a);
    std::filesystem::remove_all(tmp);
    return 0;
}

}  // namespace

void register_bench(CLI::App &app, std::function<int()> *run) {
    auto args = std::make_shared<BenchArgs>();
    CLI::App *sub = app.add_subcommand("bench", "print throughput and efficiency figures");
    sub->add_option("--res", args->res, "image side for throughput (default 256)");
    sub->add_option("--spp", args->spp, "samples per pixel (default 64)");
    sub->add_option("--ref-spp", args->ref_spp, "reference spp for efficiency (default 1024)");
    sub->add_option("--eff-res", args->eff_res, "image side for efficiency (default 96)");
    add_threads_option(sub, &args->threads);
    sub->add_option("--sphere-rings", args->sphere_rings,
                    "rings of the big sphere (2·rings² triangles·2; default 500 ≈ 1M)");
    sub->add_option("--env", args->env_path, "environment map for the big sphere");
    sub->callback([run, args] { *run = [args] { return run_bench(*args); }; });
}

}  // namespace microsculpt::cli
