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
#pragma once

#include <cstddef>

#include "util/math.h"

namespace microsculpt::poly_fit {

/// c[0]·x^(N−1) + c[1]·x^(N−2) + … + c[N−1] by Horner's rule (T: a float or a vector of
/// floats; `p * x + c` in that order for both).
template <typename T, size_t N, typename Splat>
inline T horner(T x, const Float (&c)[N], Splat splat) {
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

}  // namespace microsculpt::poly_fit
