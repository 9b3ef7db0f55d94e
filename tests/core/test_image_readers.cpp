// tests/core/test_image_readers.cpp — the image paths that need no image library: the PNG
// encoder (util/png.h) against OpenImageIO's decoder, and read_image's own PNG (stb_image)
// and OpenEXR (OpenEXR) readers against the OpenImageIO plugin path they replace, bit for
// bit ($MICROSCULPT_READ_WITH_OIIO=1 sends a read to the plugin), over generated files:
// every 8/16-bit code, grey / grey+alpha / RGB / RGBA / palette / low-bit grey / tRNS,
// gAMA and sRGB chunks, Adam7; EXRs from write_exr (half, float, Y, UV, RGB, RGBA,
// layers) and from OpenEXR directly (data windows, odd channel sets, tiles).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <Imath/ImathBox.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <OpenImageIO/imageio.h>

#include "png_bytes.h"
#include "stats/test_support.h"
#include "util/image.h"
#include "util/image_io.h"
#include "util/png.h"

namespace microsculpt {
namespace {

using namespace test_png;

/// read_image through the OpenImageIO plugin (the reference) while alive.
struct ReadWithOiio {
    ReadWithOiio() { setenv("MICROSCULPT_READ_WITH_OIIO", "1", 1); }
    ~ReadWithOiio() { unsetenv("MICROSCULPT_READ_WITH_OIIO"); }
};

void expect_same_bits(const Image &got, const Image &want, const std::string &what) {
    ASSERT_EQ(got.width(), want.width()) << what;
    ASSERT_EQ(got.height(), want.height()) << what;
    ASSERT_EQ(got.channels(), want.channels()) << what;
    ASSERT_EQ(got.data().size(), want.data().size()) << what;
    size_t differ = 0, first = 0;
    for (size_t i = 0; i < got.data().size(); ++i)
        if (std::memcmp(&got.data()[i], &want.data()[i], sizeof(Float)) != 0 && differ++ == 0)
            first = i;
    EXPECT_EQ(differ, 0u) << what << ": first differing value #" << first << " "
                          << got.data()[first] << " vs " << want.data()[first];
}

/// The direct reader and the plugin give the same floats, linear and sRGB-decoded.
void expect_reads_like_oiio(const std::string &path, const std::string &layer = "") {
    for (bool srgb : {false, true}) {
        Image direct = read_image(path, srgb, layer);
        Image reference;
        {
            ReadWithOiio oiio;
            reference = read_image(path, srgb, layer);
        }
        expect_same_bits(direct, reference, path + (srgb ? " (sRGB)" : " (linear)") + " " + layer);
    }
}

void write_file(const std::string &path, const std::string &bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

/// The stored codes of a PNG as OpenImageIO decodes them (libpng), as 16-bit values.
std::vector<uint16_t> oiio_codes(const std::string &path, int *channels) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // the codes as stored
    auto in = OIIO::ImageInput::open(path, &config);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    const OIIO::ImageSpec &s = in->spec();
    *channels = s.nchannels;
    std::vector<uint16_t> out(size_t(s.width) * size_t(s.height) * size_t(s.nchannels));
    if (s.format == OIIO::TypeDesc::UINT8) {
        std::vector<uint8_t> v(out.size());
        EXPECT_TRUE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::UINT8, v.data()));
        out.assign(v.begin(), v.end());
    } else {
        EXPECT_TRUE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::UINT16, out.data()));
    }
    return out;
}

