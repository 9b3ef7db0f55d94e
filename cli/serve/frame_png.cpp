// cli/serve/frame_png.cpp — the editor's frames as 8-bit PNGs (see frame_png.h) through
// util/png.h.
#include "serve/frame_png.h"

#include <cmath>
#include <vector>

#include "util/error.h"
#include "util/png.h"

namespace microsculpt::serve {

namespace {

/// PNG of 8-bit samples, `channels` 3 (RGB) or 4 (RGBA), rows top to bottom: util/png.h,
/// untagged, filter 0 on every row and zlib level 3 (the editor encodes every pass).
std::string encode_png(const std::vector<uint8_t> &pixels, int width, int height, int channels) {
    PngEncodeOptions opts;
    opts.colour = PngColour::Untagged;
    opts.filter = PngFilter::None;
    opts.zlib_level = 3;
    const std::vector<unsigned char> bytes =
        microsculpt::encode_png(PngCodes{width, height, channels, 8, pixels.data()}, opts, "frame");
    return std::string(bytes.begin(), bytes.end());
}

/// write_ldr's rule for one value in [0, 1] display range.
uint8_t to_code(Float v) {
    if (v >= 1.f) return 255;
    if (v > 0.f) return uint8_t(v * 255.f + 0.5f);
    return 0;  // also NaN
}

}  // namespace

std::string to_display_png(const Image &rgb, Float exposure, const ViewTransform &view) {
    const int n = rgb.channels();
    const std::vector<Float> shown =
        to_display(rgb.data(), n, std::exp2(exposure), /*srgb=*/true, view, "frame");
    std::vector<uint8_t> px(size_t(rgb.width()) * size_t(rgb.height()) * 3);
    for (size_t p = 0; p < px.size() / 3; ++p)
        for (size_t c = 0; c < 3; ++c) px[3 * p + c] = to_code(shown[p * size_t(n) + c]);
    return encode_png(px, rgb.width(), rgb.height(), 3);
}

std::string overlay_png(const Image &rgba) {
    std::vector<uint8_t> px(size_t(rgba.width()) * size_t(rgba.height()) * 4);
    size_t k = 0;
    for (int y = 0; y < rgba.height(); ++y)
        for (int x = 0; x < rgba.width(); ++x) {
            const Float a = rgba.at(x, y, 3);
            for (int c = 0; c < 3; ++c) px[k++] = to_code(a > 0 ? rgba.at(x, y, c) / a : 0.f);
            px[k++] = to_code(a);
        }
    return encode_png(px, rgba.width(), rgba.height(), 4);
}

}  // namespace microsculpt::serve
