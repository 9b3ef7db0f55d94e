// tests/core/test_envmap.cpp — the lat-long environment map of scene/envmap.h: the
// Mitsuba mapping conventions and the rotation about +Y, uv ↔ direction round trips, the
// bilinear lookup between texel centres, chi² of sample() against pdf() on synthetic maps
// (hot spot, seam, poles, rotation, MIS compensation) in the texel-aligned (u, v) domain
// and on the sphere, pdf/eval consistency of samples, the importance-sampled estimate of
// ∫L dω, input validation, the all-black map, the batch lookups and samples against the
// scalar ones bit for bit, and the shared studio HDR when available.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/envmap.h"
#include "stats/chi2.h"
#include "stats/simd_levels.h"
#include "util/error.h"
#include "util/rng.h"

namespace microsculpt {
namespace {

/// Path of a file of the shared test data (../shared/data relative to the project root).
std::string shared_data_path(const std::string &relative) {
    return std::string(MICROSCULPT_SOURCE_DIR) + "/../shared/data/" + relative;
}

bool shared_data_required() {
    const char *v = std::getenv("MICROSCULPT_REQUIRE_SHARED");
    return v && std::string(v) == "1";
}

constexpr int kW = 64, kH = 32;

/// A 64×32 map with a dim floor and Gaussian hot spots (centre in texel units, radius σ
/// in texels, peak luminance-ish height); distances in u wrap around the seam.
struct Spot {
    Float x, y, sigma, height;
};
Image synthetic_map(const std::vector<Spot> &spots, Float floor = 0.1f) {
    Image img(kW, kH, 3);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            Color3f c(floor, 0.8f * floor, 0.6f * floor);
            for (const Spot &s : spots) {
                Float dx = std::abs(x + 0.5f - s.x);
                dx = std::min(dx, kW - dx);
                Float dy = y + 0.5f - s.y;
                Float r2 = dx * dx + dy * dy;
                Float g = s.height * std::exp(-r2 / (2 * s.sigma * s.sigma));
                c += Color3f(g, 0.9f * g, 0.7f * g);
            }
            img.set_rgb(x, y, c);
        }
    return img;
}

Image hot_spot_map() { return synthetic_map({{20.5f, 12.f, 1.2f, 40.f}}); }

void report(const stats::Chi2Result &r, const char *what) {
    std::printf("[chi2] %s: p = %.4g, dof = %d, integral = %.6f\n", what, r.p_value, r.dof,
                r.pdf_integral);
}

/// chi² of sample() against pdf() in the (u, v) domain on a grid aligned with texel
/// blocks (`block` texels per bin), the solid-angle pdf turned into a density on the
/// square by the exact Jacobian 2π² sinθ. Midpoint sub-samples sit inside texel cells,
/// so the expected counts are exact.
stats::Chi2Result uv_chi2(const EnvironmentMap &env, uint64_t seed, int block = 1,
                          int samples = 500000) {
    const Image &img = env.image();
    stats::Chi2Options opts;
    opts.res_u = img.width() / block;
    opts.res_v = img.height() / block;
    opts.integration_res = block;
    opts.sample_count = samples;
    PCG32 rng(seed);
    return stats::chi2_square(
        [&](int) -> std::optional<Vec2f> {
            auto s = env.sample(rng.next_2d());
            if (!s) return std::nullopt;
            return env.direction_to_uv(s->wi);
        },
        [&](const Vec2f &uv) {
            Vec3f d = env.uv_to_direction(uv);
            return double(env.pdf(d)) * 2.0 * M_PI * M_PI * std::sin(M_PI * uv.y);
        },
        opts);
}

/// chi² on the sphere in the harness's own solid-angle measure. The map's +Y pole goes to
/// the harness's +z and its u to the harness's φ, so φ bins align with texel columns; the
/// cosθ rows do not align with texel rows, hence the fine integration.
stats::Chi2Result sphere_chi2(const EnvironmentMap &env, uint64_t seed, int ires,
                              int samples = 300000) {
    stats::Chi2Options opts;
    opts.res_theta = kW / 2;
    opts.integration_res = ires;
    opts.sample_count = samples;
    PCG32 rng(seed);
    auto to_harness = [](const Vec3f &d) { return Vec3f(-d.z, d.x, d.y); };
    auto from_harness = [](const Vec3f &w) { return Vec3f(w.y, w.z, -w.x); };
    return stats::chi2_sphere(
        [&](int) -> std::optional<Vec3f> {
            auto s = env.sample(rng.next_2d());
            if (!s) return std::nullopt;
            return to_harness(s->wi);
        },
        [&](const Vec3f &w) { return double(env.pdf(from_harness(w))); }, opts);
}

/// Reference ∫ luminance(eval) dω by a midpoint rule with `sub`² points per texel; with
/// `support_only`, only over the directions where pdf() > 0.
double reference_integral(const EnvironmentMap &env, int sub, bool support_only = false) {
    const int w = env.image().width() * sub, h = env.image().height() * sub;
    double sum = 0;
    for (int y = 0; y < h; ++y) {
        double v = (y + 0.5) / h, row = 0;
        for (int x = 0; x < w; ++x) {
            Vec3f d = env.uv_to_direction(Vec2f(Float((x + 0.5) / w), Float(v)));
            if (!support_only || env.pdf(d) > 0) row += luminance(env.eval(d));
        }
        sum += row * std::sin(M_PI * v);
    }
    return sum * 2.0 * M_PI * M_PI / (double(w) * h);
}

/// Importance-sampled estimate of ∫ luminance(L) dω, checking every sample against
/// eval() and pdf() on the way.
double sampled_integral(const EnvironmentMap &env, uint64_t seed, int n) {
    PCG32 rng(seed);
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        auto s = env.sample(rng.next_2d());
        if (!s) continue;
        EXPECT_GT(s->pdf, 0.f);
        EXPECT_TRUE(std::isfinite(s->pdf));
        EXPECT_NEAR(glm::length(s->wi), 1.f, 1e-5f);
        EXPECT_EQ(env.pdf(s->wi), s->pdf);
        EXPECT_EQ(env.eval(s->wi), s->L);
        sum += luminance(s->L) / s->pdf;
    }
    return sum / n;
}

