// core/render/src/bsdf_batch.cpp — sample_bsdfs and eval_pdf_bsdfs of render/bsdf.h: BSDF::sample
// and BSDF::eval_pdf over arrays of queries, four at a time in SSE2 lanes. Each lane computes
// exactly what the scalar path computes (core/render/src/bsdf.cpp, core/render/src/microfacet.cpp,
// core/util/src/sampling.cpp: world → local, the lobe probability, the visible-normal and the
// cosine-hemisphere samples with the polynomial sine/cosine of util/poly_fit.h, f and the mixture
// pdf, local → world), operation for operation and in the same order, so the results are the same
// bits. Branches become lane selects: both lobes are sampled and the one the scalar code would take
// is kept, every early return of the scalar code is a lane of the `ok` mask. std::min/max/clamp are
// mirrored by the operand order of minps/maxps or by explicit selects where NaN or signed zeros
// would tell them apart. The last n mod 4 queries, and every query on targets without SSE2, take
// the scalar calls themselves.
#include "render/bsdf.h"

#include <limits>

#include "util/poly_fit.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace microsculpt {

#if defined(__SSE2__)

namespace {

using F4 = __m128;

inline F4 splat(Float v) { return _mm_set1_ps(v); }
inline F4 select(F4 mask, F4 a, F4 b) {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}
/// The AND of masks (or of a mask and a value: the value where the mask is set, else +0).
inline F4 band(F4 a) { return a; }
template <typename... Rest>
inline F4 band(F4 a, F4 b, Rest... rest) {
    return band(_mm_and_ps(a, b), rest...);
}
inline F4 negate(F4 x) { return _mm_xor_ps(x, splat(-0.f)); }
inline F4 abs4(F4 x) { return _mm_andnot_ps(splat(-0.f), x); }
inline F4 finite4(F4 x) {
    return _mm_cmplt_ps(abs4(x), splat(std::numeric_limits<Float>::infinity()));
}
/// std::max(x, 0) (x unless x < 0, so −0 and NaN pass through as in the scalar code).
inline F4 max_zero(F4 x) { return _mm_max_ps(_mm_setzero_ps(), x); }
/// safe_sqrt of util/math.h.
inline F4 safe_sqrt4(F4 x) { return _mm_sqrt_ps(max_zero(x)); }
/// std::clamp(v, lo, hi): (v < lo) ? lo : (hi < v) ? hi : v.
inline F4 clamp4(F4 v, Float lo, Float hi) {
    const F4 l = splat(lo), h = splat(hi);
    return select(_mm_cmplt_ps(v, l), l, select(_mm_cmplt_ps(h, v), h, v));
}

struct V3 {
    F4 x, y, z;
};
inline V3 operator+(const V3 &a, const V3 &b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator*(F4 s, const V3 &v) { return {s * v.x, s * v.y, s * v.z}; }
inline F4 dot(const V3 &a, const V3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 select(F4 mask, const V3 &a, const V3 &b) {
    return {select(mask, a.x, b.x), select(mask, a.y, b.y), select(mask, a.z, b.z)};
}
inline F4 finite4(const V3 &v) { return band(finite4(v.x), finite4(v.y), finite4(v.z)); }
/// upper() of core/render/src/bsdf.cpp: z > 0 and finite.
inline F4 upper4(const V3 &w) { return band(_mm_cmpgt_ps(w.z, _mm_setzero_ps()), finite4(w)); }
/// glm::normalize: v · (1 / sqrt(v·v)).
inline V3 normalize(const V3 &v) {
    const F4 inv = splat(1.f) / _mm_sqrt_ps(dot(v, v));
    return {v.x * inv, v.y * inv, v.z * inv};
}
/// finite_or_black of core/render/src/bsdf.cpp.
inline V3 finite_or_black(const V3 &c) {
    const F4 ok = finite4(c);
    return {band(ok, c.x), band(ok, c.y), band(ok, c.z)};
}
inline F4 luminance4(const V3 &c) {
    return splat(0.2126f) * c.x + splat(0.7152f) * c.y + splat(0.0722f) * c.z;
}

/// The (m²)² m factor of fresnel_schlick (render/microfacet.h) for cosine c.
inline F4 schlick_weight(F4 c) {
    const F4 m = clamp4(splat(1.f) - c, 0.f, 1.f);
    const F4 m2 = m * m;
    return m2 * m2 * m;
}
inline V3 fresnel_schlick4(const V3 &f0, F4 w) {
    const F4 one = splat(1.f);
    return {f0.x + (one - f0.x) * w, f0.y + (one - f0.y) * w, f0.z + (one - f0.z) * w};
}
/// lerp(t, (a, a, a), b) of util/math.h.
inline V3 lerp_grey(F4 t, F4 a, const V3 &b) {
    const F4 s = (splat(1.f) - t) * a;
    return {s + t * b.x, s + t * b.y, s + t * b.z};
}

/// poly_fit::sincos_eighth in lanes.
inline void sincos_eighth4(F4 x, F4 *s, F4 *c) {
    const F4 x2 = x * x;
    *s = x + x * x2 * poly_fit::horner(x2, poly_fit::kSin, splat);
    *c = splat(1.f) + x2 * poly_fit::horner(x2, poly_fit::kCos, splat);
}

/// poly_fit::sincos_turn in lanes (u ∈ [0, 1]).
inline void sincos_turn4(F4 u, F4 *s, F4 *c) {
    const F4 t = splat(4.f) * u;
    const __m128i q = _mm_cvttps_epi32(t + splat(0.5f));
    const F4 x = (t - _mm_cvtepi32_ps(q)) * splat(kPiOver2);
    F4 s0, c0;
    sincos_eighth4(x, &s0, &c0);
    const __m128i one = _mm_set1_epi32(1), two = _mm_set1_epi32(2);
    const F4 swap = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(q, one), one));
    const F4 cs = select(swap, s0, c0), sn = select(swap, c0, s0);
    // Quadrant k = q & 3: cos negated for k ∈ {1, 2} ((k + 1) & 2), sin for k ∈ {2, 3}.
    const F4 neg_c =
        _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_add_epi32(q, one), two), two));
    const F4 neg_s = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(q, two), two));
    *c = select(neg_c, negate(cs), cs);
    *s = select(neg_s, negate(sn), sn);
}

