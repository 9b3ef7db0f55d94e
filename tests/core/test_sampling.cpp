// tests/core/test_sampling.cpp — the warps and tabulated distributions of util/sampling.h:
// chi² of every warp against its pdf (sphere domain for directions, exact area maps to the
// square for the disk and the triangle), pdf normalization, inverse round trips, and for
// Distribution1D/2D chi² of the cell frequencies against the weights, pdf consistency,
// integrals, inversion, discrete sampling and the all-zero fallback.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <numeric>

#include "stats/chi2.h"
#include "util/rng.h"
#include "util/sampling.h"

namespace microsculpt {
namespace {

constexpr int kChi2Samples = 500000;

stats::Chi2Options with_samples(int n) {
    stats::Chi2Options o;
    o.sample_count = n;
    return o;
}

/// Fails the test when the chi² harness rejects; prints the measured p-value.
void expect_passed(const stats::Chi2Result &r, const char *what) {
    std::printf("[chi2] %s: p = %.4g, dof = %d, integral = %.6f\n", what, r.p_value, r.dof,
                r.pdf_integral);
    EXPECT_TRUE(r.passed) << what << ": " << r.message;
}

/// Pearson chi² p-value of observed counts against expected counts, pooling cells that
/// expect fewer than 5. Cells expecting exactly 0 must observe 0 (checked by the caller).
double pearson_p_value(const std::vector<double> &observed, const std::vector<double> &expected) {
    double stat = 0, pooled_obs = 0, pooled_exp = 0;
    int cells = 0;
    for (size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] <= 0) continue;
        if (expected[i] < 5) {
            pooled_obs += observed[i];
            pooled_exp += expected[i];
            continue;
        }
        stat += sqr(observed[i] - expected[i]) / expected[i];
        ++cells;
    }
    if (pooled_exp > 0) {
        stat += sqr(pooled_obs - pooled_exp) / pooled_exp;
        ++cells;
    }
    return stats::chi2_survival(stat, cells - 1);
}

std::vector<Float> random_table(PCG32 &rng, int n, Float zero_fraction) {
    std::vector<Float> w(n);
    for (Float &x : w) x = rng.next_float() < zero_fraction ? 0.f : 0.05f + 9.f * rng.next_float();
    return w;
}

// ---- warps ----------------------------------------------------------------------------
TEST(Sampling, UniformSphereChi2) {
    PCG32 rng(1);
    auto r = stats::chi2_sphere(
        [&](int) { return std::optional<Vec3f>(sample_uniform_sphere(rng.next_2d())); },
        [](const Vec3f &) { return double(uniform_sphere_pdf()); }, with_samples(kChi2Samples));
    expect_passed(r, "uniform sphere");
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3);
}

TEST(Sampling, UniformHemisphereChi2) {
    PCG32 rng(2);
    auto r = stats::chi2_sphere(
        [&](int) { return std::optional<Vec3f>(sample_uniform_hemisphere(rng.next_2d())); },
        [](const Vec3f &w) { return w.z >= 0 ? double(uniform_hemisphere_pdf()) : 0.0; },
        with_samples(kChi2Samples));
    expect_passed(r, "uniform hemisphere");
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3);
}

TEST(Sampling, CosineHemisphereChi2) {
    PCG32 rng(3);
    auto r = stats::chi2_sphere(
        [&](int) { return std::optional<Vec3f>(sample_cosine_hemisphere(rng.next_2d())); },
        [](const Vec3f &w) { return double(cosine_hemisphere_pdf(w.z)); },
        with_samples(kChi2Samples));
    expect_passed(r, "cosine hemisphere");
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3);
}

TEST(Sampling, UniformConeChi2) {
    // cos_max = 0.7 falls on a cell border of the 40-cell cosθ grid.
    const Float cos_max = 0.7f;
    PCG32 rng(4);
    auto r = stats::chi2_sphere(
        [&](int) {
            Vec3f w = sample_uniform_cone(rng.next_2d(), cos_max);
            EXPECT_GE(w.z, cos_max - 1e-6f);
            return std::optional<Vec3f>(w);
        },
        [&](const Vec3f &w) { return w.z >= cos_max ? double(uniform_cone_pdf(cos_max)) : 0.0; },
        with_samples(kChi2Samples));
    expect_passed(r, "uniform cone");
    EXPECT_NEAR(r.pdf_integral, 1.0, 2e-3);
    EXPECT_NEAR(uniform_cone_pdf(-1.f), uniform_sphere_pdf(), 1e-7f);
    EXPECT_NEAR(uniform_cone_pdf(0.f), uniform_hemisphere_pdf(), 1e-7f);
}