/// The checks every synthetic map goes through: chi² in both domains, the integral of
/// the pdf, and the sampled ∫L dω against the reference quadrature (1%).
void check_sampling(const EnvironmentMap &env, const char *name, uint64_t seed,
                    int sphere_ires = 16, bool support_only = false) {
    auto uv = uv_chi2(env, seed);
    std::string label = std::string(name) + " (u,v)";
    report(uv, label.c_str());
    EXPECT_TRUE(uv.passed) << name << ": " << uv.message;
    EXPECT_NEAR(uv.pdf_integral, 1.0, 1e-3) << name;

    auto sph = sphere_chi2(env, seed + 1, sphere_ires);
    label = std::string(name) + " (sphere)";
    report(sph, label.c_str());
    EXPECT_TRUE(sph.passed) << name << ": " << sph.message;
    EXPECT_NEAR(sph.pdf_integral, 1.0, 1e-2) << name;  // midpoint rule vs 1/sinθ at poles

    double reference = reference_integral(env, 8, support_only);
    double estimate = sampled_integral(env, seed + 2, 100000);
    std::printf(
        "[envmap] %s: sampled int L = %.5f, quadrature = %.5f (rel %.2e), "
        "power() = %.5f\n",
        name, estimate, reference, estimate / reference - 1, env.power());
    EXPECT_NEAR(estimate / reference, 1.0, 0.01) << name;
}

// ---- mapping --------------------------------------------------------------------------
TEST(Envmap, MappingConventions) {
    EnvironmentMap env(Image(8, 4, 3, 1.f));
    auto expect_uv = [&](Vec3f d, Vec2f uv) {
        Vec2f got = env.direction_to_uv(d);
        EXPECT_NEAR(got.x, uv.x, 1e-6f) << d.x << "," << d.y << "," << d.z;
        EXPECT_NEAR(got.y, uv.y, 1e-6f) << d.x << "," << d.y << "," << d.z;
    };
    expect_uv(Vec3f(1, 0, 0), Vec2f(0.25f, 0.5f));  // u = 0.25 looks along +X
    expect_uv(Vec3f(0, 0, 1), Vec2f(0.5f, 0.5f));   // the centre column along +Z
    expect_uv(Vec3f(-1, 0, 0), Vec2f(0.75f, 0.5f));
    expect_uv(Vec3f(0, 0, -1), Vec2f(0.f, 0.5f));                    // the seam along −Z
    EXPECT_NEAR(env.direction_to_uv(Vec3f(0, 1, 0)).y, 0.f, 1e-6f);  // v = 0 is +Y
    EXPECT_NEAR(env.direction_to_uv(Vec3f(0, -1, 0)).y, 1.f, 1e-6f);
    auto expect_dir = [&](Vec2f uv, Vec3f d) {
        EXPECT_LT(glm::length(env.uv_to_direction(uv) - d), 1e-6f) << uv.x << "," << uv.y;
    };
    expect_dir(Vec2f(0.25f, 0.5f), Vec3f(1, 0, 0));
    expect_dir(Vec2f(0.5f, 0.5f), Vec3f(0, 0, 1));
    expect_dir(Vec2f(0.3f, 0.f), Vec3f(0, 1, 0));
    // u stays in [0, 1) just left of the seam.
    Vec2f near_seam = env.direction_to_uv(Vec3f(-1e-8f, 0, -1));
    EXPECT_GE(near_seam.x, 0.f);
    EXPECT_LT(near_seam.x, 1.f);
}