// The encoder's files decode (libpng, through OIIO) to exactly the codes given, for both
// depths, every channel count and odd sizes, with either filter choice.
TEST(ImageReaders, PngEncoderDecodesToTheCodes) {
    test::TempDir dir("image_readers");
    for (int bits : {8, 16})
        for (int channels = 1; channels <= 4; ++channels)
            for (auto [w, h] : {std::pair{1, 1}, {3, 7}, {257, 5}})
                for (PngFilter filter : {PngFilter::Adaptive, PngFilter::None}) {
                    std::vector<uint16_t> codes(size_t(w) * size_t(h) * size_t(channels));
                    uint32_t state = 12345u + uint32_t(bits * 7 + channels);
                    for (size_t i = 0; i < codes.size(); ++i) {
                        state = state * 1664525u + 1013904223u;
                        // Smooth ramps (filters predict well) plus noise (they do not).
                        const uint32_t v = (i % 3 == 0) ? uint32_t(i * 37) : state >> 8;
                        codes[i] = uint16_t(bits == 8 ? v & 0xffu : v & 0xffffu);
                    }
                    std::vector<uint8_t> codes8(codes.begin(), codes.end());
                    PngCodes png{w, h, channels, bits,
                                 bits == 8 ? static_cast<const void *>(codes8.data())
                                           : static_cast<const void *>(codes.data())};
                    PngEncodeOptions opts;
                    opts.filter = filter;
                    const std::vector<unsigned char> bytes = encode_png(png, opts, "test");
                    const std::string path = dir.file("e.png");
                    write_file(path, std::string(bytes.begin(), bytes.end()));
                    int got_channels = 0;
                    EXPECT_EQ(oiio_codes(path, &got_channels), codes)
                        << bits << "-bit, " << channels << " channels, " << w << "x" << h;
                    EXPECT_EQ(got_channels, channels);
                }
}

// write_ldr's PNGs (all channel counts, both depths, sRGB and linear tags) read back
// through stb_image exactly as through the plugin.
TEST(ImageReaders, PngReadOfWrittenFilesEqualsOiio) {
    test::TempDir dir("image_readers");
    for (int bits : {8, 16})
        for (int channels = 1; channels <= 4; ++channels)
            for (bool srgb : {true, false}) {
                Image img(13, 6, channels);
                for (size_t i = 0; i < img.data().size(); ++i)
                    img.data()[i] = Float(i % 29) / 27.f - 0.02f;
                LdrOptions opts;
                opts.bits = bits;
                opts.srgb = srgb;
                const std::string path = dir.file("w.png");
                write_ldr(path, img, opts);
                expect_reads_like_oiio(path);
            }
}

// Every 8-bit and every 16-bit code: the float conversion is OIIO's, not a division.
TEST(ImageReaders, PngEveryCodeReadsAsOiio) {
    test::TempDir dir("image_readers");
    const std::string p8 = dir.file("all8.png"), p16 = dir.file("all16.png");
    write_file(p8, png_file(ihdr_bytes(16, 16, 8, 0, 0),
                            zlib_compress(png_raw(16, 16, 1, 8, false,
                                                  [](int x, int y, int) { return y * 16 + x; }))));
    write_file(p16, png_file(ihdr_bytes(256, 256, 16, 0, 0),
                             zlib_compress(png_raw(256, 256, 1, 16, false, [](int x, int y, int) {
                                 return y * 256 + x;
                             }))));
    expect_reads_like_oiio(p8);
    expect_reads_like_oiio(p16);
}

/// png_raw, with samples of fewer than 8 bits packed high bits first (one channel).
template <class Code>
std::string packed_raw(int w, int h, int channels, int depth, Code code) {
    if (depth >= 8) return png_raw(w, h, channels, depth, false, code);
    std::string raw;
    for (int y = 0; y < h; ++y) {
        raw += '\0';
        int acc = 0, used = 0;
        for (int x = 0; x < w; ++x) {
            acc = (acc << depth) | code(x, y, 0);
            used += depth;
            if (used == 8) {
                raw += char(acc);
                acc = used = 0;
            }
        }
        if (used) raw += char(acc << (8 - used));
    }
    return raw;
}

