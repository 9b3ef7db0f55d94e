// tests/core/test_distribution_batch.cpp — Distribution2D's batch sample and Distribution1D's
// discrete one against their one-at-a-time forms bit for bit at each lane width the build and the
// CPU have, on tables and numbers that take every branch: smooth rows, all-zero rows (sampled
// uniformly), rows with zero cells and with one spike among tiny weights (a guide slot then spans
// hundreds of cells, longer than the lanes scan), u on 0, on the largest float below 1, on 1, below
// 0, on the CDF's own entries and NaN (which samples as 0), and batch sizes that leave remainders
// of the 4-lane groups. The AVX2 kernel is also called directly (its header is private to
// core/util): it must finish nearly every sample itself, leaving the scalar code only the long
// scans, so that the batch's agreement is the lanes' own and not the scalar fallback's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "distribution_lanes.h"  // private: core/util/src, via microsculpt_util_internals
#include "stats/simd_levels.h"
#include "util/rng.h"
#include "util/sampling.h"

namespace microsculpt {
namespace {

bool same_bits(Float a, Float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// nu × nv weights: smooth rows, an all-zero row, a row with zero cells, a spike row.
std::vector<Float> awkward_table(int nu, int nv, uint64_t seed) {
    PCG32 rng(seed);
    std::vector<Float> w(size_t(nu) * size_t(nv));
    for (int v = 0; v < nv; ++v)
        for (int x = 0; x < nu; ++x) {
            Float &c = w[size_t(v) * size_t(nu) + size_t(x)];
            switch (v % 5) {
            case 0: c = 1.f + 0.5f * std::sin(0.1f * Float(x + v)); break;
            case 1: c = 0.f; break;
            case 2: c = rng.next_float() < 0.4f ? 0.f : rng.next_float(); break;
            case 3: c = x == (v * 7) % nu ? 1e4f : 1e-6f * rng.next_float(); break;
            default: c = rng.next_float() * rng.next_float(); break;
            }
        }
    return w;
}

/// Random pairs, with the edge values and CDF-like values (multiples of 1/n) mixed in.
std::vector<Vec2f> awkward_u(size_t n, int nu, int nv, uint64_t seed) {
    PCG32 rng(seed);
    const Float nan = std::numeric_limits<Float>::quiet_NaN();
    const Float edges[] = {0.f, kOneMinusEpsilon, 1.f, -0.25f, -0.f, 0.5f};
    std::vector<Vec2f> u(n);
    for (size_t k = 0; k < n; ++k) {
        Vec2f &p = u[k];
        p = rng.next_2d();
        switch (rng.next_u32() % 8) {
        case 0: p.x = edges[rng.next_u32() % 6]; break;
        case 1: p.y = edges[rng.next_u32() % 6]; break;
        case 2: p.x = Float(rng.next_u32() % uint32_t(nu)) / Float(nu); break;
        case 3: p.y = Float(rng.next_u32() % uint32_t(nv)) / Float(nv); break;
        case 4: p.x *= 1e-3f; break;  // the first guide slot: a spike row's long scan
        default: break;
        }
        if (rng.next_u32() % 97 == 0) (rng.next_u32() % 2 ? p.x : p.y) = nan;
    }
    return u;
}

TEST(Distribution2D, BatchMatchesScalarBitForBit) {
    const std::vector<simd::Level> levels = test::simd_levels();
    ASSERT_FALSE(levels.empty());
    for (simd::Level level : levels) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        for (const auto [nu, nv] :
             {std::pair{1, 1}, std::pair{7, 3}, std::pair{512, 256}, std::pair{300, 21}}) {
            const Distribution2D d(awkward_table(nu, nv, uint64_t(nu * 31 + nv)), nu, nv);
            for (size_t n : {size_t(1), size_t(3), size_t(4), size_t(5), size_t(255), size_t(256),
                             size_t(257), size_t(3001)}) {
                const std::vector<Vec2f> u = awkward_u(n, nu, nv, n + size_t(nu));
                std::vector<Vec2f> out(n);
                std::vector<Float> pdf(n);
                std::vector<int> rows(n);
                d.sample(u.data(), n, out.data(), pdf.data(), rows.data());
                for (size_t k = 0; k < n; ++k) {
                    Float p;
                    const Vec2f e = d.sample(u[k], &p);
                    ASSERT_TRUE(same_bits(out[k].x, e.x) && same_bits(out[k].y, e.y) &&
                                same_bits(pdf[k], p))
                        << nu << "x" << nv << ", sample " << k << " of " << n << ": u = (" << u[k].x
                        << ", " << u[k].y << ") gave (" << out[k].x << ", " << out[k].y << ") pdf "
                        << pdf[k] << ", expected (" << e.x << ", " << e.y << ") pdf " << p;
                }
            }
        }
    }
}

TEST(Distribution1D, DiscreteBatchMatchesScalarBitForBit) {
    const std::vector<simd::Level> levels = test::simd_levels();
    ASSERT_FALSE(levels.empty());
    PCG32 rng(23);
    for (simd::Level level : levels) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        // One row of each kind of awkward_table (the spike row has a guide slot spanning
        // most cells), at sizes from one cell up.
        for (int cells : {1, 2, 3, 5, 17, 300}) {
            const std::vector<Float> w = awkward_table(cells, 5, uint64_t(cells));
            for (int v = 0; v < 5; ++v) {
                const Distribution1D d(
                    std::vector<Float>(w.begin() + v * cells, w.begin() + (v + 1) * cells));
                for (size_t n : {size_t(1), size_t(4), size_t(7), size_t(1000)}) {
                    const std::vector<Vec2f> pairs = awkward_u(n, cells, 1, rng.next_u32());
                    std::vector<Float> u(n), pmf(n), remapped(n);
                    for (size_t k = 0; k < n; ++k) u[k] = pairs[k].x;
                    std::vector<int> index(n);
                    d.sample_discrete(u.data(), n, index.data(), pmf.data(), remapped.data());
                    for (size_t k = 0; k < n; ++k) {
                        Float p, r;
                        const int i = d.sample_discrete(u[k], &p, &r);
                        ASSERT_TRUE(index[k] == i && same_bits(pmf[k], p) &&
                                    same_bits(remapped[k], r))
                            << cells << " cells, row kind " << v << ", sample " << k << " of " << n
                            << ": u = " << u[k] << " gave " << index[k] << " pmf " << pmf[k]
                            << " u' " << remapped[k] << ", expected " << i << " " << p << " " << r;
                    }
                }
            }
        }
    }
}

#if defined(__x86_64__)
TEST(Distribution2D, LanesFinishAlmostEverySample) {
    if (!test::cpu_has_avx2()) GTEST_SKIP() << "this CPU has no AVX2";
    // The kernel on a smooth table with random u (and NaN ones) must leave almost nothing to
    // the scalar code, and must leave it the long scans of a spike row.
    const int nu = 512, nv = 256;
    std::vector<Float> smooth(size_t(nu) * size_t(nv));
    for (size_t k = 0; k < smooth.size(); ++k) smooth[k] = 1.f + std::sin(0.01f * Float(k));
    // The flat arrays as Distribution2D lays them out, built here by DistributionTable.
    std::vector<double> cdf(size_t(nu + 1) * size_t(nv));
    std::vector<int> guide(cdf.size());
    std::vector<Float> row_integral(static_cast<size_t>(nv));
    auto fill = [&](const std::vector<Float> &w) {
        for (int v = 0; v < nv; ++v)
            row_integral[size_t(v)] = DistributionTable::build(
                w.data() + size_t(v) * size_t(nu), size_t(nu),
                cdf.data() + size_t(v) * size_t(nu + 1), guide.data() + size_t(v) * size_t(nu + 1));
    };
    auto check = [&](const std::vector<Float> &w, const std::vector<Vec2f> &u, size_t *redone) {
        fill(w);
        const Distribution1D marginal(row_integral);
        const DistributionTable m = marginal.table();
        const DistributionLanes t{m.func,   m.cdf,      m.guide,      m.integral,          nv,
                                  w.data(), cdf.data(), guide.data(), row_integral.data(), nu};
        const Distribution2D ref(w, nu, nv);
        *redone = 0;
        for (size_t k0 = 0; k0 < u.size(); k0 += 256) {
            Vec2f out[256];
            Float pdf[256];
            int rows[256];
            uint8_t redo[256];
            distribution_avx2::sample(t, u.data() + k0, 256, out, pdf, rows, redo);
            for (size_t k = 0; k < 256; ++k) {
                if (redo[k]) {
                    ++*redone;
                    continue;
                }
                Float p;
                const Vec2f e = ref.sample(u[k0 + k], &p);
                ASSERT_TRUE(same_bits(out[k].x, e.x) && same_bits(out[k].y, e.y) &&
                            same_bits(pdf[k], p))
                    << "lane sample " << k0 + k;
            }
        }
    };
    PCG32 rng(11);
    std::vector<Vec2f> u(256 * 200);
    for (Vec2f &p : u) p = rng.next_2d();
    size_t redone = 0;
    check(smooth, u, &redone);
    EXPECT_LT(double(redone), 1e-2 * double(u.size())) << redone << " of " << u.size();

    // NaN coordinates sample as 0 in the lanes too, without the scalar code.
    for (size_t k = 0; k < u.size(); k += 10)
        (k % 20 ? u[k].x : u[k].y) = std::numeric_limits<Float>::quiet_NaN();
    check(smooth, u, &redone);
    EXPECT_LT(double(redone), 1e-2 * double(u.size())) << redone << " of " << u.size();

    // Spike rows, u.x in the first guide slot: a scan of ~100 cells, beyond the lanes'.
    std::vector<Float> spike(smooth.size());
    for (int v = 0; v < nv; ++v)
        for (int x = 0; x < nu; ++x)
            spike[size_t(v) * size_t(nu) + size_t(x)] = x == 300 ? 1e5f : 1e-3f;
    for (Vec2f &p : u) p = Vec2f(rng.next_float() * 0.5f / Float(nu), rng.next_float());
    check(spike, u, &redone);
    EXPECT_GT(redone, u.size() / 2);
}
#endif

}  // namespace
}  // namespace microsculpt