// direction_to_uv uses polynomial atan2/acos; against the double-precision library
// functions over the whole sphere (incl. the seam, the poles and the octant borders) u
// and v stay within 1e-6 (a thousandth of a texel of a 1k map).
TEST(Envmap, DirectionToUvMatchesDoublePrecision) {
    EnvironmentMap env(Image(8, 4, 3, 1.f));
    PCG32 rng(5);
    double worst_u = 0, worst_v = 0;
    auto check = [&](Vec3f d) {
        d = glm::normalize(d);
        double u = std::atan2(double(d.x), -double(d.z)) / (2 * M_PI);
        u -= std::floor(u);
        double v = std::acos(std::clamp(double(d.y), -1.0, 1.0)) / M_PI;
        Vec2f got = env.direction_to_uv(d);
        double du = std::abs(got.x - u);
        du = std::min(du, 1 - du);  // across the seam 0 and 1 are the same column
        if (std::hypot(d.x, d.z) > 1e-6) worst_u = std::max(worst_u, du);
        worst_v = std::max(worst_v, std::abs(got.y - v));
    };
    for (int i = 0; i < 200000; ++i) {
        Float z = 1 - 2 * rng.next_float(), phi = 2 * kPi * rng.next_float();
        Float s = std::sqrt(std::max(0.f, 1 - z * z));
        check(Vec3f(s * std::cos(phi), z, s * std::sin(phi)));
    }
    for (Float a : {0.f, 1e-7f, 0.3f, 1.f, 3.f, 1e7f})
        for (Float sx : {-1.f, 1.f})
            for (Float sz : {-1.f, 1.f})
                for (Float y : {-0.999999f, -0.5f, 0.f, 0.5f, 0.999999f})
                    check(Vec3f(sx * a, y, sz * 1.f));
    std::printf("direction_to_uv vs double: worst |du| %.3g, |dv| %.3g\n", worst_u, worst_v);
    EXPECT_LT(worst_u, 1e-6);
    EXPECT_LT(worst_v, 1e-6);
}

TEST(Envmap, RotationMovesFeatures) {
    // A feature on the centre column (+Z) appears at R(rotation)·(+Z).
    Image img(kW, kH, 3, 0.1f);
    img.set_rgb(kW / 2, kH / 2, Color3f(50.f));
    img.set_rgb(kW / 2 - 1, kH / 2, Color3f(50.f));
    img.set_rgb(kW / 2, kH / 2 - 1, Color3f(50.f));
    img.set_rgb(kW / 2 - 1, kH / 2 - 1, Color3f(50.f));
    EnvironmentMap plain(img), turned(img, kPiOver2);
    EXPECT_NEAR(plain.eval(Vec3f(0, 0, 1)).x, 50.f, 1e-3f);
    EXPECT_NEAR(turned.eval(Vec3f(1, 0, 0)).x, 50.f, 1e-3f);  // R(π/2)·(+Z) = +X
    EXPECT_NEAR(turned.eval(Vec3f(0, 0, 1)).x, 0.1f, 1e-5f);
    EXPECT_NEAR(turned.direction_to_uv(Vec3f(1, 0, 0)).x, 0.5f, 1e-6f);

    // In general eval_R(R·d) = eval(d) with R built independently by glm.
    const Float angle = 0.7f;
    EnvironmentMap rotated(hot_spot_map(), angle), reference(hot_spot_map());
    Mat3f r(glm::rotate(Mat4f(1.f), angle, Vec3f(0, 1, 0)));
    PCG32 rng(3);
    for (int i = 0; i < 1000; ++i) {
        Float z = 1 - 2 * rng.next_float(), phi = 2 * kPi * rng.next_float();
        Float s = std::sqrt(std::max(0.f, 1 - z * z));
        Vec3f d(s * std::cos(phi), z, s * std::sin(phi));
        Color3f a = rotated.eval(r * d), b = reference.eval(d);
        ASSERT_LT(glm::length(a - b), 2e-4f * (1 + glm::length(b)));
        ASSERT_NEAR(rotated.pdf(r * d), reference.pdf(d), 1e-3f * reference.pdf(d) + 1e-6f);
    }
}

