// tests/core/png_bytes.h — hand-built PNG bytes for the image tests: chunks with zlib's
// crc32, IHDR fields, raw (filter 0) scanlines, plain or Adam7. Independent of the product's
// PNG encoder (util/png.h), so tests can use them as the oracle's input.
#pragma once

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <string>

namespace microsculpt::test_png {

inline std::string be32_bytes(uint32_t v) {
    return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

inline std::string png_chunk(const std::string &type, const std::string &data) {
    const std::string body = type + data;
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef *>(body.data()),
                            uInt(body.size()));
    return be32_bytes(uint32_t(data.size())) + body + be32_bytes(uint32_t(crc));
}

inline std::string zlib_compress(const std::string &raw) {
    uLongf size = compressBound(uLong(raw.size()));
    std::string out(size, '\0');
    EXPECT_EQ(compress(reinterpret_cast<Bytef *>(&out[0]), &size,
                       reinterpret_cast<const Bytef *>(raw.data()), uLong(raw.size())),
              Z_OK);
    out.resize(size);
    return out;
}

inline std::string ihdr_bytes(uint32_t w, uint32_t h, int depth, int colour, int interlace,
                              int compression = 0, int filter = 0) {
    return be32_bytes(w) + be32_bytes(h) +
           std::string{char(depth), char(colour), char(compression), char(filter), char(interlace)};
}

/// A whole PNG: signature, IHDR, PLTE when given, one IDAT of `idat` bytes, IEND.
inline std::string png_file(const std::string &ihdr, const std::string &idat,
                            const std::string &plte = "") {
    std::string s = "\x89PNG\r\n\x1a\n" + png_chunk("IHDR", ihdr);
    if (!plte.empty()) s += png_chunk("PLTE", plte);
    return s + png_chunk("IDAT", idat) + png_chunk("IEND", "");
}

/// Raw (filter type 0) image data of a w×h image of 8- or 16-bit samples, `code(x, y, c)`
/// each, non-interlaced or Adam7.
template <class Code>
inline std::string png_raw(int w, int h, int channels, int depth, bool adam7, Code code) {
    static const int passes[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                     {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
    static const int whole[1][4] = {{0, 0, 1, 1}};
    std::string raw;
    for (int k = 0; k < (adam7 ? 7 : 1); ++k) {
        const int *p = adam7 ? passes[k] : whole[0];
        if (p[0] >= w) continue;  // an empty pass has no rows
        for (int y = p[1]; y < h; y += p[3]) {
            raw += '\0';
            for (int x = p[0]; x < w; x += p[2])
                for (int c = 0; c < channels; ++c) {
                    const int v = code(x, y, c);
                    if (depth == 16) raw += char(v >> 8);
                    raw += char(v);
                }
        }
    }
    return raw;
}

}  // namespace microsculpt::test_png