TEST(Sampling, ConcentricDiskIsUniformByArea) {
    // A uniform point on the unit disk has (r², φ / 2π) uniform on the square: an exact
    // area test with no boundary cells.
    PCG32 rng(5);
    auto r = stats::chi2_square(
        [&](int) {
            Vec2f p = sample_uniform_disk_concentric(rng.next_2d());
            Float r2 = p.x * p.x + p.y * p.y;
            EXPECT_LE(r2, 1.f + 1e-6f);
            Float phi = std::atan2(p.y, p.x) * kInv2Pi;
            if (phi < 0) phi += 1.f;
            return std::optional<Vec2f>(
                Vec2f(std::min(r2, kOneMinusEpsilon), std::min(phi, kOneMinusEpsilon)));
        },
        [](const Vec2f &) { return 1.0; }, with_samples(kChi2Samples));
    expect_passed(r, "concentric disk (r², φ)");
}

TEST(Sampling, TriangleIsUniform) {
    // Uniform on {b0, b1 >= 0, b0 + b1 <= 1}: s = b0 + b1 has density 2s and b1/s is
    // uniform, so (s², b1/s) is uniform on the square.
    PCG32 rng(6);
    auto r = stats::chi2_square(
        [&](int) {
            Vec2f b = sample_uniform_triangle(rng.next_2d());
            EXPECT_GE(b.x, 0.f);
            EXPECT_GE(b.y, 0.f);
            EXPECT_LE(b.x + b.y, 1.f + 1e-6f);
            Float s = b.x + b.y;
            if (s == 0) return std::optional<Vec2f>();
            return std::optional<Vec2f>(
                Vec2f(std::min(s * s, kOneMinusEpsilon), std::min(b.y / s, kOneMinusEpsilon)));
        },
        [](const Vec2f &) { return 1.0; }, with_samples(kChi2Samples));
    expect_passed(r, "triangle (s², b1/s)");
}

TEST(Sampling, WarpInverseRoundTrip) {
    const int n = 64;
    Float worst_disk = 0, worst_sphere = 0, worst_hemi = 0, worst_cos = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            Vec2f u((i + 0.5f) / n, (j + 0.5f) / n);
            auto err = [&](Vec2f v) { return std::max(std::abs(v.x - u.x), std::abs(v.y - u.y)); };
            Vec2f disk = invert_uniform_disk_concentric(sample_uniform_disk_concentric(u));
            Vec2f sphere = invert_uniform_sphere(sample_uniform_sphere(u));
            Vec2f hemi = invert_uniform_hemisphere(sample_uniform_hemisphere(u));
            Vec2f cosine = invert_cosine_hemisphere(sample_cosine_hemisphere(u));
            worst_disk = std::max(worst_disk, err(disk));
            worst_sphere = std::max(worst_sphere, err(sphere));
            worst_hemi = std::max(worst_hemi, err(hemi));
            worst_cos = std::max(worst_cos, err(cosine));
        }
    EXPECT_LT(worst_disk, 1e-5f);
    EXPECT_LT(worst_sphere, 1e-5f);
    EXPECT_LT(worst_hemi, 1e-5f);
    EXPECT_LT(worst_cos, 1e-5f);

    // And the other way: sample(invert(w)) == w for random directions.
    PCG32 rng(7);
    for (int k = 0; k < 2000; ++k) {
        Vec3f w = sample_uniform_sphere(rng.next_2d());
        Vec3f h(w.x, w.y, std::abs(w.z));
        Vec3f sphere = sample_uniform_sphere(invert_uniform_sphere(w));
        Vec3f hemi = sample_uniform_hemisphere(invert_uniform_hemisphere(h));
        Vec3f cosine = sample_cosine_hemisphere(invert_cosine_hemisphere(h));
        EXPECT_LT(glm::length(sphere - w), 1e-5f);
        EXPECT_LT(glm::length(hemi - h), 1e-5f);
        EXPECT_LT(glm::length(cosine - h), 1e-3f);
        Vec2f p(w.x, w.y);
        Vec2f disk = sample_uniform_disk_concentric(invert_uniform_disk_concentric(p));
        EXPECT_LT(glm::length(disk - p), 1e-5f);
    }
    EXPECT_EQ(sample_uniform_disk_concentric(Vec2f(0.5f)), Vec2f(0.f));
    EXPECT_EQ(invert_uniform_disk_concentric(Vec2f(0.f)), Vec2f(0.5f));
}

