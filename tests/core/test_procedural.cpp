// tests/core/test_procedural.cpp — the procedural meshes: vertex and triangle counts,
// unit normals, unit tangents orthogonal to the normals with w = ±1, the UvTangent field,
// UVs in [0,1], no zero-area triangle, front faces agreeing with the normals, surface
// areas converging to the analytic ones at the expected O(h²) rate, watertightness of
// the closed meshes after welding seams by position, and agreement of the analytic
// tangents with generate_tangents (field/tangent.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "field/tangent.h"
#include "scene/procedural.h"

namespace microsculpt {
namespace {

constexpr double kPiD = 3.14159265358979323846;

double triangle_area(const Mesh &m, size_t t) {
    Vec3f a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
          c = m.positions[m.indices[3 * t + 2]];
    return 0.5 * double(glm::length(glm::cross(b - a, c - a)));
}

double surface_area(const Mesh &m) {
    double sum = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) sum += triangle_area(m, t);
    return sum;
}

/// Checks every per-vertex invariant of a generated mesh.
void check_vertex_data(const Mesh &m, const char *name) {
    SCOPED_TRACE(name);
    const size_t n = m.vertex_count();
    EXPECT_EQ(m.name, name);
    ASSERT_EQ(m.normals.size(), n);
    ASSERT_EQ(m.uv0.size(), n);
    ASSERT_EQ(m.tangents.size(), n);
    ASSERT_EQ(m.direction.size(), n);
    ASSERT_EQ(m.strength.size(), n);
    EXPECT_EQ(m.loaded_direction, m.direction);
    EXPECT_EQ(m.loaded_strength, m.strength);
    EXPECT_EQ(m.field_source, FieldSource::UvTangent);
    EXPECT_FALSE(m.field_edited);
    int bad = 0;
    for (size_t i = 0; i < n; ++i) {
        const Vec3f nrm = m.normals[i], t(m.tangents[i]);
        const Float w = m.tangents[i].w;
        bool ok = std::abs(glm::length(nrm) - 1.f) < 1e-5f &&
                  std::abs(glm::length(t) - 1.f) < 1e-5f && std::abs(glm::dot(t, nrm)) < 1e-5f &&
                  (w == 1.f || w == -1.f) && glm::length(m.direction[i] - t) < 1e-5f &&
                  m.strength[i] == 1.f && m.uv0[i].x >= 0.f && m.uv0[i].x <= 1.f &&
                  m.uv0[i].y >= 0.f && m.uv0[i].y <= 1.f && is_finite(m.positions[i]);
        if (!ok && bad++ < 5)
            ADD_FAILURE() << "vertex " << i << ": |n| " << glm::length(nrm) << " |t| "
                          << glm::length(t) << " t.n " << glm::dot(t, nrm) << " w " << w << " uv ("
                          << m.uv0[i].x << ", " << m.uv0[i].y << ")";
    }
    EXPECT_EQ(bad, 0);
}

/// Indices in range, every triangle of non-zero area (relative to the mean) and wound
/// counter-clockwise around the vertex normals.
void check_triangles(const Mesh &m, const char *name) {
    SCOPED_TRACE(name);
    ASSERT_EQ(m.indices.size() % 3, 0u);
    for (uint32_t i : m.indices) ASSERT_LT(i, m.vertex_count());
    const double mean = surface_area(m) / double(m.triangle_count());
    double min_ratio = kInfinity;
    int backwards = 0, repeated = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
        if (a == b || b == c || a == c) ++repeated;
        min_ratio = std::min(min_ratio, triangle_area(m, t) / mean);
        Vec3f fn = glm::cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
        Vec3f vn = m.normals[a] + m.normals[b] + m.normals[c];
        if (glm::dot(fn, vn) <= 0) ++backwards;
    }
    EXPECT_EQ(repeated, 0);
    EXPECT_EQ(backwards, 0);
    // The smallest triangles of the meshes tested here are pole/centre fan triangles,
    // about half a quad: far above zero. 1e-3 of the mean flags any collapsed one.
    EXPECT_GT(min_ratio, 1e-3);
}

