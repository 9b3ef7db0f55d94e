// field/line_field.h — the groove direction as a line field (DESIGN §3, §5).
//
// The field stores the GROOVE direction u (low roughness, the direction a metal is
// brushed in). KHR_materials_anisotropy, OpenPBR and Blender give the STRETCH direction
// t (high roughness): t = n × u and u = t × n. groove_to_stretch / stretch_to_groove
// are the ONLY place that converts; every import and export goes through them.
// Directions are unit, in the tangent plane of the normal n, and form a line field:
// u ≡ −u, since u and −u give the same BRDF. Every operation below is sign-independent:
//  - interpolate_line_field aligns the signs to a reference first, then projects onto
//    the tangent plane of the shading normal and normalises;
//  - blend_direction turns u toward a target on the DOUBLED angle: with θ the signed
//    angle from u to the target's line (θ ∈ [−π/2, π/2], the shorter way round), the
//    result is u turned by w·θ about n, i.e. the doubled angle 2θ is interpolated along
//    the shorter arc of the doubled-angle circle. w ≥ 1 gives the target's line exactly,
//    w ≤ 0 leaves u unchanged.
//  - ideal_direction gives u* = normalize(n × h), the groove that makes a highlight
//    appear where the half vector is h (Lu, Koenderink, Kappers 2000); it is undefined
//    where h ∥ n, and the current direction is kept there.
//  - line_field_average (DoubledAngleSum) is the doubled-angle mean of several
//    directions in the tangent plane of n: the principal axis of Σ w_j (P u_j)(P u_j)ᵀ
//    with P the projection onto the plane. It minimises Σ w_j (1 − (u·u_j)²) over unit u
//    in the plane, which is why a Gauss–Seidel sweep toward it never raises the line
//    field's Dirichlet energy (scene/mesh_topology.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/math.h"

namespace microsculpt {

/// Stretch direction t = n × u of groove u at normal n.
inline Vec3f groove_to_stretch(const Vec3f &u, const Vec3f &n) { return glm::cross(n, u); }
/// Groove direction u = t × n of stretch t at normal n (inverse of groove_to_stretch for
/// unit t orthogonal to unit n).
inline Vec3f stretch_to_groove(const Vec3f &t, const Vec3f &n) { return glm::cross(t, n); }

/// v or −v, whichever agrees with ref (dot ≥ 0).
inline Vec3f align_sign(const Vec3f &v, const Vec3f &ref) { return glm::dot(v, ref) < 0 ? -v : v; }

/// Projects v onto the plane orthogonal to unit n and normalises. Returns false (and
/// leaves *out untouched) when v is (nearly) parallel to n or not finite. A finite v too
/// long to square (|v| near the float range, as a file may carry) is scaled to unit size
/// first, so the result is a unit vector, never inf·0 = NaN.
inline bool project_to_tangent_plane(const Vec3f &v, const Vec3f &n, Vec3f *out) {
    Vec3f p = v - glm::dot(v, n) * n;
    Float len2 = glm::dot(p, p);
    if (!(len2 > 1e-14f)) return false;
    if (!(len2 <= std::numeric_limits<Float>::max())) {
        const Float m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
        if (!(m <= std::numeric_limits<Float>::max())) return false;  // inf or NaN
        const Vec3f s = v / m;
        p = s - glm::dot(s, n) * n;
        len2 = glm::dot(p, p);
        if (!(len2 > 1e-14f)) return false;
    }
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

/// u turned toward the line of `target` by the fraction w of the doubled angle (see
/// above), in the tangent plane of unit n. u is first projected onto that plane; when
/// the target is (nearly) parallel to n, u is returned unchanged.
Vec3f blend_direction(const Vec3f &u, const Vec3f &target, const Vec3f &n, Float w);

/// blend_direction's rule for a texture-space field stored as doubled angles (the brush's
/// texel samples, field/texture_field.h): unit doubled-angle vector c turned toward t by the
/// fraction w of the angle between them, the shorter way round; w ≥ 1 gives t, w ≤ 0 gives
/// c. A zero c counts as the KHR default direction (1, 0).
Vec2f blend_doubled(Vec2f c, const Vec2f &t, Float w);

/// u* = normalize(n × h). Returns false (and leaves *out alone) where h ∥ n.
bool ideal_direction(const Vec3f &n, const Vec3f &h, Vec3f *out);
/// u* = normalize(n × h), or `current` where h ∥ n.
Vec3f ideal_direction(const Vec3f &n, const Vec3f &h, const Vec3f &current);

/// The line turned by 90° about n: n × u (the direction that hides u's highlight).
inline Vec3f rotate_90(const Vec3f &u, const Vec3f &n) { return glm::cross(n, u); }

/// Doubled-angle weighted mean of `count` directions in the tangent plane of unit n; the
/// result's sign is chosen to agree with `ref`. Returns false when the mean is undefined
/// (no weight, or directions that cancel, e.g. two perpendicular lines of equal weight).
bool line_field_average(const Vec3f *dirs, const Float *weights, size_t count, const Vec3f &n,
                        const Vec3f &ref, Vec3f *out);

/// Accumulates the doubled-angle vector (Σ w (x² − y²), Σ w 2xy) of directions expressed
/// in a tangent basis (e1, e2) of n (e1 the projection of `ref`), and the total weight
/// Σ w (x² + y²); result() is their line-field mean (line_field_average).
class DoubledAngleSum {
  public:
    DoubledAngleSum(const Vec3f &n, const Vec3f &ref);
    void add(const Vec3f &d, double w);
    /// The mean direction, its sign agreeing with `ref`; false when it is undefined.
    bool result(Vec3f *out) const;

  private:
    Vec3f m_e1, m_e2;
    double m_a = 0, m_b = 0, m_total = 0;
};

}  // namespace microsculpt
