// util/poly_fit.h — polynomial evaluation shared by scalar code and its SIMD batch forms,
// and the sine/cosine of the sampling warps.
//
// The batch forms (core/scene/src/envmap_lanes.h, core/render/src/bsdf_lanes.h) evaluate the
// same coefficients in the same order as the scalar functions here, so both give the same bits;
// that is why these are polynomials and not libm calls.
//   sincos_eighth(x)   sin and cos of x ∈ [−π/4, π/4] (Taylor polynomials of degree 9 and
//                      10: truncation below 2e-9, the rest is float rounding)
//   sincos_turn(u)     sin and cos of 2πu for u ∈ [0, 1]: the quadrant is split off
//                      exactly (4u − round(4u) is exact in floats), the remainder goes to
//                      sincos_eighth, the quadrant swaps and negates the pair.
// In double precision, written on the double lanes of util/simd.h (S = simd::Double1,
// Sse2d, Avx2d) for the spherical-triangle kernel (core/util/src/spherical_lanes.h):
//   atan2_upper<S>(y, x)      atan2 for y ≥ 0: the octant reduced to a ratio r ∈ [0, 1],
//                             r > tan(π/8) mapped to (r − 1)/(r + 1) with π/4 added back,
//                             then atan t = t + t z P(z), z = t², P of degree 10: a Chebyshev
//                             fit (mpmath chebyfit, 40 digits) of (atan(√z)/√z − 1)/z on
//                             [0, tan²(π/8)]. Worst absolute error of atan t in double:
//                             5.6e-17 over 2·10⁵ points of [−tan(π/8), 0].
//   sincos_upto_turn<S>(x)    sin and cos of x ∈ [0, 2π + ε]: k = the integer nearest to
//                             x·2/π (adding and removing 2^52 rounds to nearest), r = x − kπ/2
//                             with π/2 in two parts (the first of 32 significant bits, so k
//                             times it is exact), Taylor polynomials on |r| ≤ π/4 to r^15
//                             (sin) and r^16 (cos), truncation below 5e-17; the quadrant
//                             k mod 4 swaps and negates them.
#pragma once

#include <cstddef>

#include "util/math.h"

