// tests/core/test_field_state.cpp — FieldState (scene/field_state.h): a capture restores
// the field bit for bit, vertex and texture fields alike, and field_hash follows the bits.
#include <gtest/gtest.h>

#include <cstring>

#include "edit/field_setup.h"
#include "scene/field_state.h"
#include "scene/procedural.h"

using namespace microsculpt;

namespace {

/// The sphere scene with a second mesh, a disc, whose field lives in a 64² texture.
Scene two_fields() {
    Scene s = make_anisotropic_sphere_scene(12);
    s.meshes.push_back(make_disc(1.f, 6, 24));
    s.meshes.back().material = 0;
    s.instances.push_back(Instance{1, Mat4f(1.f), -1});
    FieldChoice vertex;
    vertex.mode = FieldChoice::Mode::Vertex;
    apply_field_choice(s, vertex);
    s.meshes[1].texture_field = make_texture_field(s, 1, 64);
    return s;
}

bool same_bits(const std::vector<Vec3f> &a, const std::vector<Vec3f> &b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0;
}

}  // namespace

TEST(FieldState, RestoreGivesBackEveryBitAndTheHashFollowsThem) {
    Scene s = two_fields();
    ASSERT_TRUE(s.meshes[0].texture_field.empty());
    ASSERT_EQ(s.meshes[1].texture_field.tile_count(), 1);
    const FieldState before = FieldState::capture(s);
    const std::string h0 = field_hash(s);
    EXPECT_EQ(before.bytes(), s.meshes[0].direction.size() * sizeof(Vec3f) +
                                  s.meshes[0].strength.size() * sizeof(Float) +
                                  s.meshes[1].direction.size() * sizeof(Vec3f) +
                                  s.meshes[1].strength.size() * sizeof(Float) +
                                  64 * 64 * sizeof(Vec3f));

    // Edit one vertex direction, one strength and one texel: each changes the hash.
    const std::vector<Vec3f> dir0 = s.meshes[0].direction;
    const std::vector<Vec3f> tex1 = s.meshes[1].texture_field.tile_texels(0);
    s.meshes[0].direction[7] = -s.meshes[0].direction[7];
    const std::string h1 = field_hash(s);
    EXPECT_NE(h1, h0);
    s.meshes[0].strength[3] = 0.25f;
    const std::string h2 = field_hash(s);
    EXPECT_NE(h2, h1);
    s.meshes[1].texture_field.tile_texels(0)[100].x += 0.5f;
    s.meshes[1].field_edited = true;
    const std::string h3 = field_hash(s);
    EXPECT_NE(h3, h2);
    EXPECT_EQ(h3.size(), 16u);

    const FieldState edited = FieldState::capture(s);
    before.restore(s);
    EXPECT_EQ(field_hash(s), h0);
    EXPECT_TRUE(same_bits(s.meshes[0].direction, dir0));
    EXPECT_TRUE(same_bits(s.meshes[1].texture_field.tile_texels(0), tex1));
    EXPECT_FALSE(s.meshes[1].field_edited);
    EXPECT_EQ(s.meshes[0].strength[3], before.meshes()[0].strength[3]);

    // Redo: the edited state comes back too, flag included.
    edited.restore(s);
    EXPECT_EQ(field_hash(s), h3);
    EXPECT_TRUE(s.meshes[1].field_edited);
    EXPECT_EQ(s.meshes[0].strength[3], 0.25f);
}

TEST(FieldState, RestoreRefusesAnotherScene) {
    Scene s = two_fields();
    const FieldState state = FieldState::capture(s);
    Scene other = make_anisotropic_sphere_scene(12);
    EXPECT_DEATH(state.restore(other), "");
}
