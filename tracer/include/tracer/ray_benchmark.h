// tracer/ray_benchmark.h — the benchmark baseline of `microsculpt bench render`: raw Embree
// on a prepared scene's BVH, for the tracer's rate to be compared with (bench/bench_render.cpp).
//
// Two modes, both tracing the same kinds of rays the path tracer traces:
//  - SingleRays: one camera ray through each pixel centre of a res × res frame, then one
//    cosine-sampled bounce (about the geometric normal, fixed seed) from each camera hit,
//    each traced with a plain single-ray intersection (one rtcIntersect1 call).
//  - Streams: the calls the tracer itself makes. kStreamSamplesPerPixel jittered camera
//    rays per pixel, pixel-major (as the tracer's wavefronts order them), through
//    EmbreeScene::intersect's coherent stream, then one cosine bounce from each camera
//    hit through its incoherent stream; each block of rays is copied into a buffer first,
//    since those calls work in place.
// A trial traces them `threads` at a time in TBB blocks of 4096 rays, as often as it takes
// to run for at least min_seconds. Not for rendering: the hits are thrown away.
#pragma once

#include <cstddef>
#include <memory>

#include "scene/camera.h"
#include "tracer/prepared_scene.h"

namespace microsculpt {

class RawRayBaseline {
  public:
    enum class Mode { SingleRays, Streams };
    /// Camera rays per pixel in Streams mode: one packet of 8 AVX2 lanes (or two of SSE's
    /// 4) holds the samples of one pixel, as in the tracer at 8 spp or more.
    static constexpr int kStreamSamplesPerPixel = 8;

    /// Makes the rays (the bounces by intersecting the camera rays once). `scene` must
    /// outlive the baseline.
    RawRayBaseline(const PreparedScene &scene, const Camera &camera, int res, int threads,
                   Mode mode = Mode::SingleRays);
    ~RawRayBaseline();
    RawRayBaseline(const RawRayBaseline &) = delete;
    RawRayBaseline &operator=(const RawRayBaseline &) = delete;

    /// One trial: passes over the rays until >= min_seconds have passed; returns the rate
    /// in Mrays/s (rays traced / wall time).
    double trial(double min_seconds = 0.3);
    /// Rays per pass (camera rays + bounces).
    size_t ray_count() const;
    /// The camera rays among them (they come first).
    size_t camera_ray_count() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace microsculpt