TEST(Envmap, DirectionUvRoundTrip) {
    for (Float rot : {0.f, 1.1f, -2.5f}) {
        EnvironmentMap env(Image(4, 2, 3, 1.f), rot);
        Float worst_uv = 0, worst_d = 0;
        for (int j = 1; j < 100; ++j)
            for (int i = 0; i < 100; ++i) {
                Vec2f uv((i + 0.5f) / 100, j / 100.f);
                Vec2f back = env.direction_to_uv(env.uv_to_direction(uv));
                worst_uv = std::max({worst_uv, std::abs(back.x - uv.x), std::abs(back.y - uv.y)});
            }
        PCG32 rng(17);
        for (int k = 0; k < 5000; ++k) {
            Float z = 1 - 2 * rng.next_float(), phi = 2 * kPi * rng.next_float();
            Float s = std::sqrt(std::max(0.f, 1 - z * z));
            Vec3f d(s * std::cos(phi), s * std::sin(phi), z);
            Vec3f back = env.uv_to_direction(env.direction_to_uv(d));
            worst_d = std::max(worst_d, glm::length(back - d));
        }
        EXPECT_LT(worst_uv, 2e-5f) << "rotation " << rot;
        EXPECT_LT(worst_d, 2e-5f) << "rotation " << rot;
    }
}

TEST(Envmap, EvalIsBilinearBetweenTexelCentres) {
    const int w = 16, h = 8;
    Image img(w, h, 3);
    PCG32 rng(5);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.set_rgb(x, y, Color3f(rng.next_float(), rng.next_float(), rng.next_float()));
    EnvironmentMap env(img, 0.f, 2.f);
    auto at = [&](Float u, Float v) { return env.eval(env.uv_to_direction(Vec2f(u, v))); };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Color3f got = at((x + 0.5f) / w, (y + 0.5f) / h);
            EXPECT_LT(glm::length(got - 2.f * img.rgb(x, y)), 1e-4f) << x << "," << y;
        }
    // Half-way between two centres: the average. Across the seam u wraps.
    Color3f mid = at(3.f / w, 2.5f / h);
    EXPECT_LT(glm::length(mid - (img.rgb(2, 2) + img.rgb(3, 2))), 1e-4f);
    Color3f seam = at(0.f, 4.5f / h);
    EXPECT_LT(glm::length(seam - (img.rgb(0, 4) + img.rgb(w - 1, 4))), 1e-4f);
    // A quarter of the way in both axes: the bilinear weights 9/16, 3/16, 3/16, 1/16.
    Color3f quarter = at((5.5f + 0.25f) / w, (2.5f + 0.25f) / h);
    Color3f want = 2.f * (9.f / 16 * img.rgb(5, 2) + 3.f / 16 * img.rgb(6, 2) +
                          3.f / 16 * img.rgb(5, 3) + 1.f / 16 * img.rgb(6, 3));
    EXPECT_LT(glm::length(quarter - want), 1e-4f);
    // v clamps: above the first row of centres only u interpolates.
    Color3f top = at(7.5f / w, 0.2f / h);
    EXPECT_LT(glm::length(top - 2.f * img.rgb(7, 0)), 1e-4f);
    Color3f bottom = at(8.f / w, 1.f - 0.1f / h);
    EXPECT_LT(glm::length(bottom - (img.rgb(7, h - 1) + img.rgb(8, h - 1))), 1e-4f);
}

// ---- importance sampling --------------------------------------------------------------
TEST(Envmap, SamplingHotSpot) {
    check_sampling(EnvironmentMap(hot_spot_map()), "hot spot + floor", 100);
}

TEST(Envmap, SamplingSeam) {
    check_sampling(EnvironmentMap(synthetic_map({{0.2f, 15.f, 1.f, 60.f}})), "seam", 200);
}

TEST(Envmap, SamplingPoles) {
    Image img = synthetic_map({{10.f, 0.3f, 1.f, 30.f}, {45.f, 31.6f, 1.2f, 30.f}});
    EnvironmentMap env(img);
    check_sampling(env, "poles", 300, 32);
    // The pole rows are sampled at all, and pdf stays finite right at the poles.
    EXPECT_EQ(env.pdf(Vec3f(0, 1, 0)), 0.f);
    EXPECT_EQ(env.pdf(Vec3f(0, -1, 0)), 0.f);
    EXPECT_GT(env.pdf(glm::normalize(Vec3f(1e-3f, 1, 0))), 0.f);
}

