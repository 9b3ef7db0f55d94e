// core/render/src/microfacet.cpp — the anisotropic GGX distribution of render/microfacet.h: the
// normal distribution D, the Smith Λ, the distribution of visible normals and its sampler after
// Heitz 2018 ("Sampling the GGX distribution of visible normals", JCGT 7(4)). Everything
// is in the local shading frame (z = n, x = groove u with roughness alpha_x). The
// formulas are written in forms that stay finite at grazing angles and at kMinAlpha:
// Λ and G1/cosθ are expressed through sqrt(cos²θ + αx² x² + αy² y²) so that no
// tan θ = sin θ / cos θ is ever formed.
#include "render/microfacet.h"

#include "util/poly_fit.h"

namespace microsculpt {

namespace {

/// sqrt(z² + αx² x² + αy² y²): |w| after stretching the configuration by the alphas
/// (equivalently, cosθ · sqrt(1 + α(φ)² tan²θ)).
inline Float stretched_length(const Vec3f &w, Float ax, Float ay) {
    return std::sqrt(sqr(w.z) + sqr(ax * w.x) + sqr(ay * w.y));
}

}  // namespace

Float GGX::d(const Vec3f &wm) const {
    if (!(wm.z > 0)) return 0.f;
    // D = 1 / (π αx αy cos⁴θ (1 + tan²θ (cos²φ/αx² + sin²φ/αy²))²), which for a unit wm
    // equals 1 / (π αx αy (x²/αx² + y²/αy² + z²)²).
    Float e = sqr(wm.x / m_alpha_x) + sqr(wm.y / m_alpha_y) + sqr(wm.z);
    Float value = 1.f / (kPi * m_alpha_x * m_alpha_y * sqr(e));
    return is_finite(value) ? value : 0.f;
}

Float GGX::lambda(const Vec3f &w) const {
    // Λ = (sqrt(1 + α² tan²θ) − 1) / 2 = (s − |z|) / (2|z|) with s = stretched_length.
    Float z = std::abs(w.z);
    if (z == 0) return kInfinity;
    Float s = stretched_length(w, m_alpha_x, m_alpha_y);
    Float value = (s - z) / (2.f * z);
    if (!(value >= 0)) return 0.f;
    return value;
}

Float GGX::d_visible(const Vec3f &w, const Vec3f &wm) const { return d_visible(w, wm, d(wm)); }

Float GGX::d_visible(const Vec3f &w, const Vec3f &wm, Float dm) const {
    // w below the surface is mirrored to the upper hemisphere, as in sample_visible().
    Vec3f wu = w.z < 0 ? -w : w;
    Float cos_wm = glm::dot(wu, wm);
    if (!(cos_wm > 0)) return 0.f;
    if (dm == 0) return 0.f;
    // G1(w) / cosθ = 1 / (cosθ (1 + Λ)) = 2 / (|z| + s): finite even at cosθ = 0.
    Float denom = wu.z + stretched_length(wu, m_alpha_x, m_alpha_y);
    if (!(denom > 0)) return 0.f;
    Float value = 2.f / denom * cos_wm * dm;
    return is_finite(value) ? value : 0.f;
}

Vec3f GGX::sample_visible(const Vec3f &w, Vec2f u) const {
    // Mirror w to the upper hemisphere, then stretch the configuration so the lobe
    // becomes the hemisphere of a unit-roughness distribution.
    Vec3f wu = w.z < 0 ? -w : w;
    Vec3f wh(m_alpha_x * wu.x, m_alpha_y * wu.y, wu.z);
    Float wh_len = glm::length(wh);
    if (!(wh_len > 0)) return Vec3f(0, 0, 1);
    wh /= wh_len;

    // Orthonormal basis (t1, t2, wh) around the stretched view direction.
    Float len2 = sqr(wh.x) + sqr(wh.y);
    Vec3f t1 = len2 > 0 ? Vec3f(-wh.y, wh.x, 0) / std::sqrt(len2) : Vec3f(1, 0, 0);
    Vec3f t2 = glm::cross(wh, t1);

    // Uniform point on the unit disk (polar map), then warp its lower half so the
    // density matches the projected area of the visible hemisphere: the half of the disk
    // behind wh shrinks by the factor (1 + cosθh) / 2.
    // (sin, cos) of φ = 2π u.y by the polynomial of util/poly_fit.h, which the batch
    // form in lanes (core/render/src/bsdf_batch.cpp) evaluates identically.
    Float r = std::sqrt(u.x);
    Float sin_phi, cos_phi;
    poly_fit::sincos_turn(u.y, &sin_phi, &cos_phi);
    Float p1 = r * cos_phi;
    Float p2 = r * sin_phi;
    Float s = 0.5f * (1.f + wh.z);
    p2 = (1.f - s) * safe_sqrt(1.f - sqr(p1)) + s * p2;

    // Lift the disk point onto the hemisphere around wh, then unstretch the normal.
    Float p3 = safe_sqrt(1.f - sqr(p1) - sqr(p2));
    Vec3f nh = p1 * t1 + p2 * t2 + p3 * wh;
    Vec3f wm(m_alpha_x * nh.x, m_alpha_y * nh.y, std::max(1e-6f, nh.z));
    return glm::normalize(wm);
}

}  // namespace microsculpt
