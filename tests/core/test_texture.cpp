// tests/core/test_texture.cpp — glTF texture lookups (bilinear between texel centres,
// wrap modes, nearest, channel expansion), KHR_texture_transform and the sRGB curves.
// Test images have power-of-two sizes where exactness is claimed, so (x + 0.5)/W is
// exact in float and the expected values are exact too.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "util/image.h"
#include "util/texture.h"

namespace microsculpt {
namespace {

/// W×H grey image with value x + 10·y.
std::shared_ptr<const Image> ramp_image(int w, int h) {
    auto img = std::make_shared<Image>(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img->at(x, y, 0) = Float(x + 10 * y);
    return img;
}

/// 4×1 grey image [0, 1, 2, 3]: along u only.
std::shared_ptr<const Image> row_image() { return ramp_image(4, 1); }

Texture make_texture(std::shared_ptr<const Image> img, WrapMode s, WrapMode t,
                     bool nearest = false) {
    Texture tex;
    tex.image = std::move(img);
    tex.wrap_s = s;
    tex.wrap_t = t;
    tex.nearest = nearest;
    return tex;
}

Float sample_r(const Texture &tex, Float u, Float v = 0.5f) { return tex.sample({u, v}).x; }

TEST(Texture, BilinearIsExactAtTexelCentres) {
    const int w = 8, h = 4;
    Texture tex = make_texture(ramp_image(w, h), WrapMode::Repeat, WrapMode::Repeat);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Vec4f c = tex.sample({(x + 0.5f) / w, (y + 0.5f) / h});
            EXPECT_EQ(c.x, Float(x + 10 * y)) << x << "," << y;
            EXPECT_EQ(c.y, c.x);
            EXPECT_EQ(c.z, c.x);
            EXPECT_EQ(c.w, 1.f);
        }
}

TEST(Texture, BilinearNonPowerOfTwoCentres) {
    // (x + 0.5)/W is inexact for W = 3, 5: allow a few ulps of the largest value (42).
    Texture tex = make_texture(ramp_image(3, 5), WrapMode::ClampToEdge, WrapMode::ClampToEdge);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 3; ++x)
            EXPECT_NEAR(sample_r(tex, (x + 0.5f) / 3.f, (y + 0.5f) / 5.f), Float(x + 10 * y),
                        1e-5f);
}

TEST(Texture, BilinearHalfwayAndInterior) {
    const int w = 8, h = 4;
    Texture tex = make_texture(ramp_image(w, h), WrapMode::ClampToEdge, WrapMode::ClampToEdge);
    // Halfway between horizontal neighbours: u = (x + 1)/W.
    for (int x = 0; x + 1 < w; ++x)
        EXPECT_EQ(sample_r(tex, Float(x + 1) / w, 1.5f / h), x + 0.5f + 10.f);
    // Halfway between vertical neighbours.
    for (int y = 0; y + 1 < h; ++y)
        EXPECT_EQ(sample_r(tex, 2.5f / w, Float(y + 1) / h), 2.f + 10.f * (y + 0.5f));
    // Corner shared by four texels: the mean of (2,1), (3,1), (2,2), (3,2).
    EXPECT_EQ(sample_r(tex, 3.f / w, 2.f / h), (12.f + 13.f + 22.f + 23.f) / 4.f);
    // A generic interior point: fractions (0.25, 0.75) from texel (4, 1).
    Float expected = (1 - 0.75f) * ((1 - 0.25f) * 14.f + 0.25f * 15.f) +
                     0.75f * ((1 - 0.25f) * 24.f + 0.25f * 25.f);
    EXPECT_NEAR(sample_r(tex, (4.5f + 0.25f) / w, (1.5f + 0.75f) / h), expected, 1e-5f);
    // The ramp is linear, so bilinear reproduces it anywhere between centres.
    EXPECT_NEAR(sample_r(tex, 0.3f, 0.6f), (0.3f * w - 0.5f) + 10.f * (0.6f * h - 0.5f), 2e-5f);
}

TEST(Texture, RepeatWrap) {
    Texture tex = make_texture(row_image(), WrapMode::Repeat, WrapMode::Repeat);
    // At the borders the lookup blends the last and first texels.
    EXPECT_EQ(sample_r(tex, 0.f), 1.5f);
    EXPECT_EQ(sample_r(tex, 1.f), 1.5f);
    EXPECT_EQ(sample_r(tex, -1.f), 1.5f);
    // Beyond the borders the image repeats with period 1.
    EXPECT_EQ(sample_r(tex, 1.125f), 0.f);
    EXPECT_EQ(sample_r(tex, 2.375f), 1.f);
    EXPECT_EQ(sample_r(tex, -0.875f), 0.f);
    EXPECT_EQ(sample_r(tex, -0.125f), 3.f);
    EXPECT_EQ(sample_r(tex, -3.375f), 2.f);
    // Quarter of a texel right of the last centre: 3 → 0 by a quarter.
    EXPECT_EQ(sample_r(tex, 0.9375f), 2.25f);
    // A large coordinate stays well defined (reduced before indexing).
    EXPECT_EQ(sample_r(tex, 1024.625f), 2.f);
}

TEST(Texture, ClampToEdgeWrap) {
    Texture tex = make_texture(row_image(), WrapMode::ClampToEdge, WrapMode::ClampToEdge);
    EXPECT_EQ(sample_r(tex, 0.f), 0.f);
    EXPECT_EQ(sample_r(tex, 0.0625f), 0.f);  // inside the half texel before centre 0
    EXPECT_EQ(sample_r(tex, 1.f), 3.f);
    EXPECT_EQ(sample_r(tex, -5.f), 0.f);
    EXPECT_EQ(sample_r(tex, 7.f), 3.f);
    EXPECT_EQ(sample_r(tex, -1e30f), 0.f);
    EXPECT_EQ(sample_r(tex, 1e30f), 3.f);
    EXPECT_EQ(sample_r(tex, 0.5f), 1.5f);
}

TEST(Texture, MirroredRepeatWrap) {
    Texture tex = make_texture(row_image(), WrapMode::MirroredRepeat, WrapMode::MirroredRepeat);
    // At u = 0 and u = 1 the mirror image of the edge texel meets the edge texel.
    EXPECT_EQ(sample_r(tex, 0.f), 0.f);
    EXPECT_EQ(sample_r(tex, 1.f), 3.f);
    // [1, 2) is the image reversed: centres at 1.125, 1.375, ... hold 3, 2, 1, 0.
    EXPECT_EQ(sample_r(tex, 1.125f), 3.f);
    EXPECT_EQ(sample_r(tex, 1.375f), 2.f);
    EXPECT_EQ(sample_r(tex, 1.875f), 0.f);
    EXPECT_EQ(sample_r(tex, 1.25f), 2.5f);
    // Period 2, and negative u mirrors about 0.
    EXPECT_EQ(sample_r(tex, 2.125f), 0.f);
    EXPECT_EQ(sample_r(tex, -0.125f), 0.f);
    EXPECT_EQ(sample_r(tex, -0.375f), 1.f);
    EXPECT_EQ(sample_r(tex, -1.125f), 3.f);
    EXPECT_EQ(sample_r(tex, 2.f), 0.f);
}

TEST(Texture, WrapModesArePerAxis) {
    // 4×4 ramp: repeat along u, clamp along v.
    Texture tex = make_texture(ramp_image(4, 4), WrapMode::Repeat, WrapMode::ClampToEdge);
    EXPECT_EQ(sample_r(tex, 1.125f, 1.125f), 30.f);  // u wraps to texel 0, v clamps to 3
    EXPECT_EQ(sample_r(tex, -0.125f, -2.f), 3.f);    // u wraps to texel 3, v clamps to 0
    tex.wrap_s = WrapMode::ClampToEdge;
    tex.wrap_t = WrapMode::MirroredRepeat;
    EXPECT_EQ(sample_r(tex, 5.f, 1.125f), 33.f);    // u clamps to 3, v mirrors to 3
    EXPECT_EQ(sample_r(tex, -5.f, -0.375f), 10.f);  // u clamps to 0, v mirrors to 1
}

TEST(Texture, NearestPicksTheContainingTexel) {
    Texture tex = make_texture(ramp_image(4, 4), WrapMode::Repeat, WrapMode::Repeat, true);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            // Anywhere inside the texel, not only at its centre.
            for (Float fx : {0.01f, 0.5f, 0.99f})
                EXPECT_EQ(sample_r(tex, (x + fx) / 4.f, (y + 1.f - fx) / 4.f), Float(x + 10 * y));
        }
    EXPECT_EQ(sample_r(tex, 1.1f, 0.1f), 0.f);
    EXPECT_EQ(sample_r(tex, -0.1f, 0.1f), 3.f);
    tex.wrap_s = WrapMode::ClampToEdge;
    EXPECT_EQ(sample_r(tex, -3.f, 0.1f), 0.f);
    EXPECT_EQ(sample_r(tex, 3.f, 0.1f), 3.f);
    tex.wrap_s = WrapMode::MirroredRepeat;
    EXPECT_EQ(sample_r(tex, 1.1f, 0.1f), 3.f);
    EXPECT_EQ(sample_r(tex, 1.9f, 0.1f), 0.f);
    EXPECT_EQ(sample_r(tex, -0.1f, 0.1f), 0.f);
}

