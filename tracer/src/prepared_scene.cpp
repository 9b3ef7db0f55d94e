// tracer/src/prepared_scene.cpp — the build (world geometry, BVH on the caller's thread
// budget, emissive triangles, light samplers), the field refresh and the SceneQueries
// answers: occlusion rays converted to RayQuery arrays and traced in chunks of 256 on TBB
// (EmbreeScene::occluded uses Embree's stream call per chunk).
#include "tracer/prepared_scene.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>

#include "prepared_scene_impl.h"
#include "util/error.h"

namespace microsculpt {

namespace {

std::atomic<uint64_t> g_builds{0};

}  // namespace

PreparedScene::PreparedScene(std::shared_ptr<const Scene> scene, int threads)
    : m_impl(std::make_unique<Impl>()) {
    MICROSCULPT_CHECK(scene != nullptr);
    const auto start = std::chrono::steady_clock::now();
    const int n = threads > 0 ? threads : tbb::info::default_concurrency();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(n));
    tbb::task_arena arena(n);
    Impl &p = *m_impl;
    p.scene = std::move(scene);
    p.geometry = build_world_geometry(*p.scene);
    arena.execute([&] { p.bvh = std::make_unique<EmbreeScene>(*p.scene, p.geometry); });
    p.area_lights = AreaLights(*p.scene, p.geometry);
    p.radius = scene_radius(p.geometry);
    p.all_lights = LightSampler(*p.scene, p.area_lights, p.radius, true, true);
    p.punctual_lights = LightSampler(*p.scene, p.area_lights, p.radius, false, false);
    p.build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++g_builds;
}

PreparedScene::PreparedScene(const Scene &scene, int threads)
    : PreparedScene(std::shared_ptr<const Scene>(&scene, [](const Scene *) {}), threads) {}

PreparedScene::~PreparedScene() = default;
PreparedScene::PreparedScene(PreparedScene &&) noexcept = default;
PreparedScene &PreparedScene::operator=(PreparedScene &&) noexcept = default;

const Scene &PreparedScene::scene() const { return *m_impl->scene; }

double PreparedScene::build_seconds() const { return m_impl->build_seconds; }

uint64_t PreparedScene::build_count() { return g_builds.load(); }

void PreparedScene::refresh_field() {
    // The one transform of the field to world space is build_world_geometry's: take its
    // directions, keep everything else (the BVH was built from the positions).
    std::vector<InstanceGeometry> fresh = build_world_geometry(*m_impl->scene);
    std::vector<InstanceGeometry> &geometry = m_impl->geometry;
    MICROSCULPT_CHECK(fresh.size() == geometry.size());
    for (size_t i = 0; i < fresh.size(); ++i) geometry[i].direction.swap(fresh[i].direction);
}

const std::vector<InstanceGeometry> *PreparedScene::world_geometry() const {
    return &m_impl->geometry;
}

void PreparedScene::occluded(const ShadowRay *rays, size_t n, uint8_t *occluded) const {
    constexpr size_t kChunk = 256;
    const size_t chunks = (n + kChunk - 1) / kChunk;
    const EmbreeScene &bvh = *m_impl->bvh;
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
        const size_t begin = c * kChunk, end = std::min(n, begin + kChunk);
        RayQuery queries[kChunk];
        for (size_t i = begin; i < end; ++i) {
            RayQuery &q = queries[i - begin];
            q.o = rays[i].o;
            q.d = rays[i].d;
            q.tmin = rays[i].tmin;
            q.tmax = rays[i].tmax;
        }
        bvh.occluded(queries, end - begin, occluded + begin);
    });
}

}  // namespace microsculpt
