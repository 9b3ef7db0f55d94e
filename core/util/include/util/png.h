// util/png.h — PNG encoding of integer codes in memory, with zlib (no image library).
//
// The one PNG encoder of the project: util/image_io.h write_ldr/encode_ldr and the editor's
// frames (cli/serve/frame_png.cpp) both end here. The caller has quantised already: codes
// are 8-bit (uint8_t) or 16-bit (uint16_t, host order; written big-endian), interleaved,
// top row first, 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA) channels; alpha is
// straight. One IDAT stream, no interlace.
//  - PngColour::Srgb writes gAMA 1/2.2, sRGB (absolute colorimetric) and cHRM (BT.709),
//    PngColour::Linear writes gAMA 1.0 — the chunks OpenImageIO wrote before this encoder
//    existed, so viewers show the same picture; PngColour::Untagged writes none.
//  - PngFilter::Adaptive picks, per row, the filter (None, Sub, Up, Average, Paeth) whose
//    bytes have the smallest sum of absolute signed values (libpng's heuristic);
//    PngFilter::None is filter 0 on every row (fastest).
// The decoded pixels are exactly the codes given; the bytes are this encoder's own.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace microsculpt {

enum class PngColour { Srgb, Linear, Untagged };
enum class PngFilter { Adaptive, None };

struct PngCodes {
    int width = 0, height = 0, channels = 0;  ///< channels 1..4
    int bits = 8;                             ///< 8 or 16
    const void *pixels = nullptr;             ///< uint8_t (8) or uint16_t (16) codes
};

struct PngEncodeOptions {
    PngColour colour = PngColour::Srgb;
    PngFilter filter = PngFilter::Adaptive;
    int zlib_level = 6;  ///< 0..9
};

/// The PNG file of `codes`. Throws Error("<name>: ...") on a bad request (size, channels,
/// bits) or a zlib failure.
std::vector<unsigned char> encode_png(const PngCodes &codes, const PngEncodeOptions &opts,
                                      const std::string &name);

}  // namespace microsculpt
