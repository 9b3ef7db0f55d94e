// tests/core/edit_fixtures.h — what the replay and asset-job tests share: ray queries with
// nothing in the way (every field sample is visible, every light unshadowed) and the
// brushed metal of their planes.
#pragma once

#include <algorithm>

#include "scene/material.h"
#include "scene/scene_queries.h"

namespace microsculpt::test {

/// SceneQueries under which nothing is ever occluded.
class NoOccluders final : public SceneQueries {
  public:
    void occluded(const ShadowRay *, size_t n, uint8_t *out) const override {
        std::fill(out, out + n, uint8_t(0));
    }
};

/// An anisotropic metal (roughness 0.3, KHR anisotropy strength 0.8).
inline Material brushed_metal() {
    Material m;
    m.metallic_factor = 1.f;
    m.roughness_factor = 0.3f;
    m.has_anisotropy = true;
    m.anisotropy_strength = 0.8f;
    return m;
}

}  // namespace microsculpt::test
