// tests/core/test_image_io.cpp — image reading and writing: multi-layer EXR (names and
// values, float and half), PNG 8/16-bit and JPEG with exposure, sRGB and rounding, read
// errors (missing, corrupt, absurd sizes, non-finite pixels; PNG headers and image data,
// Radiance HDR scanlines checked before the decoder), atomic writes (failures
// leave nothing behind, overwrites replace) and the shared studio HDRI.
// Files written by microsculpt are read back with OpenImageIO directly, independently of
// read_image: OIIO's EXR reader is OpenEXR itself and reports the file's own channel
// names and pixel types, and its PNG reader gives the stored integer codes.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>
#include <zlib.h>

#include "png_bytes.h"
#include "stats/test_support.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/image.h"
#include "util/image_io.h"

namespace microsculpt {
namespace {

namespace fs = std::filesystem;

/// Path of a file in ../shared/data, or "" (after GTEST_SKIP or FAIL) when it is absent.
/// Callers return when the result is empty.
static std::string shared_data_path(const std::string &relative) {
    std::string path = std::string(MICROSCULPT_SOURCE_DIR) + "/../shared/data/" + relative;
    if (fs::exists(path)) return path;
    const char *require = std::getenv("MICROSCULPT_REQUIRE_SHARED");
    if (require && std::string(require) == "1")
        ADD_FAILURE() << "shared data file missing: " << path;
    else
        [&] { GTEST_SKIP() << "shared data file missing: " << path; }();
    return "";
}

/// A fresh directory under the system temp dir, removed with its contents at the end.
class TempDir {
  public:
    TempDir() {
        static int counter = 0;
        m_path =
            fs::temp_directory_path() / ("microsculpt_test_image_io_" + std::to_string(::getpid()) +
                                         "_" + std::to_string(counter++));
        fs::remove_all(m_path);
        fs::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::permissions(m_path, fs::perms::owner_all, fs::perm_options::add, ec);
        fs::remove_all(m_path, ec);
    }
    std::string file(const std::string &name) const { return (m_path / name).string(); }
    const fs::path &path() const { return m_path; }
    /// Names of all entries (hidden ones included).
    std::set<std::string> entries() const {
        std::set<std::string> names;
        for (const auto &e : fs::directory_iterator(m_path))
            names.insert(e.path().filename().string());
        return names;
    }