/// The parameters of four BSDFs, one per lane.
struct Lanes {
    V3 fx, fy, fz;  ///< shading frame
    V3 base;
    F4 metallic, specular_weight, ax, ay;
};

/// GltfBxDF::spec_probability.
F4 spec_probability4(const Lanes &b, const V3 &wo) {
    const F4 c = clamp4(wo.z, 0.f, 1.f);
    const F4 w = schlick_weight(c);
    const F4 fd = b.specular_weight * (splat(0.04f) + splat(1.f - 0.04f) * w);
    const F4 ws = luminance4(lerp_grey(b.metallic, fd, fresnel_schlick4(b.base, w)));
    const F4 wd = (splat(1.f) - b.metallic) * luminance4(b.base) * (splat(1.f) - fd);
    F4 p = clamp4(ws / (ws + wd), 0.05f, 0.95f);
    p = select(_mm_cmpgt_ps(ws, _mm_setzero_ps()), p, _mm_setzero_ps());
    return select(_mm_cmpgt_ps(wd, _mm_setzero_ps()), p, splat(1.f));
}

/// GGX::sample_visible (wo in the upper hemisphere; the mirror of lower ones is kept).
V3 sample_visible4(const Lanes &b, const V3 &w, F4 ux, F4 uy) {
    const F4 lower = _mm_cmplt_ps(w.z, _mm_setzero_ps());
    const V3 wu = select(lower, V3{negate(w.x), negate(w.y), negate(w.z)}, w);
    V3 wh{b.ax * wu.x, b.ay * wu.y, wu.z};
    const F4 wh_len = _mm_sqrt_ps(dot(wh, wh));
    const F4 defined = _mm_cmpgt_ps(wh_len, _mm_setzero_ps());  // false: return +z
    wh = {wh.x / wh_len, wh.y / wh_len, wh.z / wh_len};

    const F4 len2 = wh.x * wh.x + wh.y * wh.y;
    const F4 len = _mm_sqrt_ps(len2);
    const F4 has_t1 = _mm_cmpgt_ps(len2, _mm_setzero_ps());
    const F4 zero = _mm_setzero_ps();
    const V3 t1 =
        select(has_t1, V3{negate(wh.y) / len, wh.x / len, zero / len}, V3{splat(1.f), zero, zero});
    const V3 t2{wh.y * t1.z - t1.y * wh.z, wh.z * t1.x - t1.z * wh.x, wh.x * t1.y - t1.x * wh.y};

    const F4 r = _mm_sqrt_ps(ux);
    F4 sin_phi, cos_phi;
    sincos_turn4(uy, &sin_phi, &cos_phi);
    const F4 p1 = r * cos_phi;
    F4 p2 = r * sin_phi;
    const F4 s = splat(0.5f) * (splat(1.f) + wh.z);
    p2 = (splat(1.f) - s) * safe_sqrt4(splat(1.f) - p1 * p1) + s * p2;
    const F4 p3 = safe_sqrt4(splat(1.f) - p1 * p1 - p2 * p2);
    const V3 nh = p1 * t1 + p2 * t2 + p3 * wh;
    const V3 wm = normalize(V3{b.ax * nh.x, b.ay * nh.y, _mm_max_ps(nh.z, splat(1e-6f))});
    return select(defined, wm, V3{zero, zero, splat(1.f)});
}

