// scene/scene_queries.h — the ray queries core code asks of the scene (the brush engine's
// visibility from the eye, the light scorer's shadow rays). The tracer implements them
// with Embree (tracer/prepared_scene.h); tests pass fakes. Core knows no Embree.
#pragma once

#include <cstddef>
#include <cstdint>

#include "util/math.h"

namespace microsculpt {

/// A segment o + t·d, t in (tmin, tmax), d unit.
struct ShadowRay {
    Vec3f o{0.f};
    Float tmin = 0;
    Vec3f d{0, 0, 1};
    Float tmax = kInfinity;
};

/// Implementations must be thread-safe and answer each ray independently of the others
/// and of the batch order.
class SceneQueries {
  public:
    virtual ~SceneQueries() = default;
    /// occluded[i] = 1 when a surface lies on rays[i] within (tmin, tmax), else 0.
    virtual void occluded(const ShadowRay *rays, size_t n, uint8_t *occluded) const = 0;
};

}  // namespace microsculpt