TEST(Texture, ChannelExpansion) {
    const Vec2f centre(0.25f, 0.25f);  // texel (0,0) of a 2×2 image
    auto grey = std::make_shared<Image>(2, 2, 1, 0.3f);
    auto grey_alpha = std::make_shared<Image>(2, 2, 2);
    auto rgb = std::make_shared<Image>(2, 2, 3);
    auto rgba = std::make_shared<Image>(2, 2, 4);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) {
            grey_alpha->at(x, y, 0) = 0.6f;
            grey_alpha->at(x, y, 1) = 0.25f;
            for (int c = 0; c < 3; ++c) rgb->at(x, y, c) = 0.1f * (c + 1);
            for (int c = 0; c < 4; ++c) rgba->at(x, y, c) = 0.2f * (c + 1);
        }
    auto check = [&](std::shared_ptr<const Image> img, Vec4f expected) {
        for (bool nearest : {false, true}) {
            Texture tex = make_texture(img, WrapMode::Repeat, WrapMode::Repeat, nearest);
            Vec4f c = tex.sample(centre);
            for (int i = 0; i < 4; ++i)
                EXPECT_EQ(c[i], expected[i]) << img->channels() << " channels, " << i;
        }
    };
    check(grey, Vec4f(0.3f, 0.3f, 0.3f, 1.f));
    check(grey_alpha, Vec4f(0.6f, 0.6f, 0.6f, 0.25f));
    check(rgb, Vec4f(0.1f, 0.2f, 0.3f, 1.f));
    check(rgba, Vec4f(0.2f, 0.4f, 0.6f, 0.8f));
}

