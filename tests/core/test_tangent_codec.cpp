// tests/core/test_tangent_codec.cpp — the codec's own pieces (field/tangent_codec.h): the
// rotation that is applied when decoding and undone when encoding, the zero-RG rule, the
// neutral texels, and the stored direction of a degenerate groove. Values by hand.
#include <gtest/gtest.h>

#include "field/tangent_codec.h"

namespace microsculpt {
namespace {

void expect_vec2(const Vec2f &a, const Vec2f &b, Float tol = 1e-6f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
}

TEST(TangentCodec, RotationIsAppliedWhenDecodingAndUndoneWhenEncoding) {
    const KhrRotation quarter(kPiOver2);
    expect_vec2(apply_rotation(Vec2f(1, 0), quarter), Vec2f(0, 1));
    expect_vec2(undo_rotation(Vec2f(0, 1), quarter), Vec2f(1, 0));
    const KhrRotation r(0.7f);
    const Vec2f d(0.6f, -0.8f);
    expect_vec2(undo_rotation(apply_rotation(d, r), r), d);

    // n = +Z, T = +X, B = +Y: groove +X has stretch +Y, tangent-space (0, 1); a texture for a
    // rotation of 90° stores it turned by −90°: (1, 0); decoding turns it back.
    TangentFrame f;
    ASSERT_TRUE(make_tangent_frame(Vec3f(0, 0, 1), Vec3f(1, 0, 0), 1.f, &f));
    expect_vec2(groove_to_tangent_space(Vec3f(1, 0, 0), f, false), Vec2f(0, 1));
    expect_vec2(groove_to_stored_direction(Vec3f(1, 0, 0), f, false, quarter), Vec2f(1, 0));
    expect_vec2(groove_to_khr_direction(Vec3f(1, 0, 0), quarter, f), Vec2f(1, 0));
    Vec3f g;
    ASSERT_TRUE(stored_direction_to_groove(Vec2f(1, 0), f, false, quarter, &g));
    EXPECT_NEAR(g.x, 1.f, 1e-6f);
    EXPECT_NEAR(std::abs(g.y) + std::abs(g.z), 0.f, 1e-6f);
    // A degenerate groove (along n) is the default (1, 0), the rotation undone like any.
    expect_vec2(groove_to_stored_direction(Vec3f(0, 0, 1), f, false, quarter), Vec2f(0, -1));
    expect_vec2(groove_to_khr_direction(Vec3f(0, 0, 1), KhrRotation(), f), Vec2f(1, 0));
}

TEST(TangentCodec, ZeroRgRule) {
    EXPECT_EQ(khr_rg_vector(Vec2f(0.5f, 0.5f)), Vec2f(0.f));
    EXPECT_EQ(khr_rg_vector(Vec2f(1.f, 0.f)), Vec2f(1.f, -1.f));
    EXPECT_FALSE(khr_vector_has_direction(Vec2f(0.f)));
    EXPECT_FALSE(khr_vector_has_direction(Vec2f(1e-7f, 0.f)));  // |v|² = 1e-14
    EXPECT_TRUE(khr_vector_has_direction(Vec2f(1e-5f, 0.f)));   // |v|² = 1e-10
    EXPECT_EQ(decode_khr_direction(Vec2f(0.5f, 0.5f)), Vec2f(1.f, 0.f));
    expect_vec2(decode_khr_direction(Vec2f(0.5f, 0.75f)), Vec2f(0.f, 1.f));
    Vec2f d;
    Float s;
    EXPECT_FALSE(decode_khr(Vec3f(0.5f, 0.5f, 0.3f), &d, &s));
    EXPECT_EQ(d, Vec2f(1.f, 0.f));
    EXPECT_EQ(s, 0.3f);
    EXPECT_EQ(khr_texel_to_field(Vec3f(0.5f, 0.5f, 0.3f)), Vec3f(0.f, 0.f, 0.3f));
    // (0.5, 1): direction (0, 1), θ = 90°, doubled (cos 180°, sin 180°) = (−1, 0).
    Vec3f t = khr_texel_to_field(Vec3f(0.5f, 1.f, 0.9f));
    EXPECT_NEAR(t.x, -1.f, 1e-6f);
    EXPECT_NEAR(t.y, 0.f, 1e-6f);
    EXPECT_EQ(t.z, 0.9f);
    // A field texel with no direction reads as the KHR default, any sign reference.
    EXPECT_EQ(field_texel_direction(Vec3f(0.f, 0.f, 1.f), Vec2f(-1.f, 0.f)), Vec2f(-1.f, 0.f));
    expect_vec2(field_texel_direction(Vec3f(-1.f, 0.f, 1.f), Vec2f(0.f, -1.f)), Vec2f(0, -1));
}

TEST(TangentCodec, NeutralTexels) {
    EXPECT_EQ(neutral_texel(TangentEncoding::Khr), Vec4f(0.5f, 0.5f, 0.f, 0.f));
    EXPECT_EQ(neutral_texel(TangentEncoding::Rotation), Vec4f(0.f));
    EXPECT_EQ(neutral_texel(TangentEncoding::Object), Vec4f(0.5f, 0.5f, 0.5f, 0.f));
    // The neutral khr and object texels decode to no direction.
    TangentFrame f;
    Vec3f g(7.f);
    Float s;
    EXPECT_FALSE(
        decode_texel(TangentEncoding::Khr, neutral_texel(TangentEncoding::Khr), f, false, &g, &s));
    EXPECT_EQ(s, 0.f);
    g = Vec3f(7.f);
    EXPECT_FALSE(decode_texel(TangentEncoding::Object, neutral_texel(TangentEncoding::Object), f,
                              false, &g, &s));
    EXPECT_EQ(g, Vec3f(7.f));
    EXPECT_EQ(encoding_channels(TangentEncoding::Rotation), 1);
    EXPECT_STREQ(to_string(TangentEncoding::Object), "object");
}

}  // namespace
}  // namespace microsculpt