TEST(Envmap, SamplingRotated) {
    EnvironmentMap env(hot_spot_map(), 2.2f);
    check_sampling(env, "rotated", 400);
}

TEST(Envmap, SamplingMisCompensation) {
    EnvironmentMap plain(hot_spot_map()), compensated(hot_spot_map(), 0, 1, true);
    check_sampling(compensated, "MIS compensation", 500, 32, true);
    // The floor far from the spot loses all its probability; the spot gains.
    Vec3f floor_dir = plain.uv_to_direction(Vec2f(0.8f, 0.7f));
    Vec3f spot_dir = plain.uv_to_direction(Vec2f(20.5f / kW, 12.f / kH));
    EXPECT_GT(plain.pdf(floor_dir), 0.f);
    EXPECT_EQ(compensated.pdf(floor_dir), 0.f);
    EXPECT_GT(compensated.pdf(spot_dir), plain.pdf(spot_dir));
    // A constant map would vanish entirely: it keeps the plain table.
    EnvironmentMap flat(Image(8, 4, 3, 2.f), 0, 1, true);
    EXPECT_GT(flat.pdf(Vec3f(0, 0, 1)), 0.f);
    EXPECT_TRUE(flat.sample(Vec2f(0.3f, 0.6f)).has_value());
}

// sample(u, upper) is sample(u) with the directions below `upper` dropped: every kept
// sample has the bits of sample(u), every dropped one had wi · upper <= 0.
TEST(Envmap, SampleWithUpperNormalDropsOnlyLowerDirections) {
    EnvironmentMap env(hot_spot_map(), 0.4f);
    PCG32 rng(23);
    int kept = 0, dropped = 0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3f upper = sample_uniform_sphere(rng.next_2d());
        const Vec2f u = rng.next_2d();
        auto all = env.sample(u);
        auto culled = env.sample(u, upper);
        ASSERT_TRUE(all.has_value());
        if (culled) {
            ++kept;
            ASSERT_EQ(culled->wi, all->wi);
            ASSERT_EQ(culled->L, all->L);
            ASSERT_EQ(culled->pdf, all->pdf);
            ASSERT_GT(glm::dot(all->wi, upper), 0.f);
        } else {
            ++dropped;
            ASSERT_LE(glm::dot(all->wi, upper), 0.f);
        }
    }
    EXPECT_GT(kept, 5000);
    EXPECT_GT(dropped, 5000);
}

/// Maps that exercise the batch lookups: synthetic hot spots (rotated, scaled,
/// MIS-compensated), odd sizes, a constant and an all-black map (no pdf).
std::vector<EnvironmentMap> batch_test_maps() {
    std::vector<EnvironmentMap> maps;
    maps.emplace_back(hot_spot_map());
    maps.emplace_back(hot_spot_map(), 2.2f, 0.7f, true);
    maps.emplace_back(synthetic_map({{3.f, 30.f, 2.f, 9.f}}), -0.6f);
    Image odd(37, 19, 3);
    for (int y = 0; y < 19; ++y)
        for (int x = 0; x < 37; ++x) odd.set_rgb(x, y, Color3f(0.1f + x, 0.5f, 1.f + 0.3f * y));
    maps.emplace_back(odd, 0.9f);
    maps.push_back(EnvironmentMap::constant(Color3f(0.3f, 0.6f, 0.9f)));
    maps.emplace_back(Image(16, 8, 3, 0.f));
    return maps;
}

/// Directions: random ones, then the poles, the seam, the axes, signed zeros, a zero
/// vector, NaN and Inf components (which the batch hands to the scalar path).
std::vector<Vec3f> batch_test_directions(size_t random) {
    std::vector<Vec3f> d;
    PCG32 rng(41);
    for (size_t i = 0; i < random; ++i) d.push_back(sample_uniform_sphere(rng.next_2d()));
    const Float inf = std::numeric_limits<Float>::infinity();
    for (Vec3f v : {Vec3f(0, 1, 0), Vec3f(0, -1, 0), Vec3f(0, 0, -1), Vec3f(0, 0, 1),
                    Vec3f(1, 0, 0), Vec3f(-1, 0, 0), Vec3f(-0.f, 0.3f, 1), Vec3f(0.f, -0.2f, -1),
                    Vec3f(-0.f, 0.f, -0.f), Vec3f(1e-30f, 0.5f, -1), Vec3f(-1e-8f, 0.1f, 0.99f),
                    Vec3f(NAN, 0, 1), Vec3f(inf, 0, 0), Vec3f(0, -inf, 1), Vec3f(0.6f, 0.8f, 0.f)})
        d.push_back(v);
    d.push_back(Vec3f(0.2f, 0.3f, 0.4f));  // a length that leaves a partial group of four
    return d;
}

