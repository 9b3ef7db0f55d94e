// render/microfacet.h — the anisotropic GGX (Trowbridge–Reitz) microfacet distribution.
//
// All vectors are unit and expressed in the local shading frame (z = n, x = groove u,
// y = n × u; DESIGN §2). alpha_x is the roughness along x, alpha_y along y.
//   d(wm)            normal distribution; ∫ d(wm) cosθm dωm = 1 over the hemisphere
//   lambda(w)        Smith Λ for GGX
//   g1(w)            1 / (1 + Λ(w))
//   g(wo, wi)        height-correlated Smith masking-shadowing 1 / (1 + Λ(wo) + Λ(wi))
//   d_visible(w, wm) distribution of visible normals G1(w)/cosθ · max(0, w·wm) · D(wm);
//                    ∫ d_visible dωm = 1
//   sample_visible   draws wm ~ d_visible(w, ·) (Heitz 2018, "Sampling the GGX
//                    distribution of visible normals", JCGT 7(4)); w may lie below the
//                    surface: it is flipped to the upper hemisphere first
//   pdf(w, wm)       = d_visible(w, wm), the density of sample_visible (solid angle, wm)
// Alphas are clamped to at least kMinAlpha so the lobe stays a function (no deltas).
#pragma once

#include "util/frame.h"
#include "util/math.h"

namespace microsculpt {

class GGX {
  public:
    static constexpr Float kMinAlpha = 1e-3f;

    GGX(Float alpha_x, Float alpha_y)
        : m_alpha_x(std::max(alpha_x, kMinAlpha)), m_alpha_y(std::max(alpha_y, kMinAlpha)) {}

    Float alpha_x() const { return m_alpha_x; }
    Float alpha_y() const { return m_alpha_y; }

    Float d(const Vec3f &wm) const;
    Float lambda(const Vec3f &w) const;
    Float g1(const Vec3f &w) const { return 1.f / (1.f + lambda(w)); }
    Float g(const Vec3f &wo, const Vec3f &wi) const {
        return 1.f / (1.f + lambda(wo) + lambda(wi));
    }
    Float d_visible(const Vec3f &w, const Vec3f &wm) const;
    /// d_visible(w, wm) when dm = d(wm) is already known (a BSDF evaluating f and pdf
    /// together computes D once).
    Float d_visible(const Vec3f &w, const Vec3f &wm, Float dm) const;
    Vec3f sample_visible(const Vec3f &w, Vec2f u) const;
    Float pdf(const Vec3f &w, const Vec3f &wm) const { return d_visible(w, wm); }

  private:
    Float m_alpha_x, m_alpha_y;
};

/// Roughness mapping of KHR_materials_anisotropy (DESIGN §3): α = roughness²; along the
/// groove (x) α; along the stretch direction (y) mix(α, 1, strength²).
inline GGX ggx_from_khr(Float roughness, Float anisotropy_strength) {
    Float a = roughness * roughness;
    Float s2 = anisotropy_strength * anisotropy_strength;
    return GGX(a, lerp(s2, a, 1.f));
}

/// Schlick's approximation, F0 + (1 − F0)(1 − cosθ)⁵ (cosθ = |wo·wm|).
inline Color3f fresnel_schlick(const Color3f &f0, Float cos_theta) {
    Float m = std::clamp(1.f - cos_theta, 0.f, 1.f);
    Float m2 = m * m;
    return f0 + (Color3f(1.f) - f0) * (m2 * m2 * m);
}
inline Float fresnel_schlick(Float f0, Float cos_theta) {
    Float m = std::clamp(1.f - cos_theta, 0.f, 1.f);
    Float m2 = m * m;
    return f0 + (1.f - f0) * (m2 * m2 * m);
}

}  // namespace microsculpt
