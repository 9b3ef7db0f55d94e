// tests/core/test_uv_raster.cpp — the one UV rasteriser's pieces (field/uv_raster.h): REPEAT and
// UDIM placements, the top-left rule on a shared edge, the touch test, the bins, and the texel
// mapping of a square made of two triangles (expected values by hand); then its contract
// against a brute-force oracle written here (orientation tests in double precision, a dense
// point sampling of each texel footprint): a triangulated square covers every texel centre
// exactly once, which edges keep their centres, texel centres, touched texels and their
// nearest points, degenerate triangles, uvs outside [0, 1] with and without REPEAT, and the
// bins against a brute-force bounding-box overlap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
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

// ---- the contract against a brute-force oracle --------------------------------------------

using Vec2d = glm::dvec2;

/// Twice the signed area of (a, b, p) in double precision: > 0 when p lies left of a → b.
double orient(const Vec2d &a, const Vec2d &b, const Vec2d &p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

/// The edge values of p for triangle q (either winding): e[k] for the edge opposite q[k],
/// >= 0 inside.
void edge_values(const Vec2d q[3], const Vec2d &p, double e[3]) {
    const double s = orient(q[0], q[1], q[2]) > 0 ? 1.0 : -1.0;
    for (int k = 0; k < 3; ++k) e[k] = s * orient(q[(k + 1) % 3], q[(k + 2) % 3], p);
}

enum class Side { Inside, OnEdge, Outside };

/// Where p lies: edge values within ±eps (texel units²) count as on an edge.
Side classify(const Vec2d q[3], const Vec2d &p, double eps = 0) {
    double e[3];
    edge_values(q, p, e);
    if (e[0] < -eps || e[1] < -eps || e[2] < -eps) return Side::Outside;
    if (std::abs(e[0]) <= eps || std::abs(e[1]) <= eps || std::abs(e[2]) <= eps)
        return Side::OnEdge;
    return Side::Inside;
}

/// The top-left rule as uv_raster.h states it, restated geometrically (texel rows grow
/// downward): a point on edge a–b counts for the triangle when the triangle lies to the
/// right of the edge (larger x) or, for a horizontal edge, below it (larger y).
bool edge_keeps_its_points(const Vec2d &a, const Vec2d &b, const Vec2d &opposite) {
    if (a.y == b.y) return opposite.y > a.y;
    const double x_on_edge = a.x + (b.x - a.x) * (opposite.y - a.y) / (b.y - a.y);
    return opposite.x > x_on_edge;
}

/// Whether triangle q (texel units, vertices exactly representable) covers the point p by
/// the rules: inside, or on edges that all keep their points.
bool oracle_covers(const Vec2d q[3], const Vec2d &p) {
    double e[3];
    edge_values(q, p, e);
    for (int k = 0; k < 3; ++k) {
        if (e[k] < 0) return false;
        if (e[k] == 0 && !edge_keeps_its_points(q[(k + 1) % 3], q[(k + 2) % 3], q[k])) return false;
    }
    return true;
}

/// Triangle t's corners in texel units of a W × H grid, shifted by whole periods (sx, sy).
void corners(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &idx, size_t t, int w,
             int h, Vec2d q[3], int sx = 0, int sy = 0) {
    for (int k = 0; k < 3; ++k) {
        const Vec2f &uv = uvs[idx[3 * t + size_t(k)]];
        q[k] = Vec2d((double(uv.x) + sx) * w, (double(uv.y) + sy) * h);
    }
}

/// The texel points by texel index (none where a texel maps to nothing).
std::vector<std::optional<TexelPoint>> by_texel(const std::vector<TexelPoint> &pts, int w, int h) {
    std::vector<std::optional<TexelPoint>> out(size_t(w) * size_t(h));
    for (const TexelPoint &p : pts) {
        EXPECT_LT(p.texel, out.size());
        if (p.texel < out.size()) out[p.texel] = p;
    }
    return out;
}

/// The point of triangle t at barycentrics b, in texel units.
Vec2d at_bary(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &idx, size_t t, int w,
              int h, const Vec3f &b) {
    Vec2d q[3];
    corners(uvs, idx, t, w, h, q);
    return double(b.x) * q[0] + double(b.y) * q[1] + double(b.z) * q[2];
}

TEST(UvRaster, TriangulatedSquareCoversEveryTexelCentreExactlyOnce) {
    // A 16 × 16 field; the square cut at texel units 0, 1.5, 3.5, …, 13.5, 16 into quads,
    // each split along one diagonal or the other (checkerboard). Vertices, the cut lines
    // and both diagonals pass through texel centres, so 1 in 3 or so centres lies on an
    // edge or a vertex shared by up to 8 triangles. All values are exact in float.
    constexpr int kN = 16;
    const std::vector<double> cut = {0, 1.5, 3.5, 5.5, 7.5, 9.5, 11.5, 13.5, 16};
    const uint32_t n = uint32_t(cut.size());
    std::vector<Vec2f> uvs;
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i) uvs.emplace_back(float(cut[i] / kN), float(cut[j] / kN));
    std::vector<uint32_t> idx;
    for (uint32_t j = 0; j + 1 < n; ++j)
        for (uint32_t i = 0; i + 1 < n; ++i) {
            const uint32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
            if ((i + j) % 2)
                idx.insert(idx.end(), {a, b, d, a, d, c});
            else
                idx.insert(idx.end(), {a, b, c, b, d, c});
        }
    const size_t ntri = idx.size() / 3, ntex = size_t(kN) * kN;
    // Each triangle alone, against the oracle; the covering triangles of each centre.
    std::vector<int> count(ntex, 0);
    std::vector<uint32_t> first(ntex, ~0u);
    size_t on_edge = 0;
    for (size_t t = 0; t < ntri; ++t) {
        const std::vector<uint32_t> one(idx.begin() + long(3 * t), idx.begin() + long(3 * t + 3));
        const std::vector<std::optional<TexelPoint>> got =
            by_texel(map_texel_centres(uvs, one, kN, kN, false), kN, kN);
        Vec2d q[3];
        corners(uvs, idx, t, kN, kN, q);
        for (int y = 0; y < kN; ++y)
            for (int x = 0; x < kN; ++x) {
                const size_t i = size_t(y) * kN + size_t(x);
                const Vec2d c(x + 0.5, y + 0.5);
                const bool covered = got[i] && got[i]->covered;
                on_edge += classify(q, c) == Side::OnEdge;
                ASSERT_EQ(covered, oracle_covers(q, c))
                    << "triangle " << t << " texel " << x << "," << y;
                if (!covered) continue;
                ++count[i];
                if (first[i] == ~0u) first[i] = uint32_t(t);
                // The point is the centre.
                const Vec2d p = at_bary(uvs, one, 0, kN, kN, got[i]->bary);
                EXPECT_NEAR(p.x, c.x, 1e-5);
                EXPECT_NEAR(p.y, c.y, 1e-5);
            }
    }
    EXPECT_GT(on_edge, ntex / 3);
    for (size_t i = 0; i < ntex; ++i) ASSERT_EQ(count[i], 1) << "texel " << i % kN << "," << i / kN;
    // The whole mesh: every texel maps to the one triangle that covers its centre.
    const std::vector<TexelPoint> all = map_texel_centres(uvs, idx, kN, kN, false);
    ASSERT_EQ(all.size(), ntex);
    for (const TexelPoint &p : all) {
        EXPECT_TRUE(p.covered);
        EXPECT_EQ(p.triangle, first[p.texel]);
    }
    const UvOverlap o = measure_uv_overlap(uvs, idx, kN, false);
    EXPECT_EQ(o.covered, ntex);
    EXPECT_EQ(o.overlapping, 0u);
}

