// util/math.h — scalar and vector basics shared by every module.
//
// Float is 32-bit; vectors are GLM types (Vec3f = glm::vec3). World space is right-handed
// with +Y up (glTF). Angles are radians everywhere in the code; degrees appear only on the
// command line and in stroke-file fields named *_deg. Colours are linear RGB (Rec. 709
// primaries) stored in Color3f = glm::vec3.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

namespace microsculpt {

using Float = float;
using Vec2f = glm::vec2;
using Vec3f = glm::vec3;
using Vec4f = glm::vec4;
using Vec2i = glm::ivec2;
using Mat3f = glm::mat3;
using Mat4f = glm::mat4;
using Color3f = glm::vec3;

constexpr Float kPi = 3.14159265358979323846f;
constexpr Float kInvPi = 0.31830988618379067154f;
constexpr Float kInv2Pi = 0.15915494309189533577f;
constexpr Float kInv4Pi = 0.07957747154594766788f;
constexpr Float kPiOver2 = 1.57079632679489661923f;
constexpr Float kPiOver4 = 0.78539816339744830961f;
constexpr Float kInfinity = std::numeric_limits<Float>::infinity();
/// Largest float below 1: what a [0,1) sample is clamped to.
constexpr Float kOneMinusEpsilon = 0x1.fffffep-1f;

template <typename T>
constexpr T sqr(T x) {
    return x * x;
}

inline Float safe_sqrt(Float x) { return std::sqrt(std::max(x, Float(0))); }
inline Float safe_acos(Float x) { return std::acos(std::clamp(x, Float(-1), Float(1))); }
inline Float safe_asin(Float x) { return std::asin(std::clamp(x, Float(-1), Float(1))); }
inline Float radians(Float deg) { return deg * (kPi / 180.f); }
inline Float degrees(Float rad) { return rad * (180.f / kPi); }

template <typename T, typename U>
constexpr T lerp(U t, T a, T b) {
    return (1 - t) * a + t * b;
}

/// Rec. 709 luminance of a linear RGB colour.
inline Float luminance(const Color3f &c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

inline bool is_finite(Float x) { return std::isfinite(x); }
inline bool is_finite(const Vec2f &v) { return std::isfinite(v.x) && std::isfinite(v.y); }
inline bool is_finite(const Vec3f &v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool is_black(const Color3f &c) { return c.x == 0 && c.y == 0 && c.z == 0; }
inline Float max_component(const Vec3f &v) { return std::max(v.x, std::max(v.y, v.z)); }

/// Unit vector from spherical coordinates about +z (the shading-frame convention).
inline Vec3f spherical_direction(Float sin_theta, Float cos_theta, Float phi) {
    return Vec3f(std::clamp(sin_theta, -1.f, 1.f) * std::cos(phi),
                 std::clamp(sin_theta, -1.f, 1.f) * std::sin(phi),
                 std::clamp(cos_theta, -1.f, 1.f));
}

/// Builds two unit vectors that complete the unit vector n to a right-handed orthonormal
/// basis (Duff et al. 2017, "Building an orthonormal basis, revisited").
inline void coordinate_system(const Vec3f &n, Vec3f *b1, Vec3f *b2) {
    Float sign = std::copysign(1.f, n.z);
    Float a = -1.f / (sign + n.z);
    Float b = n.x * n.y * a;
    *b1 = Vec3f(1.f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    *b2 = Vec3f(b, sign + n.y * n.y * a, -n.y);
}

/// Reflects wo about n (both unit, pointing away from the surface).
inline Vec3f reflect(const Vec3f &wo, const Vec3f &n) { return -wo + 2.f * glm::dot(wo, n) * n; }

}  // namespace microsculpt
