// tracer/src/ray_benchmark.cpp — the raw-Embree baselines (see tracer/ray_benchmark.h):
// single-ray EmbreeScene::intersect1 calls, or the tracer's own stream calls, over a fixed
// set of camera and bounce rays.
#include "tracer/ray_benchmark.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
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
    Mode mode = Mode::SingleRays;
    std::vector<RayQuery> rays;
    size_t n_camera = 0;
    explicit Impl(int threads) : arena(threads) {}
};

RawRayBaseline::RawRayBaseline(const PreparedScene &scene, const Camera &camera, int res,
                               int threads, Mode mode)
    : m_impl(std::make_unique<Impl>(threads > 0 ? threads : tbb::info::default_concurrency())) {
    const PreparedScene::Impl &p = scene.impl();
    m_impl->bvh = p.bvh.get();
    m_impl->mode = mode;
    const int per_pixel = mode == Mode::Streams ? kStreamSamplesPerPixel : 1;
    std::vector<RayQuery> &rays = m_impl->rays;
    rays.reserve(size_t(res) * size_t(res) * size_t(per_pixel) * 2);
    PCG32 rng(7);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x)
            for (int k = 0; k < per_pixel; ++k) {
                const Vec2f offset = mode == Mode::Streams ? rng.next_2d() : Vec2f(0.5f);
                Ray r = camera.generate_ray(Vec2f(Float(x), Float(y)) + offset, res, res);
                RayQuery q;
                q.o = r.o;
                q.d = r.d;
                rays.push_back(q);
            }
    // The bounce rays are made with the scene itself so that they are realistic.
    const size_t n_cam = rays.size();
    m_impl->n_camera = n_cam;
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

size_t RawRayBaseline::camera_ray_count() const { return m_impl->n_camera; }

double RawRayBaseline::trial(double min_seconds) {
    const std::vector<RayQuery> &rays = m_impl->rays;
    const EmbreeScene &bvh = *m_impl->bvh;
    const auto t0 = std::chrono::steady_clock::now();
    size_t traced = 0;
    double secs = 0;
    const size_t n_camera = m_impl->n_camera;
    const bool streams = m_impl->mode == Mode::Streams;
    // Blocks of 4096 rays; in Streams mode a block holds camera rays or bounces, not both
    // (n_camera is a multiple of the block size unless the frame is small).
    constexpr size_t kBlock = 4096;
    do {
        m_impl->arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<size_t>(0, (rays.size() + kBlock - 1) / kBlock, 1),
                [&](const tbb::blocked_range<size_t> &blocks) {
                    thread_local std::vector<RayQuery> buffer;
                    for (size_t b = blocks.begin(); b != blocks.end(); ++b) {
                        const size_t begin = b * kBlock,
                                     end = std::min(rays.size(), begin + kBlock);
                        if (!streams) {
                            for (size_t i = begin; i != end; ++i) {
                                RayQuery q = rays[i];
                                bvh.intersect1(q);
                            }
                            continue;
                        }
                        for (size_t s0 = begin; s0 < end;) {
                            // Up to the end of the block or of the camera rays.
                            const size_t s1 = s0 < n_camera ? std::min(end, n_camera) : end;
                            buffer.assign(rays.begin() + std::ptrdiff_t(s0),
                                          rays.begin() + std::ptrdiff_t(s1));
                            bvh.intersect(buffer.data(), buffer.size(), s0 < n_camera);
                            s0 = s1;
                        }
                    }
                });
        });
        traced += rays.size();
        secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (secs < min_seconds);
    return double(traced) / secs * 1e-6;
}

}  // namespace microsculpt
