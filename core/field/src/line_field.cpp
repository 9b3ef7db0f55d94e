// core/field/src/line_field.cpp — line-field algebra: doubled-angle blends, the ideal
// groove u* = n × h and doubled-angle (tensor) averages. All of it works on sign-free
// lines (u ≡ −u), so no operation depends on the sign a vertex stores.
#include "field/line_field.h"

#include "field/tangent.h"

namespace microsculpt {

Vec2f blend_doubled(Vec2f c, const Vec2f &t, Float w) {
    if (!(w > 0)) return c;
    if (w >= 1) return t;
    if (!(glm::dot(c, c) > 0)) c = Vec2f(1.f, 0.f);
    Float a = std::atan2(c.y, c.x);
    Float delta = std::remainder(std::atan2(t.y, t.x) - a, 2.f * kPi);
    Float phi = a + w * delta;
    return Vec2f(std::cos(phi), std::sin(phi));
}

Vec3f blend_direction(const Vec3f &u, const Vec3f &target, const Vec3f &n, Float w) {
    if (!(w > 0)) return u;
    Vec3f t;
    if (!project_to_tangent_plane(target, n, &t)) return u;
    Vec3f a;
    if (!project_to_tangent_plane(u, n, &a)) return t;
    t = align_sign(t, a);
    if (w >= 1) return t;
    // θ ∈ [−π/2, π/2] because t·a ≥ 0: the shorter way round on the doubled angle.
    Vec3f b = glm::cross(n, a);
    Float theta = std::atan2(glm::dot(t, b), glm::dot(t, a));
    Float phi = w * theta;
    return glm::normalize(std::cos(phi) * a + std::sin(phi) * b);
}

bool ideal_direction(const Vec3f &n, const Vec3f &h, Vec3f *out) {
    Vec3f c = glm::cross(n, h);
    Float len2 = glm::dot(c, c);
    // |n × h| = sin of the angle between them; below ~1e-5 the line is numerically noise.
    if (!(len2 > 1e-10f * glm::dot(h, h))) return false;
    *out = c * (1.f / std::sqrt(len2));
    return true;
}

Vec3f ideal_direction(const Vec3f &n, const Vec3f &h, const Vec3f &current) {
    Vec3f u;
    return ideal_direction(n, h, &u) ? u : current;
}

DoubledAngleSum::DoubledAngleSum(const Vec3f &n, const Vec3f &ref) {
    if (!project_to_tangent_plane(ref, n, &m_e1)) m_e1 = arbitrary_tangent(n);
    m_e2 = glm::cross(n, m_e1);
}

void DoubledAngleSum::add(const Vec3f &d, double w) {
    double x = glm::dot(d, m_e1), y = glm::dot(d, m_e2);
    m_a += w * (x * x - y * y);
    m_b += w * 2.0 * x * y;
    m_total += w * (x * x + y * y);
}

bool DoubledAngleSum::result(Vec3f *out) const {
    double mag2 = m_a * m_a + m_b * m_b;
    if (!(m_total > 0) || !(mag2 > 1e-12 * m_total * m_total)) return false;
    // ψ ∈ (−π/2, π/2]: cos ψ ≥ 0, so the result agrees with e1 (the reference).
    double psi = 0.5 * std::atan2(m_b, m_a);
    *out = glm::normalize(Float(std::cos(psi)) * m_e1 + Float(std::sin(psi)) * m_e2);
    return true;
}

bool line_field_average(const Vec3f *dirs, const Float *weights, size_t count, const Vec3f &n,
                        const Vec3f &ref, Vec3f *out) {
    DoubledAngleSum sum(n, ref);
    for (size_t j = 0; j < count; ++j) sum.add(dirs[j], weights ? weights[j] : 1.0);
    return sum.result(out);
}

}  // namespace microsculpt
