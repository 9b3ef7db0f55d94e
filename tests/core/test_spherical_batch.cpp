// tests/core/test_spherical_batch.cpp — the double-precision polynomials of util/poly_fit.h
// (atan2_upper, sincos_upto_turn) against libm, and sample_spherical_triangles (SIMD lanes,
// core/util/src/sampling_spherical.cpp) against SphericalTriangle bit for bit at each lane
// width the build and the CPU have, on requests that take every branch: large and small
// triangles, the ref on a vertex, in the triangle's plane inside and outside it, collinear
// vertices, a solid angle near 2π, u on 0 and on the largest float below 1, NaN coordinates,
// and batch sizes that leave remainders of the 8- and 4-lane groups.
// The lanes and SphericalTriangle share the kernel's source (one template); what this checks
// is that the lane operations and the batch's plumbing give the scalar instance's values.
// The kernel's accuracy is checked against oracles of their own in test_area_light.cpp
// (Girard's solid angle, a long-double Arvo sample, a chi² of the sample's density).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "stats/simd_levels.h"
#include "util/poly_fit.h"
#include "util/rng.h"
#include "util/sampling.h"
#include "util/sampling_spherical.h"
#include "util/simd.h"

namespace microsculpt {
namespace {

TEST(PolyFit, DoubleAtan2MatchesLibm) {
    PCG32 rng(5);
    double worst = 0;
    auto check = [&](double y, double x) {
        const double a = poly_fit::atan2_upper<simd::Double1>(y, x), e = std::atan2(y, x);
        worst = std::max(worst, std::abs(a - e));
        EXPECT_NEAR(a, e, 1e-15) << "atan2(" << y << ", " << x << ")";
    };
    for (int k = 0; k < 200000; ++k) {
        // Magnitudes over many octaves and both signs of x, as the solid angle's quotient
        // takes them (numerator ≥ 0).
        const double y = std::ldexp(double(rng.next_float()), -int(rng.next_u32() % 40));
        const double x = std::ldexp(double(rng.next_float()) - 0.5, -int(rng.next_u32() % 40));
        check(y, x);
    }
    for (double x : {1.0, -1.0, 1e-300, -1e-300, 0.0}) check(0.0, x);
    check(1.0, 0.0);
    check(1.0, -0.0);
    check(2.0, 2.0);
    check(2.0, -2.0);
    check(0.41421356237309503, 1.0);  // the reduction's edge
    std::printf("[poly_fit] atan2: worst absolute error %.3g\n", worst);
}

TEST(PolyFit, DoubleSincosMatchesLibm) {
    double worst = 0;
    const int n = 400000;
    for (int k = 0; k <= n; ++k) {
        const double x = (2 * M_PI + 1e-9) * double(k) / n;
        double s, c;
        poly_fit::sincos_upto_turn<simd::Double1>(x, &s, &c);
        worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
        ASSERT_NEAR(s, std::sin(x), 1e-15) << "x = " << x;
        ASSERT_NEAR(c, std::cos(x), 1e-15) << "x = " << x;
    }
    // The quadrant edges, where k changes.
    for (int q = 0; q <= 4; ++q)
        for (double d : {-1e-12, 0.0, 1e-12}) {
            const double x = std::max(0.0, q * M_PI / 4 * 2 + d);
            double s, c;
            poly_fit::sincos_upto_turn<simd::Double1>(x, &s, &c);
            EXPECT_NEAR(s, std::sin(x), 1e-15);
            EXPECT_NEAR(c, std::cos(x), 1e-15);
        }
    std::printf("[poly_fit] sincos: worst absolute error %.3g\n", worst);
}

bool same_bits(Float a, Float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::vector<SphericalTriangleQuery> awkward_queries(size_t n, uint64_t seed) {
    PCG32 rng(seed);
    std::vector<SphericalTriangleQuery> q;
    const Float nan = std::numeric_limits<Float>::quiet_NaN();
    for (size_t k = 0; k < n; ++k) {
        SphericalTriangleQuery r;
        r.ref = 2.f * Vec3f(rng.next_float(), rng.next_float(), rng.next_float()) - 1.f;
        const Vec3f centre = r.ref + 3.f * sample_uniform_sphere(rng.next_2d());
        const Float size = rng.next_float() < 0.5f ? 0.02f : 2.f;
        r.p0 = centre + size * sample_uniform_sphere(rng.next_2d());
        r.p1 = centre + size * sample_uniform_sphere(rng.next_2d());
        r.p2 = centre + size * sample_uniform_sphere(rng.next_2d());
        r.u = rng.next_2d();
        switch (rng.next_u32() % 10) {
        case 0: r.ref = r.p1; break;                                                // on a vertex
        case 1: r.ref = r.p0 + 0.3f * (r.p1 - r.p0) + 0.3f * (r.p2 - r.p0); break;  // inside
        case 2: r.ref = r.p0 + 2.f * (r.p1 - r.p0); break;  // in the plane, outside
        case 3: r.p2 = r.p0 + 0.5f * (r.p1 - r.p0); break;  // collinear
        case 4:  // just off the centre: a solid angle near 2π
            r.ref = (r.p0 + r.p1 + r.p2) / 3.f +
                    1e-4f * glm::normalize(glm::cross(r.p1 - r.p0, r.p2 - r.p0));
            break;
        case 5: r.u = Vec2f(0.f, kOneMinusEpsilon); break;
        case 6: r.u = Vec2f(kOneMinusEpsilon, 0.f); break;
        case 7:
            if (rng.next_float() < 0.3f) r.p0.y = nan;
            break;
        default: break;
        }
        q.push_back(r);
    }
    return q;
}

TEST(SphericalTriangle, BatchMatchesScalarBitForBit) {
    const std::vector<simd::Level> levels = test::simd_levels();
    ASSERT_FALSE(levels.empty());
    int with_direction = 0, without = 0;
    for (simd::Level level : levels) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        for (size_t n :
             {size_t(1), size_t(3), size_t(7), size_t(8), size_t(9), size_t(13), size_t(2003)}) {
            const std::vector<SphericalTriangleQuery> q = awkward_queries(n, 17 + n);
            std::vector<SphericalTriangleSample> out(n);
            sample_spherical_triangles(q.data(), n, out.data());
            for (size_t k = 0; k < n; ++k) {
                const SphericalTriangleQuery &r = q[k];
                const std::optional<SphericalTriangle> st =
                    SphericalTriangle::from(r.ref, r.p0, r.p1, r.p2);
                const Float omega = st ? st->solid_angle() : 0.f;
                EXPECT_TRUE(same_bits(out[k].solid_angle, omega))
                    << "request " << k << " of " << n << ": " << out[k].solid_angle << " vs "
                    << omega;
                const std::optional<Vec3f> w = st ? st->sample(r.u) : std::nullopt;
                ASSERT_EQ(out[k].has_direction, w.has_value()) << "request " << k << " of " << n;
                if (!w) {
                    ++without;
                    continue;
                }
                ++with_direction;
                EXPECT_TRUE(same_bits(out[k].direction.x, w->x) &&
                            same_bits(out[k].direction.y, w->y) &&
                            same_bits(out[k].direction.z, w->z))
                    << "request " << k << " of " << n;
            }
        }
    }
    // Both outcomes were exercised.
    EXPECT_GT(with_direction, 1000);
    EXPECT_GT(without, 100);
}

}  // namespace
}  // namespace microsculpt
