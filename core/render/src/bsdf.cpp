// core/render/src/bsdf.cpp — the glTF metallic-roughness BxDF of render/bsdf.h and its world-space
// wrapper. GltfBxDF evaluates glTF's fresnel_mix / conductor_fresnel model with Schlick
// Fresnel on wo·wm, the anisotropic GGX lobe with height-correlated Smith masking, and a
// Lambert base; it samples the specular lobe through the visible normals (Heitz 2018)
// and the diffuse lobe with a cosine-weighted hemisphere, chosen once per sample with a
// wo-dependent probability, and reports the full f and the full one-sample mixture pdf,
// so f·cos/pdf is an unbiased estimator whichever lobe was drawn. BSDF converts world
// vectors into the shading frame and rejects every degenerate configuration (wo or wi
// on or below the shading horizon, non-finite values), so no NaN, Inf or pdf <= 0
// reaches the integrator.
#include "render/bsdf.h"

#include "util/sampling.h"

namespace microsculpt {

namespace {

constexpr Float kDielectricF0 = 0.04f;  // glTF: ior 1.5

/// The GGX specular term without Fresnel, D(wm) G2(wo, wi) / (4 cosθo cosθi), for
/// dm = D(wm). The height-correlated G2 divided by the cosines is rewritten as
///   1 / (2 (cosθi · s(wo) + cosθo · s(wi))),   s(w) = sqrt(z² + αx² x² + αy² y²),
/// which is exact and stays finite at grazing angles.
Float ggx_specular(const GGX &ggx, const Vec3f &wo, const Vec3f &wi, Float dm) {
    Float ax = ggx.alpha_x(), ay = ggx.alpha_y();
    Float so = std::sqrt(sqr(wo.z) + sqr(ax * wo.x) + sqr(ay * wo.y));
    Float si = std::sqrt(sqr(wi.z) + sqr(ax * wi.x) + sqr(ay * wi.y));
    Float denom = 2.f * (wi.z * so + wo.z * si);
    if (!(denom > 0)) return 0.f;
    Float value = dm / denom;
    return is_finite(value) ? value : 0.f;
}

/// The half vector wm of two unit directions and the cosine wo·wm = wi·wm between them.
struct HalfVector {
    Vec3f wm;
    Float cos_half;
};

/// Half vector of two unit upper-hemisphere directions, or nullopt when it is undefined.
/// wo·wm = |wo + wi| / 2 exactly for unit vectors; using that form (rather than two dot
/// products) keeps eval() exactly reciprocal in floating point and accurate when wo and
/// wi are nearly opposite.
std::optional<HalfVector> half_vector(const Vec3f &wo, const Vec3f &wi) {
    Vec3f h = wo + wi;
    Float len2 = glm::dot(h, h);
    if (!(len2 > 1e-12f)) return std::nullopt;
    Float len = std::sqrt(len2);
    return HalfVector{h / len, std::min(1.f, 0.5f * len)};
}

bool upper(const Vec3f &w) { return w.z > 0 && is_finite(w); }

Color3f finite_or_black(const Color3f &c) { return is_finite(c) ? c : Color3f(0.f); }

/// The two parts of f(wo, wi): glTF's specular lobe (Fresnel-weighted GGX) and the
/// Lambert base weighted by 1 − F_dielectric, both finite (black when undefined).
struct Lobes {
    Color3f specular{0.f}, diffuse{0.f};
};

/// The one-sample mixture pdf of wi (solid angle) for the half vector h of (wo, wi) and
/// dm = D(h.wm), with p_spec the probability of sampling the specular lobe at wo; wo and
/// wi in the upper hemisphere.
Float mixture_pdf(const GGX &ggx, Float p_spec, const Vec3f &wo, const Vec3f &wi,
                  const std::optional<HalfVector> &h, Float dm) {
    Float pdf_spec = 0;
    // Jacobian of the reflection wm → wi: dωm/dωi = 1 / (4 wo·wm).
    if (p_spec > 0 && h && h->cos_half > 0)
        pdf_spec = ggx.d_visible(wo, h->wm, dm) / (4.f * h->cos_half);
    Float pdf_diffuse = p_spec < 1 ? wi.z * kInvPi : 0.f;
    Float value = p_spec * pdf_spec + (1.f - p_spec) * pdf_diffuse;
    return is_finite(value) ? value : 0.f;
}

/// f's two parts and, when pdf is given, the mixture pdf of wi for p_spec (see
/// mixture_pdf); the half vector and D(wm) are computed once for both.
Lobes eval_lobes(const Color3f &base_color, Float metallic, Float specular_weight, const GGX &ggx,
                 const Vec3f &wo, const Vec3f &wi, Float p_spec = 0, Float *pdf = nullptr) {
    Lobes l;
    if (pdf) *pdf = 0.f;
    if (!upper(wo) || !upper(wi)) return l;
    // wo + wi = 0 happens only for opposite directions on the horizon, a set of measure
    // zero where the half vector is undefined: return 0 there, like pbrt.
    const std::optional<HalfVector> h = half_vector(wo, wi);
    const Float dm = h ? ggx.d(h->wm) : 0.f;
    if (pdf) *pdf = mixture_pdf(ggx, p_spec, wo, wi, h, dm);
    if (!h) return l;
    Float c = h->cos_half;
    Float spec = ggx_specular(ggx, wo, wi, dm);
    Float f_dielectric = specular_weight * fresnel_schlick(kDielectricF0, c);
    // mix(dielectric, metal, metallic) with dielectric = F_d spec + (1 − F_d) base/π and
    // metal = F_schlick(base) spec.
    Color3f fresnel = lerp(metallic, Color3f(f_dielectric), fresnel_schlick(base_color, c));
    l.specular = finite_or_black(fresnel * spec);
    l.diffuse = finite_or_black((1.f - metallic) * (1.f - f_dielectric) * kInvPi * base_color);
    return l;
}

}  // namespace

GltfBxDF::GltfBxDF(const Color3f &base_color, Float metallic, Float roughness,
                   Float anisotropy_strength, Float specular_weight)
    : m_base_color(glm::clamp(base_color, Color3f(0.f), Color3f(1.f))),
      m_metallic(std::clamp(metallic, 0.f, 1.f)),
      m_specular_weight(std::clamp(specular_weight, 0.f, 1.f)),
      m_ggx(ggx_from_khr(std::clamp(roughness, 0.f, 1.f),
                         std::clamp(anisotropy_strength, 0.f, 1.f))) {
    // Parameters are clamped to glTF's ranges ([0,1] each); NaN parameters (which
    // std::clamp passes through) fall back to the glTF defaults.
    if (!is_finite(m_base_color)) m_base_color = Color3f(1.f);
    if (!is_finite(m_metallic)) m_metallic = 1.f;
    if (!is_finite(m_specular_weight)) m_specular_weight = 1.f;
    if (!is_finite(m_ggx.alpha_x()) || !is_finite(m_ggx.alpha_y())) m_ggx = GGX(1.f, 1.f);
}

Color3f GltfBxDF::eval(const Vec3f &wo, const Vec3f &wi) const {
    Lobes l = eval_lobes(m_base_color, m_metallic, m_specular_weight, m_ggx, wo, wi);
    return finite_or_black(l.specular + l.diffuse);
}

Color3f GltfBxDF::eval_specular(const Vec3f &wo, const Vec3f &wi) const {
    return eval_lobes(m_base_color, m_metallic, m_specular_weight, m_ggx, wo, wi).specular;
}

Color3f GltfBxDF::eval(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular) const {
    Lobes l = eval_lobes(m_base_color, m_metallic, m_specular_weight, m_ggx, wo, wi);
    *f_specular = l.specular;
    return finite_or_black(l.specular + l.diffuse);
}

Float GltfBxDF::spec_probability(const Vec3f &wo) const {
    // Approximate lobe weights at wo, using cosθo in place of the unknown wo·wm.
    Float c = std::clamp(wo.z, 0.f, 1.f);
    Float fd = m_specular_weight * fresnel_schlick(kDielectricF0, c);
    Float ws = luminance(lerp(m_metallic, Color3f(fd), fresnel_schlick(m_base_color, c)));
    Float wd = (1.f - m_metallic) * luminance(m_base_color) * (1.f - fd);
    if (!(wd > 0)) return 1.f;
    if (!(ws > 0)) return 0.f;
    return std::clamp(ws / (ws + wd), 0.05f, 0.95f);
}

Float GltfBxDF::pdf(const Vec3f &wo, const Vec3f &wi) const {
    if (!upper(wo) || !upper(wi)) return 0.f;
    const std::optional<HalfVector> h = half_vector(wo, wi);
    return mixture_pdf(m_ggx, spec_probability(wo), wo, wi, h, h ? m_ggx.d(h->wm) : 0.f);
}

Color3f GltfBxDF::eval_pdf(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular,
                           Float *pdf) const {
    Lobes l = eval_lobes(m_base_color, m_metallic, m_specular_weight, m_ggx, wo, wi,
                         spec_probability(wo), pdf);
    *f_specular = l.specular;
    return finite_or_black(l.specular + l.diffuse);
}

std::optional<BSDFSample> GltfBxDF::sample(const Vec3f &wo, Float u_lobe, Vec2f u) const {
    if (!upper(wo)) return std::nullopt;
    Float p = spec_probability(wo);
    BSDFSample s;
    if (u_lobe < p) {
        Vec3f wm = m_ggx.sample_visible(wo, u);
        s.wi = reflect(wo, wm);
        s.lobe = LobeFlags::Glossy;
    } else {
        s.wi = sample_cosine_hemisphere(u);
        s.lobe = LobeFlags::Diffuse;
    }
    if (!upper(s.wi)) return std::nullopt;
    s.wi = glm::normalize(s.wi);
    Lobes l = eval_lobes(m_base_color, m_metallic, m_specular_weight, m_ggx, wo, s.wi, p, &s.pdf);
    if (!(s.pdf > 0) || !is_finite(s.pdf)) return std::nullopt;
    s.f = finite_or_black(l.specular + l.diffuse);
    s.f_specular = l.specular;
    return s;
}

Color3f GltfBxDF::albedo() const {
    // Diffuse colour (1 − metallic)(1 − F0) baseColor plus the specular F0,
    // mix(0.04, baseColor, metallic): mix(0.96 baseColor + 0.04, baseColor, metallic).
    Float f0_dielectric = m_specular_weight * kDielectricF0;
    Color3f diffuse = (1.f - m_metallic) * (1.f - f0_dielectric) * m_base_color;
    Color3f f0 = lerp(m_metallic, Color3f(f0_dielectric), m_base_color);
    return glm::clamp(diffuse + f0, Color3f(0.f), Color3f(1.f));
}

Color3f BSDF::eval(const Vec3f &wo, const Vec3f &wi) const {
    Vec3f lo = m_frame.to_local(wo), li = m_frame.to_local(wi);
    if (!upper(lo) || !upper(li)) return Color3f(0.f);
    return m_bxdf.eval(lo, li);
}

Color3f BSDF::eval_specular(const Vec3f &wo, const Vec3f &wi) const {
    Vec3f lo = m_frame.to_local(wo), li = m_frame.to_local(wi);
    if (!upper(lo) || !upper(li)) return Color3f(0.f);
    return m_bxdf.eval_specular(lo, li);
}

Color3f BSDF::eval(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular) const {
    Vec3f lo = m_frame.to_local(wo), li = m_frame.to_local(wi);
    *f_specular = Color3f(0.f);
    if (!upper(lo) || !upper(li)) return Color3f(0.f);
    return m_bxdf.eval(lo, li, f_specular);
}

std::optional<BSDFSample> BSDF::sample(const Vec3f &wo, Float u_lobe, Vec2f u) const {
    Vec3f lo = m_frame.to_local(wo);
    if (!upper(lo)) return std::nullopt;
    std::optional<BSDFSample> s = m_bxdf.sample(lo, u_lobe, u);
    if (!s) return std::nullopt;
    s->wi = m_frame.to_world(s->wi);
    if (!is_finite(s->wi) || !is_finite(s->f) || !is_finite(s->f_specular)) return std::nullopt;
    return s;
}

Color3f BSDF::eval_pdf(const Vec3f &wo, const Vec3f &wi, Color3f *f_specular, Float *pdf) const {
    Vec3f lo = m_frame.to_local(wo), li = m_frame.to_local(wi);
    *f_specular = Color3f(0.f);
    *pdf = 0.f;
    if (!upper(lo) || !upper(li)) return Color3f(0.f);
    return m_bxdf.eval_pdf(lo, li, f_specular, pdf);
}

Float BSDF::pdf(const Vec3f &wo, const Vec3f &wi) const {
    Vec3f lo = m_frame.to_local(wo), li = m_frame.to_local(wi);
    if (!upper(lo) || !upper(li)) return 0.f;
    return m_bxdf.pdf(lo, li);
}

}  // namespace microsculpt
