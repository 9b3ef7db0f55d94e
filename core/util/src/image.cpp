// core/util/src/image.cpp — the sRGB transfer function pair used by image I/O and textures.
// The curves are the exact piecewise definitions of IEC 61966-2-1 (a linear segment near
// black joined to a 2.4 power law), not the 2.2 gamma approximation; each is the other's
// inverse to float precision.
#include "util/image.h"

#include <cmath>

namespace microsculpt {

/// Decodes an sRGB-encoded value to linear: v/12.92 up to 0.04045, else
/// ((v + 0.055)/1.055)^2.4. Values outside [0,1] follow the same formula.
Float srgb_to_linear(Float v) {
    if (v <= 0.04045f) return v / 12.92f;
    return std::pow((v + 0.055f) / 1.055f, 2.4f);
}

/// Encodes a linear value with the sRGB curve: 12.92 v up to 0.0031308, else
/// 1.055 v^(1/2.4) − 0.055.
Float linear_to_srgb(Float v) {
    if (v <= 0.0031308f) return v * 12.92f;
    return 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

}  // namespace microsculpt
