// tests/core/test_tangent.cpp — tangent frames from UV gradients (field/tangent.h): exact
// ∂p/∂u on affine UV maps, handedness under mirroring, Gram–Schmidt against bent normals,
// and the fallbacks for degenerate UVs.
#include <gtest/gtest.h>

#include <vector>

#include "field/tangent.h"

using namespace microsculpt;

namespace {

/// A planar n×n grid p = origin + a·ex + b·ey (a, b in [0, 1]) with uv = M·(a, b) + c.
struct Grid {
    std::vector<Vec3f> positions, normals;
    std::vector<Vec2f> uvs;
    std::vector<uint32_t> indices;
};

Grid make_grid(int n, Vec3f origin, Vec3f ex, Vec3f ey, glm::mat2 uv_map, Vec2f uv_offset) {
    Grid g;
    Vec3f normal = glm::normalize(glm::cross(ex, ey));
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            Vec2f ab(Float(i) / n, Float(j) / n);
            g.positions.push_back(origin + ab.x * ex + ab.y * ey);
            g.normals.push_back(normal);
            g.uvs.push_back(uv_map * ab + uv_offset);
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            uint32_t v0 = uint32_t(j * (n + 1) + i), v1 = v0 + 1, v2 = v0 + uint32_t(n + 1),
                     v3 = v2 + 1;
            g.indices.insert(g.indices.end(), {v0, v1, v3, v0, v3, v2});
        }
    return g;
}

}  // namespace

TEST(Tangent, AffineUvsGiveExactDpduAndHandedness) {
    // A tilted plane with a sheared, scaled UV map: ∂p/∂u is the first column of
    // [ex ey]·M⁻¹, not any coordinate axis.
    Vec3f ex = glm::normalize(Vec3f(1, 0.3f, -0.2f)) * 2.f;
    Vec3f ey = glm::normalize(Vec3f(-0.1f, 1, 0.4f)) * 1.5f;
    glm::mat2 m(Vec2f(0.7f, 0.2f), Vec2f(-0.3f, 1.1f));  // columns
    Grid g = make_grid(6, Vec3f(0.5f, -1, 2), ex, ey, m, Vec2f(0.1f, -0.4f));
    glm::mat2 inv = glm::inverse(m);
    Vec3f dpdu = inv[0][0] * ex + inv[0][1] * ey;
    Vec3f dpdv = inv[1][0] * ex + inv[1][1] * ey;
    Vec3f t_expected = glm::normalize(dpdu);
    Vec3f n = g.normals[0];
    Float w_expected = glm::dot(glm::cross(n, t_expected), dpdv) > 0 ? -1.f : 1.f;

    std::vector<Vec4f> t = generate_tangents(g.positions, g.normals, g.uvs, g.indices);
    ASSERT_EQ(t.size(), g.positions.size());
    for (const Vec4f &tv : t) {
        EXPECT_NEAR(glm::length(Vec3f(tv) - t_expected), 0.f, 1e-5f);
        EXPECT_EQ(tv.w, w_expected);
    }
    // The same map on the mirrored grid (u → −u) flips T and the handedness.
    glm::mat2 mirror(Vec2f(-1, 0), Vec2f(0, 1));
    Grid gm = make_grid(6, Vec3f(0.5f, -1, 2), ex, ey, mirror * m, Vec2f(0.1f, -0.4f));
    std::vector<Vec4f> tm = generate_tangents(gm.positions, gm.normals, gm.uvs, gm.indices);
    for (const Vec4f &tv : tm) {
        EXPECT_NEAR(glm::length(Vec3f(tv) + t_expected), 0.f, 1e-5f);
        EXPECT_EQ(tv.w, -w_expected);
    }
}

TEST(Tangent, AxisAlignedGridHandedness) {
    // XY plane, N = +Z, uv = (x, y) (v growing up the plane: a mirrored map in glTF's
    // v-down convention): T = +X and B must point toward decreasing v, −Y = −cross(N, T),
    // so w = −1.
    glm::mat2 id(1.f);
    Grid g = make_grid(3, Vec3f(0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), id, Vec2f(0));
    for (const Vec4f &t : generate_tangents(g.positions, g.normals, g.uvs, g.indices)) {
        EXPECT_NEAR(t.x, 1.f, 1e-6f);
        EXPECT_NEAR(t.y, 0.f, 1e-6f);
        EXPECT_EQ(t.w, -1.f);
    }
    // v = −y (the ordinary glTF map: the image's top row at the top of the plane): T stays
    // +X, B = cross(N, T) = +Y points toward decreasing v, so w = +1.
    glm::mat2 vflip(Vec2f(1, 0), Vec2f(0, -1));
    Grid gv = make_grid(3, Vec3f(0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), vflip, Vec2f(0, 1));
    for (const Vec4f &t : generate_tangents(gv.positions, gv.normals, gv.uvs, gv.indices)) {
        EXPECT_NEAR(t.x, 1.f, 1e-6f);
        EXPECT_EQ(t.w, 1.f);
        Vec3f b = glm::cross(Vec3f(0, 0, 1), Vec3f(t)) * t.w;
        EXPECT_NEAR(b.y, 1.f, 1e-6f);
    }
}

