// core/render/src/bsdf_lanes.h — the lane kernels of sample_bsdfs and eval_pdf_bsdfs
// (render/bsdf.h), one source for both widths of util/simd.h: bsdf_batch.cpp instantiates them for
// SSE2 (4 lanes), bsdf_batch_avx2.cpp for AVX2 (8 lanes, its own -mavx2 unit). Each lane computes
// exactly what the scalar path computes (core/render/src/bsdf.cpp, core/render/src/microfacet.cpp,
// core/util/src/sampling.cpp: world → local, the lobe probability, the visible-normal and the
// cosine-hemisphere samples with the polynomial sine/cosine of util/poly_fit.h, f and the mixture
// pdf, local → world), operation for operation and in the same order, so the results are the same
// bits. Branches become lane selects: both lobes are sampled and the one the scalar code would take
// is kept, every early return of the scalar code is a lane of the `ok` mask. std::min/max/clamp are
// mirrored by the operand order of vmin/vmax or by explicit selects where NaN or signed zeros
// would tell them apart.
//
// Everything below the entry-point declarations has internal linkage (an unnamed namespace): each
// unit that includes this header compiles its own copy for its own instruction set, and no
// -mavx2 copy of a helper can stand in for the baseline one at link time (util/simd.h).
#pragma once

#include <optional>

#include "render/bsdf.h"
#include "util/poly_fit.h"
#include "util/poly_fit_lanes.h"
#include "util/simd.h"