namespace microsculpt::poly_fit {

/// c[0]·x^(N−1) + c[1]·x^(N−2) + … + c[N−1] by Horner's rule (T: a float, a double or a
/// vector of them, C the coefficients' type; `p * x + c` in that order for all).
template <typename T, typename C, size_t N, typename Splat>
inline T horner(T x, const C (&c)[N], Splat splat) {
    T p = splat(c[0]);
    for (size_t k = 1; k < N; ++k) p = p * x + splat(c[k]);
    return p;
}

template <size_t N>
inline Float horner(Float x, const Float (&c)[N]) {
    return horner(x, c, [](Float v) { return v; });
}

/// sin(x) = x + x³·S(x²), cos(x) = 1 + x²·C(x²): Taylor coefficients, highest power first.
inline constexpr Float kSin[] = {2.7557319e-6f, -1.9841270e-4f, 8.3333333e-3f, -1.6666667e-1f};
inline constexpr Float kCos[] = {-2.7557319e-7f, 2.4801587e-5f, -1.3888889e-3f, 4.1666667e-2f,
                                 -0.5f};

/// sin and cos of x for |x| ≤ π/4.
inline void sincos_eighth(Float x, Float *s, Float *c) {
    const Float x2 = x * x;
    *s = x + x * x2 * horner(x2, kSin);
    *c = 1.f + x2 * horner(x2, kCos);
}

/// sin and cos of 2πu for u ∈ [0, 1].
inline void sincos_turn(Float u, Float *s, Float *c) {
    const Float t = 4.f * u;
    const int q = int(t + 0.5f);  // round(4u) ∈ {0, …, 4}: t ≥ 0, so truncation is floor
    const Float x = (t - Float(q)) * kPiOver2;
    Float s0, c0;
    sincos_eighth(x, &s0, &c0);
    // angle = q·π/2 + x: quadrant 1 (cos, sin) = (−sin x, cos x), 2 = (−cos x, −sin x),
    // 3 = (sin x, −cos x).
    const bool swap = (q & 1) != 0;
    const Float cs = swap ? s0 : c0, sn = swap ? c0 : s0;
    const int k = q & 3;
    *c = (k == 1 || k == 2) ? -cs : cs;
    *s = (k >= 2) ? -sn : sn;
}

/// atan2(y, x) for y ≥ 0 (in [0, π]); 0 where y and x are both 0.
template <typename S>
inline typename S::D atan2_upper(typename S::D y, typename S::D x) {
    using D = typename S::D;
    // (atan(√z)/√z − 1)/z on [0, tan²(π/8)], highest power first (see the header).
    static constexpr double kP[11] = {
        -0.01917688711906226, 0.03923165829558719, -0.0508544973794026,  0.0585814891280221,
        -0.06664511447381948, 0.07692183190826087, -0.09090904578123903, 0.11111111015256361,
        -0.14285714284666542, 0.1999999999999552,  -0.3333333333333333};
    const D ax = S::abs(x);
    const typename S::M steep = S::gt(y, ax);  // beyond the diagonal: atan = π/2 − atan(ax/y)
    D hi = S::select(steep, y, ax);
    const D lo = S::select(steep, ax, y);
    hi = S::select(S::eq(hi, S::splat(0.0)), S::splat(1.0), hi);
    const D r = lo / hi;
    const typename S::M big = S::gt(r, S::splat(0.41421356237309503));  // tan(π/8)
    const D t = S::select(big, (r - S::splat(1.0)) / (r + S::splat(1.0)), r);
    const D z = t * t;
    const D p = horner(z, kP, S::splat);
    D a = S::select(big, S::splat(0.7853981633974483), S::splat(0.0)) + (t + t * (z * p));
    a = S::select(steep, S::splat(1.5707963267948966) - a, a);
    return S::select(S::lt(x, S::splat(0.0)), S::splat(3.141592653589793) - a, a);
}

/// sin and cos of x ∈ [0, 2π + ε] (see the header).
template <typename S>
inline void sincos_upto_turn(typename S::D x, typename S::D *sin_x, typename S::D *cos_x) {
    using D = typename S::D;
    const D two52 = S::splat(0x1p52);
    const D k = (x * S::splat(0.6366197723675814) + two52) - two52;  // nearest integer
    const D r = (x - k * S::splat(1.5707963267341256)) - k * S::splat(6.077100506506192e-11);
    const D z = r * r;
    // Taylor: sin r = r + r z (−1/3! + z/5! − …), cos r = 1 − z/2 + z² (1/4! − z/6! + …).
    static constexpr double kSinD[] = {
        -1.0 / 1307674368000.0, 1.0 / 6227020800.0, -1.0 / 39916800.0, 1.0 / 362880.0,
        -1.0 / 5040.0,          1.0 / 120.0,        -1.0 / 6.0};
    static constexpr double kCosD[] = {
        1.0 / 20922789888000.0, -1.0 / 87178291200.0, 1.0 / 479001600.0, -1.0 / 3628800.0,
        1.0 / 40320.0,          -1.0 / 720.0,         1.0 / 24.0};
    const D ps = horner(z, kSinD, S::splat), pc = horner(z, kCosD, S::splat);
    const D s = r + r * (z * ps);
    const D c = (S::splat(1.0) - S::splat(0.5) * z) + (z * z) * pc;
    // The quadrant k mod 4 (k is 0 … 4 for x in range).
    const typename S::M k1 = S::eq(k, S::splat(1.0)), k2 = S::eq(k, S::splat(2.0)),
                        k3 = S::eq(k, S::splat(3.0));
    const typename S::M odd = S::mor(k1, k3);
    const D sv = S::select(odd, c, s), cv = S::select(odd, s, c);
    *sin_x = S::select(S::mor(k2, k3), S::neg(sv), sv);
    *cos_x = S::select(S::mor(k1, k2), S::neg(cv), cv);
}

}  // namespace microsculpt::poly_fit