TEST(Texture, RgbaChannelsInterpolateIndependently) {
    auto img = std::make_shared<Image>(2, 1, 4);
    for (int c = 0; c < 4; ++c) {
        img->at(0, 0, c) = Float(c);
        img->at(1, 0, c) = Float(10 * (c + 1));
    }
    Texture tex = make_texture(img, WrapMode::ClampToEdge, WrapMode::ClampToEdge);
    Vec4f c = tex.sample({0.5f, 0.5f});  // halfway between the two centres
    EXPECT_EQ(c, Vec4f(5.f, 10.5f, 16.f, 21.5f));
}

TEST(Texture, TransformIdentityAndSimpleCases) {
    TextureRef ref;
    EXPECT_EQ(ref.transform({0.3f, -2.7f}), Vec2f(0.3f, -2.7f));
    ref.offset = {0.5f, 0.25f};
    EXPECT_EQ(ref.transform({0.25f, 0.5f}), Vec2f(0.75f, 0.75f));
    ref.offset = {0.f, 0.f};
    ref.scale = {2.f, 0.5f};
    EXPECT_EQ(ref.transform({0.25f, 0.5f}), Vec2f(0.5f, 0.25f));
    // Spec example: flip the T axis (bottom-left origin).
    ref.offset = {0.f, 1.f};
    ref.scale = {1.f, -1.f};
    EXPECT_EQ(ref.transform({0.25f, 0.25f}), Vec2f(0.25f, 0.75f));
}

TEST(Texture, TransformRotationSign) {
    // Positive rotation turns the uvs counter-clockwise as drawn in the v-down uv plane:
    // +u goes to −v (up), +v goes to +u.
    TextureRef ref;
    ref.rotation = kPiOver2;
    Vec2f a = ref.transform({1.f, 0.f});
    EXPECT_NEAR(a.x, 0.f, 1e-7f);
    EXPECT_NEAR(a.y, -1.f, 1e-7f);
    Vec2f b = ref.transform({0.f, 1.f});
    EXPECT_NEAR(b.x, 1.f, 1e-7f);
    EXPECT_NEAR(b.y, 0.f, 1e-7f);
}