// Hand-built PNGs of the kinds OIIO expands: palettes (with and without tRNS, 4-bit),
// 1/2/4-bit grey, tRNS on grey and RGB (8 and 16 bit), gAMA / sRGB chunks, Adam7.
TEST(ImageReaders, PngKindsReadAsOiio) {
    test::TempDir dir("image_readers");
    auto code = [](int depth) {
        return [depth](int x, int y, int c) {
            const int max = (1 << depth) - 1;
            return (x * 7 + y * 13 + c * 5) % (max + 1);
        };
    };
    std::string plte;
    for (int i = 0; i < 16; ++i) plte += std::string{char(i * 16), char(255 - i * 9), char(i * i)};
    const std::string trns_pal =
        png_chunk("tRNS", std::string{char(0), char(128), char(255), char(7)});
    auto with = [](std::string png, const std::string &chunks) {
        return png.insert(33, chunks);  // after the signature and IHDR
    };
    struct Case {
        std::string name, bytes;
    };
    std::vector<Case> cases;
    for (int depth : {1, 2, 4, 8, 16})
        cases.push_back({"grey" + std::to_string(depth),
                         png_file(ihdr_bytes(9, 5, depth, 0, 0),
                                  zlib_compress(packed_raw(9, 5, 1, depth, code(depth))))});
    cases.push_back({"grey_alpha8", png_file(ihdr_bytes(9, 5, 8, 4, 0),
                                             zlib_compress(png_raw(9, 5, 2, 8, false, code(8))))});
    cases.push_back(
        {"rgb16_adam7", png_file(ihdr_bytes(11, 9, 16, 2, 1),
                                 zlib_compress(png_raw(11, 9, 3, 16, true, code(16))))});
    for (int depth : {4, 8}) {
        const std::string idat = zlib_compress(packed_raw(9, 5, 1, depth, code(4)));
        cases.push_back({"palette" + std::to_string(depth),
                         png_file(ihdr_bytes(9, 5, depth, 3, 0), idat, plte)});
        std::string p = png_file(ihdr_bytes(9, 5, depth, 3, 0), idat, plte);
        const size_t idat_at = p.find("IDAT") - 4;
        p.insert(idat_at, trns_pal);
        cases.push_back({"palette_trns" + std::to_string(depth), p});
    }
    // tRNS on grey (value 3) and RGB (value 1, 2, 3) at 8 and 16 bits.
    for (int depth : {8, 16}) {
        std::string g = png_file(ihdr_bytes(9, 5, depth, 0, 0),
                                 zlib_compress(png_raw(9, 5, 1, depth, false, code(4))));
        g.insert(g.find("IDAT") - 4, png_chunk("tRNS", be32_bytes(3).substr(2)));
        cases.push_back({"grey_trns" + std::to_string(depth), g});
        std::string c = png_file(ihdr_bytes(9, 5, depth, 2, 0),
                                 zlib_compress(png_raw(9, 5, 3, depth, false, code(2))));
        c.insert(c.find("IDAT") - 4,
                 png_chunk("tRNS", be32_bytes(1).substr(2) + be32_bytes(2).substr(2) +
                                       be32_bytes(3).substr(2)));
        cases.push_back({"rgb_trns" + std::to_string(depth), c});
    }
    const std::string rgba =
        png_file(ihdr_bytes(9, 5, 8, 6, 0), zlib_compress(png_raw(9, 5, 4, 8, false, code(8))));
    cases.push_back({"rgba_gama", with(rgba, png_chunk("gAMA", be32_bytes(45455)))});
    cases.push_back({"rgba_gama_linear", with(rgba, png_chunk("gAMA", be32_bytes(100000)))});
    cases.push_back({"rgba_srgb", with(rgba, png_chunk("sRGB", std::string(1, '\0')) +
                                                 png_chunk("gAMA", be32_bytes(45455)))});
    for (const Case &c : cases) {
        const std::string path = dir.file(c.name + ".png");
        write_file(path, c.bytes);
        expect_reads_like_oiio(path);
    }
}

Image pattern(int w, int h, int channels, float scale) {
    Image img(w, h, channels);
    for (size_t i = 0; i < img.data().size(); ++i)
        img.data()[i] = scale * (Float(i % 97) / 7.f - 3.f) + 1e-3f * Float(i);
    return img;
}

