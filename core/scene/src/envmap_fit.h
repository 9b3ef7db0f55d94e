// core/scene/src/envmap_fit.h — the polynomial atan2 and acos of the environment's direction → uv
// mapping (core/scene/src/envmap.cpp), shared with its lane kernel
// (core/scene/src/envmap_lanes.h), which evaluates the same coefficients in the same order so
// that both give the same bits. Internal to the environment map: not a general math library.
#pragma once

#include <cmath>

#include "util/math.h"
#include "util/poly_fit.h"

namespace microsculpt::envmap_fit {

/// Coefficients of atan(t) ≈ t·P(t²) on [0, 1], highest power first: least squares on
/// Chebyshev nodes (this project's fit), within 2e-7 rad of std::atan.
inline constexpr Float kAtan[] = {
    -0.004073309246450663f, 0.021946610882878304f, -0.056063175201416016f, 0.09656256437301636f,
    -0.13915802538394928f,  0.19948509335517883f,  -0.3333010673522949f,   0.999999463558197f};
/// Coefficients of acos(a) ≈ sqrt(1 − a)·Q(a) on [0, 1], highest power first (as above),
/// within 3e-7 rad of std::acos.
inline constexpr Float kAcos[] = {
    -0.0014118539402261376f, 0.007149144541472197f, -0.01768672466278076f, 0.03125903755426407f,
    -0.05028845742344856f,   0.08899561315774918f,  -0.21459968388080597f, 1.5707963705062866f};

using poly_fit::horner;

/// atan2(y, x) within 2e-7 rad of std::atan2 (same quadrant and sign conventions), with
/// the octant reduction atan(t) = π/2 − atan(1/t). Cheaper than the library call that
/// every escaped ray and every environment sample made.
inline Float fast_atan2(Float y, Float x) {
    const Float ax = std::abs(x), ay = std::abs(y);
    const Float hi = std::max(ax, ay), lo = std::min(ax, ay);
    if (!(hi > 0) || !std::isfinite(hi)) return std::atan2(y, x);  // zeros, Inf, NaN
    const Float t = lo / hi;
    Float r = t * horner(t * t, kAtan);
    if (ay > ax) r = kPiOver2 - r;
    if (std::signbit(x)) r = kPi - r;
    return std::copysign(r, y);
}

/// acos(x) for x clamped to [−1, 1], within 3e-7 rad of std::acos; acos(−x) = π − acos(x).
inline Float fast_acos(Float x) {
    const Float a = std::min(std::abs(x), Float(1));
    const Float r = std::sqrt(1.f - a) * horner(a, kAcos);
    return x < 0 ? kPi - r : r;
}

}  // namespace microsculpt::envmap_fit
