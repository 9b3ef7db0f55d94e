// core/util/src/spherical_lanes.h — the arithmetic of util/sampling_spherical.h written once on the
// double lanes of util/simd.h (S = simd::Double1, Sse2dx2 or Avx2dx2): the unit vectors
// toward a triangle's vertices and its solid angle (prepare), and Arvo's uniform sample of
// that solid angle (sample). SphericalTriangle runs it on one double,
// sample_spherical_triangles() on 4 (SSE2) or 8 (AVX2) lanes, two registers of each. Every
// step is one IEEE operation or a select, in the same order in every instance, so the lanes
// give the scalar code's bits.
//
// Its atan2, sin and cos are the double-lane polynomials of util/poly_fit.h (atan2_upper,
// sincos_upto_turn), not libm calls, so that they run in lanes with the scalar code's bits.
//
// An AVX2 unit includes this header and instantiates the templates with simd::Avx2dx2 only
// (util/simd.h's rule for kernel headers).
#pragma once

#include "util/poly_fit.h"
#include "util/simd.h"

namespace microsculpt {
struct SphericalTriangleQuery;
struct SphericalTriangleSample;
}  // namespace microsculpt

namespace microsculpt::spherical_lanes {

template <typename S>
struct V3 {
    typename S::D x, y, z;
};

template <typename S>
inline V3<S> sub(const V3<S> &a, const V3<S> &b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename S>
inline V3<S> add(const V3<S> &a, const V3<S> &b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename S>
inline V3<S> scale(const V3<S> &a, typename S::D s) {
    return {a.x * s, a.y * s, a.z * s};
}
template <typename S>
inline typename S::D dot(const V3<S> &a, const V3<S> &b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename S>
inline V3<S> cross(const V3<S> &a, const V3<S> &b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename S>
inline V3<S> select(typename S::M m, const V3<S> &a, const V3<S> &b) {
    return {S::select(m, a.x, b.x), S::select(m, a.y, b.y), S::select(m, a.z, b.z)};
}
/// std::max(0, x): x where 0 < x, else 0 (NaN gives 0).
template <typename S>
inline typename S::D max_zero(typename S::D x) {
    return S::select(S::lt(S::splat(0.0), x), x, S::splat(0.0));
}
/// std::clamp(v, lo, hi): v < lo ? lo : (hi < v ? hi : v).
template <typename S>
inline typename S::D clamp(typename S::D v, double lo, double hi) {
    const typename S::D l = S::splat(lo), h = S::splat(hi);
    return S::select(S::lt(v, l), l, S::select(S::lt(h, v), h, v));
}

/// The unit direction from ref toward p, and whether they are apart.
template <typename S>
inline V3<S> unit_toward(const V3<S> &ref, const V3<S> &p, typename S::M *ok) {
    const V3<S> d = sub(p, ref);
    const typename S::D len = S::sqrt(dot(d, d));
    *ok = S::gt(len, S::splat(0.0));
    return scale(d, S::splat(1.0) / len);
}

/// The unit tangent at `from` (unit) of the great arc toward `to`; zero when degenerate.
template <typename S>
inline V3<S> arc_tangent(const V3<S> &from, const V3<S> &to) {
    const V3<S> t = sub(to, scale(from, dot(to, from)));
    const typename S::D len = S::sqrt(dot(t, t));
    const typename S::M pos = S::gt(len, S::splat(0.0));
    const V3<S> zero{S::splat(0.0), S::splat(0.0), S::splat(0.0)};
    return select(pos, scale(t, S::splat(1.0) / S::select(pos, len, S::splat(1.0))), zero);
}

/// Unit vectors a, b, c from ref toward p0, p1, p2 and the solid angle they span (0 where
/// ref is on a vertex, `ok` false there, or in the plane outside the triangle).
template <typename S>
inline typename S::D prepare(const V3<S> &ref, const V3<S> &p0, const V3<S> &p1, const V3<S> &p2,
                             V3<S> *a, V3<S> *b, V3<S> *c, typename S::M *ok) {
    using D = typename S::D;
    typename S::M ok0, ok1, ok2;
    *a = unit_toward(ref, p0, &ok0);
    *b = unit_toward(ref, p1, &ok1);
    *c = unit_toward(ref, p2, &ok2);
    *ok = S::mand(ok0, S::mand(ok1, ok2));
    // Van Oosterom & Strackee: tan(Ω/2) = |a·(b×c)| / (1 + a·b + b·c + c·a).
    const D num = S::abs(dot(*a, cross(*b, *c)));
    const D den = ((S::splat(1.0) + dot(*a, *b)) + dot(*b, *c)) + dot(*c, *a);
    const typename S::M flat = S::mand(S::eq(num, S::splat(0.0)), S::le(S::splat(0.0), den));
    const D area =
        S::select(flat, S::splat(0.0), S::splat(2.0) * poly_fit::atan2_upper<S>(num, den));
    return S::select(*ok, area, S::splat(0.0));
}

/// Arvo's sample of the spherical triangle a b c of solid angle `area` at (u0, u1): a unit
/// direction, `ok` false where area is not > 0 or the direction degenerates.
template <typename S>
inline V3<S> sample(const V3<S> &a, const V3<S> &b, const V3<S> &c, typename S::D area,
                    typename S::D u0, typename S::D u1, typename S::M *ok) {
    using D = typename S::D;
    using M = typename S::M;
    const D zero = S::splat(0.0), one = S::splat(1.0);
    M valid = S::gt(area, zero);
    // Interior angle α at a, between the arcs toward b and toward c: its sine and cosine
    // from the unit tangents (normalised, so rounding cannot leave the unit circle).
    const V3<S> tb = arc_tangent(a, b), tc = arc_tangent(a, c);
    const V3<S> n = cross(tb, tc);
    const D sa0 = S::sqrt(dot(n, n)), ca0 = dot(tb, tc);
    const D rr = S::sqrt(sa0 * sa0 + ca0 * ca0);
    const M rpos = S::gt(rr, zero);
    const D rs = S::select(rpos, rr, one);
    const D sin_alpha = S::select(rpos, sa0 / rs, zero), cos_alpha = S::select(rpos, ca0 / rs, one);

    // First dimension: the sub-triangle a b c' of area Ω' = u0 Ω, c' on the arc a → c;
    // s = sin(Ω' − α), t = cos(Ω' − α) by the angle-difference formulas.
    D sin_sub, cos_sub;
    poly_fit::sincos_upto_turn<S>(u0 * area, &sin_sub, &cos_sub);
    const D s = sin_sub * cos_alpha - cos_sub * sin_alpha;
    const D t = cos_sub * cos_alpha + sin_sub * sin_alpha;
    const D uu = t - cos_alpha, vv = s + sin_alpha * dot(a, b);
    const D den = (vv * s + uu * t) * sin_alpha;
    const M nz = S::neq(den, zero);
    D q = S::select(nz, ((vv * t - uu * s) * cos_alpha - vv) / S::select(nz, den, one), one);
    q = clamp<S>(q, -1.0, 1.0);
    const V3<S> c2 = add(scale(a, q), scale(tc, S::sqrt(max_zero<S>(one - q * q))));

    // Second dimension: uniform in the cosine of the arc from b toward c'.
    D zc = one - u1 * (one - dot(c2, b));
    zc = clamp<S>(zc, -1.0, 1.0);
    const V3<S> w =
        add(scale(b, zc), scale(arc_tangent(b, c2), S::sqrt(max_zero<S>(one - zc * zc))));
    const D len = S::sqrt(dot(w, w));
    const M lpos = S::gt(len, zero);
    valid = S::mand(valid, lpos);
    *ok = valid;
    return scale(w, one / S::select(lpos, len, one));
}

/// The batch's rows in and out of lanes (sampling_spherical.cpp, scalar code): gather()
/// writes requests q[0..width) as 14 rows of `lanes` doubles (ref, p0, p1, p2 by coordinate,
/// then u), the lanes past `width` repeating the last request; scatter() reads 4 such rows
/// (the direction by coordinate, then the solid angle) and the direction mask's bits into
/// out[0..width).
void gather(const SphericalTriangleQuery *q, int width, int lanes, double *rows);
void scatter(const double *rows, int direction_bits, int width, int lanes,
             SphericalTriangleSample *out);

/// Requests q[0..width) into out[0..width), width ≤ S::kWidth: one group of the batch.
template <typename S>
void sample_group(const SphericalTriangleQuery *q, int width, SphericalTriangleSample *out) {
    constexpr int W = S::kWidth;
    alignas(32) double in[14][W];
    gather(q, width, W, &in[0][0]);
    auto point = [&](int k) {
        return V3<S>{S::load(in[3 * k]), S::load(in[3 * k + 1]), S::load(in[3 * k + 2])};
    };
    V3<S> a, b, c;
    typename S::M ok_tri, ok_dir;
    const typename S::D area =
        prepare<S>(point(0), point(1), point(2), point(3), &a, &b, &c, &ok_tri);
    const V3<S> w = sample<S>(a, b, c, area, S::load(in[12]), S::load(in[13]), &ok_dir);
    alignas(32) double res[4][W];
    S::store(res[0], w.x);
    S::store(res[1], w.y);
    S::store(res[2], w.z);
    S::store(res[3], area);
    scatter(&res[0][0], S::bits(ok_dir), width, W, out);
}

}  // namespace microsculpt::spherical_lanes