bool same_bits(const void *a, const void *b, size_t n) { return std::memcmp(a, b, n) == 0; }

// The batch lookups at each lane width the build and the CPU have (util/simd.h: 4 lanes in
// SSE2, 8 in AVX2); n mod 8 and n mod 4 leave tails for the narrower paths.
TEST(Envmap, BatchEvalPdfEqualsScalar) {
    const std::vector<Vec3f> dirs = batch_test_directions(20000);
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        for (const EnvironmentMap &env : batch_test_maps()) {
            for (size_t n : {dirs.size(), dirs.size() - 3, size_t(3), size_t(0), size_t(8),
                             size_t(13), size_t(21)}) {
                std::vector<Color3f> L(n + 1, Color3f(-1.f));
                std::vector<Float> pdf(n + 1, -1.f);
                env.eval_pdf(dirs.data(), n, L.data(), pdf.data());
                int differing = 0;
                for (size_t k = 0; k < n; ++k) {
                    Float p;
                    const Color3f c = env.eval_pdf(dirs[k], &p);
                    differing +=
                        !same_bits(&c, &L[k], sizeof c) || !same_bits(&p, &pdf[k], sizeof p);
                }
                EXPECT_EQ(differing, 0) << env.image().width() << "x" << env.image().height();
                EXPECT_EQ(pdf[n], -1.f);  // nothing written past n
            }
        }
    }
}

TEST(Envmap, BatchSampleEqualsScalar) {
    PCG32 rng(43);
    std::vector<Vec2f> u(5003);
    std::vector<Vec3f> upper(u.size());
    for (size_t k = 0; k < u.size(); ++k) {
        u[k] = rng.next_2d();
        upper[k] = sample_uniform_sphere(rng.next_2d());
    }
    EnvironmentMap::SampleScratch scratch;
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        for (const EnvironmentMap &env : batch_test_maps()) {
            std::vector<std::optional<EnvironmentSample>> out(u.size());
            env.sample(u.data(), upper.data(), u.size(), out.data(), &scratch);
            int kept = 0, differing = 0;
            for (size_t k = 0; k < u.size(); ++k) {
                const auto s = env.sample(u[k], upper[k]);
                if (s.has_value() != out[k].has_value()) {
                    ++differing;
                    continue;
                }
                if (!s) continue;
                ++kept;
                differing += !same_bits(&s->wi, &out[k]->wi, sizeof s->wi) ||
                             !same_bits(&s->L, &out[k]->L, sizeof s->L) ||
                             !same_bits(&s->pdf, &out[k]->pdf, sizeof s->pdf);
            }
            EXPECT_EQ(differing, 0);
            if (env.power() > 0)
                EXPECT_GT(kept, 1500);  // about half lie above `upper`
            else
                EXPECT_EQ(kept, 0);
        }
    }
}

// uv_to_direction's polynomials (util/poly_fit.h) against the mapping in double precision,
// and its batch form against it bit for bit at each lane width, on rotated maps, the
// corners and edges of [0, 1]², and sizes that leave remainders of the lane groups.
TEST(Envmap, UvToDirectionMatchesDoublePrecisionAndBatch) {
    PCG32 rng(71);
    std::vector<Vec2f> uv(4099);
    for (Vec2f &p : uv) p = rng.next_2d();
    const Vec2f edges[] = {{0.f, 0.f},
                           {1.f, 1.f},
                           {kOneMinusEpsilon, 0.5f},
                           {0.25f, 1e-7f},
                           {0.5f, kOneMinusEpsilon},
                           {0.75f, 0.25f},
                           {1e-9f, 0.75f}};
    for (size_t k = 0; k < std::size(edges); ++k) uv[k] = edges[k];
    for (const Float rotation : {0.f, 0.7f, -2.2f}) {
        const EnvironmentMap env(Image(8, 4, 3, 1.f), rotation);
        const double c = std::cos(double(rotation)), s = std::sin(double(rotation));
        double worst = 0;
        for (const Vec2f &p : uv) {
            const double phi = 2 * M_PI * double(p.x), theta = M_PI * double(p.y);
            const double lx = std::sin(theta) * std::sin(phi), ly = std::cos(theta),
                         lz = -std::sin(theta) * std::cos(phi);
            const Vec3f d = env.uv_to_direction(p);
            worst =
                std::max({worst, std::abs(double(d.x) - (c * lx + s * lz)),
                          std::abs(double(d.y) - ly), std::abs(double(d.z) - (-s * lx + c * lz))});
        }
        std::printf("uv_to_direction vs double, rotation %g: worst component error %.3g\n",
                    double(rotation), worst);
        EXPECT_LT(worst, 4e-7) << "rotation " << rotation;
        for (simd::Level level : test::simd_levels()) {
            test::SimdLevel lanes(level);
            for (size_t n : {uv.size(), size_t(1), size_t(5), size_t(8), size_t(13)}) {
                std::vector<Vec3f> wi(n);
                env.uv_to_direction(uv.data(), n, wi.data());
                for (size_t k = 0; k < n; ++k) {
                    const Vec3f d = env.uv_to_direction(uv[k]);
                    ASSERT_TRUE(same_bits(&d, &wi[k], sizeof d))
                        << simd::level_name(level) << ", rotation " << rotation << ", uv " << k;
                }
            }
        }
    }
}