/// sample_cosine_hemisphere (concentric disk, then lifted).
V3 sample_cosine4(F4 ux, F4 uy) {
    const F4 one = splat(1.f), zero = _mm_setzero_ps();
    const F4 ox = splat(2.f) * ux - one, oy = splat(2.f) * uy - one;
    const F4 centre = band(_mm_cmpeq_ps(ox, zero), _mm_cmpeq_ps(oy, zero));
    const F4 first = _mm_cmpgt_ps(abs4(ox), abs4(oy));
    const F4 r = select(first, ox, oy);
    const F4 angle = splat(kPiOver4) * (select(first, oy, ox) / select(first, ox, oy));
    F4 s, c;
    sincos_eighth4(angle, &s, &c);
    const F4 dx = _mm_andnot_ps(centre, select(first, r * c, r * s));
    const F4 dy = _mm_andnot_ps(centre, select(first, r * s, r * c));
    return {dx, dy, safe_sqrt4(one - dx * dx - dy * dy)};
}

/// eval_lobes of core/render/src/bsdf.cpp with the mixture pdf for p_spec: lobes and pdf are zero
/// in the lanes where its early return (wo or wi not upper) is taken.
void eval_lobes4(const Lanes &b, const V3 &wo, const V3 &wi, F4 p_spec, V3 *specular, V3 *diffuse,
                 F4 *pdf) {
    const F4 zero = _mm_setzero_ps(), one = splat(1.f);
    const F4 valid = band(upper4(wo), upper4(wi));
    // Half vector.
    const V3 h = wo + wi;
    const F4 len2 = dot(h, h);
    const F4 has_h = _mm_cmpgt_ps(len2, splat(1e-12f));
    const F4 len = _mm_sqrt_ps(len2);
    const V3 wm{h.x / len, h.y / len, h.z / len};
    const F4 cos_half = _mm_min_ps(splat(0.5f) * len, one);
    // D(wm).
    const F4 ex = wm.x / b.ax, ey = wm.y / b.ay;
    const F4 e = ex * ex + ey * ey + wm.z * wm.z;
    F4 dm = one / (splat(kPi) * b.ax * b.ay * (e * e));
    dm = band(_mm_cmpgt_ps(wm.z, zero), finite4(dm), dm);
    dm = band(has_h, dm);
    // Mixture pdf (mixture_pdf, GGX::d_visible with wo upper).
    const F4 cos_wm = dot(wo, wm);
    const F4 so =
        _mm_sqrt_ps(wo.z * wo.z + (b.ax * wo.x) * (b.ax * wo.x) + (b.ay * wo.y) * (b.ay * wo.y));
    const F4 vis_denom = wo.z + so;
    F4 dvis = splat(2.f) / vis_denom * cos_wm * dm;
    dvis = band(_mm_cmpgt_ps(cos_wm, zero), _mm_cmpneq_ps(dm, zero), _mm_cmpgt_ps(vis_denom, zero),
                finite4(dvis), dvis);
    const F4 use_spec = band(_mm_cmpgt_ps(p_spec, zero), has_h, _mm_cmpgt_ps(cos_half, zero));
    const F4 pdf_spec = band(use_spec, dvis / (splat(4.f) * cos_half));
    const F4 pdf_diffuse = band(_mm_cmplt_ps(p_spec, one), wi.z * splat(kInvPi));
    F4 value = p_spec * pdf_spec + (one - p_spec) * pdf_diffuse;
    *pdf = band(valid, finite4(value), value);
    // The specular term (ggx_specular) and the two lobes.
    const F4 si =
        _mm_sqrt_ps(wi.z * wi.z + (b.ax * wi.x) * (b.ax * wi.x) + (b.ay * wi.y) * (b.ay * wi.y));
    const F4 denom = splat(2.f) * (wi.z * so + wo.z * si);
    F4 spec = dm / denom;
    spec = band(_mm_cmpgt_ps(denom, zero), finite4(spec), spec);
    const F4 w = schlick_weight(cos_half);
    const F4 fd = b.specular_weight * (splat(0.04f) + splat(1.f - 0.04f) * w);
    const V3 fresnel = lerp_grey(b.metallic, fd, fresnel_schlick4(b.base, w));
    const F4 keep = band(valid, has_h);
    const V3 s = finite_or_black(spec * fresnel);
    const V3 d = finite_or_black((one - b.metallic) * (one - fd) * splat(kInvPi) * b.base);
    *specular = {band(keep, s.x), band(keep, s.y), band(keep, s.z)};
    *diffuse = {band(keep, d.x), band(keep, d.y), band(keep, d.z)};
}

