// tracer/src/brush_view.cpp — SceneQueries on Embree for the brush engine: world geometry and
// BVH built once, occlusion queries converted to RayQuery arrays and traced in chunks of
// 256 rays on TBB (EmbreeScene::occluded uses Embree's stream call per chunk).
#include "tracer/brush_view.h"

#include <tbb/parallel_for.h>

namespace microsculpt {

BrushView::BrushView(const Scene &scene)
    : m_geometry(build_world_geometry(scene)),
      m_bvh(std::make_unique<EmbreeScene>(scene, m_geometry)) {}

void BrushView::occluded(const ShadowRay *rays, size_t n, uint8_t *occluded) const {
    constexpr size_t kChunk = 256;
    const size_t chunks = (n + kChunk - 1) / kChunk;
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
        m_bvh->occluded(queries, end - begin, occluded + begin);
    });
}

}  // namespace microsculpt