TEST(UvRaster, LeftAndTopEdgesKeepTheirCentres) {
    // By hand on an 8 × 8 field: the right triangle (1.5, 1.5), (5.5, 1.5), (1.5, 5.5) keeps
    // its left edge x = 1.5 and top edge y = 1.5, not its hypotenuse x + y = 7; its mirror
    // (5.5, 5.5), (1.5, 5.5), (5.5, 1.5) keeps only the hypotenuse (it lies right of it).
    auto covered = [](const std::vector<Vec2f> &uvs) {
        std::vector<std::pair<int, int>> out;
        for (const TexelPoint &p : map_texel_centres(uvs, {0, 1, 2}, 8, 8, false))
            if (p.covered) out.emplace_back(int(p.texel % 8), int(p.texel / 8));
        return out;
    };
    auto uv = [](double x, double y) { return Vec2f(float(x / 8), float(y / 8)); };
    // Centres (x + 0.5, y + 0.5) with x ≥ 1, y ≥ 1 and x + y + 1 < 7, i.e. x + y ≤ 4.
    EXPECT_EQ(covered({uv(1.5, 1.5), uv(5.5, 1.5), uv(1.5, 5.5)}),
              (std::vector<std::pair<int, int>>{
                  {1, 1}, {2, 1}, {3, 1}, {4, 1}, {1, 2}, {2, 2}, {3, 2}, {1, 3}, {2, 3}, {1, 4}}));
    // Centres with x ≤ 4, y ≤ 4 and x + y + 1 ≥ 7, i.e. x + y ≥ 6: the hypotenuse's
    // (4, 2), (3, 3), (2, 4) and the interior's (4, 3), (3, 4), (4, 4) — not x = 5 or y = 5.
    EXPECT_EQ(covered({uv(5.5, 5.5), uv(1.5, 5.5), uv(5.5, 1.5)}),
              (std::vector<std::pair<int, int>>{{4, 2}, {3, 3}, {4, 3}, {2, 4}, {3, 4}, {4, 4}}));
}