// ---- Distribution1D -------------------------------------------------------------------
TEST(Sampling, Distribution1DChi2AndPdf) {
    PCG32 rng(11);
    std::vector<Float> w = random_table(rng, 41, 0.3f);
    w.front() = 0;  // zero cells at both ends exercise u → 0 and u → 1
    w.back() = 0;
    Distribution1D d(w);
    const int n = int(w.size());
    double sum = std::accumulate(w.begin(), w.end(), 0.0);
    EXPECT_NEAR(d.integral(), sum / n, 1e-6 * sum / n);

    const int count = 400000;
    std::vector<double> cells(n, 0), within(20, 0);
    PCG32 us(12);
    for (int k = 0; k < count; ++k) {
        Float pdf;
        int offset;
        Float x = d.sample(us.next_float(), &pdf, &offset);
        ASSERT_GE(x, 0.f);
        ASSERT_LT(x, 1.f);
        ASSERT_EQ(offset, std::min(int(double(x) * n), n - 1));
        ASSERT_GT(w[offset], 0.f) << "sampled a zero cell";
        ASSERT_EQ(pdf, d.pdf(x));
        ASSERT_NEAR(pdf, w[offset] / (sum / n), 1e-5 * pdf);
        cells[offset] += 1;
        within[std::min(int((double(x) * n - offset) * 20), 19)] += 1;
    }
    std::vector<double> expected(n), flat(20, count / 20.0);
    for (int i = 0; i < n; ++i) expected[i] = count * w[i] / sum;
    double p_cells = pearson_p_value(cells, expected);
    double p_within = pearson_p_value(within, flat);
    std::printf("[chi2] Distribution1D cells: p = %.4g, within cells: p = %.4g\n", p_cells,
                p_within);
    EXPECT_GT(p_cells, 0.01);
    EXPECT_GT(p_within, 0.01);
    EXPECT_EQ(d.pdf(-0.1f), 0.f);
    EXPECT_EQ(d.pdf(1.f), 0.f);
}

TEST(Sampling, Distribution1DNeverReturnsOneAndSkipsZeroCells) {
    Distribution1D d({0.f, 2.f, 0.f, 1.f, 0.f, 0.f});
    for (Float u : {0.f, 1e-9f, 0.5f, 0.9999f, kOneMinusEpsilon, 1.f, 1.5f, -0.5f}) {
        int offset;
        Float pdf;
        Float x = d.sample(u, &pdf, &offset);
        EXPECT_GE(x, 0.f);
        EXPECT_LT(x, 1.f);
        EXPECT_TRUE(offset == 1 || offset == 3) << "u = " << u << " offset " << offset;
        EXPECT_GT(pdf, 0.f);
        EXPECT_EQ(pdf, d.pdf(x));
    }
    EXPECT_EQ(d.sample(0.f, nullptr, nullptr), Float(1) / 6);
    EXPECT_LT(d.sample(kOneMinusEpsilon), Float(4) / 6);
    // A single cell: x = u.
    Distribution1D one({3.f});
    EXPECT_EQ(one.sample(0.25f), 0.25f);
    EXPECT_LT(one.sample(1.f), 1.f);
}

TEST(Sampling, Distribution1DInvertRoundTrip) {
    PCG32 rng(13);
    std::vector<Float> w = random_table(rng, 29, 0.25f);
    Distribution1D d(w);
    Float worst_u = 0, worst_x = 0;
    for (int k = 0; k < 1000; ++k) {
        Float u = (k + 0.5f) / 1000;
        Float x = d.sample(u);
        worst_u = std::max(worst_u, std::abs(d.invert(x) - u));
    }
    for (int k = 0; k < 1000; ++k) {
        Float x = (k + 0.5f) / 1000;
        if (d.pdf(x) == 0) continue;
        worst_x = std::max(worst_x, std::abs(d.sample(d.invert(x)) - x));
    }
    EXPECT_LT(worst_u, 1e-5f);
    EXPECT_LT(worst_x, 1e-5f);
}

