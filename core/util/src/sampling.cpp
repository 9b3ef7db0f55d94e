// core/util/src/sampling.cpp — the warps of util/sampling.h. Each warp has its density and,
// where the renderer needs it, its inverse. The tabulated distributions are in
// distribution.cpp.
#include "util/sampling.h"

#include <algorithm>

#include "util/poly_fit.h"

namespace microsculpt {

// ---- warps ----------------------------------------------------------------------------
Vec2f sample_uniform_disk_concentric(Vec2f u) {
    Vec2f o = 2.f * u - Vec2f(1.f);
    if (o.x == 0 && o.y == 0) return Vec2f(0.f);
    // θ = π/4 · o.y/o.x in the first wedge pair, π/2 − π/4 · o.x/o.y in the second,
    // where (cos θ, sin θ) = (sin, cos) of π/4 · o.x/o.y: the polynomial of
    // util/poly_fit.h on |angle| ≤ π/4 either way (the batch form in lanes,
    // core/render/src/bsdf_batch.cpp, evaluates it identically).
    const bool first = std::abs(o.x) > std::abs(o.y);
    const Float r = first ? o.x : o.y;
    const Float angle = kPiOver4 * (first ? o.y / o.x : o.x / o.y);
    Float s, c;
    poly_fit::sincos_eighth(angle, &s, &c);
    return first ? Vec2f(r * c, r * s) : Vec2f(r * s, r * c);
}

Vec2f invert_uniform_disk_concentric(Vec2f p) {
    Float r = std::sqrt(p.x * p.x + p.y * p.y);
    if (r == 0) return Vec2f(0.5f);
    Vec2f o;
    if (std::abs(p.x) >= std::abs(p.y)) {
        // First wedge pair: o.x carries the radius, o.y/o.x = θ/(π/4), θ ∈ [−π/4, π/4].
        o.x = std::copysign(r, p.x);
        o.y = o.x * std::atan(p.y / p.x) / kPiOver4;
    } else {
        // Second wedge pair: o.y carries the radius, o.x/o.y = (π/2 − θ) / (π/4).
        o.y = std::copysign(r, p.y);
        o.x = o.y * std::atan(p.x / p.y) / kPiOver4;
    }
    return Vec2f(clamp_unit(0.5f * (o.x + 1.f)), clamp_unit(0.5f * (o.y + 1.f)));
}

Vec3f sample_uniform_sphere(Vec2f u) {
    Float z = 1.f - 2.f * u.x;
    Float r = safe_sqrt(1.f - z * z);
    Float phi = 2.f * kPi * u.y;
    return Vec3f(r * std::cos(phi), r * std::sin(phi), z);
}

/// Azimuth of w about +z as a fraction of a turn in [0, 1).
static Float azimuth_fraction(const Vec3f &w) {
    Float f = std::atan2(w.y, w.x) * kInv2Pi;
    if (f < 0) f += 1.f;
    return clamp_unit(f);
}

Vec2f invert_uniform_sphere(const Vec3f &w) {
    return Vec2f(clamp_unit(0.5f * (1.f - w.z)), azimuth_fraction(w));
}

Vec3f sample_uniform_hemisphere(Vec2f u) {
    Float z = u.x;
    Float r = safe_sqrt(1.f - z * z);
    Float phi = 2.f * kPi * u.y;
    return Vec3f(r * std::cos(phi), r * std::sin(phi), z);
}

Vec2f invert_uniform_hemisphere(const Vec3f &w) {
    return Vec2f(clamp_unit(w.z), azimuth_fraction(w));
}

Vec3f sample_cosine_hemisphere(Vec2f u) {
    Vec2f d = sample_uniform_disk_concentric(u);
    Float z = safe_sqrt(1.f - d.x * d.x - d.y * d.y);
    return Vec3f(d.x, d.y, z);
}

Vec2f invert_cosine_hemisphere(const Vec3f &w) {
    return invert_uniform_disk_concentric(Vec2f(w.x, w.y));
}

Vec3f sample_uniform_cone(Vec2f u, Float cos_max) {
    Float cos_theta = (1.f - u.x) + u.x * cos_max;
    Float sin_theta = safe_sqrt(1.f - cos_theta * cos_theta);
    Float phi = 2.f * kPi * u.y;
    return spherical_direction(sin_theta, cos_theta, phi);
}

Float uniform_cone_pdf(Float cos_max) { return 1.f / (2.f * kPi * (1.f - cos_max)); }

Vec2f sample_uniform_triangle(Vec2f u) {
    // Heitz 2019, "A low-distortion map between triangle and square": the square is
    // folded along its diagonal, so neighbouring u stay neighbours on the triangle.
    Float b0, b1;
    if (u.x < u.y) {
        b0 = 0.5f * u.x;
        b1 = u.y - b0;
    } else {
        b1 = 0.5f * u.y;
        b0 = u.x - b1;
    }
    return Vec2f(b0, b1);
}

}  // namespace microsculpt
