// core/field.h — line-field operations on the groove direction (DESIGN §3).
//
// The field stores the GROOVE direction u (low roughness, the direction a metal is
// brushed in). KHR_materials_anisotropy, OpenPBR and Blender give the STRETCH direction
// t (high roughness): t = n × u and u = t × n. groove_to_stretch / stretch_to_groove
// are the ONLY place that converts; every import and export goes through them.
// The field is a line field: u and −u give the same BRDF. Interpolation aligns signs to
// a reference first, then projects onto the tangent plane of the shading normal and
// normalises. Blends work on the doubled angle, so they are sign-independent.
#pragma once

#include "core/math.h"

namespace microsculpt {

/// Stretch direction t = n × u of groove u at normal n.
inline Vec3f groove_to_stretch(const Vec3f &u, const Vec3f &n) { return glm::cross(n, u); }
/// Groove direction u = t × n of stretch t at normal n (inverse of groove_to_stretch for
/// unit t orthogonal to unit n).
inline Vec3f stretch_to_groove(const Vec3f &t, const Vec3f &n) { return glm::cross(t, n); }

/// v or −v, whichever agrees with ref (dot ≥ 0).
inline Vec3f align_sign(const Vec3f &v, const Vec3f &ref) {
    return glm::dot(v, ref) < 0 ? -v : v;
}

/// Projects v onto the plane orthogonal to unit n and normalises. Returns false (and
/// leaves *out untouched) when v is (nearly) parallel to n.
inline bool project_to_tangent_plane(const Vec3f &v, const Vec3f &n, Vec3f *out) {
    Vec3f p = v - glm::dot(v, n) * n;
    Float len2 = glm::dot(p, p);
    if (!(len2 > 1e-14f)) return false;
    *out = p * (1.f / std::sqrt(len2));
    return true;
}

/// Line-field interpolation of three vertex directions with barycentrics (b0, b1, b2):
/// signs aligned to u0, weighted sum, projected onto the tangent plane of n. Returns
/// false when the result degenerates (then the caller falls back to another tangent).
inline bool interpolate_line_field(const Vec3f &u0, const Vec3f &u1, const Vec3f &u2,
                                   const Vec3f &b, const Vec3f &n, Vec3f *out) {
    Vec3f s = b.x * u0 + b.y * align_sign(u1, u0) + b.z * align_sign(u2, u0);
    return project_to_tangent_plane(s, n, out);
}

}  // namespace microsculpt