TEST(Envmap, TableIsCellAverageOfBilinearTimesSinTheta) {
    // p(u, v) of a cell must be proportional to the mean of luminance(eval) over the cell
    // (measured here by a 16 × 16 midpoint rule) times sinθ at the cell centre.
    const int w = 16, h = 8, sub = 16;
    Image img(w, h, 3);
    PCG32 rng(8);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.set_rgb(x, y, Color3f(rng.next_float() < 0.3f ? 0.f : 3 * rng.next_float()));
    EnvironmentMap env(img);
    double ratio_min = 1e30, ratio_max = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double mean = 0;
            for (int j = 0; j < sub; ++j)
                for (int i = 0; i < sub; ++i) {
                    Vec2f uv((x + (i + 0.5f) / sub) / w, (y + (j + 0.5f) / sub) / h);
                    mean += luminance(env.eval(env.uv_to_direction(uv)));
                }
            mean /= sub * sub;
            double weight = mean * std::sin(M_PI * (y + 0.5) / h);
            Vec2f centre((x + 0.5f) / w, (y + 0.5f) / h);
            Vec3f d = env.uv_to_direction(centre);
            double p = env.pdf(d) * 2 * M_PI * M_PI * std::sin(M_PI * centre.y);
            if (weight == 0) {
                EXPECT_EQ(p, 0.0) << x << "," << y;
                continue;
            }
            ratio_min = std::min(ratio_min, p / weight);
            ratio_max = std::max(ratio_max, p / weight);
        }
    EXPECT_LT(ratio_max / ratio_min - 1, 1e-4);
}

TEST(Envmap, PdfCoversEveryDirectionWhereEvalIsPositive) {
    // One bright texel on black: the bilinear lookup spreads it into the neighbouring
    // cells, and the table must follow, or importance sampling would be biased.
    Image img(kW, kH, 3, 0.f);
    img.set_rgb(40, 9, Color3f(100.f, 50.f, 20.f));
    EnvironmentMap env(img);
    int positive = 0;
    for (int y = 0; y < kH * 8; ++y)
        for (int x = 0; x < kW * 8; ++x) {
            Vec3f d = env.uv_to_direction(Vec2f((x + 0.5f) / (kW * 8), (y + 0.5f) / (kH * 8)));
            if (luminance(env.eval(d)) > 0) {
                ++positive;
                ASSERT_GT(env.pdf(d), 0.f) << x << "," << y;
            }
        }
    EXPECT_EQ(positive, 16 * 16);  // texel centre ± one texel in both axes, open interval
    double reference = reference_integral(env, 16);
    double estimate = sampled_integral(env, 77, 100000);
    std::printf("[envmap] single texel: sampled int L = %.5f, quadrature = %.5f\n", estimate,
                reference);
    EXPECT_NEAR(estimate / reference, 1.0, 0.01);
}

