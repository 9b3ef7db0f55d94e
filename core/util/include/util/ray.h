// util/ray.h — rays and axis-aligned bounds.
#pragma once

#include "util/math.h"

namespace microsculpt {

/// o + t·d for t in [0, tmax]; d need not be unit (the tracer keeps camera rays unit).
struct Ray {
    Vec3f o{0.f}, d{0, 0, 1};
    Float tmax = kInfinity;
};

struct Bounds3f {
    Vec3f min{kInfinity}, max{-kInfinity};
    void expand(const Vec3f &p) {
        min = glm::min(min, p);
        max = glm::max(max, p);
    }
    void expand(const Bounds3f &b) {
        min = glm::min(min, b.min);
        max = glm::max(max, b.max);
    }
    bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
    Vec3f center() const { return 0.5f * (min + max); }
    Vec3f diagonal() const { return max - min; }
};

/// Offsets a ray origin off a surface along the geometric normal ng (unit, on the side of
/// the new direction), scaled by the magnitude of the coordinates (Embree tutorial /
/// pbrt-v4 style) so that self-intersection is avoided at any scene scale.
inline Vec3f offset_ray_origin(const Vec3f &p, const Vec3f &ng, const Vec3f &w) {
    Float mag = std::max(std::abs(p.x), std::max(std::abs(p.y), std::abs(p.z)));
    Float eps = 1e-4f * std::max(mag, 1e-2f) * 0.1f;
    Vec3f n = glm::dot(w, ng) < 0 ? -ng : ng;
    return p + eps * n;
}

}  // namespace microsculpt
