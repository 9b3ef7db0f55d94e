// tracer/ray_benchmark.h — the benchmark baseline of `microsculpt bench render`: raw Embree
// on a prepared scene's BVH, for the tracer's rate to be compared with (bench/bench_render.cpp).
//
// The rays: one camera ray through each pixel centre of a res × res frame, then one
// cosine-sampled bounce (about the geometric normal, fixed seed) from each camera hit —
// the same kinds of rays the path tracer traces. A trial traces them with plain single-ray
// intersections (one rtcIntersect1 call each), `threads` at a time in TBB blocks of 4096
// rays, as often as it takes to run for at least min_seconds. Not for rendering: the hits
// are thrown away.
#pragma once

#include <cstddef>
#include <memory>

#include "scene/camera.h"
#include "tracer/prepared_scene.h"

namespace microsculpt {

class RawRayBaseline {
  public:
    /// Makes the rays (the bounces by intersecting the camera rays once). `scene` must
    /// outlive the baseline.
    RawRayBaseline(const PreparedScene &scene, const Camera &camera, int res, int threads);
    ~RawRayBaseline();
    RawRayBaseline(const RawRayBaseline &) = delete;
    RawRayBaseline &operator=(const RawRayBaseline &) = delete;

    /// One trial: passes over the rays until >= min_seconds have passed; returns the rate
    /// in Mrays/s (rays traced / wall time).
    double trial(double min_seconds = 0.3);
    /// Rays per pass (camera rays + bounces).
    size_t ray_count() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace microsculpt