/// Vertex → representative after welding by position (tolerance relative to the size).
std::vector<uint32_t> weld_by_position(const Mesh &m) {
    const size_t n = m.vertex_count();
    Float scale = 0;
    for (const Vec3f &p : m.positions) scale = std::max(scale, max_component(glm::abs(p)));
    const Float tol = 1e-5f * scale;
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(),
              [&](uint32_t a, uint32_t b) { return m.positions[a].x < m.positions[b].x; });
    // Union-find whose roots are the smallest index of each cluster.
    std::vector<uint32_t> rep(n);
    std::iota(rep.begin(), rep.end(), 0u);
    auto find = [&](uint32_t v) {
        while (rep[v] != v) v = rep[v] = rep[rep[v]];
        return v;
    };
    for (size_t i = 0; i < n; ++i) {
        for (size_t j = i + 1; j < n; ++j) {
            uint32_t a = order[i], b = order[j];
            if (m.positions[b].x - m.positions[a].x > tol) break;
            if (glm::length(m.positions[b] - m.positions[a]) > tol) continue;
            uint32_t ra = find(a), rb = find(b);
            if (ra != rb) rep[std::max(ra, rb)] = std::min(ra, rb);
        }
    }
    for (size_t i = 0; i < n; ++i) rep[i] = find(uint32_t(i));
    return rep;
}

struct EdgeCounts {
    int boundary = 0;   ///< edges used by one triangle
    int manifold = 0;   ///< edges used by two triangles with opposite orientation
    int other = 0;      ///< anything else (non-manifold or inconsistent winding)
    int collapsed = 0;  ///< triangles with two corners welded together
};

EdgeCounts count_welded_edges(const Mesh &m) {
    std::vector<uint32_t> rep = weld_by_position(m);
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    EdgeCounts out;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        uint32_t v[3] = {rep[m.indices[3 * t]], rep[m.indices[3 * t + 1]],
                         rep[m.indices[3 * t + 2]]};
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
            ++out.collapsed;
            continue;
        }
        for (int e = 0; e < 3; ++e) ++directed[{v[e], v[(e + 1) % 3]}];
    }
    for (const auto &[edge, count] : directed) {
        auto back = directed.find({edge.second, edge.first});
        int reverse = back == directed.end() ? 0 : back->second;
        if (count == 1 && reverse == 0)
            ++out.boundary;
        else if (count == 1 && reverse == 1)
            ++out.manifold;  // counted once per direction
        else
            ++out.other;
    }
    out.manifold /= 2;
    return out;
}

/// Relative area error of a mesh against the analytic area.
double area_error(const Mesh &m, double exact) { return (exact - surface_area(m)) / exact; }

/// Analytic tangents agree with generate_tangents on vertices where `use` holds.
template <typename Pred>
void check_against_generated_tangents(const Mesh &m, Pred use) {
    SCOPED_TRACE(m.name);
    std::vector<Vec4f> gen = generate_tangents(m.positions, m.normals, m.uv0, m.indices);
    ASSERT_EQ(gen.size(), m.vertex_count());
    int used = 0, bad = 0;
    double min_dot = 1;
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        if (!use(i)) continue;
        ++used;
        double d = glm::dot(Vec3f(gen[i]), Vec3f(m.tangents[i]));
        min_dot = std::min(min_dot, d);
        if (!(d > 0.99) || gen[i].w != m.tangents[i].w) {
            if (bad++ < 5)
                ADD_FAILURE() << "vertex " << i << ": dot " << d << ", w " << m.tangents[i].w
                              << " vs generated " << gen[i].w;
        }
    }
    EXPECT_GT(used, int(m.vertex_count() / 2));
    EXPECT_EQ(bad, 0) << "min dot " << min_dot;
}

