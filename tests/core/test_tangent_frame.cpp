// tests/core/test_tangent_frame.cpp — the one owner of the tangent frame and the KHR decode
// (field/tangent_frame.h): frames and their fallbacks, the normal map, the KHR direction
// pair, and the zero-direction texel decoded the same way by the renderer (texture and
// texture field), the baker's decoder and the loader's rule.
#include <gtest/gtest.h>

#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "field/tangent_codec.h"
#include "field/tangent_frame.h"
#include "field/texture_field.h"
#include "render/interaction.h"
#include "scene/procedural.h"
#include "util/rng.h"

namespace microsculpt {
namespace {

TEST(TangentFrame, OrthonormalWithHandedness) {
    PCG32 rng(3);
    for (int i = 0; i < 500; ++i) {
        Vec3f n = glm::normalize(
            Vec3f(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f));
        Vec3f t(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f);
        Float w = rng.next_float() < 0.5f ? -1.f : 1.f;
        TangentFrame f;
        if (!make_tangent_frame(n, t, w, &f)) continue;
        EXPECT_NEAR(glm::dot(f.t, f.n), 0.f, 1e-5f);
        EXPECT_NEAR(glm::length(f.t), 1.f, 1e-5f);
        EXPECT_NEAR(glm::length(f.b), 1.f, 1e-5f);
        // B = cross(N, T)·w, and T keeps the tangent's side.
        EXPECT_NEAR(glm::distance(f.b, glm::cross(n, f.t) * w), 0.f, 1e-5f);
        EXPECT_GT(glm::dot(f.t, t), 0.f);
    }
}

TEST(TangentFrame, ParallelOrMissingTangentFallsBack) {
    TangentFrame f;
    EXPECT_FALSE(make_tangent_frame(Vec3f(0, 0, 1), Vec3f(0, 0, 2), -1.f, &f));
    EXPECT_NEAR(glm::dot(f.t, f.n), 0.f, 1e-6f);
    // The fallback ignores w: B = cross(N, T).
    EXPECT_NEAR(glm::distance(f.b, glm::cross(f.n, f.t)), 0.f, 1e-6f);
    EXPECT_FALSE(make_tangent_frame(Vec3f(0, 1, 0), Vec3f(0.f), 1.f, &f));
}

TEST(TangentFrame, NormalMap) {
    TangentFrame f;
    ASSERT_TRUE(make_tangent_frame(Vec3f(0, 0, 1), Vec3f(1, 0, 0), 1.f, &f));
    // The flat texel (0.5, 0.5, 1) changes nothing.
    TangentFrame g = f;
    ASSERT_TRUE(apply_normal_map(Vec3f(0.5f, 0.5f, 1.f), 1.f, Vec3f(0, 0, 1), 1.f, &g));
    EXPECT_NEAR(glm::distance(g.n, f.n), 0.f, 1e-6f);
    EXPECT_NEAR(glm::distance(g.t, f.t), 0.f, 1e-6f);
    // Tilted toward +T: the normal leans to +x, T is re-orthogonalised, B stays cross(N, T).
    g = f;
    ASSERT_TRUE(apply_normal_map(Vec3f(0.75f, 0.5f, 0.9f), 1.f, Vec3f(0, 0, 1), 1.f, &g));
    EXPECT_GT(g.n.x, 0.2f);
    EXPECT_NEAR(glm::dot(g.n, g.t), 0.f, 1e-5f);
    EXPECT_NEAR(glm::distance(g.b, glm::cross(g.n, g.t)), 0.f, 1e-5f);
    // A normal below the geometric normal is refused and leaves the frame alone.
    g = f;
    EXPECT_FALSE(apply_normal_map(Vec3f(0.5f, 0.5f, 0.f), 1.f, Vec3f(0, 0, 1), 1.f, &g));
    EXPECT_EQ(g.n, f.n);
}

TEST(TangentFrame, KhrDirectionPairIsInverse) {
    PCG32 rng(11);
    for (int i = 0; i < 500; ++i) {
        Vec3f n = glm::normalize(
            Vec3f(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() + 0.2f));
        TangentFrame f;
        if (!make_tangent_frame(n, Vec3f(1, rng.next_float(), 0),
                                rng.next_float() < 0.5f ? -1.f : 1.f, &f))
            continue;
        KhrRotation r(6.f * rng.next_float() - 3.f);
        Float a = 2.f * kPi * rng.next_float();
        Vec2f d(std::cos(a), std::sin(a));
        Vec3f groove;
        ASSERT_TRUE(khr_direction_to_groove(d, r, f, &groove));
        EXPECT_NEAR(glm::dot(groove, f.n), 0.f, 1e-5f);
        Vec2f back = groove_to_khr_direction(groove, r, f);
        EXPECT_NEAR(std::abs(back.x * d.x + back.y * d.y), 1.f, 1e-5f);
        // The groove is perpendicular to the stretch direction R(r)·d in (T, B).
        Vec2f rd = rotate_2d(d, r.c, r.s);
        EXPECT_NEAR(glm::dot(groove, rd.x * f.t + rd.y * f.b), 0.f, 1e-5f);
    }
}

TEST(TangentFrame, DoubledAngleRoundTrip) {
    for (int k = -8; k <= 8; ++k) {
        Float a = Float(k) * 0.19f;
        Vec2f d(std::cos(a), std::sin(a)), back;
        ASSERT_TRUE(half_angle(doubled_angle(d), &back));
        EXPECT_NEAR(std::abs(glm::dot(back, d)), 1.f, 1e-6f);
        EXPECT_GE(back.x, 0.f);
    }
    Vec2f untouched(7.f, 7.f);
    EXPECT_FALSE(half_angle(Vec2f(0.f), &untouched));
    EXPECT_EQ(untouched, Vec2f(7.f, 7.f));
}

/// A zero-direction KHR texel (RG = 0.5, 0.5) is the KHR default direction (1, 0) for the
/// renderer's texture path, its texture-field path, the baker's decoder and the loader's
/// rule (decode_khr_direction), and a field made of such texels has no direction of its
/// own (doubled angle 0) so it never biases a bilinear blend.
TEST(TangentFrame, ZeroDirectionTexelDecodesTheSameEverywhere) {
    const Float rotation = 0.7f;
    EXPECT_EQ(decode_khr_direction(Vec2f(0.5f, 0.5f)), Vec2f(1.f, 0.f));
    Vec2f d;
    Float s;
    EXPECT_FALSE(decode_khr(Vec3f(0.5f, 0.5f, 0.8f), &d, &s));
    EXPECT_EQ(d, Vec2f(1.f, 0.f));
    EXPECT_EQ(s, 0.8f);
    Vec3f ft = khr_texel_to_field(Vec3f(0.5f, 0.5f, 0.8f));
    EXPECT_EQ(ft, Vec3f(0.f, 0.f, 0.8f));

    // A plane whose material has a constant zero-direction anisotropy texture.
    Scene scene;
    scene.meshes.push_back(make_plane(2.f, 2));
    Mesh &mesh = scene.meshes[0];
    mesh.material = 0;
    mesh.field_source = FieldSource::KhrAnisotropy;
    Material m;
    m.has_anisotropy = true;
    m.anisotropy_strength = 1.f;
    m.anisotropy_rotation = rotation;
    m.anisotropy_texture.index = 0;
    scene.materials.push_back(m);
    auto img = std::make_shared<Image>(4, 4, 3);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) img->set_rgb(x, y, Vec3f(0.5f, 0.5f, 0.8f));
    Texture tex;
    tex.image = img;
    scene.textures.push_back(tex);
    scene.instances.push_back(Instance{0, Mat4f(1.f), -1});
    ASSERT_EQ(mesh.tangents.size(), mesh.vertex_count());