TEST(Texture, TransformSpecExampleSelectsLowerLeftQuadrant) {
    // KHR_texture_transform README: offset [0, 1], rotation π/2, scale [0.5, 0.5] uses
    // only the lower-left quadrant of the image. Corners of the unit square map to:
    TextureRef ref;
    ref.offset = {0.f, 1.f};
    ref.rotation = 1.57079632679f;
    ref.scale = {0.5f, 0.5f};
    const Vec2f in[4] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    const Vec2f out[4] = {{0, 1}, {0, 0.5f}, {0.5f, 1}, {0.5f, 0.5f}};
    for (int i = 0; i < 4; ++i) {
        Vec2f r = ref.transform(in[i]);
        EXPECT_NEAR(r.x, out[i].x, 1e-7f) << i;
        EXPECT_NEAR(r.y, out[i].y, 1e-7f) << i;
    }
}

TEST(Texture, TransformGeneralCaseAgainstHandComputed) {
    // scale (2, 0.5), rotation 0.3, offset (0.1, −0.2) applied to (0.25, 0.75):
    // S·uv = (0.5, 0.375); R: (c·0.5 + s·0.375, −s·0.5 + c·0.375); + offset.
    TextureRef ref;
    ref.offset = {0.1f, -0.2f};
    ref.rotation = 0.3f;
    ref.scale = {2.f, 0.5f};
    Vec2f r = ref.transform({0.25f, 0.75f});
    // A handful of float roundings of values below 1: a few 1e-7.
    EXPECT_NEAR(r.x, 0.6884883220608052f, 4e-7f);
    EXPECT_NEAR(r.y, 0.010491080091432486f, 4e-7f);
}

TEST(Texture, SrgbKnownValues) {
    EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404114048223255f, 2e-7f);
    EXPECT_NEAR(srgb_to_linear(128.f / 255.f), 0.21586050011389926f, 2e-7f);
    EXPECT_NEAR(srgb_to_linear(0.8f), 0.6038273388553378f, 2e-7f);
    EXPECT_NEAR(linear_to_srgb(0.18f), 0.46135612950044164f, 2e-7f);
    EXPECT_EQ(srgb_to_linear(0.f), 0.f);
    EXPECT_EQ(linear_to_srgb(0.f), 0.f);
    EXPECT_NEAR(srgb_to_linear(1.f), 1.f, 1e-7f);
    EXPECT_NEAR(linear_to_srgb(1.f), 1.f, 1e-7f);
    // Linear segment below the break points.
    EXPECT_FLOAT_EQ(srgb_to_linear(0.02f), 0.02f / 12.92f);
    EXPECT_FLOAT_EQ(linear_to_srgb(0.001f), 0.001f * 12.92f);
    // The two pieces meet at the break points (to the standard's 4-digit constants).
    EXPECT_NEAR(srgb_to_linear(0.04045f), 0.0031308049535603713f, 1e-9f);
    EXPECT_NEAR(srgb_to_linear(0.04046f), 0.0031315946847454176f, 2e-9f);  // power piece
    EXPECT_NEAR(linear_to_srgb(0.0031308f), 0.040449936f, 1e-7f);
    EXPECT_NEAR(linear_to_srgb(0.0031309f), 0.04045117746199647f, 1e-7f);  // power piece
    // Not the 2.2 gamma approximation: 0.5^2.2 = 0.2176.
    EXPECT_GT(std::abs(srgb_to_linear(0.5f) - 0.2176376f), 3e-3f);
}

TEST(Texture, SrgbRoundTripAndMonotonic) {
    Float max_err = 0, prev = -1;
    for (int i = 0; i <= 4096; ++i) {
        Float x = i / 4096.f;
        Float lin = srgb_to_linear(x);
        EXPECT_GT(lin, prev) << x;
        prev = lin;
        max_err = std::max(max_err, std::abs(linear_to_srgb(lin) - x));
        max_err = std::max(max_err, std::abs(srgb_to_linear(linear_to_srgb(x)) - x));
    }
    EXPECT_LT(max_err, 1e-6f);
}

}  // namespace
}  // namespace microsculpt
