// tracer/src/ray_benchmark.cpp — the raw-Embree baseline (see tracer/ray_benchmark.h):
// single-ray EmbreeScene::intersect1 calls over a fixed set of camera and bounce rays.
#include "tracer/ray_benchmark.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <vector>

#include "prepared_scene_impl.h"
#include "render/interaction.h"
#include "util/rng.h"
#include "util/sampling.h"

namespace microsculpt {

struct RawRayBaseline::Impl {
    const EmbreeScene *bvh = nullptr;
    tbb::task_arena arena;
    std::vector<RayQuery> rays;
    explicit Impl(int threads) : arena(threads) {}
};

RawRayBaseline::RawRayBaseline(const PreparedScene &scene, const Camera &camera, int res,
                               int threads)
    : m_impl(std::make_unique<Impl>(threads > 0 ? threads : tbb::info::default_concurrency())) {
    const PreparedScene::Impl &p = scene.impl();
    m_impl->bvh = p.bvh.get();
    std::vector<RayQuery> &rays = m_impl->rays;
    rays.reserve(size_t(res) * size_t(res) * 2);
    PCG32 rng(7);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            Ray r = camera.generate_ray(Vec2f(x + 0.5f, y + 0.5f), res, res);
            RayQuery q;
            q.o = r.o;
            q.d = r.d;
            rays.push_back(q);
        }
    // The bounce rays are made with the scene itself so that they are realistic.
    const size_t n_cam = rays.size();
    for (size_t i = 0; i < n_cam; ++i) {
        RayQuery q = rays[i];
        p.bvh->intersect1(q);
        if (!q.hit()) continue;
        SurfaceInteraction si;
        compute_interaction(*p.scene, p.geometry[size_t(q.instance)], q.primitive, q.b1, q.b2, q.d,
                            &si);
        Frame f = Frame::from_z(si.ng);
        RayQuery b;
        b.d = f.to_world(sample_cosine_hemisphere(rng.next_2d()));
        b.o = offset_ray_origin(si.p, si.ng, b.d);
        rays.push_back(b);
    }
}

RawRayBaseline::~RawRayBaseline() = default;

size_t RawRayBaseline::ray_count() const { return m_impl->rays.size(); }

double RawRayBaseline::trial(double min_seconds) {
    const std::vector<RayQuery> &rays = m_impl->rays;
    const EmbreeScene &bvh = *m_impl->bvh;
    const auto t0 = std::chrono::steady_clock::now();
    size_t traced = 0;
    double secs = 0;
    do {
        m_impl->arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096),
                              [&](const tbb::blocked_range<size_t> &r) {
                                  for (size_t i = r.begin(); i != r.end(); ++i) {
                                      RayQuery q = rays[i];
                                      bvh.intersect1(q);
                                  }
                              });
        });
        traced += rays.size();
        secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (secs < min_seconds);
    return double(traced) / secs * 1e-6;
}

}  // namespace microsculpt
