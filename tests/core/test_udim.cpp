// tests/core/test_udim.cpp — the one uv → UDIM tile helper (field/udim.h): tile numbers of
// uvs, triangles and tile coordinates, tile corners and tile-local uvs, straddling triangles.
// Expected numbers are written out by hand from 1001 + U + 10·V, U = ⌊u⌋, V = ⌊1 − v⌋.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "field/udim.h"

namespace microsculpt {
namespace {

TEST(Udim, TileNumbers) {
    EXPECT_EQ(udim_tile(0, 0), 1001);
    EXPECT_EQ(udim_tile(9, 0), 1010);
    EXPECT_EQ(udim_tile(0, 1), 1011);
    EXPECT_EQ(udim_tile(9, 99), 2000);
    EXPECT_EQ(udim_tile(10, 0), 0);
    EXPECT_EQ(udim_tile(-1, 0), 0);
    EXPECT_EQ(udim_tile(0, 100), 0);
    EXPECT_EQ(udim_tile(std::nan(""), 0), 0);

    EXPECT_EQ(udim_of_uv(Vec2f(0.5f, 0.5f)), 1001);
    EXPECT_EQ(udim_of_uv(Vec2f(1.5f, 0.5f)), 1002);
    EXPECT_EQ(udim_of_uv(Vec2f(0.5f, -0.5f)), 1011);  // v runs down: 1 − v = 1.5
    EXPECT_EQ(udim_of_uv(Vec2f(3.25f, -1.75f)), 1024);
    // Tile borders: u = 1 starts tile 1002; v = 0 (1 − v = 1) starts row 1.
    EXPECT_EQ(udim_of_uv(Vec2f(1.f, 0.5f)), 1002);
    EXPECT_EQ(udim_of_uv(Vec2f(0.5f, 0.f)), 1011);
    EXPECT_EQ(udim_of_uv(Vec2f(0.5f, 1.f)), 1001);
    EXPECT_EQ(udim_of_uv(Vec2f(-0.01f, 0.5f)), 0);
    EXPECT_EQ(udim_of_uv(Vec2f(0.5f, 1.01f)), 0);
    EXPECT_EQ(udim_of_uv(Vec2f(std::numeric_limits<Float>::infinity(), 0.5f)), 0);
}

TEST(Udim, TrianglesGoToTheTileOfTheirCentroid) {
    // Corners in 1001 and 1002; the centroid (0.9, 0.5) is in 1001.
    EXPECT_EQ(udim_of_triangle(Vec2f(0.5f, 0.2f), Vec2f(1.2f, 0.5f), Vec2f(1.0f, 0.8f)), 1001);
    // Centroid (1.1, 0.5): 1002.
    EXPECT_EQ(udim_of_triangle(Vec2f(0.8f, 0.2f), Vec2f(1.5f, 0.5f), Vec2f(1.0f, 0.8f)), 1002);
    EXPECT_EQ(uv_centroid(Vec2f(0, 0), Vec2f(3, 0), Vec2f(0, 3)), Vec2f(1, 1));
    EXPECT_EQ(udim_of_triangle(Vec2f(-3, 0), Vec2f(-2, 0), Vec2f(-2, 1)), 0);
}

TEST(Udim, CornersAndTileLocalUvs) {
    EXPECT_EQ(udim_origin(1001), Vec2f(0.f, 0.f));
    EXPECT_EQ(udim_origin(1002), Vec2f(1.f, 0.f));
    EXPECT_EQ(udim_origin(1012), Vec2f(1.f, -1.f));
    EXPECT_EQ(udim_origin(2000), Vec2f(9.f, -99.f));
    const std::vector<Vec2f> uvs = {Vec2f(1.25f, -0.5f), Vec2f(1.75f, -0.25f)};
    const std::vector<Vec2f> local = tile_local_uvs(uvs, 1012);
    ASSERT_EQ(local.size(), 2u);
    EXPECT_EQ(local[0], Vec2f(0.25f, 0.5f));
    EXPECT_EQ(local[1], Vec2f(0.75f, 0.75f));
}

TEST(Udim, StraddlingTrianglesAreCounted) {
    const std::vector<Vec2f> uv = {Vec2f(0.2f, 0.2f), Vec2f(0.8f, 0.2f), Vec2f(0.5f, 0.8f),
                                   Vec2f(0.7f, 0.2f), Vec2f(1.5f, 0.5f), Vec2f(1.1f, 0.8f),
                                   Vec2f(1.0f, 0.2f), Vec2f(1.5f, 0.2f), Vec2f(1.2f, 0.8f),
                                   Vec2f(-5.f, 0.f),  Vec2f(-4.f, 0.f),  Vec2f(-4.f, 1.f)};
    // Triangle 0 inside 1001; 1 has its centroid (1.1, 0.5) in 1002 and a corner at u = 0.7
    // outside it; 2 touches the border u = 1 from inside 1002; 3 is in no tile.
    const std::vector<uint32_t> idx = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    EXPECT_EQ(count_udim_straddling(uv, idx), 1u);
}

}  // namespace
}  // namespace microsculpt
