// util/poly_fit_lanes.h — the float sine and cosine of util/poly_fit.h (sincos_eighth,
// sincos_turn) on the float lanes of util/simd.h, for the BSDF's batch sample
// (core/render/src/bsdf_lanes.h) and the environment's batch light sample
// (core/scene/src/envmap_lanes.h). Each lane performs the scalar function's operations in
// the same order, so a lane gives the scalar bits.
//
// Like the kernel headers that include it, its templates have internal linkage (an unnamed
// namespace): an SSE2 unit and an AVX2 unit each compile their own copy for their own
// instruction set (util/simd.h).
#pragma once

#include "util/poly_fit.h"
#include "util/simd.h"

#if defined(__SSE2__)

namespace microsculpt {
namespace {
namespace poly_fit_lanes {

/// poly_fit::sincos_eighth in lanes (|x| ≤ π/4).
template <typename S>
inline void sincos_eighth(typename S::F x, typename S::F *s, typename S::F *c) {
    const typename S::F x2 = x * x;
    *s = x + x * x2 * poly_fit::horner(x2, poly_fit::kSin, S::splat);
    *c = S::splat(1.f) + x2 * poly_fit::horner(x2, poly_fit::kCos, S::splat);
}

/// poly_fit::sincos_turn in lanes: sin and cos of 2πu for u ∈ [0, 1].
template <typename S>
inline void sincos_turn(typename S::F u, typename S::F *s, typename S::F *c) {
    using namespace simd;
    using F = typename S::F;
    using I = typename S::I;
    const F t = S::splat(4.f) * u;
    const I q = vtrunc_int(t + S::splat(0.5f));
    const F x = (t - vto_float(q)) * S::splat(kPiOver2);
    F s0, c0;
    sincos_eighth<S>(x, &s0, &c0);
    const I one = S::isplat(1), two = S::isplat(2);
    const F swap = vas_float(veq(vand(q, one), one));
    const F cs = vselect(swap, s0, c0), sn = vselect(swap, c0, s0);
    // Quadrant k = q & 3: cos negated for k ∈ {1, 2} ((k + 1) & 2), sin for k ∈ {2, 3}.
    const F neg_c = vas_float(veq(vand(vadd(q, one), two), two));
    const F neg_s = vas_float(veq(vand(q, two), two));
    *c = vselect(neg_c, vnegate<S>(cs), cs);
    *s = vselect(neg_s, vnegate<S>(sn), sn);
}

}  // namespace poly_fit_lanes
}  // namespace
}  // namespace microsculpt

#endif
