// tests/core/test_image_io.cpp — image reading and writing: multi-layer EXR (names and
// values, float and half), PNG 8/16-bit and JPEG with exposure, sRGB and rounding, read
// errors (missing, corrupt, absurd sizes, non-finite pixels), atomic writes (failures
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
    EXPECT_EQ(read_with_oiio(dir.file("a.PNG")).spec.get_string_attribute("oiio:ColorSpace"),
              "Linear");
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

}  // namespace
}  // namespace microsculpt