    TangentFrame f;
    make_tangent_frame(mesh.normals[0], Vec3f(mesh.tangents[0]), mesh.tangents[0].w, &f);
    Vec3f expected;
    ASSERT_TRUE(khr_direction_to_groove(Vec2f(1.f, 0.f), KhrRotation(rotation), f, &expected));

    auto render_groove = [&](const Scene &s) {
        std::vector<InstanceGeometry> g = build_world_geometry(s);
        SurfaceInteraction si;
        compute_interaction(s, g[0], 0, 0.25f, 0.25f, Vec3f(0, -1, 0), &si);
        return si.groove;
    };
    auto same_line = [](const Vec3f &a, const Vec3f &b) {
        return std::abs(glm::dot(glm::normalize(a), glm::normalize(b))) > 1 - 1e-6f;
    };
    EXPECT_TRUE(same_line(render_groove(scene), expected)) << "renderer, KHR texture path";
    Scene with_field = scene;
    with_field.meshes[0].texture_field = texture_field_from_khr(tex, m.anisotropy_texture);
    EXPECT_TRUE(same_line(render_groove(with_field), expected)) << "renderer, texture field";
    Vec3f baked;
    Float bs;
    decode_texel(TangentEncoding::Khr, Vec4f(0.5f, 0.5f, 0.8f, 0.f), f, false, &baked, &bs,
                 rotation);
    EXPECT_TRUE(same_line(baked, expected)) << "baker's decoder";
}

}  // namespace
}  // namespace microsculpt