TEST(Envmap, PowerIsTheSolidAngleIntegral) {
    // Constant map: 4π · luminance exactly; intensity scales.
    EnvironmentMap c = EnvironmentMap::constant(Color3f(1.f, 2.f, 3.f));
    Float lum = luminance(Color3f(1.f, 2.f, 3.f));
    EXPECT_NEAR(c.power(), 4 * kPi * lum, 1e-5f * 4 * kPi * lum);
    EXPECT_EQ(c.eval(Vec3f(0.3f, 0.9f, 0.1f)), Color3f(1.f, 2.f, 3.f));
    EnvironmentMap scaled(Image(8, 4, 3, 1.f), 0.f, 3.f);
    EXPECT_NEAR(scaled.power(), 3 * 4 * kPi, 1e-4f);
    // A smooth synthetic map: the texel sum agrees with the bilinear integral to 1%.
    EnvironmentMap env(hot_spot_map());
    double reference = reference_integral(env, 8);
    std::printf("[envmap] power() = %.5f, quadrature of eval = %.5f\n", env.power(), reference);
    EXPECT_NEAR(env.power() / reference, 1.0, 0.01);
    // The constant map samples right too.
    double estimate = sampled_integral(c, 9, 20000);
    EXPECT_NEAR(estimate / (4 * M_PI * lum), 1.0, 0.01);
}

// ---- validation and degenerate maps ---------------------------------------------------
TEST(Envmap, RejectsBadTexels) {
    auto message = [](Image img) -> std::string {
        try {
            EnvironmentMap env(std::move(img), 0, 1, false, "sky.exr");
        } catch (const Error &e) {
            return e.what();
        }
        return "";
    };
    Image nan_img(8, 4, 3, 1.f);
    nan_img.at(3, 2, 1) = std::nanf("");
    EXPECT_EQ(message(nan_img), "sky.exr: texel (3, 2) is not finite");
    Image inf_img(8, 4, 3, 1.f);
    inf_img.at(7, 0, 0) = kInfinity;
    EXPECT_EQ(message(inf_img), "sky.exr: texel (7, 0) is not finite");
    Image neg_img(8, 4, 3, 1.f);
    neg_img.at(1, 3, 2) = -0.5f;
    EXPECT_EQ(message(neg_img), "sky.exr: texel (1, 3) is negative");
    EXPECT_NE(message(Image()).find("sky.exr"), std::string::npos);
    EXPECT_THROW(EnvironmentMap(Image(2, 2, 3, 1.f), 0, -1.f), Error);
    EXPECT_THROW(EnvironmentMap::load("/nonexistent/dir/sky.hdr"), Error);
}

TEST(Envmap, AllBlackMapIsHarmless) {
    for (const EnvironmentMap &env :
         {EnvironmentMap(Image(16, 8, 3, 0.f)), EnvironmentMap::constant(Color3f(0.f))}) {
        EXPECT_EQ(env.power(), 0.f);
        PCG32 rng(1);
        for (int i = 0; i < 1000; ++i) {
            Vec2f u = rng.next_2d();
            Vec3f d = env.uv_to_direction(u);
            EXPECT_EQ(env.eval(d), Color3f(0.f));
            Float p = env.pdf(d);
            EXPECT_TRUE(std::isfinite(p));
            EXPECT_EQ(p, 0.f);
            auto s = env.sample(u);
            if (s) {
                EXPECT_TRUE(std::isfinite(s->pdf));
                EXPECT_TRUE(is_finite(s->wi));
                EXPECT_EQ(s->pdf, env.pdf(s->wi));
            }
        }
    }
}

// ---- the shared studio HDR ------------------------------------------------------------
TEST(Envmap, StudioHdr) {
    std::string path = shared_data_path("env/studio_small_03_1k.hdr");
    if (!std::filesystem::exists(path)) {
        if (shared_data_required()) FAIL() << path << " is missing";
        GTEST_SKIP() << path << " is not available";
    }
    EnvironmentMap env = EnvironmentMap::load(path, 0.4f);
    ASSERT_EQ(env.image().width(), 1024);
    ASSERT_EQ(env.image().height(), 512);
    // Texel-aligned chi² on a 128 × 64 grid (8 × 8 texels per bin, one integration point
    // per texel centre: exact expected counts).
    auto r = uv_chi2(env, 900, 8, 1000000);
    report(r, "studio_small_03 (u,v) 128x64");
    EXPECT_TRUE(r.passed) << r.message;
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3);
    double reference = reference_integral(env, 2);
    double estimate = sampled_integral(env, 901, 200000);
    std::printf(
        "[envmap] studio: sampled int L = %.3f, quadrature = %.3f (rel %.2e), "
        "power() = %.3f\n",
        estimate, reference, estimate / reference - 1, env.power());
    EXPECT_NEAR(estimate / reference, 1.0, 0.01);
    EXPECT_NEAR(env.power() / reference, 1.0, 0.01);
}

}  // namespace
}  // namespace microsculpt