// write_exr's files (half and float; Y, UV, RGB, RGBA; layers) through OpenEXR directly,
// every layer, as through the plugin.
TEST(ImageReaders, ExrOfWriteExrReadsAsOiio) {
    test::TempDir dir("image_readers");
    for (ExrPixelType type : {ExrPixelType::Half, ExrPixelType::Float})
        for (int channels = 1; channels <= 4; ++channels) {
            const Image beauty = pattern(7, 5, channels, 1.f);
            const std::string single = dir.file("single.exr");
            write_exr(single, {ExrLayer{"", &beauty}}, type);
            expect_reads_like_oiio(single);
            const Image albedo = pattern(7, 5, 3, 0.25f), depth = pattern(7, 5, 1, 40.f);
            const Image uv = pattern(7, 5, 2, 2.f);
            const std::string layered = dir.file("layered.exr");
            write_exr(layered,
                      {ExrLayer{"", &beauty}, ExrLayer{"albedo", &albedo},
                       ExrLayer{"depth", &depth}, ExrLayer{"uv", &uv}},
                      type);
            for (const char *layer : {"", "albedo", "depth", "uv"})
                expect_reads_like_oiio(layered, layer);
        }
}

/// An EXR written by OpenEXR directly: `names` FLOAT (or HALF) channels, data window
/// `data`, display window `display`, scanlines or 4×3 tiles.
void write_raw_exr(const std::string &path, const std::vector<std::string> &names,
                   const Imath::Box2i &data, const Imath::Box2i &display, bool half, bool tiled) {
    Imf::Header header(display, data);
    const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
    const int w = data.max.x - data.min.x + 1, h = data.max.y - data.min.y + 1;
    const size_t n = names.size();
    std::vector<float> px(size_t(w) * size_t(h) * n);
    std::vector<Imath::half> hpx(px.size());
    for (size_t i = 0; i < px.size(); ++i) {
        px[i] = float(int(i % 41) - 20) * 0.37f;
        hpx[i] = Imath::half(px[i]);
    }
    Imf::FrameBuffer fb;
    const size_t elem = half ? sizeof(Imath::half) : sizeof(float);
    char *base = half ? reinterpret_cast<char *>(hpx.data()) : reinterpret_cast<char *>(px.data());
    for (size_t c = 0; c < n; ++c) {
        header.channels().insert(names[c], Imf::Channel(type));
        fb.insert(names[c],
                  Imf::Slice::Make(type, base + c * elem, data, elem * n, elem * n * size_t(w)));
    }
    if (tiled) {
        header.setTileDescription(Imf::TileDescription(4, 3, Imf::ONE_LEVEL));
        Imf::TiledOutputFile file(path.c_str(), header);
        file.setFrameBuffer(fb);
        file.writeTiles(0, file.numXTiles() - 1, 0, file.numYTiles() - 1);
    } else {
        Imf::OutputFile file(path.c_str(), header);
        file.setFrameBuffer(fb);
        file.writePixels(h);
    }
}

// Files from other writers: data windows off the origin and unlike the display window,
// channel sets in OpenEXR's (alphabetical) order that OIIO reorders, tiles.
TEST(ImageReaders, ExrWindowsChannelOrdersAndTilesReadAsOiio) {
    test::TempDir dir("image_readers");
    const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(9, 7));
    const std::vector<Imath::Box2i> windows = {display,
                                               Imath::Box2i(Imath::V2i(2, 3), Imath::V2i(6, 5)),
                                               Imath::Box2i(Imath::V2i(-3, -2), Imath::V2i(12, 9))};
    const std::vector<std::vector<std::string>> sets = {
        {"R", "G", "B"},
        {"A", "B", "G", "R"},
        {"Y", "A"},
        {"R", "G", "B", "A", "Z"},
        {"Z", "Y", "foo", "bar"},
        {"r", "g", "b"},
        {"red", "Green", "Blue", "alpha", "depth"},
        {"X", "Y", "Z"},
        {"X", "Z", "A"},
        {"X", "A"},
        {"Y", "Z", "A"},
        {"real", "imag", "Y"},
        {"diffuse.R", "diffuse.G", "diffuse.B", "R", "G", "B", "A"}};
    int k = 0;
    for (const auto &names : sets)
        for (const Imath::Box2i &win : windows)
            for (bool half : {false, true})
                for (bool tiled : {false, true}) {
                    const std::string path = dir.file("raw" + std::to_string(k++) + ".exr");
                    write_raw_exr(path, names, win, display, half, tiled);
                    expect_reads_like_oiio(path);
                }
}

}  // namespace
}  // namespace microsculpt