  private:
    fs::path m_path;
};

/// What OIIO finds in a file: its spec and all channels, as float or as integer codes.
struct OiioImage {
    OIIO::ImageSpec spec;
    std::vector<float> pixels;
    int index(const std::string &channel) const {
        for (int c = 0; c < spec.nchannels; ++c)
            if (spec.channel_name(c) == channel) return c;
        return -1;
    }
    float at(int x, int y, int c) const {
        return pixels[(size_t(y) * spec.width + x) * spec.nchannels + c];
    }
};

OiioImage read_with_oiio(const std::string &path, OIIO::TypeDesc as = OIIO::TypeDesc::FLOAT) {
    OiioImage out;
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        ADD_FAILURE() << "OIIO cannot open " << path << ": " << OIIO::geterror();
        return out;
    }
    out.spec = in->spec();
    std::vector<uint16_t> codes;
    const size_t n = size_t(out.spec.width) * out.spec.height * out.spec.nchannels;
    bool ok;
    if (as == OIIO::TypeDesc::FLOAT) {
        out.pixels.resize(n);
        ok = in->read_image(0, 0, 0, out.spec.nchannels, as, out.pixels.data());
    } else {
        codes.resize(n);
        ok = in->read_image(0, 0, 0, out.spec.nchannels, OIIO::TypeDesc::UINT16, codes.data());
        out.pixels.assign(codes.begin(), codes.end());
    }
    EXPECT_TRUE(ok) << in->geterror();
    return out;
}

/// Integer codes of an 8-bit file (read as UINT16 by OIIO, which rescales 8-bit
/// codes by 257, so divide back).
std::vector<int> codes8(const OiioImage &img) {
    std::vector<int> codes;
    for (float v : img.pixels) {
        EXPECT_EQ(int(v) % 257, 0);
        codes.push_back(int(v) / 257);
    }
    return codes;
}

/// Runs f and returns the Error message it throws ("" and a test failure if none).
template <typename F>
std::string error_of(F &&f) {
    try {
        f();
    } catch (const Error &e) {
        return e.what();
    } catch (const std::exception &e) {
        ADD_FAILURE() << "not a microsculpt::Error: " << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no Error thrown";
    return "";
}

bool starts_with(const std::string &s, const std::string &prefix) {
    return s.compare(0, prefix.size(), prefix) == 0;
}

void expect_one_line_naming(const std::string &msg, const std::string &path) {
    EXPECT_TRUE(starts_with(msg, path + ": ")) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

/// Image whose every sample is distinct and not a short binary fraction.
Image pattern_image(int w, int h, int channels, float scale, float bias) {
    Image img(w, h, channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c)
                img.at(x, y, c) = bias + scale * (0.1f * x + 0.37f * y + 1.3f * c + 0.01f);
    return img;
}

// -------------------------------------------------------------------------------------
// EXR

std::vector<ExrLayer> test_layers(const Image &beauty, const Image &albedo, const Image &depth,
                                  const Image &uv, const Image &normal) {
    return {
        {"", &beauty}, {"albedo", &albedo}, {"depth", &depth}, {"uv", &uv}, {"normal", &normal}};
}

const std::map<std::string, std::pair<int, int>> &expected_exr_channels() {
    // channel name → (layer index, channel in layer)
    static const std::map<std::string, std::pair<int, int>> m = {
        {"R", {0, 0}},        {"G", {0, 1}},        {"B", {0, 2}},        {"A", {0, 3}},
        {"albedo.R", {1, 0}}, {"albedo.G", {1, 1}}, {"albedo.B", {1, 2}}, {"depth.Y", {2, 0}},
        {"uv.U", {3, 0}},     {"uv.V", {3, 1}},     {"normal.R", {4, 0}}, {"normal.G", {4, 1}},
        {"normal.B", {4, 2}}};
    return m;
}

TEST(ImageIo, ExrMultiLayerFloatRoundTrip) {
    TempDir dir;
    const int w = 7, h = 5;
    Image beauty = pattern_image(w, h, 4, 3.1f, 0.001f);
    Image albedo = pattern_image(w, h, 3, 0.05f, 0.f);
    Image depth = pattern_image(w, h, 1, 1234.5f, 1e-3f);
    Image uv = pattern_image(w, h, 2, 0.11f, -0.3f);
    Image normal = pattern_image(w, h, 3, -0.2f, 0.5f);
    std::vector<ExrLayer> layers = test_layers(beauty, albedo, depth, uv, normal);
    const std::string path = dir.file("aov.exr");
    write_exr(path, layers, ExrPixelType::Float);

    OiioImage r = read_with_oiio(path);
    ASSERT_EQ(r.spec.width, w);
    ASSERT_EQ(r.spec.height, h);
    std::set<std::string> names;
    for (int c = 0; c < r.spec.nchannels; ++c) names.insert(r.spec.channel_name(c));
    std::set<std::string> expected_names;
    for (const auto &kv : expected_exr_channels()) expected_names.insert(kv.first);
    EXPECT_EQ(names, expected_names);
    EXPECT_EQ(r.spec.get_string_attribute("compression"), "zip");
    for (int c = 0; c < r.spec.nchannels; ++c)
        EXPECT_EQ(r.spec.channelformat(c), OIIO::TypeDesc::FLOAT) << r.spec.channel_name(c);

    // Bit-exact values, channel by channel.
    int compared = 0;
    for (const auto &kv : expected_exr_channels()) {
        int c = r.index(kv.first);
        ASSERT_GE(c, 0) << kv.first;
        const Image &src = *layers[size_t(kv.second.first)].image;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x, ++compared)
                ASSERT_EQ(r.at(x, y, c), src.at(x, y, kv.second.second))
                    << kv.first << " at " << x << "," << y;
    }
    EXPECT_EQ(compared, 13 * w * h);
    EXPECT_EQ(dir.entries(), std::set<std::string>{"aov.exr"});
}

TEST(ImageIo, ExrHalfRoundTrip) {
    TempDir dir;
    const int w = 6, h = 4;
    Image beauty = pattern_image(w, h, 4, 3.1f, 0.001f);
    Image albedo = pattern_image(w, h, 3, 0.05f, 0.f);
    Image depth = pattern_image(w, h, 1, 123.f, 1e-3f);
    Image uv = pattern_image(w, h, 2, 0.11f, -0.3f);
    Image normal = pattern_image(w, h, 3, -0.2f, 0.5f);
    std::vector<ExrLayer> layers = test_layers(beauty, albedo, depth, uv, normal);
    const std::string path = dir.file("aov_half.exr");
    write_exr(path, layers, ExrPixelType::Half);

    OiioImage r = read_with_oiio(path);
    ASSERT_EQ(r.spec.nchannels, 13);
    float max_rel = 0;
    for (const auto &kv : expected_exr_channels()) {
        int c = r.index(kv.first);
        ASSERT_GE(c, 0) << kv.first;
        EXPECT_EQ(r.spec.channelformat(c), OIIO::TypeDesc::HALF) << kv.first;
        const Image &src = *layers[size_t(kv.second.first)].image;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                float v = src.at(x, y, kv.second.second), got = r.at(x, y, c);
                // Round to nearest half: exactly the converted value, within 2^-11
                // relative (all test values are normal halves).
                EXPECT_EQ(got, float(Imath::half(v))) << kv.first;
                EXPECT_LE(std::abs(got - v), std::ldexp(std::abs(v), -11)) << kv.first;
                max_rel = std::max(max_rel, std::abs(got - v) / std::abs(v));
            }
    }
    EXPECT_GT(max_rel, 0.f);  // really stored as half
}

TEST(ImageIo, ExrReadImageGivesTheBeauty) {
    TempDir dir;
    Image rgb = pattern_image(9, 3, 3, 17.f, -2.f);
    const std::string path = dir.file("beauty.exr");
    write_image(path, rgb);
    Image back = read_image(path);
    ASSERT_EQ(back.width(), 9);
    ASSERT_EQ(back.height(), 3);
    ASSERT_EQ(back.channels(), 3);
    EXPECT_EQ(back.data(), rgb.data());
    // The sRGB flag does not touch float data.
    EXPECT_EQ(read_image(path, true).data(), rgb.data());

    // A layered EXR: the beauty by channel name (no warning), each AOV layer by name, and
    // a clear error for a layer that is not there.
    Image rgba = pattern_image(9, 3, 4, 2.f, 0.5f), extra(9, 3, 3, -1.f), depth(9, 3, 1, 7.f),
          uv(9, 3, 2, 0.25f);
    const std::string multi = dir.file("multi.exr");
    write_exr(multi, {{"", &rgba}, {"extra", &extra}, {"depth", &depth}, {"uv", &uv}});
    Image beauty, extra_back, depth_back, uv_back;
    std::vector<std::string> warnings;
    {
        test::WarningCapture capture;
        beauty = read_image(multi);
        extra_back = read_image(multi, false, "extra");
        depth_back = read_image(multi, false, "depth");
        uv_back = read_image(multi, false, "uv");
        warnings = capture.messages;
    }
    EXPECT_EQ(beauty.data(), rgba.data());
    EXPECT_EQ(extra_back.data(), extra.data());
    EXPECT_EQ(depth_back.data(), depth.data());
    EXPECT_EQ(uv_back.channels(), 2);
    EXPECT_EQ(uv_back.data(), uv.data());
    EXPECT_TRUE(warnings.empty());
    std::string msg = error_of([&] { read_image(multi, false, "albedo"); });
    expect_one_line_naming(msg, multi);
    EXPECT_NE(msg.find("no layer 'albedo'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("depth, extra, uv"), std::string::npos) << msg;
}

TEST(ImageIo, ExrValidation) {
    TempDir dir;
    const std::string path = dir.file("bad.exr");
    Image a(4, 4, 3, 1.f), b(4, 3, 3, 1.f), five(4, 4, 5, 1.f), empty;
    std::string msg = error_of([&] { write_exr(path, {{"", &a}, {"albedo", &b}}); });
    expect_one_line_naming(msg, path);
    EXPECT_NE(msg.find("4x3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("same size"), std::string::npos) << msg;
    msg = error_of([&] { write_exr(path, {{"x", &a}, {"x", &a}}); });
    EXPECT_NE(msg.find("duplicate"), std::string::npos) << msg;
    expect_one_line_naming(error_of([&] { write_exr(path, {}); }), path);
    expect_one_line_naming(error_of([&] { write_exr(path, {{"n", nullptr}}); }), path);
    expect_one_line_naming(error_of([&] { write_exr(path, {{"", &empty}}); }), path);
    expect_one_line_naming(error_of([&] { write_exr(path, {{"", &five}}); }), path);
    // Nothing, not even a temporary file, was left behind.
    EXPECT_TRUE(dir.entries().empty());
}

// -------------------------------------------------------------------------------------
// PNG / JPEG

TEST(ImageIo, Png8LinearRoundTrip) {
    TempDir dir;
    Image img(16, 16, 3);
    for (int i = 0; i < 256; ++i)
        for (int c = 0; c < 3; ++c) img.at(i % 16, i / 16, c) = ((i + 85 * c) % 256) / 255.f;
    const std::string path = dir.file("lin8.png");
    write_ldr(path, img, {0.f, false, 8});
    OiioImage raw = read_with_oiio(path, OIIO::TypeDesc::UINT16);
    EXPECT_EQ(raw.spec.format, OIIO::TypeDesc::UINT8);
    std::vector<int> codes = codes8(raw);
    for (int i = 0; i < 256; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(codes[size_t(i * 3 + c)], (i + 85 * c) % 256);
    Image back = read_image(path);
    ASSERT_EQ(back.channels(), 3);
    for (size_t k = 0; k < img.data().size(); ++k)
        EXPECT_NEAR(back.data()[k], img.data()[k], 1e-6f);
}

TEST(ImageIo, Png8SrgbRoundTrip) {
    TempDir dir;
    Image img(256, 1, 1);
    for (int k = 0; k < 256; ++k) img.at(k, 0, 0) = srgb_to_linear(k / 255.f);
    const std::string path = dir.file("srgb8.png");
    write_ldr(path, img);  // defaults: sRGB, 8 bits, exposure 0
    // Stored codes are exactly k: the encoder inverts the decoder before rounding.
    std::vector<int> codes = codes8(read_with_oiio(path, OIIO::TypeDesc::UINT16));
    for (int k = 0; k < 256; ++k) EXPECT_EQ(codes[size_t(k)], k);
    Image raw = read_image(path, false);
    Image lin = read_image(path, true);
    for (int k = 0; k < 256; ++k) {
        EXPECT_NEAR(raw.at(k, 0, 0), k / 255.f, 1e-6f);
        EXPECT_NEAR(lin.at(k, 0, 0), img.at(k, 0, 0), 1e-6f);
    }
}

TEST(ImageIo, Png16RoundTrip) {
    TempDir dir;
    const int ks[] = {0, 1, 2, 3, 257, 1000, 12345, 32767, 32768, 50000, 65534, 65535};
    const int n = int(sizeof(ks) / sizeof(ks[0]));
    Image lin(n, 1, 3), srgb(n, 1, 3);
    for (int i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            lin.at(i, 0, c) = ks[(i + c) % n] / 65535.f;
            srgb.at(i, 0, c) = srgb_to_linear(ks[(i + c) % n] / 65535.f);
        }
    const std::string plin = dir.file("lin16.png"), psrgb = dir.file("srgb16.png");
    write_ldr(plin, lin, {0.f, false, 16});
    write_ldr(psrgb, srgb, {0.f, true, 16});
    OiioImage rl = read_with_oiio(plin, OIIO::TypeDesc::UINT16);
    OiioImage rs = read_with_oiio(psrgb, OIIO::TypeDesc::UINT16);
    EXPECT_EQ(rl.spec.format, OIIO::TypeDesc::UINT16);
    EXPECT_EQ(rs.spec.format, OIIO::TypeDesc::UINT16);
    for (int i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(int(rl.at(i, 0, c)), ks[(i + c) % n]);
            // Float rounding in the sRGB pair may move a 16-bit code by one at most.
            EXPECT_NEAR(int(rs.at(i, 0, c)), ks[(i + c) % n], 1);
        }
    Image back = read_image(psrgb, true);
    for (size_t k = 0; k < srgb.data().size(); ++k)
        EXPECT_NEAR(back.data()[k], srgb.data()[k], 2e-5f);
}

TEST(ImageIo, LdrRoundsToNearestAndClamps) {
    TempDir dir;
    Image img(8, 1, 1);
    const float values[8] = {(10 + 0.49f) / 255,
                             (10 + 0.51f) / 255,
                             (200 + 0.499f) / 255,
                             (200 + 0.501f) / 255,
                             1.7f,
                             -0.3f,
                             std::numeric_limits<float>::quiet_NaN(),
                             0.5f};
    const int expected[8] = {10, 11, 200, 201, 255, 0, 0, 128};
    for (int i = 0; i < 8; ++i) img.at(i, 0, 0) = values[i];
    const std::string path = dir.file("round.png");
    write_ldr(path, img, {0.f, false, 8});
    std::vector<int> codes = codes8(read_with_oiio(path, OIIO::TypeDesc::UINT16));
    for (int i = 0; i < 8; ++i) EXPECT_EQ(codes[size_t(i)], expected[i]) << values[i];
}

TEST(ImageIo, LdrExposure) {
    TempDir dir;
    Image img(3, 1, 4);
    const float rgb[3] = {0.2f, 0.05f, 0.3f};
    for (int x = 0; x < 3; ++x) {
        for (int c = 0; c < 3; ++c) img.at(x, 0, c) = rgb[c];
        img.at(x, 0, 3) = 0.5f;
    }
    // +1 stop, linear: 0.2 → 0.4 (102), 0.05 → 0.1 (25.5 → 26), 0.3 → 0.6 (153).
    const std::string p1 = dir.file("exp_plus1.png");
    write_ldr(p1, img, {1.f, false, 8});
    std::vector<int> c1 = codes8(read_with_oiio(p1, OIIO::TypeDesc::UINT16));
    EXPECT_EQ(c1[0], 102);
    EXPECT_EQ(c1[1], 26);
    EXPECT_EQ(c1[2], 153);
    EXPECT_EQ(c1[3], 128);  // alpha gets no exposure: 0.5 → 127.5 → 128
    // −2 stops with sRGB: code = round(255 · srgb(v / 4)).
    const std::string p2 = dir.file("exp_minus2.png");
    write_ldr(p2, img, {-2.f, true, 8});
    std::vector<int> c2 = codes8(read_with_oiio(p2, OIIO::TypeDesc::UINT16));
    for (int c = 0; c < 3; ++c)
        EXPECT_EQ(c2[size_t(c)], int(std::floor(255.f * linear_to_srgb(rgb[c] / 4.f) + 0.5f)));
    EXPECT_EQ(c2[3], 128);  // alpha gets no sRGB either
}

TEST(ImageIo, PngAlphaIsStraight) {
    TempDir dir;
    // RGBA: colour must come back unpremultiplied.
    Image rgba(2, 2, 4);
    Image ga(2, 2, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) {
            rgba.at(x, y, 0) = 0.8f;
            rgba.at(x, y, 1) = 0.4f;
            rgba.at(x, y, 2) = 0.2f;
            rgba.at(x, y, 3) = 0.25f;
            ga.at(x, y, 0) = 0.6f;
            ga.at(x, y, 1) = 0.5f;
        }
    const std::string p4 = dir.file("rgba.png"), p2 = dir.file("ga.png");
    write_ldr(p4, rgba, {0.f, false, 16});
    write_ldr(p2, ga, {0.f, true, 8});
    Image b4 = read_image(p4);
    ASSERT_EQ(b4.channels(), 4);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(b4.at(1, 1, c), rgba.at(1, 1, c), 1e-5f);
    Image b2 = read_image(p2, true);
    ASSERT_EQ(b2.channels(), 2);
    // Grey is encoded then decoded: the 8-bit code nearest to srgb(0.6), decoded.
    const float code = std::floor(255.f * linear_to_srgb(0.6f) + 0.5f);
    EXPECT_NEAR(b2.at(0, 1, 0), srgb_to_linear(code / 255.f), 1e-6f);
    EXPECT_NEAR(b2.at(0, 1, 1), 128.f / 255.f,
                1e-6f);  // alpha neither encoded nor decoded
}

TEST(ImageIo, JpegWritesRgbQuality95) {
    TempDir dir;
    const int w = 32, h = 16;
    Image img(w, h, 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Achromatic, so chroma subsampling plays no part and only quantisation of
            // the luma DCT at quality 95 limits the error.
            const float v = 0.5f * x / float(w - 1) + 0.4f * y / float(h - 1);
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = v;
            img.at(x, y, 3) = 0.1f;  // dropped: JPEG has no alpha
        }
    const std::string path = dir.file("smooth.jpg");
    write_ldr(path, img, {0.f, false, 16});  // bits are ignored for JPEG
    Image back = read_image(path);
    ASSERT_EQ(back.channels(), 3);
    float max_err = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                max_err = std::max(max_err, std::abs(back.at(x, y, c) - img.at(x, y, c)));
    // A smooth grey gradient at quality 95 comes back within about one code (measured
    // 1.3); quality 50 would be several codes off.
    EXPECT_LT(max_err, 3.f / 255.f);
    EXPECT_EQ(read_with_oiio(path).spec.format, OIIO::TypeDesc::UINT8);
}

TEST(ImageIo, WriteImageByExtension) {
    TempDir dir;
    Image img(4, 2, 3, 0.25f);
    write_image(dir.file("a.PNG"), img, {0.f, false, 8});
    write_image(dir.file("b.jpeg"), img);
    write_image(dir.file("c.exr"), img);
    // Tagged linear: gAMA 1.0 (100000) and no sRGB chunk (util/png.h).
    std::ifstream png_in(dir.file("a.PNG"), std::ios::binary);
    const std::string png((std::istreambuf_iterator<char>(png_in)),
                          std::istreambuf_iterator<char>());
    EXPECT_NE(png.find(std::string("gAMA\0\x01\x86\xa0", 8)), std::string::npos);
    EXPECT_EQ(png.find("sRGB"), std::string::npos);
    EXPECT_TRUE(OIIO::Strutil::iequals(
        read_with_oiio(dir.file("a.PNG")).spec.get_string_attribute("oiio:ColorSpace"), "linear"));
    EXPECT_NEAR(read_image(dir.file("a.PNG")).at(3, 1, 2), 64.f / 255.f, 1e-6f);
    EXPECT_EQ(read_image(dir.file("c.exr")).at(3, 1, 2), 0.25f);
    EXPECT_EQ(dir.entries(), (std::set<std::string>{"a.PNG", "b.jpeg", "c.exr"}));

    const std::string bad = dir.file("d.xyz");
    EXPECT_EQ(error_of([&] { write_image(bad, img); }),
              bad + ": unsupported image format '.xyz' (use .exr, .png, .jpg)");
    EXPECT_EQ(error_of([&] { write_ldr(dir.file("e.tif"), img); }),
              dir.file("e.tif") + ": unsupported image format '.tif' (use .exr, .png, .jpg)");
    expect_one_line_naming(error_of([&] { write_image(dir.file("noext"), img); }),
                           dir.file("noext"));
    expect_one_line_naming(error_of([&] {
                               write_ldr(dir.file("f.png"), img, {0.f, true, 12});
                           }),
                           dir.file("f.png"));
    EXPECT_EQ(dir.entries().size(), 3u);
}

TEST(ImageIo, FileExtension) {
    EXPECT_EQ(file_extension("out/render.EXR"), ".exr");
    EXPECT_EQ(file_extension("a.JpEg"), ".jpeg");
    EXPECT_EQ(file_extension("x.tar.gz"), ".gz");
    EXPECT_EQ(file_extension("noext"), "");
    EXPECT_EQ(file_extension("dir.v2/file"), "");
    EXPECT_EQ(file_extension(".hidden"), "");
    EXPECT_EQ(file_extension("trailing."), "");
}

// -------------------------------------------------------------------------------------
// Read errors

void write_bytes(const std::string &path, const std::string &bytes) {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
}

TEST(ImageIo, ReadMissingAndCorruptFiles) {
    TempDir dir;
    const std::string missing = dir.file("missing.png");
    EXPECT_EQ(error_of([&] { read_image(missing); }), missing + ": no such file");
    expect_one_line_naming(error_of([&] { read_image(dir.path().string()); }), dir.path().string());

    const std::string garbage = dir.file("garbage.png");
    std::string bytes;
    for (int i = 0; i < 3000; ++i) bytes += char((i * 7919 + 13) % 251);
    write_bytes(garbage, bytes);
    expect_one_line_naming(error_of([&] { read_image(garbage); }), garbage);

    // A real PNG cut in the middle of its pixel data.
    Image img = pattern_image(64, 64, 3, 0.01f, 0.f);
    const std::string good = dir.file("good.png"), cut = dir.file("cut.png");
    write_ldr(good, img, {0.f, false, 16});
    std::ifstream in(good, std::ios::binary);
    std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(png.size(), 200u);
    write_bytes(cut, png.substr(0, png.size() / 2));
    expect_one_line_naming(error_of([&] { read_image(cut); }), cut);

    const std::string empty = dir.file("empty.exr");
    write_bytes(empty, "");
    expect_one_line_naming(error_of([&] { read_image(empty); }), empty);
}

TEST(ImageIo, ReadRejectsAbsurdAndZeroSizes) {
    TempDir dir;
    // Radiance headers are text, so the size is whatever we write; no pixel data follows.
    auto hdr = [&](const std::string &name, const std::string &size_line) {
        std::string path = dir.file(name);
        write_bytes(path, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + size_line + "\n");
        return path;
    };
    const std::string wide = hdr("wide.hdr", "-Y 16 +X 70000");
    std::string msg = error_of([&] { read_image(wide); });
    expect_one_line_naming(msg, wide);
    EXPECT_NE(msg.find("too large"), std::string::npos) << msg;
    // 65536 × 65536 is within the side limit but 2^32 pixels.
    const std::string huge = hdr("huge.hdr", "-Y 65536 +X 65536");
    msg = error_of([&] { read_image(huge); });
    expect_one_line_naming(msg, huge);
    EXPECT_NE(msg.find("too large"), std::string::npos) << msg;
    const std::string zero = hdr("zero.hdr", "-Y 0 +X 8");
    expect_one_line_naming(error_of([&] { read_image(zero); }), zero);
}

TEST(ImageIo, ReadRejectsNonFinitePixels) {
    TempDir dir;
    Image img(4, 3, 3, 0.5f);
    img.at(2, 1, 1) = std::numeric_limits<float>::quiet_NaN();
    const std::string nan_path = dir.file("nan.exr");
    write_exr(nan_path, {{"", &img}}, ExrPixelType::Float);
    EXPECT_EQ(error_of([&] { read_image(nan_path); }), nan_path + ": pixel (2, 1) is not finite");
    // 1e5 overflows half precision (max 65504) and is stored as +inf.
    Image big(4, 3, 1, 0.5f);
    big.at(0, 2, 0) = 1e5f;
    const std::string inf_path = dir.file("inf.exr");
    write_exr(inf_path, {{"", &big}}, ExrPixelType::Half);
    EXPECT_EQ(error_of([&] { read_image(inf_path); }), inf_path + ": pixel (0, 2) is not finite");
}

// -------------------------------------------------------------------------------------
// Atomic writes

TEST(ImageIo, FailedWritesLeaveNothingBehind) {
    TempDir dir;
    Image img(4, 4, 3, 0.5f);

    // Into a directory that does not exist: nothing is created on the way.
    const std::string nodir = dir.file("nope/out.png");
    std::string msg = error_of([&] { write_ldr(nodir, img); });
    expect_one_line_naming(msg, nodir);
    EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
    msg = error_of([&] { write_exr(dir.file("nope/out.exr"), {{"", &img}}); });
    expect_one_line_naming(msg, dir.file("nope/out.exr"));
    EXPECT_TRUE(dir.entries().empty());

    // Under a regular file.
    write_bytes(dir.file("file.txt"), "x");
    const std::string under_file = dir.file("file.txt/out.exr");
    expect_one_line_naming(error_of([&] { write_image(under_file, img); }), under_file);

    // Over an existing directory: the data is written, the rename fails, the temporary
    // file must go.
    fs::create_directory(dir.file("taken.png"));
    fs::create_directory(dir.file("taken.exr"));
    expect_one_line_naming(error_of([&] { write_image(dir.file("taken.png"), img); }),
                           dir.file("taken.png"));
    expect_one_line_naming(error_of([&] { write_image(dir.file("taken.exr"), img); }),
                           dir.file("taken.exr"));
    EXPECT_TRUE(fs::is_directory(dir.file("taken.png")));

    // Mismatched layers fail before anything is written.
    Image small(2, 4, 3, 0.5f);
    expect_one_line_naming(error_of([&] {
                               write_exr(dir.file("layers.exr"), {{"", &img}, {"x", &small}});
                           }),
                           dir.file("layers.exr"));

    EXPECT_EQ(dir.entries(), (std::set<std::string>{"file.txt", "taken.png", "taken.exr"}));
}

/// True in the unprivileged copy of a test that run_as_unprivileged_user started.
static bool is_unprivileged_copy() {
    return std::getenv("MICROSCULPT_UNPRIVILEGED_COPY") != nullptr;
}

/// As root, permissions are not enforced, so a test of them would prove nothing: this runs
/// the current test again in a fresh process of this executable as `nobody` (uid and gid
/// 65534, no supplementary groups, through util-linux's setpriv) and returns its exit
/// status (0 = the copy passed); -1 when setpriv could not be started.
static int run_as_unprivileged_user() {
    const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string filter = std::string(info->test_suite_name()) + "." + info->name();
    const std::string exe = fs::read_symlink("/proc/self/exe").string();
    const std::string command =
        "MICROSCULPT_UNPRIVILEGED_COPY=1 setpriv --reuid=65534 "
        "--regid=65534 --clear-groups '" +
        exe + "' --gtest_filter='" + filter + "' --gtest_brief=1";
    const int status = std::system(command.c_str());
    if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) == 127) return -1;
    return WEXITSTATUS(status);
}

/// Fails in CI (MICROSCULPT_REQUIRE_SHARED=1) and skips elsewhere: for a test that cannot
/// check what it names on this machine.
#define MICROSCULPT_CANNOT_RUN(why)                                              \
    do {                                                                         \
        const char *require = std::getenv("MICROSCULPT_REQUIRE_SHARED");         \
        if ((require && std::string(require) == "1") || is_unprivileged_copy())  \
            FAIL() << (why) << " (required in CI and in the unprivileged copy)"; \
        GTEST_SKIP() << (why);                                                   \
    } while (0)

TEST(ImageIo, UnwritableDirectory) {
    if (::geteuid() == 0 && !is_unprivileged_copy()) {
        const int status = run_as_unprivileged_user();
        if (status == -1)
            MICROSCULPT_CANNOT_RUN("root, and setpriv cannot run this test as nobody");
        EXPECT_EQ(status, 0) << "the copy of this test run as nobody failed (its output is above)";
        return;
    }
    TempDir dir;
    fs::permissions(dir.path(), fs::perms::owner_read | fs::perms::owner_exec);
    {
        // Some containers let this user write anyway: then nothing can be tested here.
        std::ofstream probe(dir.file("probe"));
        if (probe.good()) {
            probe.close();
            fs::remove(dir.file("probe"));
            MICROSCULPT_CANNOT_RUN("permissions are not enforced for this user");
        }
    }
    Image img(4, 4, 3, 0.5f);
    expect_one_line_naming(error_of([&] { write_image(dir.file("a.png"), img); }),
                           dir.file("a.png"));
    expect_one_line_naming(error_of([&] { write_image(dir.file("a.exr"), img); }),
                           dir.file("a.exr"));
    EXPECT_TRUE(dir.entries().empty());
}

// (The generic helpers, write_atomically and the file sets, are tested in
// test_atomic_file.cpp.)

// encode_ldr gives in memory the very bytes write_ldr writes to a file.
TEST(ImageIo, EncodeLdrGivesTheFileBytes) {
    TempDir dir;
    const Image rgb = pattern_image(7, 5, 3, 1.f, 0.f), ga = pattern_image(6, 4, 2, 1.f, 0.f);
    struct Case {
        const Image *image;
        const char *ext;
        LdrOptions opts;
    };
    const Case cases[] = {{&rgb, ".png", {0.f, false, 8}},
                          {&rgb, ".png", {0.5f, true, 16}},
                          {&ga, ".png", {0.f, false, 16}},
                          {&rgb, ".jpg", {0.f, true, 8}},
                          {&ga, ".jpeg", {-1.f, true, 8}}};
    for (const Case &c : cases) {
        const std::string path = dir.file(std::string("x") + c.ext);
        write_ldr(path, *c.image, c.opts);
        std::ifstream in(path, std::ios::binary);
        std::vector<unsigned char> file((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
        ASSERT_FALSE(file.empty()) << c.ext;
        EXPECT_EQ(encode_ldr(*c.image, c.ext, c.opts), file) << c.ext << " " << c.opts.bits;
    }
    expect_one_line_naming(error_of([&] { encode_ldr(rgb, ".exr", {}, "tile"); }), "tile");
    expect_one_line_naming(error_of([&] { encode_ldr(rgb, ".png", {0.f, false, 12}, "t"); }), "t");
    EXPECT_EQ(dir.entries(), (std::set<std::string>{"x.png", "x.jpg", "x.jpeg"}));
}

TEST(ImageIo, OverwriteReplacesExistingFile) {
    TempDir dir;
    const std::string png = dir.file("out.png"), exr = dir.file("out.exr");
    write_ldr(png, Image(4, 4, 3, 0.2f), {0.f, false, 8});
    write_ldr(png, Image(8, 2, 1, 0.6f), {0.f, false, 8});
    Image p = read_image(png);
    EXPECT_EQ(p.width(), 8);
    EXPECT_EQ(p.channels(), 1);
    EXPECT_NEAR(p.at(5, 1, 0), 153.f / 255.f, 1e-6f);

    Image a(3, 3, 4, 1.5f), b(3, 3, 3, -2.f);
    write_exr(exr, {{"", &a}, {"extra", &a}});
    write_exr(exr, {{"", &b}});
    OiioImage e = read_with_oiio(exr);
    EXPECT_EQ(e.spec.nchannels, 3);
    EXPECT_EQ(e.at(1, 1, 0), -2.f);
    EXPECT_EQ(dir.entries(), (std::set<std::string>{"out.png", "out.exr"}));
}

// -------------------------------------------------------------------------------------
// Shared data

TEST(ImageIo, StudioHdri) {
    const std::string path = shared_data_path("env/studio_small_03_1k.hdr");
    if (path.empty()) return;
    Image img = read_image(path);  // throws on any non-finite value
    EXPECT_EQ(img.width(), 1024);
    EXPECT_EQ(img.height(), 512);
    EXPECT_EQ(img.channels(), 3);
    float max_lum = 0, min_value = std::numeric_limits<float>::infinity();
    double sum = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            Color3f c = img.rgb(x, y);
            max_lum = std::max(max_lum, luminance(c));
            min_value = std::min(min_value, std::min(c.x, std::min(c.y, c.z)));
            sum += luminance(c);
        }
    EXPECT_GE(min_value, 0.f);
    EXPECT_GT(sum, 0.);
    // SOURCES.md: max luminance ≈ 3352 (Rec. 709 weights).
    EXPECT_NEAR(max_lum, 3352.f, 5.f);
}

/// Each (path, needle): read_image fails with "<path>: ..." containing needle and prints
/// nothing on stderr.
void expect_read_errors(const std::vector<std::pair<std::string, std::string>> &cases) {
    for (const auto &c : cases) {
        testing::internal::CaptureStderr();
        std::string msg;
        try {
            read_image(c.first);
        } catch (const Error &e) {
            msg = e.what();
        }
        std::string err = testing::internal::GetCapturedStderr();
        EXPECT_EQ(err, "") << c.first;
        EXPECT_EQ(msg.rfind(c.first + ": ", 0), 0u) << msg;
        EXPECT_NE(msg.find(c.second), std::string::npos) << msg;
    }
}

// Truncated and corrupted PNGs fail with one message of ours: libpng printed its own
// "libpng error: ..." line on stderr and OIIO's error path leaked (issue 10).
TEST(ImageIo, TruncatedAndCorruptPngsGiveOneMessageAndNothingOnStderr) {
    TempDir dir;
    Image img(32, 32, 3);
    for (size_t k = 0; k < img.data().size(); ++k) img.data()[k] = float(k % 7) / 7.f;
    const std::string full = dir.file("full.png");
    write_ldr(full, img, {0.f, false, 8});
    std::ifstream in(full, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 80u);
    auto write = [&](const std::string &name, const std::vector<char> &b) {
        std::ofstream(dir.file(name), std::ios::binary).write(b.data(), std::streamsize(b.size()));
        return dir.file(name);
    };
    std::vector<char> corrupt = bytes;
    corrupt[bytes.size() - 20] ^= 0x5a;  // inside IDAT: its CRC no longer matches
    std::vector<char> ascii = bytes;
    ascii[7] = 'A';  // the signature's last byte: libpng printed "corrupted by ASCII
                     // conversion" (found by fuzz_image)
    const std::vector<std::pair<std::string, std::string>> cases = {
        {write("cut70.png", std::vector<char>(bytes.begin(), bytes.begin() + 70)), "truncated PNG"},
        {write("cut12.png", std::vector<char>(bytes.begin(), bytes.end() - 12)), "truncated PNG"},
        {write("cut3.png", std::vector<char>(bytes.begin(), bytes.end() - 3)), "truncated PNG"},
        {write("crc.png", corrupt), "CRC mismatch"},
        {write("ascii.png", ascii), "corrupt PNG signature"},
        {write("sig5.png", std::vector<char>(bytes.begin(), bytes.begin() + 5)),
         "corrupt PNG signature"}};
    expect_read_errors(cases);
    EXPECT_EQ(read_image(full).width(), 32);
}

// libjpeg fills a JPEG cut short with grey after a warning; it is an error here, as a cut
// PNG is. Bytes after the end-of-image marker (cameras append them) are allowed.
TEST(ImageIo, TruncatedJpegsAreErrors) {
    TempDir dir;
    Image img(48, 40, 3);
    for (size_t k = 0; k < img.data().size(); ++k) img.data()[k] = float(k % 11) / 11.f;
    const std::string full = dir.file("full.jpg");
    write_ldr(full, img, {0.f, false, 8});
    std::ifstream in(full, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 400u);
    auto write = [&](const std::string &name, const std::vector<char> &b) {
        std::ofstream(dir.file(name), std::ios::binary).write(b.data(), std::streamsize(b.size()));
        return dir.file(name);
    };
    const std::vector<std::pair<std::string, std::string>> cases = {
        {write("cut_data.jpg", std::vector<char>(bytes.begin(), bytes.end() - 40)),
         "truncated JPEG (it ends inside its image data"},
        {write("cut_eoi.jpg", std::vector<char>(bytes.begin(), bytes.end() - 2)),
         "truncated JPEG (it ends inside its image data"},
        {write("cut_header.jpg", std::vector<char>(bytes.begin(), bytes.begin() + 25)),
         "truncated JPEG"},
        {write("soi_eoi.jpg", std::vector<char>{char(0xFF), char(0xD8), char(0xFF), char(0xD9)}),
         "corrupt JPEG (it ends before its image data)"}};
    expect_read_errors(cases);
    std::vector<char> trailing = bytes;
    trailing.insert(trailing.end(), {'e', 'x', 't', 'r', 'a'});
    const Image back = read_image(write("trailing.jpg", trailing));
    EXPECT_EQ(back.width(), 48);
    EXPECT_EQ(read_image(full).height(), 40);
}

// -------------------------------------------------------------------------------------
// PNG headers and image data, Radiance HDR scanlines (check_image_bytes)
//
// PNGs are written here byte by byte: chunk CRCs by zlib's crc32 and image data by zlib's
// compress, independently of the product's own CRC and inflate walk.

using namespace test_png;

void write_bytes_to(const std::string &path, const std::string &bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// Hand-written valid PNGs of every 8/16-bit colour type, palette and Adam7 (sizes with
// empty passes included) read with their stored values.
TEST(ImageIo, ValidPngsOfEveryKindReadWithTheirPixels) {
    TempDir dir;
    struct Kind {
        int colour, channels, depth;
        bool adam7;
        int w, h;
    };
    const std::vector<Kind> kinds = {
        {0, 1, 8, false, 7, 5},  {0, 1, 16, false, 6, 3}, {4, 2, 8, false, 5, 4},
        {4, 2, 16, false, 3, 3}, {2, 3, 8, false, 9, 6},  {2, 3, 16, false, 4, 7},
        {6, 4, 8, false, 5, 5},  {6, 4, 16, false, 3, 2}, {2, 3, 8, true, 1, 1},
        {2, 3, 8, true, 3, 5},   {6, 4, 16, true, 9, 10}, {0, 1, 8, true, 17, 2}};
    for (const Kind &k : kinds) {
        const int max = k.depth == 16 ? 65535 : 255;
        auto code = [&](int x, int y, int c) {
            return (x * 37 + y * 101 + c * 53) * 97 % (max + 1);
        };
        const std::string path = dir.file("c" + std::to_string(k.colour) + "_" +
                                          std::to_string(k.depth) + (k.adam7 ? "_i" : "") + "_" +
                                          std::to_string(k.w) + "x" + std::to_string(k.h) + ".png");
        write_bytes_to(
            path, png_file(ihdr_bytes(k.w, k.h, k.depth, k.colour, k.adam7),
                           zlib_compress(png_raw(k.w, k.h, k.channels, k.depth, k.adam7, code))));
        testing::internal::CaptureStderr();
        const Image img = read_image(path);
        EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << path;
        ASSERT_EQ(img.width(), k.w) << path;
        ASSERT_EQ(img.height(), k.h) << path;
        ASSERT_EQ(img.channels(), k.channels) << path;
        int wrong = 0;
        for (int y = 0; y < k.h; ++y)
            for (int x = 0; x < k.w; ++x)
                for (int c = 0; c < k.channels; ++c)
                    wrong += std::lround(img.at(x, y, c) * max) != code(x, y, c);
        EXPECT_EQ(wrong, 0) << path;
    }
    // Palette (8-bit indices, and 2-bit indices packed four to a byte).
    std::string plte;
    for (int i = 0; i < 4; ++i)
        plte += std::string{char(10 + 60 * i), char(200 - 50 * i), char(7 * i)};
    const std::string pal8 = dir.file("pal8.png"), pal2 = dir.file("pal2.png");
    write_bytes_to(pal8,
                   png_file(ihdr_bytes(5, 3, 8, 3, 0),
                            zlib_compress(png_raw(5, 3, 1, 8, false,
                                                  [](int x, int y, int) { return (x + y) % 4; })),
                            plte));
    // 2-bit: 5 pixels per row in 2 bytes, indices (x + y) % 4 from the high bits down.
    std::string raw2;
    for (int y = 0; y < 3; ++y) {
        int b[2] = {0, 0};
        for (int x = 0; x < 5; ++x) b[x / 4] |= ((x + y) % 4) << (6 - 2 * (x % 4));
        raw2 += std::string{'\0', char(b[0]), char(b[1])};
    }
    write_bytes_to(pal2, png_file(ihdr_bytes(5, 3, 2, 3, 0), zlib_compress(raw2), plte));
    for (const std::string &path : {pal8, pal2}) {
        const Image img = read_image(path);
        ASSERT_EQ(img.channels(), 3) << path;
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 5; ++x)
                for (int c = 0; c < 3; ++c)
                    EXPECT_EQ(std::lround(img.at(x, y, c) * 255),
                              (unsigned char)plte[size_t(3 * ((x + y) % 4) + c)])
                        << path << " " << x << "," << y;
    }
    // OIIO's own 8- and 16-bit RGBA output still reads back.
    Image rgba = pattern_image(20, 9, 4, 0.02f, 0.f);
    const std::string own = dir.file("own.png");
    write_ldr(own, rgba, {0.f, false, 16});
    EXPECT_NEAR(read_image(own).at(19, 8, 3), rgba.at(19, 8, 3), 1e-4f);
}

// Headers that break the PNG spec and image data that does not fit the header: libpng
// printed "libpng error: Invalid IHDR data" / "bad adaptive filter value" on stderr before
// our line (found by scripts/sweep_adversarial.py, family images).
TEST(ImageIo, PngHeadersAndImageDataAreChecked) {
    TempDir dir;
    auto rgb = [](int w, int h, bool adam7 = false) {
        return png_raw(w, h, 3, 8, adam7,
                       [](int x, int y, int c) { return (x + 2 * y + c) % 256; });
    };
    const std::string good16 = zlib_compress(rgb(16, 16));
    std::string bad_filter = rgb(16, 16);
    bad_filter[size_t(5 * (1 + 48))] = 5;  // row 6's filter type
    std::vector<std::pair<std::string, std::string>> cases;
    auto add = [&](const std::string &name, const std::string &bytes, const std::string &needle) {
        write_bytes_to(dir.file(name), bytes);
        cases.push_back({dir.file(name), needle});
    };
    add("zero.png", png_file(ihdr_bytes(0, 0, 8, 2, 0), good16),
        "corrupt PNG (its header declares a 0x0 image)");
    add("wide.png", png_file(ihdr_bytes(2147483647, 1, 8, 2, 0), good16),
        "image size 2147483647x1 is too large (at most 65536 per side and 2^31 pixels)");
    add("tall.png", png_file(ihdr_bytes(1, 2147483647, 8, 2, 0), good16),
        "image size 1x2147483647 is too large");
    add("ihdr12.png",
        "\x89PNG\r\n\x1a\n" + png_chunk("IHDR", ihdr_bytes(16, 16, 8, 2, 0).substr(0, 12)) +
            png_chunk("IDAT", good16) + png_chunk("IEND", ""),
        "corrupt PNG (its IHDR chunk has 12 bytes, not 13)");
    add("depth3.png", png_file(ihdr_bytes(16, 16, 3, 2, 0), good16),
        "corrupt PNG (bit depth 3 with colour type 2");
    add("rgb4.png", png_file(ihdr_bytes(16, 16, 4, 2, 0), good16),
        "corrupt PNG (bit depth 4 with colour type 2");
    add("pal16.png", png_file(ihdr_bytes(16, 16, 16, 3, 0), good16, std::string(3, 'x')),
        "corrupt PNG (bit depth 16 with colour type 3");
    add("colour5.png", png_file(ihdr_bytes(16, 16, 8, 5, 0), good16), "corrupt PNG (colour type 5");
    add("compress1.png", png_file(ihdr_bytes(16, 16, 8, 2, 0, 1), good16),
        "corrupt PNG (compression method 1");
    add("filter1.png", png_file(ihdr_bytes(16, 16, 8, 2, 0, 0, 1), good16), "filter method 1");
    add("interlace2.png", png_file(ihdr_bytes(16, 16, 8, 2, 2), good16),
        "corrupt PNG (interlace method 2");
    add("small_data.png", png_file(ihdr_bytes(16, 16, 8, 2, 0), zlib_compress(rgb(16, 8))),
        "truncated PNG (its image data ends in row 9 of 16)");
    // 12x12 data under a 16x16 header: row 2 starts at byte 49, a sample of value 7.
    add("narrow_data.png", png_file(ihdr_bytes(16, 16, 8, 2, 0), zlib_compress(rgb(12, 12))),
        "corrupt PNG (row 2 of 16 has filter type 7; 0 to 4 exist)");
    // 784 bytes of zeros (16 rows of 1 + 48) under an Adam7 header that needs 798.
    add("adam7_short.png",
        png_file(ihdr_bytes(16, 16, 8, 2, 1), zlib_compress(std::string(16 * 49, '\0'))),
        "truncated PNG (its image data ends in row 8 of 8 in Adam7 pass 7)");
    add("filter5.png", png_file(ihdr_bytes(16, 16, 8, 2, 0), zlib_compress(bad_filter)),
        "corrupt PNG (row 6 of 16 has filter type 5; 0 to 4 exist)");
    add("not_zlib.png", png_file(ihdr_bytes(16, 16, 8, 2, 0), std::string(64, 'z')),
        "corrupt PNG (its image data does not inflate: ");
    add("cut_stream.png",
        png_file(ihdr_bytes(16, 16, 8, 2, 0), good16.substr(0, good16.size() / 2)),
        "truncated PNG (its image data ends in row");
    add("no_adler.png", png_file(ihdr_bytes(16, 16, 8, 2, 0), good16.substr(0, good16.size() - 4)),
        "truncated PNG (its image data ends before its zlib stream does)");
    add("no_idat.png",
        "\x89PNG\r\n\x1a\n" + png_chunk("IHDR", ihdr_bytes(16, 16, 8, 2, 0)) +
            png_chunk("IEND", ""),
        "corrupt PNG (no IDAT chunk");
    expect_read_errors(cases);

    // Surplus data (a 17th row, bytes after the zlib stream) is allowed, as libpng allows
    // it; so is the data split over several IDAT chunks. The in-memory check (glTF
    // embedded images) names its image.
    write_bytes_to(dir.file("long.png"),
                   png_file(ihdr_bytes(16, 16, 8, 2, 0), zlib_compress(rgb(16, 17))));
    EXPECT_EQ(std::lround(read_image(dir.file("long.png")).at(3, 15, 1) * 255), 3 + 30 + 1);
    write_bytes_to(dir.file("trail.png"), png_file(ihdr_bytes(16, 16, 8, 2, 0), good16 + "xx"));
    EXPECT_EQ(read_image(dir.file("trail.png")).height(), 16);
    std::string split = "\x89PNG\r\n\x1a\n" + png_chunk("IHDR", ihdr_bytes(16, 16, 8, 2, 0));
    for (size_t at = 0; at < good16.size(); at += 7)
        split += png_chunk("IDAT", good16.substr(at, 7));
    split += png_chunk("IEND", "");
    write_bytes_to(dir.file("split.png"), split);
    const Image img = read_image(dir.file("split.png"));
    EXPECT_EQ(std::lround(img.at(15, 15, 2) * 255), (15 + 30 + 2) % 256);
    const std::string bad = png_file(ihdr_bytes(16, 16, 8, 2, 0), zlib_compress(bad_filter));
    EXPECT_EQ(error_of([&] {
                  check_image_bytes(reinterpret_cast<const unsigned char *>(bad.data()), bad.size(),
                                    "image[3]");
              }),
              "image[3]: corrupt PNG (row 6 of 16 has filter type 5; 0 to 4 exist)");
}

std::string read_bytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// A Radiance file written by OIIO (run-length encoded scanlines), w×h RGB.
std::string oiio_hdr(const std::string &path, int w, int h) {
    std::vector<float> px(size_t(w) * size_t(h) * 3);
    for (size_t i = 0; i < px.size(); ++i) px[i] = 0.05f + float(i % 23) * 0.37f;
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out && out->open(path, OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
    return read_bytes(path);
}

// A cut Radiance file read as success with the rest of the image zero (found by
// scripts/sweep_adversarial.py: texture_hdr_truncated_at_75/150/270).
TEST(ImageIo, RadianceHdrScanlinesAreChecked) {
    TempDir dir;
    const std::string full = dir.file("full.hdr");
    const std::string bytes = oiio_hdr(full, 40, 12);
    // Valid: read_image gives exactly what OIIO itself reads.
    {
        auto in = OIIO::ImageInput::open(full);
        ASSERT_TRUE(in);
        std::vector<float> ref(40 * 12 * 3);
        ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, ref.data()));
        const Image img = read_image(full);
        ASSERT_EQ(img.width(), 40);
        ASSERT_EQ(img.height(), 12);
        for (size_t i = 0; i < ref.size(); ++i) ASSERT_EQ(img.data()[i], ref[i]) << i;
        // The file really is run-length encoded (2, 2, 0, 40 after the header).
        ASSERT_NE(bytes.find(std::string("\n\x02\x02\x00\x28", 5)), std::string::npos);
    }
    const size_t data_at = bytes.find("+X 40\n") + 6;
    std::vector<std::pair<std::string, std::string>> cases;
    auto add = [&](const std::string &name, const std::string &b, const std::string &needle) {
        write_bytes_to(dir.file(name), b);
        cases.push_back({dir.file(name), needle});
    };
    add("cut_first.hdr", bytes.substr(0, data_at + 10),
        "truncated Radiance HDR (it ends in scanline 1 of 12)");
    add("cut_mid.hdr", bytes.substr(0, data_at + (bytes.size() - data_at) / 2),
        "truncated Radiance HDR (it ends in scanline ");
    add("cut_last.hdr", bytes.substr(0, bytes.size() - 1),
        "truncated Radiance HDR (it ends in scanline 12 of 12)");
    add("no_data.hdr", bytes.substr(0, data_at),
        "truncated Radiance HDR (it ends in scanline 1 of 12)");
    std::string wrong_width = bytes;
    wrong_width[data_at + 3] = 41;
    add("width41.hdr", wrong_width,
        "corrupt Radiance HDR (scanline 1 says it is 41 pixels wide, not 40)");
    // Flat pixels (a width below 8 cannot be run-length encoded).
    const std::string flat_head = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 3 +X 4\n";
    std::string flat = flat_head;
    for (int i = 0; i < 12; ++i) flat += std::string{char(100 + i), char(50), char(20), char(129)};
    add("flat_cut.hdr", flat.substr(0, flat.size() - 20),
        "truncated Radiance HDR (it ends in scanline 2 of 3)");
    // One new-style scanline of width 8 whose red packets cover 9 pixels.
    const std::string rle_head = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 8\n";
    std::string over = rle_head + std::string("\x02\x02\x00\x08", 4) + std::string("\x85\x10", 2) +
                       std::string("\x04\x01\x02\x03\x04", 5);
    add("packet_over.hdr", over,
        "corrupt Radiance HDR (a packet of 4 pixels in scanline 1 runs past its 8 pixels)");
    expect_read_errors(cases);

    write_bytes_to(dir.file("flat.hdr"), flat);
    const Image img = read_image(dir.file("flat.hdr"));
    EXPECT_EQ(img.width(), 4);
    // RGBE (111, 50, 20, 129): red is 111 × 2^(129 − 136) (give or take half a step).
    EXPECT_NEAR(img.at(3, 2, 0), 111.f / 128.f, 0.01f);
    // A valid new-style scanline: runs and literals adding up to 8 in every channel.
    const std::string rle = rle_head + std::string("\x02\x02\x00\x08", 4) +
                            std::string("\x88\x40", 2) + std::string("\x88\x20", 2) +
                            std::string("\x03\x01\x02\x03\x85\x10", 6) + std::string("\x88\x81", 2);
    write_bytes_to(dir.file("rle.hdr"), rle);
    EXPECT_EQ(read_image(dir.file("rle.hdr")).width(), 8);
    // In memory, the header is the check's own: a resolution line it cannot read.
    const std::string odd = "#?RADIANCE\n\n-Y 2 *X 8\n";
    EXPECT_EQ(error_of([&] {
                  check_image_bytes(reinterpret_cast<const unsigned char *>(odd.data()), odd.size(),
                                    "image[0]");
              }),
              "image[0]: corrupt Radiance HDR (its resolution line '-Y 2 *X 8' is not like "
              "'-Y <height> +X <width>')");
}

}  // namespace
}  // namespace microsculpt
