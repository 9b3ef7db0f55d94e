// render/bsdf.h — the glTF metallic-roughness BSDF with the anisotropic specular lobe.
//
// Conventions (pbrt-v4): wo points toward the camera / previous vertex, wi toward the
// light / sampled direction; both point away from the surface and are unit.
//   eval(wo, wi)   returns f(wo, wi), the BSDF value WITHOUT the cosine factor.
//   sample(...)    returns wi with f(wo, wi) and pdf(wi) (solid angle); the caller
//                  multiplies by |cos θi| / pdf.
//   pdf(wo, wi)    the density of sample() in solid angle.
//   eval_pdf(...)  eval() and pdf() of one pair at once (what next-event estimation
//                  with MIS needs), the same bits as the two calls.
//   sample_bsdfs, eval_pdf_bsdfs  sample() and eval_pdf() of many queries at once in SIMD
//                  lanes, the same bits.
// The BxDF (GltfBxDF) works in the local shading frame only (z = n, x = groove u). The
// BSDF wrapper owns the Frame, converts world ↔ local and does every degeneracy check
// (wo or wi on or below the shading horizon → f = 0, pdf = 0, no sample), so the
// integrator never touches local vectors.
//
// Material model (DESIGN §3, glTF 2.0 + KHR_materials_anisotropy):
//   specular(wo, wi) = D(wm) G2(wo, wi) / (4 cosθo cosθi), GGX from ggx_from_khr()
//   metal      = F_schlick(baseColor, wo·wm) · specular
//   dielectric = s F_schlick(0.04, wo·wm) · specular + (1 − s F_schlick(0.04, wo·wm)) · baseColor/π
//                with s the KHR_materials_specular weight (1 by default; 0 = pure Lambert)
//   f          = mix(dielectric, metal, metallic)
// This is glTF's fresnel_mix / conductor_fresnel, so the renders match glTF viewers.
// sample() picks the specular lobe with probability spec_probability() and the cosine
// lobe otherwise; pdf() is the matching one-sample mixture. The specular part alone
// (f_specular) feeds the specular-only AOV.
#pragma once

#include <optional>

#include "render/microfacet.h"
#include "util/frame.h"
#include "util/math.h"

namespace microsculpt {

enum class LobeFlags : uint32_t { None = 0, Diffuse = 1, Glossy = 2 };

struct BSDFSample {
    Vec3f wi;                          ///< sampled direction (world space when returned by BSDF)
    Color3f f;                         ///< f(wo, wi) without the cosine
    Color3f f_specular;                ///< the specular lobe's part of f
    Float pdf = 0;                     ///< density of wi (solid angle); > 0 for a valid sample
    LobeFlags lobe = LobeFlags::None;  ///< the lobe that was sampled
};

/// Local-frame glTF metallic-roughness BxDF.
class GltfBxDF {
  public:
    GltfBxDF(const Color3f &base_color, Float metallic, Float roughness, Float anisotropy_strength,
             Float specular_weight = 1.f);

    /// f(wo, wi) without cosine; both in the local frame, upper hemisphere expected.
    Color3f eval(const Vec3f &wo, const Vec3f &wi) const;
    /// The specular lobe's part of eval().
    Color3f eval_specular(const Vec3f &wo, const Vec3f &wi) const;
    /// eval() and, in *f_specular, its specular part, computed once.
    Color3f eval(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular) const;
    /// u_lobe chooses the lobe, u the direction.
    std::optional<BSDFSample> sample(const Vec3f &wo, Float u_lobe, Vec2f u) const;
    Float pdf(const Vec3f &wo, const Vec3f &wi) const;
    /// eval(wo, wi, f_specular) and pdf(wo, wi) (in *pdf) with one half vector and one
    /// D(wm): the same values as the separate calls, bit for bit.
    Color3f eval_pdf(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular, Float *pdf) const;

    /// Probability with which sample() picks the specular lobe (depends on wo).
    Float spec_probability(const Vec3f &wo) const;
    /// The parameters after clamping to glTF's ranges.
    const Color3f &base_color() const { return m_base_color; }
    Float metallic() const { return m_metallic; }
    Float specular_weight() const { return m_specular_weight; }
    /// Albedo used for the albedo AOV: the diffuse colour plus the specular F0, clamped.
    Color3f albedo() const;
    const GGX &distribution() const { return m_ggx; }

  private:
    Color3f m_base_color;
    Float m_metallic;
    Float m_specular_weight;
    GGX m_ggx;
};

/// World-space wrapper: the shading frame plus the local BxDF.
class BSDF {
  public:
    BSDF(const Frame &shading_frame, const GltfBxDF &bxdf) : m_frame(shading_frame), m_bxdf(bxdf) {}

    const Frame &frame() const { return m_frame; }
    const GltfBxDF &bxdf() const { return m_bxdf; }

    Color3f eval(const Vec3f &wo, const Vec3f &wi) const;
    Color3f eval_specular(const Vec3f &wo, const Vec3f &wi) const;
    Color3f eval(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular) const;
    std::optional<BSDFSample> sample(const Vec3f &wo, Float u_lobe, Vec2f u) const;
    Float pdf(const Vec3f &wo, const Vec3f &wi) const;
    /// eval(wo, wi, f_specular) and pdf(wo, wi) from one local-frame conversion.
    Color3f eval_pdf(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular, Float *pdf) const;

  private:
    Frame m_frame;
    GltfBxDF m_bxdf;
};

/// One request of the batch sample below: BSDF::sample(wo, u_lobe, u) of `bsdf`.
struct BSDFSampleQuery {
    BSDF bsdf;
    Vec3f wo;
    Float u_lobe;
    Vec2f u;
};

/// out[k] = q[k].bsdf.sample(q[k].wo, q[k].u_lobe, q[k].u) for k < n, the same bits,
/// in SIMD lanes where the target has SSE2: eight at a time in AVX2 where the CPU has it, else
/// four (util/simd.h, core/render/src/bsdf_batch.cpp).
void sample_bsdfs(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out);

/// One request of the batch evaluation below: BSDF::eval_pdf(wo, wi, ...) of *bsdf (which
/// the caller keeps alive; several light samples of one vertex share it).
struct BSDFEvalQuery {
    const BSDF *bsdf;
    Vec3f wo, wi;
};

/// f[k] = q[k].bsdf->eval_pdf(q[k].wo, q[k].wi, &f_specular[k], &pdf[k]) for k < n, the
/// same bits, in SIMD lanes as sample_bsdfs.
void eval_pdf_bsdfs(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular, Float *pdf);

}  // namespace microsculpt