/// One field of four queries as lanes.
template <typename Query, typename Field>
inline F4 load(const Query *q, Field field) {
    return _mm_setr_ps(field(q[0]), field(q[1]), field(q[2]), field(q[3]));
}

#define MS_LANE(expr) load(q, [](const auto &e) -> Float { return expr; })

inline const BSDF &bsdf_of(const BSDFSampleQuery &q) { return q.bsdf; }
inline const BSDF &bsdf_of(const BSDFEvalQuery &q) { return *q.bsdf; }

/// The BSDF parameters of four queries.
template <typename Query>
Lanes load_bsdfs(const Query *q) {
    Lanes b;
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
inline V3 to_local(const Lanes &b, const V3 &w) {
    return {dot(w, b.fx), dot(w, b.fy), dot(w, b.fz)};
}

/// Four queries q[0..3] into out[0..3].
void sample4(const BSDFSampleQuery *q, std::optional<BSDFSample> *out) {
    const Lanes b = load_bsdfs(q);
    const V3 wo_world{MS_LANE(e.wo.x), MS_LANE(e.wo.y), MS_LANE(e.wo.z)};
    const F4 u_lobe = MS_LANE(e.u_lobe), ux = MS_LANE(e.u.x), uy = MS_LANE(e.u.y);

    // World → local (Frame::to_local), then GltfBxDF::sample.
    const V3 wo = to_local(b, wo_world);
    F4 ok = upper4(wo);
    const F4 p = spec_probability4(b, wo);
    const F4 glossy = _mm_cmplt_ps(u_lobe, p);
    const V3 wm = sample_visible4(b, wo, ux, uy);
    const F4 k = splat(2.f) * dot(wo, wm);
    const V3 reflected{negate(wo.x) + k * wm.x, negate(wo.y) + k * wm.y, negate(wo.z) + k * wm.z};
    V3 wi = select(glossy, reflected, sample_cosine4(ux, uy));
    ok = band(ok, upper4(wi));
    wi = normalize(wi);
    V3 specular, diffuse;
    F4 pdf;
    eval_lobes4(b, wo, wi, p, &specular, &diffuse, &pdf);
    ok = band(ok, _mm_cmpgt_ps(pdf, _mm_setzero_ps()), finite4(pdf));
    const V3 f = finite_or_black(specular + diffuse);
    // Local → world (Frame::to_world) and BSDF::sample's final checks.
    const V3 wi_world = wi.x * b.fx + wi.y * b.fy + wi.z * b.fz;
    ok = band(ok, finite4(wi_world), finite4(f), finite4(specular));

    alignas(16) Float v[13][4];
    const F4 parts[13] = {wi_world.x, wi_world.y, wi_world.z,      f.x,        f.y,
                          f.z,        specular.x, specular.y,      specular.z, pdf,
                          ok,         glossy,     _mm_setzero_ps()};
    for (int j = 0; j < 13; ++j) _mm_store_ps(v[j], parts[j]);
    const int ok_bits = _mm_movemask_ps(ok), glossy_bits = _mm_movemask_ps(glossy);
    for (int l = 0; l < 4; ++l) {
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

/// Four queries q[0..3] into f, f_specular, pdf [0..3] (BSDF::eval_pdf, then
/// GltfBxDF::eval_pdf: the lobes with the mixture pdf for spec_probability(wo)).
void eval_pdf4(const BSDFEvalQuery *q, Color3f *f, Color3f *f_specular, Float *pdf) {
    const Lanes b = load_bsdfs(q);
    const V3 wo = to_local(b, V3{MS_LANE(e.wo.x), MS_LANE(e.wo.y), MS_LANE(e.wo.z)});
    const V3 wi = to_local(b, V3{MS_LANE(e.wi.x), MS_LANE(e.wi.y), MS_LANE(e.wi.z)});
    V3 specular, diffuse;
    F4 p;
    // Where wo or wi is not upper, eval_lobes4's lobes and pdf are zero already: the
    // values BSDF::eval_pdf returns there.
    eval_lobes4(b, wo, wi, spec_probability4(b, wo), &specular, &diffuse, &p);
    const V3 sum = finite_or_black(specular + diffuse);
    alignas(16) Float v[7][4];
    const F4 parts[7] = {sum.x, sum.y, sum.z, specular.x, specular.y, specular.z, p};
    for (int j = 0; j < 7; ++j) _mm_store_ps(v[j], parts[j]);
    for (int l = 0; l < 4; ++l) {
        f[l] = Color3f(v[0][l], v[1][l], v[2][l]);
        f_specular[l] = Color3f(v[3][l], v[4][l], v[5][l]);
        pdf[l] = v[6][l];
    }
}

#undef MS_LANE

}  // namespace

void sample_bsdfs(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out) {
    size_t k = 0;
    for (; k + 4 <= n; k += 4) sample4(q + k, out + k);
    for (; k < n; ++k) out[k] = q[k].bsdf.sample(q[k].wo, q[k].u_lobe, q[k].u);
}

void eval_pdf_bsdfs(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular, Float *pdf) {
    size_t k = 0;
    for (; k + 4 <= n; k += 4) eval_pdf4(q + k, f + k, f_specular + k, pdf + k);
    for (; k < n; ++k) f[k] = q[k].bsdf->eval_pdf(q[k].wo, q[k].wi, &f_specular[k], &pdf[k]);
}

#else

void sample_bsdfs(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out) {
    for (size_t k = 0; k < n; ++k) out[k] = q[k].bsdf.sample(q[k].wo, q[k].u_lobe, q[k].u);
}

void eval_pdf_bsdfs(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular, Float *pdf) {
    for (size_t k = 0; k < n; ++k)
        f[k] = q[k].bsdf->eval_pdf(q[k].wo, q[k].wi, &f_specular[k], &pdf[k]);
}

#endif

}  // namespace microsculpt
