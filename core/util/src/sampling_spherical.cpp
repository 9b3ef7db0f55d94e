// core/util/src/sampling_spherical.cpp — Arvo's spherical-triangle sampling and the solid angle of
// a triangle, in double precision (see sampling_spherical.h).
#include "util/sampling_spherical.h"

namespace microsculpt {

namespace {

using Vec3d = glm::dvec3;

/// Unit vector from ref toward p; false when they coincide.
bool unit_toward(const Vec3f &ref, const Vec3f &p, Vec3d *out) {
    Vec3d d = Vec3d(p) - Vec3d(ref);
    double len = glm::length(d);
    if (!(len > 0)) return false;
    *out = d * (1.0 / len);  // one division, not three
    return true;
}

/// The unit tangent at `from` (unit) of the great arc toward `to`; zero when degenerate.
Vec3d arc_tangent(const Vec3d &from, const Vec3d &to) {
    Vec3d t = to - glm::dot(to, from) * from;
    double len = glm::length(t);
    return len > 0 ? t * (1.0 / len) : Vec3d(0.0);
}

double solid_angle_of(const Vec3d &a, const Vec3d &b, const Vec3d &c) {
    double num = std::abs(glm::dot(a, glm::cross(b, c)));
    double den = 1.0 + glm::dot(a, b) + glm::dot(b, c) + glm::dot(c, a);
    if (num == 0 && den >= 0) return 0;
    return 2.0 * std::atan2(num, den);
}

}  // namespace

std::optional<SphericalTriangle> SphericalTriangle::from(const Vec3f &ref, const Vec3f &p0,
                                                         const Vec3f &p1, const Vec3f &p2) {
    SphericalTriangle t;
    if (!unit_toward(ref, p0, &t.m_a) || !unit_toward(ref, p1, &t.m_b) ||
        !unit_toward(ref, p2, &t.m_c))
        return std::nullopt;
    t.m_area = solid_angle_of(t.m_a, t.m_b, t.m_c);
    return t;
}

std::optional<Vec3f> SphericalTriangle::sample(Vec2f u) const {
    const Vec3d &a = m_a, &b = m_b;
    const double area = m_area;
    if (!(area > 0)) return std::nullopt;
    // Interior angle at vertex a, between the arcs toward b and toward c.
    const Vec3d tb = arc_tangent(a, b), tc = arc_tangent(a, m_c);
    // Its sine and cosine are |tb × tc| and tb · tc (the tangents are unit), normalised
    // so that rounding cannot leave the unit circle; no angle is formed (Arvo's formulas
    // need α only inside sin(Ω' − α) and cos(Ω' − α), expanded below).
    double sin_alpha = glm::length(glm::cross(tb, tc)), cos_alpha = glm::dot(tb, tc);
    const double r = std::sqrt(sin_alpha * sin_alpha + cos_alpha * cos_alpha);
    if (r > 0) {
        sin_alpha /= r;
        cos_alpha /= r;
    } else {
        sin_alpha = 0;  // as the angle atan2(0, 0) = 0 would give
        cos_alpha = 1;
    }

    // First dimension: the sub-triangle a b c' of area Ω' = u.x·Ω, c' on the arc from a
    // to c; s = sin(Ω' − α), t = cos(Ω' − α).
    const double sub = double(u.x) * area;
    const double sin_sub = std::sin(sub), cos_sub = std::cos(sub);
    const double s = sin_sub * cos_alpha - cos_sub * sin_alpha;
    const double t = cos_sub * cos_alpha + sin_sub * sin_alpha;
    const double uu = t - cos_alpha, vv = s + sin_alpha * glm::dot(a, b);
    const double den = (vv * s + uu * t) * sin_alpha;
    double q = den != 0 ? ((vv * t - uu * s) * cos_alpha - vv) / den : 1.0;
    q = std::clamp(q, -1.0, 1.0);
    const Vec3d c2 = q * a + std::sqrt(std::max(0.0, 1.0 - q * q)) * tc;

    // Second dimension: uniform in cos of the arc from b toward c'.
    double z = 1.0 - double(u.y) * (1.0 - glm::dot(c2, b));
    z = std::clamp(z, -1.0, 1.0);
    const Vec3d w = z * b + std::sqrt(std::max(0.0, 1.0 - z * z)) * arc_tangent(b, c2);
    double len = glm::length(w);
    if (!(len > 0)) return std::nullopt;
    return Vec3f(w * (1.0 / len));
}

Float spherical_triangle_solid_angle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                     const Vec3f &p2) {
    const std::optional<SphericalTriangle> t = SphericalTriangle::from(ref, p0, p1, p2);
    return t ? t->solid_angle() : 0.f;
}

std::optional<Vec3f> sample_spherical_triangle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                               const Vec3f &p2, Vec2f u) {
    const std::optional<SphericalTriangle> t = SphericalTriangle::from(ref, p0, p1, p2);
    return t ? t->sample(u) : std::nullopt;
}

}  // namespace microsculpt
