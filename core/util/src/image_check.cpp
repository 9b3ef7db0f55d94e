// core/util/src/image_check.cpp — check_image_bytes (util/image_io.h): the structure of
// PNG, JPEG and Radiance HDR bytes, checked before a decoder sees them, so that a damaged
// image becomes one Error("<name>: ...") instead of a decoder's own stderr line (libpng)
// or a silently grey or zero image (libjpeg, OIIO's HDR reader). Nothing is decoded: a
// PNG's chunks, header and inflated image data (row count and filter bytes only), a
// JPEG's markers, an HDR file's header and scanline packets. The checks read the bytes in
// memory and allocate nothing in proportion to the image (a PNG's data is inflated
// through a fixed buffer).
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "util/error.h"
#include "util/image_io.h"
#include "util/limits.h"

namespace microsculpt {

namespace {

std::string size_string(uint64_t w, uint64_t h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

// ---------------------------------------------------------------------------------------
// PNG

uint32_t png_crc(const unsigned char *p, size_t n) {
    static const std::array<uint32_t, 256> table = [] {
        std::array<uint32_t, 256> t{};
        for (uint32_t i = 0; i < 256; ++i) {
            uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
            t[i] = c;
        }
        return t;
    }();
    uint32_t c = ~0u;
    for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
    return ~c;
}

uint32_t be32(const unsigned char *p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
}

/// The rows a PNG's inflated image data must hold, walked as the data arrives: for each
/// pass (one, or Adam7's seven) its rows of one filter-type byte (0..4) and the pass's
/// row bytes.
class PngRows {
  public:
    /// From the 13 bytes of an IHDR chunk; throws for a header that breaks the PNG spec.
    PngRows(const unsigned char *ihdr, const std::string &path) {
        const uint32_t w = be32(ihdr), h = be32(ihdr + 4);
        const int depth = ihdr[8], colour = ihdr[9];
        if (w == 0 || h == 0)
            throw Error(path + ": corrupt PNG (its header declares a " + size_string(w, h) +
                        " image)");
        if (w > uint32_t(kMaxReadImageSide) || h > uint32_t(kMaxReadImageSide) ||
            uint64_t(w) * h > uint64_t(kMaxReadImagePixels))
            throw_image_too_large(path, w, h);
        int channels = 0;
        bool depth_ok = false;
        switch (colour) {
        case 0:
            channels = 1, depth_ok = depth == 1 || depth == 2 || depth == 4 || depth >= 8;
            break;
        case 2: channels = 3, depth_ok = depth >= 8; break;
        case 3:
            channels = 1, depth_ok = depth == 1 || depth == 2 || depth == 4 || depth == 8;
            break;
        case 4: channels = 2, depth_ok = depth >= 8; break;
        case 6: channels = 4, depth_ok = depth >= 8; break;
        default:
            throw Error(path + ": corrupt PNG (colour type " + std::to_string(colour) +
                        " in its header)");
        }
        depth_ok =
            depth_ok && (depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16);
        if (!depth_ok)
            throw Error(path + ": corrupt PNG (bit depth " + std::to_string(depth) +
                        " with colour type " + std::to_string(colour) + " in its header)");
        if (ihdr[10] != 0 || ihdr[11] != 0)
            throw Error(path + ": corrupt PNG (compression method " + std::to_string(ihdr[10]) +
                        ", filter method " + std::to_string(ihdr[11]) +
                        " in its header; only 0 and 0 exist)");
        if (ihdr[12] > 1)
            throw Error(path + ": corrupt PNG (interlace method " + std::to_string(ihdr[12]) +
                        " in its header)");
        m_interlaced = ihdr[12] == 1;
        const uint64_t bits = uint64_t(channels) * uint64_t(depth);
        // Adam7 passes: first column and row, column and row steps.
        static const int adam7[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                        {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
        const int passes = m_interlaced ? 7 : 1;
        for (int k = 0; k < passes; ++k) {
            const int *a = m_interlaced ? adam7[k] : nullptr;
            const uint64_t pw = a ? (w > uint32_t(a[0]) ? (w - a[0] + a[2] - 1) / a[2] : 0) : w;
            const uint64_t ph = a ? (h > uint32_t(a[1]) ? (h - a[1] + a[3] - 1) / a[3] : 0) : h;
            // An empty pass has no rows, not even filter bytes.
            m_rows[k] = pw == 0 ? 0 : ph;
            m_row_bytes[k] = 1 + (pw * bits + 7) / 8;
        }
        skip_empty_passes();
    }

    /// Takes the next `n` inflated bytes.
    void take(const unsigned char *p, size_t n, const std::string &path) {
        while (n > 0) {
            if (done()) return;  // surplus data: libpng ignores it too
            if (m_at == 0 && p[0] > 4)
                throw Error(path + ": corrupt PNG (row " + row_name() + " has filter type " +
                            std::to_string(p[0]) + "; 0 to 4 exist)");
            const uint64_t step = std::min<uint64_t>(n, m_row_bytes[m_pass] - m_at);
            p += step;
            n -= size_t(step);
            m_at += step;
            if (m_at == m_row_bytes[m_pass]) {
                m_at = 0;
                ++m_row;
                skip_empty_passes();
            }
        }
    }

    bool done() const { return m_pass >= 7 || (!m_interlaced && m_pass >= 1); }

    /// "5 of 16", or "5 of 2 in Adam7 pass 3" (1-based).
    std::string row_name() const {
        std::string s = std::to_string(m_row + 1) + " of " + std::to_string(m_rows[m_pass]);
        return m_interlaced ? s + " in Adam7 pass " + std::to_string(m_pass + 1) : s;
    }

  private:
    void skip_empty_passes() {
        const int passes = m_interlaced ? 7 : 1;
        while (m_pass < passes && m_row >= m_rows[m_pass]) {
            ++m_pass;
            m_row = 0;
        }
        if (m_pass >= passes) m_pass = 7;
    }

    bool m_interlaced = false;
    uint64_t m_rows[7] = {}, m_row_bytes[7] = {};
    int m_pass = 0;
    uint64_t m_row = 0, m_at = 0;  // row in the pass, byte in the row
};

/// Inflates a PNG's IDAT chunks as they come, through a fixed buffer, into PngRows.
class PngInflater {
  public:
    explicit PngInflater(const std::string &path) : m_path(path) {
        if (inflateInit(&m_z) != Z_OK) throw Error(path + ": cannot check PNG (zlib init)");
    }
    ~PngInflater() { inflateEnd(&m_z); }
    PngInflater(const PngInflater &) = delete;
    PngInflater &operator=(const PngInflater &) = delete;

    void feed(const unsigned char *p, size_t n, PngRows &rows) {
        if (m_ended) return;  // bytes after the zlib stream: libpng ignores them too
        m_z.next_in = const_cast<Bytef *>(p);
        m_z.avail_in = uInt(n);
        while (true) {
            m_z.next_out = m_buf.data();
            m_z.avail_out = uInt(m_buf.size());
            const int ret = inflate(&m_z, Z_NO_FLUSH);
            if (ret != Z_OK && ret != Z_STREAM_END && ret != Z_BUF_ERROR)
                throw Error(m_path + ": corrupt PNG (its image data does not inflate: " +
                            (m_z.msg ? m_z.msg : "zlib error " + std::to_string(ret)) + ")");
            rows.take(m_buf.data(), m_buf.size() - m_z.avail_out, m_path);
            if (ret == Z_STREAM_END) {
                m_ended = true;
                return;
            }
            if (m_z.avail_in == 0 && m_z.avail_out > 0) return;  // wants the next chunk
        }
    }

    bool ended() const { return m_ended; }

  private:
    std::string m_path;
    z_stream m_z{};
    std::array<unsigned char, 1 << 16> m_buf{};
    bool m_ended = false;
};

/// A PNG's chunks from the signature to IEND: lengths inside the data, CRCs, a valid
/// IHDR first (see PngRows), then IDAT data that inflates to a whole zlib stream holding
/// every row of every pass with valid filter bytes. Surplus data after the last row or
/// after the stream's end is allowed, as libpng allows it (silently).
void check_png_bytes(const unsigned char *p, size_t n, const std::string &path) {
    size_t at = 8;
    bool first = true, seen_idat = false;
    std::unique_ptr<PngRows> rows;
    std::unique_ptr<PngInflater> inflater;
    while (true) {
        if (at + 12 > n) throw Error(path + ": truncated PNG (it ends before its IEND chunk)");
        const uint64_t length = be32(p + at);
        if (at + 12 + length > n)
            throw Error(path + ": truncated PNG (a chunk of " + std::to_string(length) +
                        " bytes runs past the end of the file)");
        const std::string type(reinterpret_cast<const char *>(p + at + 4), 4);
        if (first && type != "IHDR") throw Error(path + ": corrupt PNG (no IHDR chunk first)");
        const unsigned char *data = p + at + 8;
        if (png_crc(p + at + 4, size_t(length) + 4) != be32(data + length))
            throw Error(path + ": corrupt PNG (CRC mismatch in chunk '" + type + "')");
        if (first) {
            if (length != 13)
                throw Error(path + ": corrupt PNG (its IHDR chunk has " + std::to_string(length) +
                            " bytes, not 13)");
            rows = std::make_unique<PngRows>(data, path);
            inflater = std::make_unique<PngInflater>(path);
        } else if (type == "IDAT") {
            seen_idat = true;
            inflater->feed(data, size_t(length), *rows);
        }
        at += 12 + size_t(length);
        first = false;
        if (type == "IEND") break;
    }
    if (!seen_idat) throw Error(path + ": corrupt PNG (no IDAT chunk: it holds no image data)");
    if (!rows->done())
        throw Error(path + ": truncated PNG (its image data ends in row " + rows->row_name() + ")");
    if (!inflater->ended())
        throw Error(path + ": truncated PNG (its image data ends before its zlib stream does)");
}

// ---------------------------------------------------------------------------------------
// JPEG

/// JPEG markers from SOI to EOI: every segment's length inside the data; after a
/// start-of-scan the entropy-coded data runs to the next marker (0xFF followed by
/// anything but a stuffed 0x00 or a restart marker RST0..7), so progressive files with
/// several scans are walked too. Bytes after EOI are allowed (cameras append them).
void check_jpeg_bytes(const unsigned char *p, size_t n, const std::string &path) {
    size_t i = 2;
    bool scanned = false;
    while (true) {
        if (i >= n)
            throw Error(path + (scanned ? ": truncated JPEG (it ends inside its image data, "
                                          "before the end-of-image marker)"
                                        : ": truncated JPEG (it ends before its image data)"));
        if (p[i] != 0xFF)
            throw Error(path + ": corrupt JPEG (no marker at byte " + std::to_string(i) + ")");
        while (i < n && p[i] == 0xFF) ++i;  // fill bytes before a marker
        if (i >= n) continue;
        const unsigned char m = p[i++];
        if (m == 0xD9) {
            if (!scanned) throw Error(path + ": corrupt JPEG (it ends before its image data)");
            return;
        }
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) continue;  // markers without a length
        if (i + 2 > n) continue;                              // reported as truncated above
        const size_t len = size_t(p[i]) << 8 | p[i + 1];
        if (len < 2)
            throw Error(path + ": corrupt JPEG (a segment of length " + std::to_string(len) + ")");
        if (i + len > n)
            throw Error(path + ": truncated JPEG (a segment of " + std::to_string(len) +
                        " bytes runs past the end of the file)");
        i += len;
        if (m != 0xDA) continue;
        scanned = true;
        while (i + 1 < n &&
               !(p[i] == 0xFF && p[i + 1] != 0x00 && !(p[i + 1] >= 0xD0 && p[i + 1] <= 0xD7)))
            ++i;
        if (i + 1 >= n) i = n;
    }
}

// ---------------------------------------------------------------------------------------
// Radiance HDR

/// A Radiance (RGBE) file: header lines up to a blank line, the resolution line
/// ("-Y <height> +X <width>" or another of the format's eight orientations: the first
/// axis counts the scanlines, the second the pixels in one), then every scanline, either
/// new-style run-length encoded (2, 2, width high, width low, then per channel run and
/// literal packets that add up to exactly the width) or flat 4-byte pixels (a scanline
/// not starting with 2, 2 makes the rest of the file flat, as Greg Ward's reader and
/// OIIO's read it). Bytes after the last scanline are allowed.
void check_hdr_bytes(const unsigned char *p, size_t n, const std::string &path) {
    const std::string bad = path + ": corrupt Radiance HDR (";
    size_t i = 0;
    // Header: lines up to the first empty one.
    while (true) {
        const void *nl = std::memchr(p + i, '\n', n - i);
        if (!nl) throw Error(path + ": truncated Radiance HDR (it ends in its header)");
        const size_t end = size_t(static_cast<const unsigned char *>(nl) - p);
        const bool empty = end == i;
        i = end + 1;
        if (empty) break;
    }
    const void *nl = std::memchr(p + i, '\n', n - i);
    if (!nl) throw Error(path + ": truncated Radiance HDR (it ends in its resolution line)");
    const size_t end = size_t(static_cast<const unsigned char *>(nl) - p);
    const std::string line(reinterpret_cast<const char *>(p + i), end - i);
    i = end + 1;
    char s1 = 0, a1 = 0, s2 = 0, a2 = 0;
    long long n1 = -1, n2 = -1;
    int used = 0;
    if (std::sscanf(line.c_str(), " %c%c %lld %c%c %lld %n", &s1, &a1, &n1, &s2, &a2, &n2, &used) !=
            6 ||
        size_t(used) != line.size() || (s1 != '-' && s1 != '+') || (s2 != '-' && s2 != '+') ||
        !((a1 == 'Y' && a2 == 'X') || (a1 == 'X' && a2 == 'Y')))
        throw Error(bad + "its resolution line '" + line.substr(0, 40) +
                    "' is not like '-Y <height> +X <width>')");
    if (n1 <= 0 || n2 <= 0)
        throw Error(bad + "its resolution line declares a " +
                    (a1 == 'Y'
                         ? size_string(uint64_t(std::max(n2, 0LL)), uint64_t(std::max(n1, 0LL)))
                         : size_string(uint64_t(std::max(n1, 0LL)), uint64_t(std::max(n2, 0LL)))) +
                    " image)");
    const uint64_t lines = uint64_t(n1), width = uint64_t(n2);
    auto truncated = [&](uint64_t y) {
        throw Error(path + ": truncated Radiance HDR (it ends in scanline " +
                    std::to_string(y + 1) + " of " + std::to_string(lines) + ")");
    };
    const bool rle_possible = width >= 8 && width <= 0x7fff;
    for (uint64_t y = 0; y < lines; ++y) {
        if (!rle_possible || i + 4 > n || p[i] != 2 || p[i + 1] != 2 || (p[i + 2] & 0x80)) {
            // Flat pixels from here to the end.
            const uint64_t need = (lines - y) * width * 4;
            if (n - i < need) truncated(y + (n - i) / (width * 4));
            return;
        }
        if ((uint64_t(p[i + 2]) << 8 | p[i + 3]) != width)
            throw Error(bad + "scanline " + std::to_string(y + 1) + " says it is " +
                        std::to_string(uint64_t(p[i + 2]) << 8 | p[i + 3]) + " pixels wide, not " +
                        std::to_string(width) + ")");
        i += 4;
        for (int c = 0; c < 4; ++c) {
            for (uint64_t x = 0; x < width;) {
                if (i >= n) truncated(y);
                const unsigned count = p[i] > 128 ? p[i] - 128u : p[i];
                if (count == 0 || count > width - x)
                    throw Error(bad + "a packet of " + std::to_string(count) +
                                " pixels in scanline " + std::to_string(y + 1) + " runs past its " +
                                std::to_string(width) + " pixels)");
                const size_t bytes = p[i] > 128 ? 2 : 1 + size_t(count);
                if (n - i < bytes) truncated(y);
                i += bytes;
                x += count;
            }
        }
    }
}

}  // namespace

void throw_image_too_large(const std::string &path, uint64_t w, uint64_t h) {
    throw Error(path + ": image size " + size_string(w, h) + " is too large (at most " +
                std::to_string(kMaxReadImageSide) + " per side and 2^31 pixels)");
}

void check_image_bytes(const unsigned char *p, size_t n, const std::string &name) {
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n >= 4 && std::memcmp(p, sig, 4) == 0) {
        // (libpng prints its own line for a damaged signature: found by fuzz_image.)
        if (n < 8 || std::memcmp(p, sig, 8) != 0)
            throw Error(name + ": corrupt PNG signature (a text-mode transfer?)");
        check_png_bytes(p, n, name);
    } else if (n >= 2 && p[0] == 0xFF && p[1] == 0xD8) {
        check_jpeg_bytes(p, n, name);
    } else if (n >= 2 && p[0] == '#' && p[1] == '?') {
        check_hdr_bytes(p, n, name);
    }
}

}  // namespace microsculpt