namespace microsculpt {

/// The 8-lane kernels (bsdf_batch_avx2.cpp, built where MICROSCULPT_AVX2_KERNELS is defined):
/// the queries [0, n) with n a multiple of 8, on a CPU with AVX2 only.
namespace bsdf_avx2 {
void sample_bsdfs(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out);
void eval_pdf_bsdfs(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular, Float *pdf);
}  // namespace bsdf_avx2

#if defined(__SSE2__)

namespace {
namespace bsdf_lanes {

using namespace simd;

template <typename S>
struct V3 {
    typename S::F x, y, z;
};
template <typename S>
inline V3<S> operator+(const V3<S> &a, const V3<S> &b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename S>
inline V3<S> operator*(typename S::F s, const V3<S> &v) {
    return {s * v.x, s * v.y, s * v.z};
}
template <typename S>
inline typename S::F dot(const V3<S> &a, const V3<S> &b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename S>
inline V3<S> select3(typename S::F mask, const V3<S> &a, const V3<S> &b) {
    return {vselect(mask, a.x, b.x), vselect(mask, a.y, b.y), vselect(mask, a.z, b.z)};
}
template <typename S>
inline typename S::F finite3(const V3<S> &v) {
    return vall(vfinite<S>(v.x), vfinite<S>(v.y), vfinite<S>(v.z));
}
/// upper() of core/render/src/bsdf.cpp: z > 0 and finite.
template <typename S>
inline typename S::F upper(const V3<S> &w) {
    return vall(vgt(w.z, S::zero()), finite3(w));
}
/// glm::normalize: v · (1 / sqrt(v·v)).
template <typename S>
inline V3<S> normalize(const V3<S> &v) {
    const typename S::F inv = S::splat(1.f) / vsqrt(dot(v, v));
    return {v.x * inv, v.y * inv, v.z * inv};
}
/// finite_or_black of core/render/src/bsdf.cpp.
template <typename S>
inline V3<S> finite_or_black(const V3<S> &c) {
    const typename S::F ok = finite3(c);
    return {vall(ok, c.x), vall(ok, c.y), vall(ok, c.z)};
}
template <typename S>
inline typename S::F luminance(const V3<S> &c) {
    return S::splat(0.2126f) * c.x + S::splat(0.7152f) * c.y + S::splat(0.0722f) * c.z;
}

/// The (m²)² m factor of fresnel_schlick (render/microfacet.h) for cosine c.
template <typename S>
inline typename S::F schlick_weight(typename S::F c) {
    const typename S::F m = vclamp<S>(S::splat(1.f) - c, 0.f, 1.f);
    const typename S::F m2 = m * m;
    return m2 * m2 * m;
}
template <typename S>
inline V3<S> fresnel_schlick(const V3<S> &f0, typename S::F w) {
    const typename S::F one = S::splat(1.f);
    return {f0.x + (one - f0.x) * w, f0.y + (one - f0.y) * w, f0.z + (one - f0.z) * w};
}
/// lerp(t, (a, a, a), b) of util/math.h.
template <typename S>
inline V3<S> lerp_grey(typename S::F t, typename S::F a, const V3<S> &b) {
    const typename S::F s = (S::splat(1.f) - t) * a;
    return {s + t * b.x, s + t * b.y, s + t * b.z};
}

/// The parameters of one BSDF per lane.
template <typename S>
struct Params {
    V3<S> fx, fy, fz;  ///< shading frame
    V3<S> base;
    typename S::F metallic, specular_weight, ax, ay;
};

/// GltfBxDF::spec_probability.
template <typename S>
typename S::F spec_probability(const Params<S> &b, const V3<S> &wo) {
    using F = typename S::F;
    const F c = vclamp<S>(wo.z, 0.f, 1.f);
    const F w = schlick_weight<S>(c);
    const F fd = b.specular_weight * (S::splat(0.04f) + S::splat(1.f - 0.04f) * w);
    const F ws = luminance(lerp_grey(b.metallic, fd, fresnel_schlick(b.base, w)));
    const F wd = (S::splat(1.f) - b.metallic) * luminance(b.base) * (S::splat(1.f) - fd);
    F p = vclamp<S>(ws / (ws + wd), 0.05f, 0.95f);
    p = vselect(vgt(ws, S::zero()), p, S::zero());
    return vselect(vgt(wd, S::zero()), p, S::splat(1.f));
}

/// GGX::sample_visible (wo in the upper hemisphere; the mirror of lower ones is kept).
template <typename S>
V3<S> sample_visible(const Params<S> &b, const V3<S> &w, typename S::F ux, typename S::F uy) {
    using F = typename S::F;
    const F zero = S::zero(), one = S::splat(1.f);
    const F lower = vlt(w.z, zero);
    const V3<S> wu = select3(lower, V3<S>{vnegate<S>(w.x), vnegate<S>(w.y), vnegate<S>(w.z)}, w);
    V3<S> wh{b.ax * wu.x, b.ay * wu.y, wu.z};
    const F wh_len = vsqrt(dot(wh, wh));
    const F defined = vgt(wh_len, zero);  // false: return +z
    wh = {wh.x / wh_len, wh.y / wh_len, wh.z / wh_len};

    const F len2 = wh.x * wh.x + wh.y * wh.y;
    const F len = vsqrt(len2);
    const F has_t1 = vgt(len2, zero);
    const V3<S> t1 = select3(has_t1, V3<S>{vnegate<S>(wh.y) / len, wh.x / len, zero / len},
                             V3<S>{one, zero, zero});
    const V3<S> t2{wh.y * t1.z - t1.y * wh.z, wh.z * t1.x - t1.z * wh.x, wh.x * t1.y - t1.x * wh.y};

    const F r = vsqrt(ux);
    F sin_phi, cos_phi;
    poly_fit_lanes::sincos_turn<S>(uy, &sin_phi, &cos_phi);
    const F p1 = r * cos_phi;
    F p2 = r * sin_phi;
    const F s = S::splat(0.5f) * (one + wh.z);
    p2 = (one - s) * vsafe_sqrt<S>(one - p1 * p1) + s * p2;
    const F p3 = vsafe_sqrt<S>(one - p1 * p1 - p2 * p2);
    const V3<S> nh = p1 * t1 + p2 * t2 + p3 * wh;
    const V3<S> wm = normalize(V3<S>{b.ax * nh.x, b.ay * nh.y, vmax(nh.z, S::splat(1e-6f))});
    return select3(defined, wm, V3<S>{zero, zero, one});
}

/// sample_cosine_hemisphere (concentric disk, then lifted).
template <typename S>
V3<S> sample_cosine(typename S::F ux, typename S::F uy) {
    using F = typename S::F;
    const F one = S::splat(1.f), zero = S::zero();
    const F ox = S::splat(2.f) * ux - one, oy = S::splat(2.f) * uy - one;
    const F centre = vall(veq(ox, zero), veq(oy, zero));
    const F first = vgt(vabs<S>(ox), vabs<S>(oy));
    const F r = vselect(first, ox, oy);
    const F angle = S::splat(kPiOver4) * (vselect(first, oy, ox) / vselect(first, ox, oy));
    F s, c;
    poly_fit_lanes::sincos_eighth<S>(angle, &s, &c);
    const F dx = vandnot(centre, vselect(first, r * c, r * s));
    const F dy = vandnot(centre, vselect(first, r * s, r * c));
    return {dx, dy, vsafe_sqrt<S>(one - dx * dx - dy * dy)};
}

/// eval_lobes of core/render/src/bsdf.cpp with the mixture pdf for p_spec: lobes and pdf are zero
/// in the lanes where its early return (wo or wi not upper) is taken.
template <typename S>
void eval_lobes(const Params<S> &b, const V3<S> &wo, const V3<S> &wi, typename S::F p_spec,
                V3<S> *specular, V3<S> *diffuse, typename S::F *pdf) {
    using F = typename S::F;
    const F zero = S::zero(), one = S::splat(1.f);
    const F valid = vall(upper(wo), upper(wi));
    // Half vector.
    const V3<S> h = wo + wi;
    const F len2 = dot(h, h);
    const F has_h = vgt(len2, S::splat(1e-12f));
    const F len = vsqrt(len2);
    const V3<S> wm{h.x / len, h.y / len, h.z / len};
    const F cos_half = vmin(S::splat(0.5f) * len, one);
    // D(wm).
    const F ex = wm.x / b.ax, ey = wm.y / b.ay;
    const F e = ex * ex + ey * ey + wm.z * wm.z;
    F dm = one / (S::splat(kPi) * b.ax * b.ay * (e * e));
    dm = vall(vgt(wm.z, zero), vfinite<S>(dm), dm);
    dm = vall(has_h, dm);
    // Mixture pdf (mixture_pdf, GGX::d_visible with wo upper).
    const F cos_wm = dot(wo, wm);
    const F so = vsqrt(wo.z * wo.z + (b.ax * wo.x) * (b.ax * wo.x) + (b.ay * wo.y) * (b.ay * wo.y));
    const F vis_denom = wo.z + so;
    F dvis = S::splat(2.f) / vis_denom * cos_wm * dm;
    dvis = vall(vgt(cos_wm, zero), vneq(dm, zero), vgt(vis_denom, zero), vfinite<S>(dvis), dvis);
    const F use_spec = vall(vgt(p_spec, zero), has_h, vgt(cos_half, zero));
    const F pdf_spec = vall(use_spec, dvis / (S::splat(4.f) * cos_half));
    const F pdf_diffuse = vall(vlt(p_spec, one), wi.z * S::splat(kInvPi));
    F value = p_spec * pdf_spec + (one - p_spec) * pdf_diffuse;
    *pdf = vall(valid, vfinite<S>(value), value);
    // The specular term (ggx_specular) and the two lobes.
    const F si = vsqrt(wi.z * wi.z + (b.ax * wi.x) * (b.ax * wi.x) + (b.ay * wi.y) * (b.ay * wi.y));
    const F denom = S::splat(2.f) * (wi.z * so + wo.z * si);
    F spec = dm / denom;
    spec = vall(vgt(denom, zero), vfinite<S>(spec), spec);
    const F w = schlick_weight<S>(cos_half);
    const F fd = b.specular_weight * (S::splat(0.04f) + S::splat(1.f - 0.04f) * w);
    const V3<S> fresnel = lerp_grey(b.metallic, fd, fresnel_schlick(b.base, w));
    const F keep = vall(valid, has_h);
    const V3<S> s = finite_or_black(spec * fresnel);
    const V3<S> d = finite_or_black((one - b.metallic) * (one - fd) * S::splat(kInvPi) * b.base);
    *specular = {vall(keep, s.x), vall(keep, s.y), vall(keep, s.z)};
    *diffuse = {vall(keep, d.x), vall(keep, d.y), vall(keep, d.z)};
}

/// One field of S::kWidth queries as lanes.
template <typename S, typename Query, typename Field>
inline typename S::F load(const Query *q, Field field) {
    alignas(32) Float v[S::kWidth];
    for (int l = 0; l < S::kWidth; ++l) v[l] = field(q[l]);
    return S::load(v);
}

#define MS_LANE(expr) load<S>(q, [](const auto &e) -> Float { return expr; })

inline const BSDF &bsdf_of(const BSDFSampleQuery &q) { return q.bsdf; }
inline const BSDF &bsdf_of(const BSDFEvalQuery &q) { return *q.bsdf; }

/// The BSDF parameters of S::kWidth queries.
template <typename S, typename Query>
Params<S> load_bsdfs(const Query *q) {
    Params<S> b;
    b.fx = {MS_LANE(bsdf_of(e).frame().x.x), MS_LANE(bsdf_of(e).frame().x.y),
            MS_LANE(bsdf_of(e).frame().x.z)};
    b.fy = {MS_LANE(bsdf_of(e).frame().y.x), MS_LANE(bsdf_of(e).frame().y.y),
            MS_LANE(bsdf_of(e).frame().y.z)};
    b.fz = {MS_LANE(bsdf_of(e).frame().z.x), MS_LANE(bsdf_of(e).frame().z.y),
            MS_LANE(bsdf_of(e).frame().z.z)};
    b.base = {MS_LANE(bsdf_of(e).bxdf().base_color().x), MS_LANE(bsdf_of(e).bxdf().base_color().y),
              MS_LANE(bsdf_of(e).bxdf().base_color().z)};
    b.metallic = MS_LANE(bsdf_of(e).bxdf().metallic());
    b.specular_weight = MS_LANE(bsdf_of(e).bxdf().specular_weight());
    b.ax = MS_LANE(bsdf_of(e).bxdf().distribution().alpha_x());
    b.ay = MS_LANE(bsdf_of(e).bxdf().distribution().alpha_y());
    return b;
}

/// Frame::to_local in lanes.
template <typename S>
inline V3<S> to_local(const Params<S> &b, const V3<S> &w) {
    return {dot(w, b.fx), dot(w, b.fy), dot(w, b.fz)};
}

/// S::kWidth queries q[0..W) into out[0..W).
template <typename S>
void sample_group(const BSDFSampleQuery *q, std::optional<BSDFSample> *out) {
    using F = typename S::F;
    constexpr int W = S::kWidth;
    const Params<S> b = load_bsdfs<S>(q);
    const V3<S> wo_world{MS_LANE(e.wo.x), MS_LANE(e.wo.y), MS_LANE(e.wo.z)};
    const F u_lobe = MS_LANE(e.u_lobe), ux = MS_LANE(e.u.x), uy = MS_LANE(e.u.y);

    // World → local (Frame::to_local), then GltfBxDF::sample.
    const V3<S> wo = to_local(b, wo_world);
    F ok = upper(wo);
    const F p = spec_probability(b, wo);
    const F glossy = vlt(u_lobe, p);
    const V3<S> wm = sample_visible(b, wo, ux, uy);
    const F k = S::splat(2.f) * dot(wo, wm);
    const V3<S> reflected{vnegate<S>(wo.x) + k * wm.x, vnegate<S>(wo.y) + k * wm.y,
                          vnegate<S>(wo.z) + k * wm.z};
    V3<S> wi = select3(glossy, reflected, sample_cosine<S>(ux, uy));
    ok = vall(ok, upper(wi));
    wi = normalize(wi);
    V3<S> specular, diffuse;
    F pdf;
    eval_lobes(b, wo, wi, p, &specular, &diffuse, &pdf);
    ok = vall(ok, vgt(pdf, S::zero()), vfinite<S>(pdf));
    const V3<S> f = finite_or_black(specular + diffuse);
    // Local → world (Frame::to_world) and BSDF::sample's final checks.
    const V3<S> wi_world = wi.x * b.fx + wi.y * b.fy + wi.z * b.fz;
    ok = vall(ok, finite3(wi_world), finite3(f), finite3(specular));

    alignas(32) Float v[10][W];
    const F parts[10] = {wi_world.x, wi_world.y, wi_world.z, f.x,        f.y,
                         f.z,        specular.x, specular.y, specular.z, pdf};
    for (int j = 0; j < 10; ++j) S::store(v[j], parts[j]);
    const int ok_bits = vmovemask(ok), glossy_bits = vmovemask(glossy);
    for (int l = 0; l < W; ++l) {
        if (!(ok_bits >> l & 1)) {
            out[l].reset();
            continue;
        }
        BSDFSample s;
        s.wi = Vec3f(v[0][l], v[1][l], v[2][l]);
        s.f = Color3f(v[3][l], v[4][l], v[5][l]);
        s.f_specular = Color3f(v[6][l], v[7][l], v[8][l]);
        s.pdf = v[9][l];
        s.lobe = (glossy_bits >> l & 1) ? LobeFlags::Glossy : LobeFlags::Diffuse;
        out[l] = s;
    }
}

/// S::kWidth queries into f, f_specular, pdf [0..W) (BSDF::eval_pdf, then GltfBxDF::eval_pdf:
/// the lobes with the mixture pdf for spec_probability(wo)).
template <typename S>
void eval_pdf_group(const BSDFEvalQuery *q, Color3f *f, Color3f *f_specular, Float *pdf) {
    using F = typename S::F;
    constexpr int W = S::kWidth;
    const Params<S> b = load_bsdfs<S>(q);
    const V3<S> wo = to_local(b, V3<S>{MS_LANE(e.wo.x), MS_LANE(e.wo.y), MS_LANE(e.wo.z)});
    const V3<S> wi = to_local(b, V3<S>{MS_LANE(e.wi.x), MS_LANE(e.wi.y), MS_LANE(e.wi.z)});
    V3<S> specular, diffuse;
    F p;
    // Where wo or wi is not upper, eval_lobes' lobes and pdf are zero already: the values
    // BSDF::eval_pdf returns there.
    eval_lobes(b, wo, wi, spec_probability(b, wo), &specular, &diffuse, &p);
    const V3<S> sum = finite_or_black(specular + diffuse);
    alignas(32) Float v[7][W];
    const F parts[7] = {sum.x, sum.y, sum.z, specular.x, specular.y, specular.z, p};
    for (int j = 0; j < 7; ++j) S::store(v[j], parts[j]);
    for (int l = 0; l < W; ++l) {
        f[l] = Color3f(v[0][l], v[1][l], v[2][l]);
        f_specular[l] = Color3f(v[3][l], v[4][l], v[5][l]);
        pdf[l] = v[6][l];
    }
}

#undef MS_LANE

/// The groups of S::kWidth queries in [0, n), n a multiple of S::kWidth.
template <typename S>
void sample_groups(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out) {
    for (size_t k = 0; k < n; k += S::kWidth) sample_group<S>(q + k, out + k);
}
template <typename S>
void eval_pdf_groups(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular,
                     Float *pdf) {
    for (size_t k = 0; k < n; k += S::kWidth)
        eval_pdf_group<S>(q + k, f + k, f_specular + k, pdf + k);
}

}  // namespace bsdf_lanes
}  // namespace

#endif

}  // namespace microsculpt
