// core/util/src/png.cpp — encode_png (util/png.h): filtered rows deflated by zlib as one
// IDAT stream, chunks with zlib's crc32. Rows are filtered and compressed one at a time
// (no copy of the whole image); filters work on bytes, one pixel = channels × bits/8 bytes
// to the left, as the PNG specification defines them.
#include "util/png.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <string>

#include "util/error.h"

namespace microsculpt {

namespace {

void put_u32(std::vector<unsigned char> *out, uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out->push_back((unsigned char)((v >> s) & 0xffu));
}

void put_chunk(std::vector<unsigned char> *out, const char *type,
               const std::vector<unsigned char> &data) {
    put_u32(out, uint32_t(data.size()));
    const size_t start = out->size();
    out->insert(out->end(), type, type + 4);
    out->insert(out->end(), data.begin(), data.end());
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, out->data() + start, uInt(out->size() - start));
    put_u32(out, uint32_t(crc));
}

std::vector<unsigned char> u32_bytes(std::initializer_list<uint32_t> values) {
    std::vector<unsigned char> out;
    for (uint32_t v : values) put_u32(&out, v);
    return out;
}

int paeth(int a, int b, int c) {
    const int p = a + b - c;
    const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    if (pa <= pb && pa <= pc) return a;
    return pb <= pc ? b : c;
}

/// Row `cur` (previous row `prev`, zeros for the first) filtered with `type` into `out`
/// (filter byte first).
void filter_row(int type, const unsigned char *cur, const unsigned char *prev, size_t n, size_t bpp,
                unsigned char *out) {
    out[0] = (unsigned char)type;
    for (size_t i = 0; i < n; ++i) {
        const int a = i >= bpp ? cur[i - bpp] : 0;
        const int b = prev[i];
        const int c = i >= bpp ? prev[i - bpp] : 0;
        int pred = 0;
        switch (type) {
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: pred = paeth(a, b, c); break;
        default: break;
        }
        out[i + 1] = (unsigned char)((cur[i] - pred) & 0xff);
    }
}

/// libpng's heuristic: the sum of the filtered bytes read as signed values.
uint64_t filtered_cost(const unsigned char *row, size_t n) {
    uint64_t sum = 0;
    for (size_t i = 1; i <= n; ++i) sum += uint64_t(std::abs(int(int8_t(row[i]))));
    return sum;
}

}  // namespace

std::vector<unsigned char> encode_png(const PngCodes &codes, const PngEncodeOptions &opts,
                                      const std::string &name) {
    if (codes.width <= 0 || codes.height <= 0 || !codes.pixels)
        throw Error(name + ": PNG has no pixels");
    if (codes.channels < 1 || codes.channels > 4)
        throw Error(name + ": PNG cannot have " + std::to_string(codes.channels) + " channels");
    if (codes.bits != 8 && codes.bits != 16)
        throw Error(name + ": PNG bit depth must be 8 or 16 (got " + std::to_string(codes.bits) +
                    ")");
    const size_t bpp = size_t(codes.channels) * size_t(codes.bits / 8);
    const size_t row_bytes = size_t(codes.width) * bpp;
    if (uint64_t(codes.width) > 0x7fffffffu || uint64_t(codes.height) > 0x7fffffffu ||
        row_bytes + 1 > size_t(0xffffffffu))
        throw Error(name + ": image too large for PNG");

    z_stream zs;
    std::memset(&zs, 0, sizeof zs);
    if (deflateInit(&zs, opts.zlib_level) != Z_OK) throw Error(name + ": zlib cannot start");
    std::vector<unsigned char> idat;
    std::array<unsigned char, 1 << 16> chunk;
    auto feed = [&](const unsigned char *data, size_t n, int flush) {
        zs.next_in = const_cast<Bytef *>(data);
        zs.avail_in = uInt(n);
        int rc;
        do {
            zs.next_out = chunk.data();
            zs.avail_out = uInt(chunk.size());
            rc = deflate(&zs, flush);
            if (rc == Z_STREAM_ERROR) {
                deflateEnd(&zs);
                throw Error(name + ": PNG compression failed");
            }
            idat.insert(idat.end(), chunk.data(), chunk.data() + (chunk.size() - zs.avail_out));
        } while (zs.avail_out == 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
    };

    // Rows as big-endian bytes; filters need this row and the previous one.
    std::vector<unsigned char> cur(row_bytes), prev(row_bytes, 0);
    std::vector<unsigned char> best(row_bytes + 1), trial(row_bytes + 1);
    const size_t row_values = size_t(codes.width) * size_t(codes.channels);
    for (int y = 0; y < codes.height; ++y) {
        if (codes.bits == 8) {
            const auto *src = static_cast<const uint8_t *>(codes.pixels) + size_t(y) * row_values;
            std::memcpy(cur.data(), src, row_bytes);
        } else {
            const auto *src = static_cast<const uint16_t *>(codes.pixels) + size_t(y) * row_values;
            for (size_t i = 0; i < row_values; ++i) {
                cur[2 * i] = (unsigned char)(src[i] >> 8);
                cur[2 * i + 1] = (unsigned char)(src[i] & 0xffu);
            }
        }
        if (opts.filter == PngFilter::None) {
            filter_row(0, cur.data(), prev.data(), row_bytes, bpp, best.data());
        } else {
            uint64_t best_cost = UINT64_MAX;
            for (int type = 0; type <= 4; ++type) {
                filter_row(type, cur.data(), prev.data(), row_bytes, bpp, trial.data());
                const uint64_t cost = filtered_cost(trial.data(), row_bytes);
                if (cost < best_cost) {
                    best_cost = cost;
                    best.swap(trial);
                }
            }
        }
        feed(best.data(), best.size(), Z_NO_FLUSH);
        cur.swap(prev);
    }
    feed(nullptr, 0, Z_FINISH);
    deflateEnd(&zs);

    std::vector<unsigned char> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    std::vector<unsigned char> ihdr = u32_bytes({uint32_t(codes.width), uint32_t(codes.height)});
    static const unsigned char kColourType[] = {0, 0, 4, 2, 6};  // by channel count
    ihdr.push_back((unsigned char)codes.bits);
    ihdr.push_back(kColourType[codes.channels]);
    ihdr.insert(ihdr.end(), {0, 0, 0});  // deflate, adaptive filtering, no interlace
    put_chunk(&out, "IHDR", ihdr);
    if (opts.colour == PngColour::Srgb) {
        put_chunk(&out, "gAMA", u32_bytes({45455}));
        put_chunk(&out, "sRGB", {3});
        // BT.709 white point and primaries, ×100000 (the PNG specification's sRGB values).
        put_chunk(&out, "cHRM", u32_bytes({31270, 32900, 64000, 33000, 30000, 60000, 15000, 6000}));
    } else if (opts.colour == PngColour::Linear) {
        put_chunk(&out, "gAMA", u32_bytes({100000}));
    }
    // One IDAT chunk (split only past the 2^31 - 1 bytes a chunk can hold).
    constexpr size_t kIdatMax = 0x7fffffff;
    size_t at = 0;
    do {
        const size_t n = std::min(kIdatMax, idat.size() - at);
        put_chunk(&out, "IDAT",
                  std::vector<unsigned char>(idat.begin() + long(at), idat.begin() + long(at + n)));
        at += n;
    } while (at < idat.size());
    put_chunk(&out, "IEND", {});
    return out;
}

}  // namespace microsculpt
