// cli/serve/frame_png.cpp — 8-bit PNG encoding with zlib (see frame_png.h).
#include "serve/frame_png.h"

#include <zlib.h>

#include <cmath>
#include <vector>

#include "util/error.h"

namespace microsculpt::serve {

namespace {

void put_u32(std::string *out, uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out->push_back(char((v >> s) & 0xff));
}

void put_chunk(std::string *out, const char *type, const std::string &data) {
    put_u32(out, uint32_t(data.size()));
    std::string body = std::string(type, 4) + data;
    out->append(body);
    put_u32(out,
            uint32_t(crc32(0, reinterpret_cast<const Bytef *>(body.data()), uInt(body.size()))));
}

/// PNG of 8-bit samples, `channels` 3 (RGB) or 4 (RGBA), rows top to bottom.
std::string encode_png(const std::vector<uint8_t> &pixels, int width, int height, int channels) {
    const size_t row = size_t(width) * size_t(channels);
    std::vector<uint8_t> raw;
    raw.reserve((row + 1) * size_t(height));
    for (int y = 0; y < height; ++y) {
        raw.push_back(0);  // filter: none
        raw.insert(raw.end(), pixels.begin() + long(y * row), pixels.begin() + long((y + 1) * row));
    }
    uLongf packed_size = compressBound(uLong(raw.size()));
    std::string packed(packed_size, '\0');
    if (compress2(reinterpret_cast<Bytef *>(&packed[0]), &packed_size, raw.data(),
                  uLong(raw.size()), 3) != Z_OK)
        throw Error("frame: PNG compression failed");
    packed.resize(packed_size);

    std::string out("\x89PNG\r\n\x1a\n", 8);
    std::string ihdr;
    put_u32(&ihdr, uint32_t(width));
    put_u32(&ihdr, uint32_t(height));
    ihdr += char(8);                      // bit depth
    ihdr += char(channels == 4 ? 6 : 2);  // colour type: RGBA or RGB
    ihdr += std::string("\0\0\0", 3);     // deflate, adaptive filters, no interlace
    put_chunk(&out, "IHDR", ihdr);
    put_chunk(&out, "IDAT", packed);
    put_chunk(&out, "IEND", "");
    return out;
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