TEST(Sampling, Distribution1DSampleDiscrete) {
    PCG32 rng(14);
    std::vector<Float> w = random_table(rng, 23, 0.3f);
    Distribution1D d(w);
    double sum = std::accumulate(w.begin(), w.end(), 0.0);
    const int count = 300000;
    std::vector<double> cells(w.size(), 0), remapped(16, 0);
    PCG32 us(15);
    for (int k = 0; k < count; ++k) {
        Float pmf, ur;
        int i = d.sample_discrete(us.next_float(), &pmf, &ur);
        ASSERT_GT(w[i], 0.f);
        ASSERT_NEAR(pmf, w[i] / sum, 1e-6);
        ASSERT_EQ(pmf, d.pmf(i));
        ASSERT_GE(ur, 0.f);
        ASSERT_LT(ur, 1.f);
        cells[i] += 1;
        remapped[int(ur * 16)] += 1;
    }
    std::vector<double> expected(w.size()), flat(16, count / 16.0);
    for (size_t i = 0; i < w.size(); ++i) expected[i] = count * w[i] / sum;
    double p = pearson_p_value(cells, expected), p_r = pearson_p_value(remapped, flat);
    std::printf("[chi2] sample_discrete: p = %.4g, u_remapped: p = %.4g\n", p, p_r);
    EXPECT_GT(p, 0.01);
    EXPECT_GT(p_r, 0.01);
    double pmf_sum = 0;
    for (size_t i = 0; i < w.size(); ++i) pmf_sum += d.pmf(int(i));
    EXPECT_NEAR(pmf_sum, 1.0, 1e-6);
    EXPECT_EQ(d.pmf(-1), 0.f);
    EXPECT_EQ(d.pmf(int(w.size())), 0.f);
}

TEST(Sampling, Distribution1DAllZeroIsUniform) {
    Distribution1D d(std::vector<Float>(8, 0.f));
    EXPECT_EQ(d.integral(), 0.f);
    for (int k = 0; k < 100; ++k) {
        Float u = (k + 0.5f) / 100;
        Float pdf;
        Float x = d.sample(u, &pdf);
        EXPECT_NEAR(x, u, 1e-6f);
        EXPECT_EQ(pdf, 1.f);
        EXPECT_EQ(d.pdf(x), 1.f);
        EXPECT_EQ(d.sample_discrete(u), int(u * 8));
        EXPECT_NEAR(d.invert(x), u, 1e-6f);
    }
    EXPECT_NEAR(d.pmf(3), 1.f / 8, 1e-7f);
    EXPECT_LT(d.sample(1.f), 1.f);
}

// ---- Distribution2D -------------------------------------------------------------------
TEST(Sampling, Distribution2DChi2AndPdf) {
    const int nu = 13, nv = 7;
    PCG32 rng(21);
    std::vector<Float> w = random_table(rng, nu * nv, 0.3f);
    for (int u = 0; u < nu; ++u) w[3 * nu + u] = 0;  // a whole zero row
    Distribution2D d(w, nu, nv);
    double sum = std::accumulate(w.begin(), w.end(), 0.0);
    EXPECT_NEAR(d.integral(), sum / (nu * nv), 1e-5 * sum / (nu * nv));
    EXPECT_EQ(d.width(), nu);
    EXPECT_EQ(d.height(), nv);

    const int count = 400000;
    std::vector<double> cells(w.size(), 0);
    PCG32 us(22);
    for (int k = 0; k < count; ++k) {
        Float pdf;
        Vec2f p = d.sample(us.next_2d(), &pdf);
        ASSERT_GE(p.x, 0.f);
        ASSERT_LT(p.x, 1.f);
        ASSERT_GE(p.y, 0.f);
        ASSERT_LT(p.y, 1.f);
        int cu = std::min(int(p.x * nu), nu - 1), cv = std::min(int(p.y * nv), nv - 1);
        ASSERT_GT(w[cv * nu + cu], 0.f) << "sampled a zero cell";
        ASSERT_EQ(pdf, d.pdf(p));
        ASSERT_NEAR(pdf, w[cv * nu + cu] / (sum / (nu * nv)), 1e-4 * pdf);
        cells[cv * nu + cu] += 1;
    }
    std::vector<double> expected(w.size());
    for (size_t i = 0; i < w.size(); ++i) expected[i] = count * w[i] / sum;
    double p = pearson_p_value(cells, expected);
    std::printf("[chi2] Distribution2D cells: p = %.4g\n", p);
    EXPECT_GT(p, 0.01);

    // The harness on a grid finer than the table (4 bins per cell): shape inside cells too.
    PCG32 us2(23);
    stats::Chi2Options opts;
    opts.res_u = 4 * nu;
    opts.res_v = 4 * nv;
    opts.sample_count = 400000;
    auto r = stats::chi2_square([&](int) { return std::optional<Vec2f>(d.sample(us2.next_2d())); },
                                [&](const Vec2f &q) { return double(d.pdf(q)); }, opts);
    expect_passed(r, "Distribution2D (harness)");
}

TEST(Sampling, Distribution2DInvertRoundTrip) {
    const int nu = 9, nv = 11;
    PCG32 rng(24);
    Distribution2D d(random_table(rng, nu * nv, 0.2f), nu, nv);
    Float worst = 0;
    for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 40; ++i) {
            Vec2f u((i + 0.5f) / 40, (j + 0.5f) / 40);
            Vec2f back = d.invert(d.sample(u));
            worst = std::max({worst, std::abs(back.x - u.x), std::abs(back.y - u.y)});
        }
    EXPECT_LT(worst, 1e-4f);
}

