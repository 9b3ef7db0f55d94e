// tests/core/test_uv_raster.cpp — the one UV rasteriser's pieces (field/uv_raster.h): REPEAT and
// UDIM placements, the top-left rule on a shared edge, the touch test, the bins, and the texel
// mapping of a square made of two triangles. Expected values by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "field/uv_raster.h"

namespace microsculpt {
namespace {

TEST(UvRaster, RepeatPlacements) {
    // u in [0.5, 1.9], v in [0.2, 0.8]: shifts sx = −1 and 0 bring part of it into [0, 1)
    // (sx = −2 would put it at u ≤ −0.1); sy = 0 only.
    const Vec2f uv[3] = {Vec2f(0.5f, 0.2f), Vec2f(1.9f, 0.2f), Vec2f(0.5f, 0.8f)};
    std::vector<std::pair<int, int>> shifts;
    EXPECT_EQ(place_repeat(uv, [&](int sx, int sy) { shifts.emplace_back(sx, sy); }),
              UvPlaceResult::Placed);
    EXPECT_EQ(shifts, (std::vector<std::pair<int, int>>{{-1, 0}, {0, 0}}));
    // A triangle entirely at u in [2.2, 2.6]: shifted by −2 only.
    const Vec2f far[3] = {Vec2f(2.2f, -0.8f), Vec2f(2.6f, -0.8f), Vec2f(2.2f, -0.4f)};
    shifts.clear();
    place_repeat(far, [&](int sx, int sy) { shifts.emplace_back(sx, sy); });
    EXPECT_EQ(shifts, (std::vector<std::pair<int, int>>{{-2, 1}}));
    const Vec2f wide[3] = {Vec2f(0.f, 0.f), Vec2f(20.f, 0.f), Vec2f(0.f, 1.f)};
    EXPECT_EQ(place_repeat(wide, [](int, int) { ADD_FAILURE(); }), UvPlaceResult::TooWide);
    const Vec2f nan[3] = {Vec2f(0.f, 0.f), Vec2f(std::nanf(""), 0.f), Vec2f(0.f, 1.f)};
    EXPECT_EQ(place_repeat(nan, [](int, int) { ADD_FAILURE(); }), UvPlaceResult::NotFinite);
}

TEST(UvRaster, UdimPlacement) {
    // Centroid (1.5, −0.5): tile 1012, shifted by (−1, +1) into the unit square.
    const Vec2f uv[3] = {Vec2f(1.2f, -0.8f), Vec2f(1.8f, -0.8f), Vec2f(1.5f, 0.1f)};
    UvPlacement pl;
    EXPECT_EQ(place_udim(uv, 7, &pl), 1012);
    EXPECT_EQ(pl.triangle, 7u);
    EXPECT_EQ(pl.sx, -1);
    EXPECT_EQ(pl.sy, 1);
    const Vec2f out[3] = {Vec2f(-1.f, 0.f), Vec2f(-0.5f, 0.f), Vec2f(-1.f, 0.5f)};
    EXPECT_EQ(place_udim(out, 0, &pl), 0);
}

TEST(UvRaster, TopLeftRuleCountsASharedEdgeOnce) {
    // The square [0, 2]² split along its diagonal; samples exactly on the diagonal.
    const Vec2f a[3] = {Vec2f(0, 0), Vec2f(2, 0), Vec2f(2, 2)};
    const Vec2f b[3] = {Vec2f(0, 0), Vec2f(2, 2), Vec2f(0, 2)};
    TriangleEdges ea, eb;
    ASSERT_TRUE(triangle_edges(a, &ea));
    ASSERT_TRUE(triangle_edges(b, &eb));
    EXPECT_NEAR(ea.inv_area, 0.25f, 1e-7f);
    for (Float t : {0.5f, 1.f, 1.5f}) {
        Float e1[3], e2[3];
        ea.at(t, t, e1);
        eb.at(t, t, e2);
        EXPECT_EQ(int(ea.covers(e1)) + int(eb.covers(e2)), 1) << t;
    }
    // Inside a, outside b.
    Float e[3];
    ea.at(1.5f, 0.5f, e);
    EXPECT_TRUE(ea.covers(e));
    const Vec3f bc = ea.barycentrics(e);
    EXPECT_NEAR(bc.x + bc.y + bc.z, 1.f, 1e-6f);
    // p = bc.x·(0,0) + bc.y·(2,0) + bc.z·(2,2) = (1.5, 0.5): bc = (0.25, 0.5, 0.25).
    EXPECT_NEAR(bc.x, 0.25f, 1e-6f);
    EXPECT_NEAR(bc.y, 0.5f, 1e-6f);
    EXPECT_NEAR(bc.z, 0.25f, 1e-6f);
    const Vec3f pb = ea.plane_barycentrics(e);
    EXPECT_NEAR(pb.y, 0.5f, 1e-6f);
    eb.at(1.5f, 0.5f, e);
    EXPECT_FALSE(eb.covers(e));
    // The texel whose centre is (2.5, 0.5) touches a (its footprint reaches x = 2), the one
    // at (3.5, 0.5) does not.
    ea.at(2.5f, 0.5f, e);
    EXPECT_FALSE(ea.covers(e));
    EXPECT_TRUE(ea.touches(e));
    ea.at(3.5f, 0.5f, e);
    EXPECT_FALSE(ea.touches(e));
    EXPECT_EQ(subsample(3, 4, 1, 0, 0.5f), Vec2f(3.75f, 4.25f));
}

TEST(UvRaster, BinsKeepPlacementOrder) {
    // Two triangles on a 128 × 64 grid: one in the left bin, one spanning both bins.
    const std::vector<Vec2f> uvs = {Vec2f(0.05f, 0.1f), Vec2f(0.3f, 0.1f), Vec2f(0.1f, 0.9f),
                                    Vec2f(0.2f, 0.2f),  Vec2f(0.9f, 0.2f), Vec2f(0.4f, 0.8f)};
    const std::vector<uint32_t> idx = {0, 1, 2, 3, 4, 5};
    const std::vector<UvPlacement> pls = {{0, 0, 0}, {1, 0, 0}};
    UvBins bins(uvs, idx, pls, 128, 64);
    ASSERT_EQ(bins.bin_count(), 2u);
    std::vector<std::vector<uint32_t>> seen(2);
    std::vector<std::pair<int, int>> origin(2);
    bins.parallel_for_each<int>([&](const UvBin &bin, int &) {
        seen[bin.index].assign(bin.list, bin.list + bin.count);
        origin[bin.index] = {bin.x0, bin.x1};
    });
    EXPECT_EQ(seen[0], (std::vector<uint32_t>{0, 1}));
    EXPECT_EQ(seen[1], (std::vector<uint32_t>{1}));
    EXPECT_EQ(origin[1], std::make_pair(64, 128));
}

TEST(UvRaster, TexelCentresOfASquare) {
    // The unit square as two triangles on a 4 × 4 field: every texel maps exactly once, by
    // its centre, to the triangle on its side of the diagonal u = v.
    const std::vector<Vec2f> uvs = {Vec2f(0, 0), Vec2f(1, 0), Vec2f(1, 1), Vec2f(0, 1)};
    const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
    std::vector<TexelPoint> pts = map_texel_centres(uvs, idx, 4, 4, false);
    ASSERT_EQ(pts.size(), 16u);
    for (size_t k = 0; k < pts.size(); ++k) {
        const TexelPoint &p = pts[k];
        EXPECT_EQ(p.texel, uint32_t(k));
        const int x = int(k % 4), y = int(k / 4);
        EXPECT_TRUE(p.covered);
        // Diagonal texels (x == y): the centre lies on the shared edge; the top-left rule
        // gives it to exactly one triangle, the lower index here.
        EXPECT_EQ(p.triangle, x >= y ? 0u : 1u) << x << "," << y;
        // The point is the centre: b reproduces uv ((x + 0.5)/4, (y + 0.5)/4).
        const uint32_t *t = &idx[3 * p.triangle];
        const Vec2f at = p.bary.x * uvs[t[0]] + p.bary.y * uvs[t[1]] + p.bary.z * uvs[t[2]];
        EXPECT_NEAR(at.x, (x + 0.5f) / 4.f, 1e-6f);
        EXPECT_NEAR(at.y, (y + 0.5f) / 4.f, 1e-6f);
    }
    EXPECT_EQ(triangle_charts(idx, 4), (std::vector<uint32_t>{0, 0}));
    UvOverlap o = measure_uv_overlap(uvs, idx, 8, false);
    EXPECT_EQ(o.covered, 64u);
    EXPECT_EQ(o.overlapping, 0u);
}

}  // namespace
}  // namespace microsculpt
