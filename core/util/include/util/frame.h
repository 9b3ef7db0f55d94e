// util/frame.h — orthonormal frames.
//
// Shading-frame convention (DESIGN §2): z = shading normal n, x = anisotropy groove
// direction u, y = n × u. `to_local` maps world vectors into (x, y, z) coordinates;
// `to_world` is its inverse. The frame is right-handed: cross(x, y) = z.
#pragma once

#include "util/math.h"

namespace microsculpt {

struct Frame {
    Vec3f x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};

    Frame() = default;
    Frame(const Vec3f &x_, const Vec3f &y_, const Vec3f &z_) : x(x_), y(y_), z(z_) {}

    /// Frame whose z is `z` (unit) and whose x is `x` made orthogonal to z by
    /// Gram–Schmidt. Falls back to an arbitrary x when `x` is (nearly) parallel to z.
    static Frame from_xz(const Vec3f &x, const Vec3f &z) {
        Vec3f xo = x - glm::dot(x, z) * z;
        Float len2 = glm::dot(xo, xo);
        if (!(len2 > 1e-12f)) return from_z(z);
        xo *= 1.f / std::sqrt(len2);
        return Frame(xo, glm::cross(z, xo), z);
    }
    /// Frame whose z is `z` (unit), with a stable arbitrary x.
    static Frame from_z(const Vec3f &z) {
        Vec3f x, y;
        coordinate_system(z, &x, &y);
        return Frame(x, y, z);
    }

    Vec3f to_local(const Vec3f &v) const {
        return Vec3f(glm::dot(v, x), glm::dot(v, y), glm::dot(v, z));
    }
    Vec3f to_world(const Vec3f &v) const { return v.x * x + v.y * y + v.z * z; }

    // Trigonometry of a unit vector expressed in this frame (z = normal).
    static Float cos_theta(const Vec3f &w) { return w.z; }
    static Float cos2_theta(const Vec3f &w) { return w.z * w.z; }
    static Float abs_cos_theta(const Vec3f &w) { return std::abs(w.z); }
    static Float sin2_theta(const Vec3f &w) { return std::max(0.f, 1.f - w.z * w.z); }
    static Float sin_theta(const Vec3f &w) { return std::sqrt(sin2_theta(w)); }
    static Float tan2_theta(const Vec3f &w) { return sin2_theta(w) / cos2_theta(w); }
    static Float cos_phi(const Vec3f &w) {
        Float s = sin_theta(w);
        return s == 0 ? 1.f : std::clamp(w.x / s, -1.f, 1.f);
    }
    static Float sin_phi(const Vec3f &w) {
        Float s = sin_theta(w);
        return s == 0 ? 0.f : std::clamp(w.y / s, -1.f, 1.f);
    }
};

}  // namespace microsculpt