TEST(UvRaster, CentresTouchesAndNearestPointsOfAnyTriangle) {
    // A 24 × 16 field (W ≠ H: x scales with W, y with H) and triangles of every kind: large,
    // a sliver, one inside a single texel around its centre, one inside a texel missing its
    // centre, one reaching past the square. Oracle per texel: a centre strictly inside
    // (edge values beyond ±1e-4 texel², far above float rounding at these sizes) maps,
    // covered, to itself; one strictly outside is not covered; a footprint that the dense
    // sampling finds inside the triangle maps (covered or touched); a footprint whose four
    // corners lie outside one edge maps to nothing; a touched texel maps to a point of the
    // triangle at least as close to its centre as any of 201² points sampled over it.
    constexpr int kW = 24, kH = 16;
    auto uv = [](double x, double y) { return Vec2f(float(x / kW), float(y / kH)); };
    const std::vector<std::vector<Vec2f>> tris = {
        {uv(2.2, 1.3), uv(21.7, 4.1), uv(9.4, 14.6)},
        {uv(0.3, 0.2), uv(23.6, 2.9), uv(0.8, 1.1)},
        {uv(5.3, 3.2), uv(5.8, 3.4), uv(5.4, 3.9)},
        {uv(7.2, 2.15), uv(7.4, 2.2), uv(7.25, 2.4)},
        {uv(-3.0, 8.2), uv(30.0, 10.5), uv(12.0, 19.0)},
    };
    for (size_t k = 0; k < tris.size(); ++k) {
        const std::vector<uint32_t> idx = {0, 1, 2};
        const std::vector<TexelPoint> pts = map_texel_centres(tris[k], idx, kW, kH, false);
        const std::vector<std::optional<TexelPoint>> got = by_texel(pts, kW, kH);
        Vec2d q[3];
        corners(tris[k], idx, 0, kW, kH, q);
        std::vector<Vec2d> samples;
        for (int i = 0; i <= 200; ++i)
            for (int j = 0; i + j <= 200; ++j) {
                const double a = i / 200.0, b = j / 200.0;
                samples.push_back((1 - a - b) * q[0] + a * q[1] + b * q[2]);
            }
        size_t n_covered = 0, n_touched = 0;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const std::optional<TexelPoint> &p = got[size_t(y) * kW + size_t(x)];
                const Vec2d c(x + 0.5, y + 0.5);
                const Side side = classify(q, c, 1e-4);
                const std::string where = "triangle " + std::to_string(k) + " texel " +
                                          std::to_string(x) + "," + std::to_string(y);
                if (side == Side::Inside) {
                    ASSERT_TRUE(p && p->covered) << where;
                    const Vec2d at = at_bary(tris[k], idx, 0, kW, kH, p->bary);
                    EXPECT_NEAR(at.x, c.x, 1e-4) << where;
                    EXPECT_NEAR(at.y, c.y, 1e-4) << where;
                }
                if (side == Side::Outside) EXPECT_FALSE(p && p->covered) << where;
                bool overlaps = false;
                for (int j = 0; j <= 8 && !overlaps; ++j)
                    for (int i = 0; i <= 8 && !overlaps; ++i)
                        overlaps =
                            classify(q, Vec2d(x + i / 8.0, y + j / 8.0), 1e-4) == Side::Inside;
                for (int v = 0; v < 3 && !overlaps; ++v)
                    overlaps = q[v].x > x && q[v].x < x + 1 && q[v].y > y && q[v].y < y + 1;
                if (overlaps) EXPECT_TRUE(p) << where;
                bool separated = false;
                for (int e = 0; e < 3; ++e) {
                    int out = 0;
                    for (int cy = 0; cy <= 1; ++cy)
                        for (int cx = 0; cx <= 1; ++cx) {
                            double ev[3];
                            edge_values(q, Vec2d(x + cx, y + cy), ev);
                            out += ev[e] < -1e-4;
                        }
                    separated = separated || out == 4;
                }
                if (separated) EXPECT_FALSE(p) << where;
                if (!p) continue;
                n_covered += p->covered;
                if (p->covered) continue;
                ++n_touched;
                EXPECT_GE(std::min({p->bary.x, p->bary.y, p->bary.z}), -1e-6f) << where;
                EXPECT_NEAR(p->bary.x + p->bary.y + p->bary.z, 1.f, 1e-5f) << where;
                double best = 1e30;
                for (const Vec2d &s : samples) best = std::min(best, glm::length(s - c));
                const Vec2d at = at_bary(tris[k], idx, 0, kW, kH, p->bary);
                EXPECT_LE(glm::length(at - c), best + 1e-4) << where;
            }
        // Each kind shows up. (The touch test is conservative, so a tiny triangle may also
        // touch a diagonal neighbour that no edge separates; the oracle above allows that.)
        if (k == 2) EXPECT_EQ(n_covered, 1u);
        if (k == 3) EXPECT_EQ(n_covered, 0u);
        if (k == 3) EXPECT_TRUE(got[size_t(2) * kW + 7].has_value());
        if (k == 0 || k == 4) EXPECT_GT(n_touched, 10u);
    }
    // The single-texel triangle 2 covers texel (5, 3), at its centre (5.5, 3.5).
    const std::vector<std::optional<TexelPoint>> one =
        by_texel(map_texel_centres(tris[2], {0, 1, 2}, kW, kH, false), kW, kH);
    ASSERT_TRUE(one[size_t(3) * kW + 5].has_value());
    EXPECT_TRUE(one[size_t(3) * kW + 5]->covered);
}

