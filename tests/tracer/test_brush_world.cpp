// tests/tracer/test_brush_world.cpp — the brush reads the prepared scene's world geometry
// (SceneQueries::world_geometry) instead of building a second copy, and builds its own only
// when the queries lend none or one of another layout; either way the same data.
#include <gtest/gtest.h>

#include "edit/brush.h"
#include "scene/procedural.h"
#include "scene/world_geometry.h"
#include "tracer/prepared_scene.h"

namespace microsculpt {
namespace {

/// Queries that see nothing and lend no world geometry.
class OpenSky : public SceneQueries {
  public:
    void occluded(const ShadowRay *, size_t n, uint8_t *out) const override {
        for (size_t i = 0; i < n; ++i) out[i] = 0;
    }
};

/// Queries lending the world geometry of another scene.
class Foreign : public OpenSky {
  public:
    explicit Foreign(std::vector<InstanceGeometry> g) : m_world(std::move(g)) {}
    const std::vector<InstanceGeometry> *world_geometry() const override { return &m_world; }

  private:
    std::vector<InstanceGeometry> m_world;
};

TEST(BrushWorld, SharesThePreparedScenesGeometry) {
    Scene scene = make_anisotropic_sphere_scene(24);
    PreparedScene prepared(scene);
    const std::vector<InstanceGeometry> *lent = prepared.world_geometry();
    ASSERT_NE(lent, nullptr);
    ASSERT_EQ(lent->size(), scene.instances.size());
    BrushEngine engine(scene, prepared);
    // The very arrays of the prepared scene, not a copy.
    ASSERT_EQ(engine.world().size(), lent->size());
    EXPECT_EQ(engine.world().data(), lent->data());
    EXPECT_EQ(engine.world()[0].positions.data(), (*lent)[0].positions.data());
}

TEST(BrushWorld, BuildsItsOwnWithoutOrWithAForeignOne) {
    Scene scene = make_anisotropic_sphere_scene(24);
    const std::vector<InstanceGeometry> expected = build_world_geometry(scene);

    OpenSky none;
    BrushEngine a(scene, none);
    ASSERT_EQ(a.world().size(), expected.size());
    EXPECT_EQ(a.world()[0].positions, expected[0].positions);
    EXPECT_EQ(a.world()[0].normals, expected[0].normals);

    // A world of another mesh size is not used: the engine's is the scene's own.
    Foreign other(build_world_geometry(make_anisotropic_sphere_scene(12)));
    ASSERT_NE(other.world_geometry()->at(0).positions.size(), expected[0].positions.size());
    BrushEngine b(scene, other);
    EXPECT_NE(b.world().data(), other.world_geometry()->data());
    EXPECT_EQ(b.world()[0].positions, expected[0].positions);
}

}  // namespace
}  // namespace microsculpt