TEST(Sampling, Distribution2DAllZeroIsUniform) {
    Distribution2D d(std::vector<Float>(6 * 4, 0.f), 6, 4);
    EXPECT_EQ(d.integral(), 0.f);
    for (int k = 0; k < 50; ++k) {
        Vec2f u((k + 0.5f) / 50, std::fmod(0.37f * k, 1.f));
        Float pdf;
        Vec2f p = d.sample(u, &pdf);
        EXPECT_NEAR(p.x, u.x, 1e-6f);
        EXPECT_NEAR(p.y, u.y, 1e-6f);
        EXPECT_EQ(pdf, 1.f);
        EXPECT_EQ(d.pdf(p), 1.f);
    }
    Vec2f edge = d.sample(Vec2f(1.f, 1.f));
    EXPECT_LT(edge.x, 1.f);
    EXPECT_LT(edge.y, 1.f);
}

TEST(Sampling, Distribution2DBatchSampleEqualsScalar) {
    // A peaky table (a bright spot, zero rows and zero cells, a smooth floor) and u on
    // cell edges, 0, 1 and out of range: the staged batch gives the scalar bits.
    const int nu = 97, nv = 41;
    std::vector<Float> w(size_t(nu) * nv);
    PCG32 rng(21);
    for (int v = 0; v < nv; ++v)
        for (int x = 0; x < nu; ++x) {
            Float value = v % 7 == 3 ? 0.f : 0.01f + rng.next_float();
            if (std::abs(v - 20) < 3 && std::abs(x - 60) < 4) value = 5000.f;
            if (x % 11 == 0) value = 0.f;
            w[size_t(v) * nu + size_t(x)] = value;
        }
    const Distribution2D d(w, nu, nv);
    std::vector<Vec2f> u(4001);
    for (size_t k = 0; k < u.size(); ++k) u[k] = rng.next_2d();
    u[0] = Vec2f(0.f);
    u[1] = Vec2f(1.f);
    u[2] = Vec2f(-0.5f, 2.f);
    u[3] = Vec2f(Float(30) / nu, Float(20) / nv);
    std::vector<Vec2f> out(u.size() + 1, Vec2f(-1.f));
    std::vector<Float> pdf(u.size() + 1, -1.f);
    std::vector<int> rows(u.size());
    d.sample(u.data(), u.size(), out.data(), pdf.data(), rows.data());
    int differing = 0;
    for (size_t k = 0; k < u.size(); ++k) {
        Float p;
        const Vec2f s = d.sample(u[k], &p);
        differing +=
            std::memcmp(&s, &out[k], sizeof s) != 0 || std::memcmp(&p, &pdf[k], sizeof p) != 0;
    }
    EXPECT_EQ(differing, 0);
    EXPECT_EQ(pdf[u.size()], -1.f);  // nothing written past n
}

}  // namespace
}  // namespace microsculpt

namespace microsculpt {
namespace {

// The guide table only narrows the CDF search: every u must land in the cell a full
// search of the normalised prefix sums finds, including tables with long zero runs.
TEST(Sampling, Distribution1DGuideTableMatchesFullSearch) {
    PCG32 rng(99);
    for (int table = 0; table < 20; ++table) {
        int n = 1 + int(rng.next_u32(300));
        std::vector<Float> w(static_cast<size_t>(n), 0.f);
        for (Float &x : w) x = rng.next_float() < 0.4f ? 0.f : rng.next_float() * 10.f;
        if (table == 0) std::fill(w.begin(), w.end(), 0.f);  // all zero: uniform
        Distribution1D d(w);
        std::vector<double> cdf(size_t(n) + 1, 0.0);
        for (int i = 0; i < n; ++i) cdf[i + 1] = cdf[i] + double(w[i]) / n;
        double total = cdf[n];
        for (int i = 0; i <= n; ++i) cdf[i] = total > 0 ? cdf[i] / total : double(i) / n;
        cdf[n] = 1.0;
        for (int k = 0; k < 2000; ++k) {
            Float u = rng.next_float();
            int offset = -1;
            d.sample(u, nullptr, &offset);
            int expected =
                int(std::upper_bound(cdf.begin(), cdf.end(), double(u)) - cdf.begin()) - 1;
            expected = std::clamp(expected, 0, n - 1);
            ASSERT_EQ(offset, expected) << "table " << table << " n " << n << " u " << u;
        }
    }
}

}  // namespace
}  // namespace microsculpt