TEST(Tangent, GramSchmidtAgainstBentNormals) {
    glm::mat2 id(1.f);
    Grid g = make_grid(4, Vec3f(0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), id, Vec2f(0));
    // Normals tilted towards ±X (as on a cylinder): T must leave the X axis to stay ⟂ N.
    for (size_t i = 0; i < g.normals.size(); ++i)
        g.normals[i] = glm::normalize(Vec3f(0.6f * (g.positions[i].x - 0.5f), 0.1f, 1.f));
    std::vector<Vec4f> t = generate_tangents(g.positions, g.normals, g.uvs, g.indices);
    for (size_t i = 0; i < t.size(); ++i) {
        Vec3f tv(t[i]);
        EXPECT_NEAR(glm::length(tv), 1.f, 1e-6f);
        EXPECT_NEAR(glm::dot(tv, g.normals[i]), 0.f, 1e-6f);
        // Still the projection of +X: the component along X dominates and is positive.
        Vec3f expected = glm::normalize(Vec3f(1, 0, 0) - g.normals[i].x * g.normals[i]);
        EXPECT_NEAR(glm::length(tv - expected), 0.f, 1e-5f);
    }
    std::vector<Vec3f> d = uv_tangent_directions(g.positions, g.normals, g.uvs, g.indices);
    ASSERT_EQ(d.size(), t.size());
    for (size_t i = 0; i < d.size(); ++i) EXPECT_EQ(d[i], Vec3f(t[i]));
}

TEST(Tangent, DegenerateUvsFallBackToOrthogonalUnitTangent) {
    glm::mat2 zero(0.f);  // every vertex at the same uv
    Vec3f ex = glm::normalize(Vec3f(1, 1, 0)), ey(0, 0, 1);
    Grid g = make_grid(2, Vec3f(0), ex, ey, zero, Vec2f(0.3f, 0.3f));
    std::vector<Vec4f> t = generate_tangents(g.positions, g.normals, g.uvs, g.indices);
    for (size_t i = 0; i < t.size(); ++i) {
        Vec3f tv(t[i]);
        EXPECT_NEAR(glm::length(tv), 1.f, 1e-6f);
        EXPECT_NEAR(glm::dot(tv, g.normals[i]), 0.f, 1e-6f);
        EXPECT_EQ(tv, arbitrary_tangent(g.normals[i]));
        EXPECT_EQ(t[i].w, 1.f);
    }
    // Collinear UVs (u = v along a line) are degenerate too.
    glm::mat2 line(Vec2f(1, 1), Vec2f(2, 2));
    Grid gl = make_grid(2, Vec3f(0), ex, ey, line, Vec2f(0));
    for (const Vec4f &tv : generate_tangents(gl.positions, gl.normals, gl.uvs, gl.indices))
        EXPECT_EQ(Vec3f(tv), arbitrary_tangent(gl.normals[0]));
}

TEST(Tangent, DegenerateTriangleDoesNotDisturbNeighbours) {
    glm::mat2 id(1.f);
    Grid g = make_grid(2, Vec3f(0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), id, Vec2f(0));
    // An extra vertex sharing position 0 whose uv collapses one triangle's uv area.
    g.positions.push_back(g.positions[4]);
    g.normals.push_back(g.normals[4]);
    g.uvs.push_back(g.uvs[0]);
    uint32_t extra = uint32_t(g.positions.size() - 1);
    g.indices.insert(g.indices.end(), {0, 1, extra});
    std::vector<Vec4f> t = generate_tangents(g.positions, g.normals, g.uvs, g.indices);
    // Vertices 0 and 1 keep the exact +X tangent.
    for (int v : {0, 1}) EXPECT_NEAR(glm::length(Vec3f(t[size_t(v)]) - Vec3f(1, 0, 0)), 0, 1e-6);
}

TEST(Tangent, ArbitraryTangentIsUnitAndOrthogonal) {
    const Vec3f ns[] = {{0, 0, 1},
                        {0, 0, -1},
                        {1, 0, 0},
                        {0, 1, 0},
                        glm::normalize(Vec3f(1, -2, 3)),
                        glm::normalize(Vec3f(-1e-4f, 0, -1))};
    for (const Vec3f &n : ns) {
        Vec3f t = arbitrary_tangent(n);
        EXPECT_NEAR(glm::length(t), 1.f, 1e-6f);
        EXPECT_NEAR(glm::dot(t, n), 0.f, 1e-6f);
        EXPECT_EQ(t, arbitrary_tangent(n));  // stable
    }
}