TEST(Procedural, SphereCountsAndVertexData) {
    const int rings = 12, segments = 24;
    Mesh m = make_uv_sphere(0.5f, rings, segments);
    EXPECT_EQ(m.vertex_count(), size_t(2 * segments + (rings - 1) * (segments + 1)));
    EXPECT_EQ(m.triangle_count(), size_t(2 * segments * (rings - 1)));
    check_vertex_data(m, "sphere");
    check_triangles(m, "sphere");
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        ASSERT_NEAR(glm::length(m.positions[i]), 0.5f, 1e-6f);
        ASSERT_LT(glm::length(m.normals[i] - 2.f * m.positions[i]), 1e-5f);
    }
}

TEST(Procedural, DiscCountsAndVertexData) {
    const int rings = 5, segments = 32;
    Mesh m = make_disc(0.55f, rings, segments);
    EXPECT_EQ(m.vertex_count(), size_t(segments + rings * (segments + 1)));
    EXPECT_EQ(m.triangle_count(), size_t(segments * (2 * rings - 1)));
    check_vertex_data(m, "disc");
    check_triangles(m, "disc");
    // The default field runs in concentric circles: orthogonal to the radius.
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        const Vec3f &p = m.positions[i];
        ASSERT_EQ(p.y, 0.f);
        ASSERT_EQ(m.normals[i], Vec3f(0, 1, 0));
        if (glm::length(p) > 1e-3f)
            ASSERT_LT(std::abs(glm::dot(m.direction[i], glm::normalize(p))), 1e-5f);
    }
}

TEST(Procedural, TorusCountsAndVertexData) {
    const int nu = 24, nv = 12;
    Mesh m = make_torus(0.4f, 0.15f, nu, nv);
    EXPECT_EQ(m.vertex_count(), size_t((nu + 1) * (nv + 1)));
    EXPECT_EQ(m.triangle_count(), size_t(2 * nu * nv));
    check_vertex_data(m, "torus");
    check_triangles(m, "torus");
    // Every vertex lies at distance r from the core circle, its normal pointing away.
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        const Vec3f &p = m.positions[i];
        Vec3f core = 0.4f * glm::normalize(Vec3f(p.x, 0.f, p.z));
        ASSERT_NEAR(glm::length(p - core), 0.15f, 1e-6f);
        ASSERT_LT(glm::length(m.normals[i] - (p - core) / 0.15f), 1e-5f);
    }
}

TEST(Procedural, PlaneCountsAndVertexData) {
    const int n = 7;
    Mesh m = make_plane(8.f, n);
    EXPECT_EQ(m.vertex_count(), size_t((n + 1) * (n + 1)));
    EXPECT_EQ(m.triangle_count(), size_t(2 * n * n));
    check_vertex_data(m, "plane");
    check_triangles(m, "plane");
    for (const Vec3f &p : m.positions) {
        ASSERT_LE(std::abs(p.x), 4.f);
        ASSERT_LE(std::abs(p.z), 4.f);
        ASSERT_EQ(p.y, 0.f);
    }
}

// An inscribed tessellation with steps h underestimates the area by O(h²): halving h
// must divide the error by ~4 (3.5–4.5 leaves room for the O(h⁴) terms at these sizes).
// The absolute bound is the leading term of the chord error of both parameter
// directions, (Δθ² + Δφ²)/6, which dominates the measured error.
TEST(Procedural, SphereAreaConverges) {
    const double r = 0.5, exact = 4 * kPiD * r * r;
    double e1 = area_error(make_uv_sphere(Float(r), 16, 32), exact);
    double e2 = area_error(make_uv_sphere(Float(r), 32, 64), exact);
    double h = kPiD / 32;
    EXPECT_GT(e2, 0);
    EXPECT_LT(e2, (h * h + 4 * h * h) / 6);
    EXPECT_GT(e1 / e2, 3.5);
    EXPECT_LT(e1 / e2, 4.5);
}

TEST(Procedural, DiscAreaIsTheInscribedPolygon) {
    const double r = 0.55;
    for (int segments : {16, 64}) {
        Mesh m = make_disc(Float(r), 4, segments);
        double polygon = 0.5 * segments * r * r * std::sin(2 * kPiD / segments);
        EXPECT_NEAR(surface_area(m), polygon, 1e-5 * polygon);
        double h = 2 * kPiD / segments;
        EXPECT_LT(area_error(m, kPiD * r * r), h * h / 6 * 1.001);
    }
}

