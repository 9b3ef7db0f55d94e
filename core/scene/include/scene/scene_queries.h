// scene/scene_queries.h — the ray queries core code asks of the scene (the brush engine's
// visibility from the eye, the light scorer's shadow rays). The tracer implements them
// with Embree (tracer/prepared_scene.h); tests pass fakes. Core knows no Embree. An
// implementation built on the scene's world-space vertex data (scene/world_geometry.h) lends
// it through world_geometry(), so the brush does not build a second copy.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "scene/world_geometry.h"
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
    /// The world geometry of the scene the queries answer for (build_world_geometry of it),
    /// when the implementation holds one: its positions and normals stay as they are for the
    /// implementation's lifetime (a field refresh changes directions only). Null: none.
    virtual const std::vector<InstanceGeometry> *world_geometry() const { return nullptr; }
};

}  // namespace microsculpt