TEST(UvRaster, DegenerateTrianglesMapNothing) {
    const std::vector<Vec2f> uvs = {Vec2f(0, 0), Vec2f(1, 0), Vec2f(1, 1), Vec2f(0, 1),
                                    Vec2f(0.5f, 0.5f)};
    // Collinear (the diagonal through (0.5, 0.5)), a repeated vertex, all three equal.
    for (const std::vector<uint32_t> &idx :
         {std::vector<uint32_t>{0, 4, 2}, std::vector<uint32_t>{1, 1, 3},
          std::vector<uint32_t>{4, 4, 4}}) {
        EXPECT_TRUE(map_texel_centres(uvs, idx, 8, 8, false).empty()) << idx[0] << idx[1];
        EXPECT_TRUE(map_texel_centres(uvs, idx, 8, 8, true).empty()) << idx[0] << idx[1];
        EXPECT_EQ(measure_uv_overlap(uvs, idx, 8, true).covered, 0u);
    }
    // Before the square's triangles, a degenerate triangle takes no texel from them: the
    // map is the square's own with triangle indices one higher.
    const std::vector<TexelPoint> square = map_texel_centres(uvs, {0, 1, 2, 0, 2, 3}, 8, 8, false);
    const std::vector<TexelPoint> with =
        map_texel_centres(uvs, {0, 4, 2, 0, 1, 2, 0, 2, 3}, 8, 8, false);
    ASSERT_EQ(with.size(), square.size());
    ASSERT_EQ(square.size(), 64u);
    for (size_t i = 0; i < square.size(); ++i) {
        EXPECT_EQ(with[i].texel, square[i].texel);
        EXPECT_EQ(with[i].triangle, square[i].triangle + 1);
        EXPECT_EQ(with[i].bary, square[i].bary);
    }
    // A uv that is not finite: the triangle is skipped, with or without REPEAT.
    const std::vector<Vec2f> bad = {Vec2f(0, 0), Vec2f(std::nanf(""), 0), Vec2f(0, 1)};
    EXPECT_TRUE(map_texel_centres(bad, {0, 1, 2}, 8, 8, false).empty());
    EXPECT_TRUE(map_texel_centres(bad, {0, 1, 2}, 8, 8, true).empty());
}

