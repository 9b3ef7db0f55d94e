// tests/core/test_line_field.cpp — the line-field algebra of the brush engine: doubled-angle
// blends, the ideal groove u* = n × h (checked against the GGX lobe it is meant to light),
// doubled-angle averages, seam welding, welded 1-rings and the Dirichlet energy.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "field/line_field.h"
#include "render/bsdf.h"
#include "scene/mesh_topology.h"
#include "scene/procedural.h"
#include "util/rng.h"

namespace microsculpt {
namespace {

/// Signed angle of the line u in the xz plane (n = +Y), in degrees, folded to (−90, 90].
double line_angle_deg(const Vec3f &u) {
    double a = std::atan2(double(-u.z), double(u.x)) * 180.0 / 3.14159265358979323846;
    while (a > 90) a -= 180;
    while (a <= -90) a += 180;
    return a;
}

Vec3f in_plane(double deg) {
    double a = deg * 3.14159265358979323846 / 180.0;
    return Vec3f(Float(std::cos(a)), 0.f, Float(-std::sin(a)));
}

const Vec3f kUp(0, 1, 0);

TEST(LineField, ProjectionOfAVectorNearTheFloatRangeIsUnitAndFinite) {
    // |v|² overflows: v − (v·n) n alone would give inf · 0 = NaN.
    const Float big = 3e38f;
    Vec3f u(7.f);
    ASSERT_TRUE(project_to_tangent_plane(Vec3f(big, 0.5f * big, big), kUp, &u));
    EXPECT_NEAR(u.x, 1 / std::sqrt(2.f), 1e-6f);
    EXPECT_NEAR(u.z, 1 / std::sqrt(2.f), 1e-6f);
    EXPECT_EQ(u.y, 0.f);
    // Parallel to n, infinite or NaN: refused, *out untouched.
    u = Vec3f(7.f);
    EXPECT_FALSE(project_to_tangent_plane(Vec3f(0, big, 0), kUp, &u));
    const Float inf = std::numeric_limits<Float>::infinity();
    EXPECT_FALSE(project_to_tangent_plane(Vec3f(inf, 0, 0), kUp, &u));
    EXPECT_FALSE(project_to_tangent_plane(Vec3f(std::nanf(""), 1, 0), kUp, &u));
    EXPECT_EQ(u, Vec3f(7.f));
}

TEST(LineField, BlendEndpointsAndSign) {
    Vec3f u = in_plane(10), t = in_plane(70);
    EXPECT_EQ(blend_direction(u, t, kUp, 0.f), u);
    EXPECT_NEAR(line_angle_deg(blend_direction(u, t, kUp, 1.f)), 70.0, 1e-4);
    // A line field: the target's and the current vector's signs do not matter.
    for (Float w : {0.25f, 0.5f, 0.8f}) {
        Vec3f a = blend_direction(u, t, kUp, w), b = blend_direction(-u, -t, kUp, w);
        EXPECT_NEAR(std::abs(glm::dot(a, b)), 1.0, 1e-6);
        EXPECT_NEAR(line_angle_deg(a), 10.0 + w * 60.0, 1e-3) << w;
        EXPECT_NEAR(glm::length(a), 1.0, 1e-6);
        EXPECT_NEAR(glm::dot(a, kUp), 0.0, 1e-6);
    }
}

TEST(LineField, BlendTakesTheShorterWayOnTheDoubledAngle) {
    // From 0° toward the line at 120° (= −60°): the shorter way is −60°, so half-way is −30°.
    Vec3f u = in_plane(0);
    EXPECT_NEAR(line_angle_deg(blend_direction(u, in_plane(120), kUp, 0.5f)), -30.0, 1e-3);
    EXPECT_NEAR(line_angle_deg(blend_direction(u, in_plane(60), kUp, 0.5f)), 30.0, 1e-3);
    // The target is projected onto the tangent plane first; a normal-parallel target is a no-op.
    Vec3f tilted = glm::normalize(in_plane(40) + Vec3f(0, 3, 0));
    EXPECT_NEAR(line_angle_deg(blend_direction(u, tilted, kUp, 1.f)), 40.0, 1e-3);
    EXPECT_EQ(blend_direction(u, kUp, kUp, 0.7f), u);
}

TEST(LineField, IdealDirectionIsOrthogonalToHalfVectorAndNormal) {
    PCG32 rng(3);
    for (int i = 0; i < 100; ++i) {
        Vec3f h = glm::normalize(
            Vec3f(rng.next_float() - 0.5f, rng.next_float() + 0.1f, rng.next_float() - 0.5f));
        Vec3f u;
        ASSERT_TRUE(ideal_direction(kUp, h, &u));
        EXPECT_NEAR(glm::dot(u, h), 0.0, 1e-6);
        EXPECT_NEAR(glm::dot(u, kUp), 0.0, 1e-6);
        EXPECT_NEAR(glm::length(u), 1.0, 1e-6);
        Vec3f r = rotate_90(u, kUp);
        EXPECT_NEAR(glm::dot(r, u), 0.0, 1e-6);
        EXPECT_NEAR(glm::dot(r, kUp), 0.0, 1e-6);
    }
    // h ∥ n: undefined, the current direction is kept.
    Vec3f cur = in_plane(33), out = cur;
    EXPECT_FALSE(ideal_direction(kUp, kUp, &out));
    EXPECT_EQ(ideal_direction(kUp, kUp, cur), cur);
    EXPECT_EQ(ideal_direction(kUp, -kUp, cur), cur);
}

TEST(LineField, IdealDirectionMaximisesTheAnisotropicHighlight) {
    // Over all groove rotations, the GGX density at the half vector of a strongly
    // anisotropic lobe is largest when the groove is u* (Lu et al.: u ⟂ h) and smallest
    // when it is turned 90°; the full specular lobe (with Smith masking, which also
    // depends on the rotation a little) peaks within 1% of its value at u*.
    GltfBxDF bxdf(Color3f(0.9f), 1.f, 0.4f, 0.9f);
    PCG32 rng(11);
    for (int trial = 0; trial < 20; ++trial) {
        Vec3f wo = glm::normalize(
            Vec3f(rng.next_float() - 0.5f, 0.6f + rng.next_float(), rng.next_float() - 0.5f));
        Vec3f wi = glm::normalize(
            Vec3f(rng.next_float() - 0.5f, 0.6f + rng.next_float(), rng.next_float() - 0.5f));
        Vec3f h = glm::normalize(wo + wi);
        Vec3f ustar;
        ASSERT_TRUE(ideal_direction(kUp, h, &ustar));
        auto density = [&](const Vec3f &u) {
            return bxdf.distribution().d(Frame::from_xz(u, kUp).to_local(h));
        };
        auto lobe = [&](const Vec3f &u) {
            Frame f = Frame::from_xz(u, kUp);
            return luminance(bxdf.eval_specular(f.to_local(wo), f.to_local(wi)));
        };
        Float best = density(ustar), worst = density(rotate_90(ustar, kUp));
        Float lobe_best = 0;
        for (int k = 0; k < 180; ++k) {
            Float v = density(in_plane(k));
            EXPECT_LE(v, best * (1 + 1e-5f));
            EXPECT_GE(v, worst * (1 - 1e-5f));
            lobe_best = std::max(lobe_best, lobe(in_plane(k)));
        }
        EXPECT_GE(lobe(ustar), 0.99f * lobe_best);
        EXPECT_GT(best, worst);
    }
}

TEST(LineField, AverageIsTheDoubledAngleMean) {
    // Lines at ±30° average to 0°, whatever the stored signs.
    Vec3f dirs[3] = {in_plane(30), -in_plane(-30), in_plane(0)};
    Vec3f out;
    ASSERT_TRUE(line_field_average(dirs, nullptr, 2, kUp, in_plane(5), &out));
    EXPECT_NEAR(line_angle_deg(out), 0.0, 1e-4);
    EXPECT_GT(glm::dot(out, in_plane(5)), 0.f);  // sign follows the reference
    // Perpendicular lines of equal weight have no mean.
    Vec3f perp[2] = {in_plane(0), in_plane(90)};
    EXPECT_FALSE(line_field_average(perp, nullptr, 2, kUp, in_plane(0), &out));
    // It minimises Σ w (1 − (u·u_j)²) over the plane's lines.
    PCG32 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
        Vec3f d[5];
        Float w[5];
        for (int j = 0; j < 5; ++j) {
            d[j] = glm::normalize(in_plane(180.0 * rng.next_float()) +
                                  Vec3f(0, 0.3f * (rng.next_float() - 0.5f), 0));
            w[j] = 0.2f + rng.next_float();
        }
        ASSERT_TRUE(line_field_average(d, w, 5, kUp, in_plane(0), &out));
        auto energy = [&](const Vec3f &u) {
            double e = 0;
            for (int j = 0; j < 5; ++j) e += w[j] * (1.0 - sqr(double(glm::dot(u, d[j]))));
            return e;
        };
        double e_star = energy(out);
        for (int k = 0; k < 360; ++k) EXPECT_LE(e_star, energy(in_plane(0.5 * k)) + 1e-5);
    }
}

TEST(LineField, WeldsSphereSeamAndPoles) {
    const int rings = 12, segments = 16;
    Mesh m = make_uv_sphere(1.f, rings, segments);
    MeshTopology topo(m);
    // Groups: one per pole plus one per (ring, segment); the u = 0 / u = 1 columns weld.
    EXPECT_EQ(topo.representatives().size(), size_t(2 + (rings - 1) * segments));
    for (uint32_t v = 0; v < m.vertex_count(); ++v) {
        uint32_t r = topo.representative(v);
        EXPECT_LE(r, v);
        EXPECT_LT(glm::length(m.positions[v] - m.positions[r]), 1e-5f);
        EXPECT_EQ(*topo.copies_begin(r), r);
    }
    size_t copies = 0;
    for (uint32_t r : topo.representatives()) copies += topo.copy_count(r);
    EXPECT_EQ(copies, m.vertex_count());
    // Distinct surface points stay apart.
    for (uint32_t a : topo.representatives())
        for (uint32_t b : topo.representatives())
            if (a < b) ASSERT_GT(glm::length(m.positions[a] - m.positions[b]), 1e-3f);
}

TEST(LineField, WeldToleranceIsRelativeToTheBoundingBox) {
    // Two triangles sharing an edge through split vertices, at a large scale: jitter of
    // 1e-7 of the size welds, 1e-3 does not.
    for (Float scale : {1e-3f, 1.f, 1e4f}) {
        for (auto [jitter, welds] : {std::pair{1e-7f, true}, std::pair{1e-3f, false}}) {
            Mesh m;
            m.positions = {Vec3f(0, 0, 0),          Vec3f(1, 0, 0),          Vec3f(0, 1, 0),
                           Vec3f(1 + jitter, 0, 0), Vec3f(0, 1 + jitter, 0), Vec3f(1, 1, 0)};
            for (Vec3f &p : m.positions) p *= scale;
            m.indices = {0, 1, 2, 3, 5, 4};
            MeshTopology topo(m);
            EXPECT_EQ(topo.representative(3) == 1, welds) << scale << " " << jitter;
            EXPECT_EQ(topo.representative(4) == 2, welds) << scale << " " << jitter;
            topo.build_rings(m);
            // Welded: vertex 1's ring holds 0, 2 and (through its copy 3) 5.
            size_t ring = size_t(topo.ring_end(1) - topo.ring_begin(1));
            EXPECT_EQ(ring, welds ? 3u : 2u);
        }
    }
}

TEST(LineField, PlaneRingsAndEdges) {
    const int n = 6;
    Mesh m = make_plane(2.f, n);
    MeshTopology topo(m);
    topo.build_rings(m);
    // An (n+1)² grid of quads split into triangles has 3n² + 2n edges.
    EXPECT_EQ(topo.edge_count(), size_t(3 * n * n + 2 * n));
    size_t interior_six = 0;
    for (uint32_t r : topo.representatives()) {
        size_t k = size_t(topo.ring_end(r) - topo.ring_begin(r));
        EXPECT_GE(k, 2u);
        EXPECT_LE(k, 6u);
        if (k == 6) ++interior_six;
        for (const uint32_t *p = topo.ring_begin(r); p != topo.ring_end(r); ++p) {
            EXPECT_NE(*p, r);
            if (p + 1 != topo.ring_end(r)) EXPECT_LT(*p, *(p + 1));
        }
    }
    EXPECT_EQ(interior_six, size_t((n - 1) * (n - 1)));
}

TEST(LineField, DirichletEnergy) {
    Mesh m = make_plane(2.f, 8);
    MeshTopology topo(m);
    for (Vec3f &u : m.direction) u = in_plane(25);
    EXPECT_NEAR(dirichlet_energy(m, topo), 0.0, 1e-9);
    // Sign flips cost nothing (line field).
    for (size_t i = 0; i < m.direction.size(); i += 2) m.direction[i] = -m.direction[i];
    EXPECT_NEAR(dirichlet_energy(m, topo), 0.0, 1e-9);
    // Alternating 0° / 90° rows: every edge between rows costs 1.
    PCG32 rng(9);
    for (Vec3f &u : m.direction) u = in_plane(180.0 * rng.next_float());
    double random = dirichlet_energy(m, topo);
    EXPECT_GT(random, 0.3 * double(topo.edge_count()));
    EXPECT_LT(random, 0.7 * double(topo.edge_count()));  // E[sin²] = 1/2 per edge
    // A Gauss–Seidel sweep toward the 1-ring average never raises it.
    double prev = random;
    for (int sweep = 0; sweep < 5; ++sweep) {
        for (uint32_t r : topo.representatives()) {
            Vec3f avg;
            if (ring_average(m, topo, r, &avg))
                m.direction[r] = blend_direction(m.direction[r], avg, m.normals[r], 0.7f);
        }
        double e = dirichlet_energy(m, topo);
        EXPECT_LT(e, prev) << sweep;
        prev = e;
    }
    EXPECT_LT(prev, 0.5 * random);
}

}  // namespace
}  // namespace microsculpt
