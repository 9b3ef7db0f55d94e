// tests/tracer/test_embree_rays.cpp — the Embree wrapper's guard against rays Embree cannot
// take (issue 10): NaN/Inf or out-of-range origins and directions are dropped (a miss,
// counted as occluded) instead of reaching Embree's ray.valid() assertion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "embree_scene.h"  // private: the tracer's own tests see src/
#include "render/interaction.h"
#include "scene/procedural.h"

using namespace microsculpt;

TEST(EmbreeRays, NonFiniteAndOutOfRangeRaysAreDropped) {
    Scene scene = make_anisotropic_sphere_scene(16);
    std::vector<InstanceGeometry> geometry = build_world_geometry(scene);
    EmbreeScene embree(scene, geometry);
    const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
    // A ray at the sphere from +Z, then the same ray with each kind of bad value.
    RayQuery good;
    good.o = Vec3f(0, 0, 5);
    good.d = Vec3f(0, 0, -1);
    std::vector<RayQuery> rays(33, good);
    rays[1].o.x = nan;
    rays[2].d.y = nan;
    rays[3].o.z = inf;
    rays[4].d.x = -inf;
    rays[5].o.x = 3e38f;
    rays[6].tmin = nan;
    rays[7].tmax = nan;
    // Bad rays mixed into a 32-ray block must not disturb the good ones.
    embree.intersect(rays.data(), rays.size(), true);
    EXPECT_TRUE(rays[0].hit());
    for (int i = 1; i <= 7; ++i) EXPECT_FALSE(rays[size_t(i)].hit()) << i;
    for (size_t i = 8; i < rays.size(); ++i) EXPECT_TRUE(rays[i].hit()) << i;

    std::vector<RayQuery> shadow(8, good);
    shadow[1].d.z = nan;
    shadow[2].o.y = -inf;
    std::vector<uint8_t> occluded(shadow.size(), 7);
    embree.occluded(shadow.data(), shadow.size(), occluded.data());
    EXPECT_EQ(occluded[0], 1);
    EXPECT_EQ(occluded[1], 1);  // dropped: counts as occluded (no light through it)
    EXPECT_EQ(occluded[2], 1);
    RayQuery single = good;
    single.d = Vec3f(nan);
    embree.intersect1(single);
    EXPECT_FALSE(single.hit());
    EXPECT_TRUE(embree.occluded1(single));
}