TEST(UvRaster, UvsOutsideTheSquareWithAndWithoutRepeat) {
    constexpr int kN = 16;
    // Without REPEAT the parts outside [0, 1]² are cut off: every texel index is on the grid
    // and the centres covered are those the oracle puts inside.
    const std::vector<Vec2f> big = {Vec2f(-0.53f, -0.27f), Vec2f(1.61f, 0.23f),
                                    Vec2f(0.21f, 1.77f)};
    const std::vector<uint32_t> idx = {0, 1, 2};
    Vec2d q[3];
    corners(big, idx, 0, kN, kN, q);
    const std::vector<std::optional<TexelPoint>> got =
        by_texel(map_texel_centres(big, idx, kN, kN, false), kN, kN);
    for (int y = 0; y < kN; ++y)
        for (int x = 0; x < kN; ++x) {
            const Side side = classify(q, Vec2d(x + 0.5, y + 0.5), 1e-4);
            const std::optional<TexelPoint> &p = got[size_t(y) * kN + size_t(x)];
            if (side == Side::Inside) EXPECT_TRUE(p && p->covered) << x << "," << y;
            if (side == Side::Outside) EXPECT_FALSE(p && p->covered) << x << "," << y;
        }
    // With REPEAT a triangle whole periods away maps exactly like its copy in the square
    // (exact shifts: every coordinate is a multiple of 1/16).
    const std::vector<Vec2f> in = {Vec2f(0.25f, 0.125f), Vec2f(0.75f, 0.1875f),
                                   Vec2f(0.3125f, 0.8125f)};
    std::vector<Vec2f> away = in;
    for (Vec2f &v : away) v += Vec2f(2.f, -1.f);
    const std::vector<TexelPoint> a = map_texel_centres(in, idx, kN, kN, true),
                                  b = map_texel_centres(away, idx, kN, kN, true);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 20u);
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].texel, b[i].texel);
        EXPECT_EQ(a[i].covered, b[i].covered);
        EXPECT_EQ(a[i].bary, b[i].bary);
    }
    // Without REPEAT the far copy maps nothing.
    EXPECT_TRUE(map_texel_centres(away, idx, kN, kN, false).empty());
    // A triangle across the corner (1, 1) wraps into all four corners of the square: a
    // centre is covered when some whole-period shift of the triangle holds it.
    const std::vector<Vec2f> corner = {Vec2f(0.81f, 0.86f), Vec2f(1.23f, 0.91f),
                                       Vec2f(0.93f, 1.29f)};
    const std::vector<std::optional<TexelPoint>> wrapped =
        by_texel(map_texel_centres(corner, idx, kN, kN, true), kN, kN);
    size_t quadrants[4] = {0, 0, 0, 0};
    for (int y = 0; y < kN; ++y)
        for (int x = 0; x < kN; ++x) {
            const Vec2d c(x + 0.5, y + 0.5);
            bool inside = false, outside = true;
            for (int sy = -1; sy <= 0; ++sy)
                for (int sx = -1; sx <= 0; ++sx) {
                    Vec2d s[3];
                    corners(corner, idx, 0, kN, kN, s, sx, sy);
                    const Side side = classify(s, c, 1e-4);
                    inside = inside || side == Side::Inside;
                    outside = outside && side == Side::Outside;
                }
            const std::optional<TexelPoint> &p = wrapped[size_t(y) * kN + size_t(x)];
            if (inside) EXPECT_TRUE(p && p->covered) << x << "," << y;
            if (outside) EXPECT_FALSE(p && p->covered) << x << "," << y;
            if (p && p->covered) ++quadrants[(x < kN / 2 ? 0 : 1) + (y < kN / 2 ? 0 : 2)];
        }
    for (size_t n : quadrants) EXPECT_GT(n, 0u);
}