TEST(Procedural, TorusAreaConverges) {
    const double R = 0.4, r = 0.15, exact = 4 * kPiD * kPiD * R * r;
    double e1 = area_error(make_torus(Float(R), Float(r), 32, 16), exact);
    double e2 = area_error(make_torus(Float(R), Float(r), 64, 32), exact);
    double h = 2 * kPiD / 32;
    EXPECT_GT(e2, 0);
    EXPECT_LT(e2, 2 * h * h / 6);
    EXPECT_GT(e1 / e2, 3.5);
    EXPECT_LT(e1 / e2, 4.5);
}

TEST(Procedural, PlaneAreaIsExact) {
    EXPECT_NEAR(surface_area(make_plane(8.f, 16)), 64.0, 64.0 * 1e-6);
    EXPECT_NEAR(surface_area(make_plane(0.3f, 1)), 0.09, 0.09 * 1e-6);
}

TEST(Procedural, ClosedMeshesAreWatertight) {
    for (const Mesh &m : {make_uv_sphere(1.f, 9, 13), make_torus(1.f, 0.3f, 17, 7)}) {
        SCOPED_TRACE(m.name);
        EdgeCounts e = count_welded_edges(m);
        EXPECT_EQ(e.boundary, 0);
        EXPECT_EQ(e.other, 0);
        EXPECT_EQ(e.collapsed, 0);
        // Every triangle edge is shared by exactly two triangles.
        EXPECT_EQ(2 * e.manifold, 3 * int(m.triangle_count()));
    }
}

TEST(Procedural, OpenMeshesHaveTheExpectedBoundary) {
    const int segments = 20, n = 5;
    EdgeCounts disc = count_welded_edges(make_disc(1.f, 3, segments));
    EXPECT_EQ(disc.boundary, segments);
    EXPECT_EQ(disc.other, 0);
    EXPECT_EQ(disc.collapsed, 0);
    EdgeCounts plane = count_welded_edges(make_plane(2.f, n));
    EXPECT_EQ(plane.boundary, 4 * n);
    EXPECT_EQ(plane.other, 0);
}

TEST(Procedural, SeamVerticesAreDuplicatedWithBothUs) {
    Mesh m = make_uv_sphere(1.f, 6, 10);
    std::vector<uint32_t> rep = weld_by_position(m);
    int seam_pairs = 0;
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        if (m.uv0[i].x != 1.f) continue;
        uint32_t j = rep[i];
        ASSERT_NE(j, i);
        EXPECT_EQ(m.uv0[j].x, 0.f);
        EXPECT_EQ(m.uv0[j].y, m.uv0[i].y);
        EXPECT_EQ(m.positions[j], m.positions[i]);  // bit for bit
        ++seam_pairs;
    }
    EXPECT_EQ(seam_pairs, 6 - 1);
    // Pole vertices: one per segment, each at its segment's centre u.
    int north = 0;
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        if (m.uv0[i].y != 0.f) continue;
        EXPECT_NEAR(m.uv0[i].x * 10 - std::floor(m.uv0[i].x * 10), 0.5f, 1e-5f);
        ++north;
    }
    EXPECT_EQ(north, 10);
}

TEST(Procedural, TangentsMatchGenerateTangents) {
    Mesh sphere = make_uv_sphere(0.5f, 24, 48);
    check_against_generated_tangents(
        sphere, [&](size_t i) { return std::abs(sphere.normals[i].y) < 0.95f; });
    Mesh disc = make_disc(0.55f, 6, 48);
    check_against_generated_tangents(
        disc, [&](size_t i) { return glm::length(disc.positions[i]) > 0.1f; });
    Mesh torus = make_torus(0.4f, 0.15f, 48, 24);
    check_against_generated_tangents(torus, [](size_t) { return true; });
    Mesh plane = make_plane(8.f, 4);
    check_against_generated_tangents(plane, [](size_t) { return true; });
}

}  // namespace
}  // namespace microsculpt