TEST(UvRaster, BinsMatchABruteForceBoundingBoxOverlap) {
    // 200 × 130 texels: 4 × 3 bins of 64, the last column and row partial. Placements of
    // pseudo-random triangles, some shifted by a period; each bin must list exactly the
    // placements whose clipped corner bounding box (texel units) meets the bin's texels,
    // in placement order, and every texel must lie in exactly one bin.
    constexpr int kW = 200, kH = 130;
    uint32_t state = 12345;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return double(state >> 8) / double(1u << 24);
    };
    std::vector<Vec2f> uvs;
    std::vector<uint32_t> idx;
    std::vector<UvPlacement> pls;
    for (uint32_t t = 0; t < 60; ++t) {
        const double cx = next() * 1.2 - 0.1, cy = next() * 1.2 - 0.1, r = 0.02 + 0.3 * next();
        for (int k = 0; k < 3; ++k) {
            idx.push_back(uint32_t(uvs.size()));
            uvs.emplace_back(float(cx + r * (next() - 0.5)), float(cy + r * (next() - 0.5)));
        }
        pls.push_back({t, 0, 0});
        if (t % 7 == 0) pls.push_back({t, 1, 0});  // a period to the right: mostly off the grid
    }
    // Last, one triangle over the whole grid, so that every bin holds a placement.
    for (const Vec2f &v : {Vec2f(0.01f, 0.01f), Vec2f(1.9f, 0.02f), Vec2f(0.02f, 1.9f)}) {
        idx.push_back(uint32_t(uvs.size()));
        uvs.push_back(v);
    }
    pls.push_back({60, 0, 0});
    UvBins bins(uvs, idx, pls, kW, kH);
    const int nx = (kW + 63) / 64, ny = (kH + 63) / 64;
    ASSERT_EQ(bins.bin_count(), size_t(nx * ny));
    std::vector<std::vector<uint32_t>> seen(bins.bin_count());
    std::vector<UvBin> rect(bins.bin_count());
    std::vector<uint8_t> visited(bins.bin_count(), 0);
    bins.parallel_for_each<int>([&](const UvBin &bin, int &) {
        seen[bin.index].assign(bin.list, bin.list + bin.count);
        rect[bin.index] = bin;
        visited[bin.index] = 1;
    });
    std::vector<int> owner(size_t(kW) * kH, 0);
    for (size_t b = 0; b < bins.bin_count(); ++b) {
        const int x0 = int(b % size_t(nx)) * 64, y0 = int(b / size_t(nx)) * 64;
        const int x1 = std::min(kW, x0 + 64), y1 = std::min(kH, y0 + 64);
        std::vector<uint32_t> want;
        for (size_t k = 0; k < pls.size(); ++k) {
            Vec2d q[3];
            corners(uvs, idx, pls[k].triangle, kW, kH, q, pls[k].sx, pls[k].sy);
            const double lo_x = std::max(0.0, std::floor(std::min({q[0].x, q[1].x, q[2].x})));
            const double hi_x = std::min(kW - 1.0, std::floor(std::max({q[0].x, q[1].x, q[2].x})));
            const double lo_y = std::max(0.0, std::floor(std::min({q[0].y, q[1].y, q[2].y})));
            const double hi_y = std::min(kH - 1.0, std::floor(std::max({q[0].y, q[1].y, q[2].y})));
            if (lo_x <= hi_x && lo_y <= hi_y && lo_x < x1 && hi_x >= x0 && lo_y < y1 && hi_y >= y0)
                want.push_back(uint32_t(k));
        }
        EXPECT_EQ(bool(visited[b]), !want.empty()) << "bin " << b;
        if (!visited[b]) continue;
        EXPECT_EQ(seen[b], want) << "bin " << b;
        EXPECT_EQ(rect[b].x0, x0);
        EXPECT_EQ(rect[b].y0, y0);
        EXPECT_EQ(rect[b].x1, x1);
        EXPECT_EQ(rect[b].y1, y1);
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) ++owner[size_t(y) * kW + size_t(x)];
    }
    // Every bin holds placements here, so the visited bins tile the grid.
    for (size_t b = 0; b < bins.bin_count(); ++b) EXPECT_TRUE(visited[b]) << "bin " << b;
    for (int c : owner) ASSERT_EQ(c, 1);
}

}  // namespace
}  // namespace microsculpt
