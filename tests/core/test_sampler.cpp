// tests/core/test_sampler.cpp — the per-pixel sample streams of util/sampler.h: the first
// two Sobol' dimensions form (0, k, 2)-nets, Owen scrambling and the index shuffle keep
// that stratification for every pixel and padded dimension, values stay in [0, 1), values
// are a pure function of (pixel, index, dimension, seed) for both kinds, pixels and
// dimensions are decorrelated, and Sobol' integrates a smooth 2D function with several
// times less error than independent samples.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <set>
#include <vector>

#include "stats/chi2.h"
#include "stats/simd_levels.h"
#include "util/rng.h"
#include "util/sampler.h"

namespace microsculpt {
namespace {

/// Index of the elementary interval of shape 2^a × 2^b that holds the point (x, y), both
/// 32-bit fractions.
uint32_t elementary_cell(uint32_t x, uint32_t y, int a, int b) {
    uint32_t cx = a == 0 ? 0 : x >> (32 - a);
    uint32_t cy = b == 0 ? 0 : y >> (32 - b);
    return (cx << b) | cy;
}

/// True when the 2^k points form a (0, k, 2)-net in base 2: every elementary interval of
/// every shape 2^a × 2^(k−a) holds exactly one point.
::testing::AssertionResult is_02_net(const std::vector<std::pair<uint32_t, uint32_t>> &pts, int k) {
    const size_t n = size_t(1) << k;
    if (pts.size() != n) return ::testing::AssertionFailure() << "wrong point count";
    for (int a = 0; a <= k; ++a) {
        std::vector<int> count(n, 0);
        for (auto [x, y] : pts) ++count[elementary_cell(x, y, a, k - a)];
        for (size_t c = 0; c < n; ++c)
            if (count[c] != 1)
                return ::testing::AssertionFailure()
                       << "k = " << k << ", shape 2^" << a << " x 2^" << (k - a) << ": cell " << c
                       << " holds " << count[c] << " points";
    }
    return ::testing::AssertionSuccess();
}

/// A float in [0,1) as a 32-bit fraction (exact: x · 2^32 is an integer below 2^32).
uint32_t to_fraction(Float x) { return uint32_t(double(x) * 4294967296.0); }

double correlation(const std::vector<double> &a, const std::vector<double> &b) {
    double ma = 0, mb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        ma += a[i];
        mb += b[i];
    }
    ma /= a.size();
    mb /= b.size();
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += sqr(a[i] - ma);
        sbb += sqr(b[i] - mb);
    }
    return sab / std::sqrt(saa * sbb);
}

TEST(Sampler, SobolFirstDimensions) {
    // Dimension 0 is the van der Corput sequence (bit reversal).
    EXPECT_EQ(sobol_u32(0, 0), 0u);
    EXPECT_EQ(sobol_u32(1, 0), 0x80000000u);
    EXPECT_EQ(sobol_u32(2, 0), 0x40000000u);
    EXPECT_EQ(sobol_u32(3, 0), 0xc0000000u);
    EXPECT_EQ(sobol_u32(0x80000000u, 0), 1u);
    // Dimension 1: the generator columns are the published direction numbers of the
    // second Sobol' dimension (m = 1, 3, 5, 15, 17, 51, 85, 255).
    const uint32_t m[8] = {1, 3, 5, 15, 17, 51, 85, 255};
    for (int j = 0; j < 8; ++j) EXPECT_EQ(sobol_u32(1u << j, 1), m[j] << (31 - j)) << j;
    // Linearity over GF(2).
    EXPECT_EQ(sobol_u32(5, 1), sobol_u32(1, 1) ^ sobol_u32(4, 1));
    // Every index against the generator matrix applied bit by bit: column j has digit i
    // (weight 2^-(i+1)) iff C(j, i) is odd, computed here by Pascal's rule mod 2.
    bool pascal[32][32] = {};
    for (int j = 0; j < 32; ++j)
        for (int i = 0; i <= j; ++i)
            pascal[j][i] = i == 0 || i == j || (pascal[j - 1][i - 1] != pascal[j - 1][i]);
    PCG32 rng(99);
    for (int k = 0; k < 20000; ++k) {
        const uint32_t a = k < 64 ? (k < 32 ? 1u << k : ~0u >> (k - 32)) : rng.next_u32();
        uint32_t expected = 0;
        for (int j = 0; j < 32; ++j)
            if (a & (1u << j))
                for (int i = 0; i <= j; ++i)
                    if (pascal[j][i]) expected ^= 1u << (31 - i);
        ASSERT_EQ(sobol_u32(a, 1), expected) << "index " << a;
    }
}

// Sampler::values_at (the 1D and 2D values of many streams at one dimension: integer lanes
// where AVX2 is in use) against each stream's own get_1d / get_2d, bit for bit, for both
// kinds and both widths, at dimensions from 2 to past 2^16, in batches that leave every
// remainder of a group of 8 and span more than one block of 64.
TEST(Sampler, ValuesAtMatchesEachStream) {
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
        PCG32 rng(11);
        std::vector<Sampler> streams;
        for (int k = 0; k < 203; ++k) {
            Sampler s(kind, 5, 64);
            s.start_pixel_sample(Vec2i(int(rng.next_u32() % 500), int(rng.next_u32() % 300)),
                                 k % 3 == 0 ? rng.next_u32() : uint32_t(k % 64), 2);
            streams.push_back(s);
        }
        std::vector<const Sampler *> ptrs;
        for (const Sampler &s : streams) ptrs.push_back(&s);
        for (simd::Level level : test::simd_levels()) {
            test::SimdLevel lanes(level);
            for (size_t n : {size_t(1), size_t(8), size_t(15), size_t(64), size_t(203)})
                for (uint32_t dim : {2u, 9u, 16u, 70000u})
                    for (int count : {1, 2}) {
                        std::vector<Float> out(size_t(count) * n);
                        Sampler::values_at(ptrs.data(), n, dim, count, out.data());
                        for (size_t k = 0; k < n; ++k) {
                            Sampler one = streams[k];
                            one.set_dimension(dim);
                            Float v[2];
                            if (count == 1) {
                                v[0] = one.get_1d();
                            } else {
                                const Vec2f p = one.get_2d();
                                v[0] = p.x;
                                v[1] = p.y;
                            }
                            ASSERT_EQ(std::memcmp(v, &out[size_t(count) * k],
                                                  sizeof(Float) * size_t(count)),
                                      0)
                                << simd::level_name(level) << ", stream " << k << " of " << n
                                << ", dim " << dim << ", count " << count;
                        }
                    }
        }
    }
}

// Sampler::multijittered_at (the multi-jittered pairs of many streams at one dimension:
// integer lanes where AVX2 is in use and the grid is of powers of two) against each stream's
// own get_2d_multijittered, bit for bit, for power-of-two counts (square and not) and others
// (the scalar path), indices past the count, both kinds and both widths. At 2^20 samples
// a stratum is 16 floats wide, and a value the float rounding pushes onto the stratum's top
// edge is stepped down to the largest float below it: such values occur there (counted).
TEST(Sampler, MultijitteredAtMatchesEachStream) {
    int at_edge = 0;
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent})
        for (uint32_t count : {1u, 2u, 8u, 32u, 64u, 256u, 12u, 1u << 20}) {
            PCG32 rng(count);
            std::vector<Sampler> streams;
            for (int k = 0; k < 301; ++k) {
                Sampler s(kind, 9, count);
                const uint32_t index = k % 5 == 0 ? rng.next_u32() : rng.next_u32() % count;
                s.start_pixel_sample(Vec2i(int(rng.next_u32() % 900), int(rng.next_u32() % 900)),
                                     index, 2);
                streams.push_back(s);
            }
            std::vector<const Sampler *> ptrs;
            for (const Sampler &s : streams) ptrs.push_back(&s);
            for (simd::Level level : test::simd_levels()) {
                test::SimdLevel lanes(level);
                for (uint32_t dim : {5u, 12u}) {
                    std::vector<Vec2f> out(ptrs.size());
                    Sampler::multijittered_at(ptrs.data(), ptrs.size(), dim, out.data());
                    for (size_t k = 0; k < ptrs.size(); ++k) {
                        Sampler one = streams[k];
                        one.set_dimension(dim);
                        const Vec2f v = one.get_2d_multijittered();
                        ASSERT_EQ(std::memcmp(&v, &out[k], sizeof v), 0)
                            << simd::level_name(level) << ", count " << count << ", stream " << k;
                        if (count == (1u << 20) && kind == SamplerKind::Sobol)
                            for (Float c : {v.x, v.y}) {
                                const double up = double(std::nextafter(c, 1.f)) * count;
                                at_edge += up == std::floor(up) ? 1 : 0;
                            }
                    }
                }
            }
        }
    EXPECT_GT(at_edge, 0);
}

// The film positions of many paths at once (Sampler::get_pixel_2d's batch: integer lanes
// where AVX2 is in use) against one stream at a time, bit for bit, for both kinds, at each
// lane width, with pixels and sample indices as a renderer's wavefront lays them out and
// at random (large indices too), in batches that leave every remainder of a group of 8.
TEST(Sampler, FilmPositionBatchMatchesOneAtATime) {
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
        const Sampler tile(kind, 7, 64);
        std::vector<Sampler::PixelSeeds> seeds;
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 7; ++x) seeds.push_back(tile.pixel_seeds(Vec2i(100 + x, 40 + y)));
        PCG32 rng(3);
        for (simd::Level level : test::simd_levels()) {
            test::SimdLevel lanes(level);
            for (size_t n : {size_t(1), size_t(7), size_t(8), size_t(13), size_t(2240)}) {
                std::vector<int> pixels(n);
                std::vector<uint32_t> indices(n);
                for (size_t k = 0; k < n; ++k) {
                    const bool ordered = n == 2240;  // 35 pixels × 64 samples, pixel-major
                    pixels[k] = ordered ? int(k / 64) : int(rng.next_u32() % seeds.size());
                    indices[k] = ordered ? uint32_t(k % 64) : rng.next_u32() >> (k % 32);
                }
                std::vector<Vec2f> out(n);
                tile.get_pixel_2d(seeds.data(), pixels.data(), indices.data(), n, out.data());
                for (size_t k = 0; k < n; ++k) {
                    Sampler one = tile;
                    one.start_pixel_sample(seeds[size_t(pixels[k])], indices[k], 0);
                    const Vec2f v = one.get_pixel_2d();
                    ASSERT_EQ(std::memcmp(&v, &out[k], sizeof v), 0)
                        << simd::level_name(level) << ", path " << k << " of " << n;
                }
            }
        }
    }
}

TEST(Sampler, SobolIsA02Net) {
    for (int k = 1; k <= 14; ++k) {
        std::vector<std::pair<uint32_t, uint32_t>> pts;
        for (uint32_t i = 0; i < (1u << k); ++i) pts.emplace_back(sobol_u32(i, 0), sobol_u32(i, 1));
        EXPECT_TRUE(is_02_net(pts, k));
    }
    // Every aligned block of 2^k consecutive indices is a net too (what the index shuffle
    // relies on).
    for (int k = 1; k <= 10; ++k)
        for (uint32_t block : {1u, 3u, 17u, 1000u}) {
            std::vector<std::pair<uint32_t, uint32_t>> pts;
            for (uint32_t i = 0; i < (1u << k); ++i) {
                uint32_t a = (block << k) + i;
                pts.emplace_back(sobol_u32(a, 0), sobol_u32(a, 1));
            }
            EXPECT_TRUE(is_02_net(pts, k)) << "block " << block;
        }
}

TEST(Sampler, OwenScramblingPreservesTheNet) {
    PCG32 rng(99);
    for (int trial = 0; trial < 8; ++trial) {
        uint32_t s0 = rng.next_u32(), s1 = rng.next_u32();
        for (int k = 1; k <= 12; ++k) {
            std::vector<std::pair<uint32_t, uint32_t>> pts;
            for (uint32_t i = 0; i < (1u << k); ++i)
                pts.emplace_back(owen_scramble(sobol_u32(i, 0), s0),
                                 owen_scramble(sobol_u32(i, 1), s1));
            EXPECT_TRUE(is_02_net(pts, k));
        }
    }
    // The scramble is a bijection that changes values (not the identity).
    EXPECT_NE(owen_scramble(0x12345678u, 7u), 0x12345678u);
}

TEST(Sampler, IndexShuffleMapsPrefixesOntoAlignedBlocks) {
    PCG32 rng(5);
    for (int trial = 0; trial < 8; ++trial) {
        uint32_t seed = rng.next_u32();
        for (int k = 0; k <= 12; ++k) {
            std::set<uint32_t> low, high;
            for (uint32_t i = 0; i < (1u << k); ++i) {
                uint32_t s = nested_uniform_scramble_index(i, seed);
                low.insert(s & ((1u << k) - 1));
                high.insert(k == 0 ? s : s >> k);
            }
            EXPECT_EQ(low.size(), size_t(1) << k) << "not a permutation of a block";
            EXPECT_EQ(high.size(), 1u) << "prefix of length 2^" << k << " spans blocks";
        }
    }
}

TEST(Sampler, ScrambledPixelStreamsAreNets) {
    for (Vec2i pixel : {Vec2i(0, 0), Vec2i(3, 7), Vec2i(-5, 1200)}) {
        for (uint32_t dim : {0u, 2u, 5u}) {
            for (int k = 1; k <= 12; ++k) {
                Sampler sampler(SamplerKind::Sobol, 42);
                std::vector<std::pair<uint32_t, uint32_t>> pts;
                std::vector<int> strata(size_t(1) << k, 0);
                for (uint32_t i = 0; i < (1u << k); ++i) {
                    sampler.start_pixel_sample(pixel, i, dim);
                    Vec2f v = dim == 0 ? sampler.get_pixel_2d() : sampler.get_2d();
                    pts.emplace_back(to_fraction(v.x), to_fraction(v.y));
                    Float w = sampler.get_1d();  // the next dimension, 1D
                    ++strata[to_fraction(w) >> (32 - k)];
                }
                EXPECT_TRUE(is_02_net(pts, k))
                    << "pixel " << pixel.x << "," << pixel.y << " dim " << dim;
                for (int c : strata) ASSERT_EQ(c, 1) << "1D stratification, k = " << k;
            }
        }
    }
}

// The stream computes its values with the bit reversals of the scrambles and of Sobol'
// dimension 0 cancelled against each other; the exported building blocks compose them
// one by one. Both must give the same bits for every request (seed derivation as
// documented in core/util/src/sampler.cpp: one hash_combine(hash(px, py, seed), dim) per request,
// its low/high halves for the two coordinates and a remix for the index shuffle).
TEST(Sampler, StreamEqualsComposedBuildingBlocks) {
    const uint64_t kIndexShuffleTag = 0x696e646578ULL;
    size_t checked = 0;
    for (uint32_t seed : {0u, 7u})
        for (int py = 0; py < 5; ++py)
            for (int px = 0; px < 5; ++px)
                for (uint32_t index : {0u, 1u, 2u, 3u, 63u, 1000u, 65535u, 4000000u}) {
                    Sampler s(SamplerKind::Sobol, seed);
                    s.start_pixel_sample(Vec2i(px, py), index, 0);
                    const uint64_t pixel_hash = hash(uint32_t(px), uint32_t(py), seed);
                    Vec2f p = s.get_pixel_2d();
                    Float one = s.get_1d();
                    Vec2f two = s.get_2d();
                    auto expect = [&](uint32_t dim, int d) {
                        const uint64_t h = hash_combine(pixel_hash, dim);
                        const uint32_t shuffled = nested_uniform_scramble_index(
                            index, uint32_t(mix_bits(h ^ kIndexShuffleTag)));
                        const uint32_t v = owen_scramble(sobol_u32(shuffled, d),
                                                         d == 0 ? uint32_t(h) : uint32_t(h >> 32));
                        return Float(v >> 8) * 0x1p-24f;
                    };
                    ASSERT_EQ(p.x, expect(0, 0));
                    ASSERT_EQ(p.y, expect(0, 1));
                    ASSERT_EQ(one, expect(2, 0));
                    ASSERT_EQ(two.x, expect(3, 0));
                    ASSERT_EQ(two.y, expect(3, 1));
                    checked += 5;
                }
    EXPECT_EQ(checked, size_t(2 * 25 * 8 * 5));
}

TEST(Sampler, ValuesInUnitInterval) {
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
        Sampler s(kind, 3);
        Float lo = 1, hi = 0;
        for (int p = 0; p < 64; ++p)
            for (uint32_t i = 0; i < 256; ++i) {
                s.start_pixel_sample(Vec2i(p, 2 * p), i);
                Vec2f a = s.get_pixel_2d();
                Float b = s.get_1d();
                Vec2f c = s.get_2d();
                for (Float v : {a.x, a.y, b, c.x, c.y}) {
                    ASSERT_GE(v, 0.f);
                    ASSERT_LT(v, 1.f);
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
            }
        EXPECT_LT(lo, 1e-3f);
        EXPECT_GT(hi, 0.999f);
    }
}

/// The values of dimensions 0..11 for one (pixel, index) read in the integrator's order:
/// pixel 2D, then 1D, 2D, 1D, 2D, ...
std::vector<Float> sequential_values(Sampler &s, Vec2i pixel, uint32_t index) {
    s.start_pixel_sample(pixel, index, 0);
    std::vector<Float> v;
    Vec2f p = s.get_pixel_2d();
    v.push_back(p.x);
    v.push_back(p.y);
    while (v.size() < 12) {
        v.push_back(s.get_1d());
        Vec2f q = s.get_2d();
        v.push_back(q.x);
        v.push_back(q.y);
    }
    return v;
}

TEST(Sampler, ValuesArePureFunctionsOfPosition) {
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
        Sampler a(kind, 11), b(kind, 11);
        const Vec2i pixels[3] = {Vec2i(10, 20), Vec2i(11, 20), Vec2i(0, 0)};
        std::vector<std::vector<Float>> reference;
        for (Vec2i p : pixels)
            for (uint32_t i = 0; i < 16; ++i) reference.push_back(sequential_values(a, p, i));
        // Random access in reverse order, interleaving pixels, on another sampler object.
        // Entry d of a reference row is dimension d; 2D requests sat at dims 3, 6, 9, and
        // a 1D request at the first dimension of a 2D one reads the same value.
        for (int r = int(reference.size()) - 1; r >= 0; --r) {
            Vec2i p = pixels[r / 16];
            uint32_t i = uint32_t(r % 16);
            b.start_pixel_sample(p, i, 2);
            EXPECT_EQ(b.get_1d(), reference[r][2]);
            b.start_pixel_sample(p, i, 6);
            EXPECT_EQ(b.get_1d(), reference[r][6]);
            b.start_pixel_sample(p, i, 3);
            Vec2f q = b.get_2d();
            EXPECT_EQ(q.x, reference[r][3]);
            EXPECT_EQ(q.y, reference[r][4]);
            b.start_pixel_sample(p, i, 9);
            Vec2f t = b.get_2d();
            EXPECT_EQ(t.x, reference[r][9]);
            EXPECT_EQ(t.y, reference[r][10]);
            EXPECT_EQ(b.get_1d(), reference[r][11]);
            b.start_pixel_sample(p, i, 0);
            Vec2f px = b.get_2d();
            EXPECT_EQ(px.x, reference[r][0]);
            EXPECT_EQ(px.y, reference[r][1]);
            // get_pixel_2d always reads dimensions 0–1, wherever the stream stands.
            b.start_pixel_sample(p, i, 7);
            Vec2f px2 = b.get_pixel_2d();
            EXPECT_EQ(px2.x, reference[r][0]);
            EXPECT_EQ(px2.y, reference[r][1]);
        }
        // The same position twice in a row gives the same value (no hidden state).
        a.start_pixel_sample(Vec2i(4, 4), 9, 3);
        Float first = a.get_1d();
        a.start_pixel_sample(Vec2i(4, 4), 9, 3);
        EXPECT_EQ(a.get_1d(), first);
        // The seed matters.
        Sampler c(kind, 12);
        c.start_pixel_sample(Vec2i(4, 4), 9, 3);
        EXPECT_NE(c.get_1d(), first);
    }
}

TEST(Sampler, PixelsAndDimensionsAreDecorrelated) {
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
        Sampler s(kind, 0);
        const int n = 4096;
        // Along the sample index: two neighbouring pixels, and two dimensions of one pixel.
        std::vector<double> a(n), b(n), d0(n), d2(n);
        for (int i = 0; i < n; ++i) {
            s.start_pixel_sample(Vec2i(100, 50), uint32_t(i), 0);
            a[i] = s.get_1d();
            s.start_pixel_sample(Vec2i(101, 50), uint32_t(i), 0);
            b[i] = s.get_1d();
            s.start_pixel_sample(Vec2i(7, 9), uint32_t(i), 0);
            d0[i] = s.get_2d().x;
            d2[i] = s.get_2d().x;
        }
        // Across pixels at a fixed index: neighbours uncorrelated, values uniform.
        std::vector<double> row(n), next(n), bins(64, 0), flat(64, n / 64.0);
        for (int x = 0; x < n; ++x) {
            s.start_pixel_sample(Vec2i(x, 3), 0, 0);
            row[x] = s.get_1d();
            s.start_pixel_sample(Vec2i(x + 1, 3), 0, 0);
            next[x] = s.get_1d();
            bins[int(row[x] * 64)] += 1;
        }
        double stat = 0;
        for (int k = 0; k < 64; ++k) stat += sqr(bins[k] - flat[k]) / flat[k];
        double p_uniform = stats::chi2_survival(stat, 63);
        // 1/sqrt(4096) = 0.0156 is one standard deviation of a null correlation: 5σ bounds.
        const double bound = 5.0 / std::sqrt(double(n));
        double c_pix = correlation(a, b), c_dim = correlation(d0, d2);
        double c_across = correlation(row, next);
        std::printf(
            "[sampler] %s: corr(pixel, pixel+1) = %.4f, corr(dim0, dim2) = %.4f, "
            "corr across pixels = %.4f, uniformity across pixels p = %.4g\n",
            kind == SamplerKind::Sobol ? "sobol" : "independent", c_pix, c_dim, c_across,
            p_uniform);
        EXPECT_LT(std::abs(c_pix), bound);
        EXPECT_LT(std::abs(c_dim), bound);
        EXPECT_LT(std::abs(c_across), bound);
        EXPECT_GT(p_uniform, 1e-3);
    }
}

/// Root-mean-square error over 256 pixels of the 64-sample estimate of a Gaussian bump's
/// integral over [0,1)², the points the pixel stream's dimensions 2–3 (get_2d, or with
/// `multijittered` get_2d_multijittered over the 64 samples).
double gaussian_rms_error(SamplerKind kind, bool multijittered = false) {
    const double sigma = 0.25, cx = 0.5, cy = 0.45;
    auto f = [&](Vec2f p) {
        return std::exp(-(sqr(p.x - cx) + sqr(p.y - cy)) / (2 * sigma * sigma));
    };
    auto axis = [&](double c) {
        double k = 1.0 / (std::sqrt(2.0) * sigma);
        return std::sqrt(M_PI / 2) * sigma * (std::erf((1 - c) * k) - std::erf(-c * k));
    };
    const double exact = axis(cx) * axis(cy);
    Sampler s(kind, 7, 64);
    double sum_sq = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            double est = 0;
            for (uint32_t i = 0; i < 64; ++i) {
                s.start_pixel_sample(Vec2i(x, y), i, 0);
                s.get_pixel_2d();
                est += f(multijittered ? s.get_2d_multijittered() : s.get_2d());
            }
            sum_sq += sqr(est / 64 - exact);
        }
    return std::sqrt(sum_sq / 256);
}

TEST(Sampler, SobolBeatsIndependentOnASmoothIntegrand) {
    double sobol = gaussian_rms_error(SamplerKind::Sobol);
    double independent = gaussian_rms_error(SamplerKind::Independent);
    std::printf(
        "[sampler] Gaussian bump, 64 spp x 256 pixels: rms error sobol = %.3e, "
        "independent = %.3e, ratio = %.1f\n",
        sobol, independent, independent / sobol);
    // Measured 9.5 (σ = 0.25); the design asks for "several times": keep a margin.
    EXPECT_GT(independent / sobol, 6.0);
}

TEST(Sampler, PrecomputedPixelSeedsGiveTheSameStream) {
    // start_pixel_sample(pixel_seeds(p), i, d) is start_pixel_sample(p, i, d): every value
    // of the film position and of 40 further dimensions, both kinds, several seeds.
    int compared = 0, differing = 0;
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent})
        for (uint32_t seed : {0u, 7u, 0xdeadbeefu})
            for (int y = 0; y < 6; ++y)
                for (int x = 0; x < 6; ++x)
                    for (uint32_t index : {0u, 1u, 5u, 63u, 1000u}) {
                        const Vec2i pixel(37 * x, 11 * y + 1);
                        Sampler a(kind, seed), b(kind, seed);
                        // The oracle of the film position is the generic request at
                        // dimension 0 (get_2d hashes its seeds per call; get_pixel_2d takes
                        // the precomputed ones).
                        a.start_pixel_sample(pixel, index, 0);
                        const Vec2f film = a.get_2d();
                        a.start_pixel_sample(pixel, index, 0);
                        b.start_pixel_sample(b.pixel_seeds(pixel), index, 0);
                        differing += film != b.get_pixel_2d();
                        differing += a.get_pixel_2d() != film;
                        for (int d = 0; d < 20; ++d) {
                            differing += a.get_2d() != b.get_2d();
                            differing += a.get_1d() != b.get_1d();
                            compared += 2;
                        }
                        // Restarted mid-stream, as the integrator never does but may.
                        a.start_pixel_sample(pixel, index, 9);
                        b.start_pixel_sample(b.pixel_seeds(pixel), index, 9);
                        differing += a.get_2d() != b.get_2d();
                        compared += 2;
                    }
    EXPECT_EQ(differing, 0);
    EXPECT_GT(compared, 20000);
    // Different pixels' seeds differ (the precomputation is not a constant).
    const Sampler s;
    EXPECT_NE(s.pixel_seeds(Vec2i(0, 0)).film_seed, s.pixel_seeds(Vec2i(1, 0)).film_seed);
}

TEST(Sampler, PermuteIndexIsAPermutation) {
    // Every length (powers of two and not, 1 included) and several seeds (hashed, as the
    // sampler's are): the images of 0..n-1 are 0..n-1, each once; and the seeds give
    // different orders.
    for (uint32_t n : {1u, 2u, 3u, 7u, 8u, 12u, 64u, 100u, 1000u}) {
        std::set<std::vector<uint32_t>> orders;
        for (uint64_t k = 0; k < 5; ++k) {
            const uint32_t seed = uint32_t(mix_bits(k));
            std::vector<uint32_t> image(n);
            std::vector<int> hits(n, 0);
            for (uint32_t i = 0; i < n; ++i) {
                image[i] = permute_index(i, n, seed);
                ASSERT_LT(image[i], n) << "n " << n << " seed " << seed;
                ++hits[image[i]];
            }
            for (uint32_t k = 0; k < n; ++k) EXPECT_EQ(hits[k], 1) << "n " << n << " value " << k;
            orders.insert(image);
        }
        if (n >= 7) EXPECT_EQ(orders.size(), 5u) << "n " << n;
    }
}

TEST(Sampler, MultijitteredPatternsAreStratified) {
    // For each count, the samples 0..count-1 of one (pixel, dimension): one per cell of the
    // grid (the largest divisor <= sqrt(count) columns), and each coordinate alone one per
    // stratum of width 1/count. Counted here from the values, not from the pattern's code.
    struct Case {
        uint32_t count, columns;
    };
    int patterns = 0;
    for (Case c : {Case{64, 8}, Case{32, 4}, Case{12, 3}, Case{7, 1}, Case{1, 1}, Case{256, 16}}) {
        const uint32_t rows = c.count / c.columns;
        Sampler sampler(SamplerKind::Sobol, 3, c.count);
        EXPECT_EQ(sampler.sample_count(), c.count);
        for (int pixel = 0; pixel < 5; ++pixel)
            for (uint32_t dim : {2u, 5u, 12u}) {
                std::vector<int> cells(c.count, 0), xs(c.count, 0), ys(c.count, 0);
                for (uint32_t i = 0; i < c.count; ++i) {
                    sampler.start_pixel_sample(Vec2i(pixel, 2 * pixel + 1), i, dim);
                    const Vec2f u = sampler.get_2d_multijittered();
                    ASSERT_GE(u.x, 0.f);
                    ASSERT_LT(u.x, 1.f);
                    ASSERT_GE(u.y, 0.f);
                    ASSERT_LT(u.y, 1.f);
                    const uint32_t cx = uint32_t(double(u.x) * c.columns);
                    const uint32_t cy = uint32_t(double(u.y) * rows);
                    ++cells[cy * c.columns + cx];
                    ++xs[uint32_t(double(u.x) * c.count)];
                    ++ys[uint32_t(double(u.y) * c.count)];
                }
                for (uint32_t k = 0; k < c.count; ++k) {
                    EXPECT_EQ(cells[k], 1) << "count " << c.count << " cell " << k;
                    EXPECT_EQ(xs[k], 1) << "count " << c.count << " x stratum " << k;
                    EXPECT_EQ(ys[k], 1) << "count " << c.count << " y stratum " << k;
                }
                ++patterns;
            }
    }
    EXPECT_EQ(patterns, 6 * 5 * 3);
}

TEST(Sampler, MultijitteredSamplesAreUniform) {
    // Any one sample index, over many pixels, is uniform on the square (chi² against the
    // constant density): the pattern's randomisation leaves each sample unbiased.
    for (uint32_t index : {0u, 37u, 63u}) {
        Sampler sampler(SamplerKind::Sobol, 11, 64);
        const stats::Chi2Result r = stats::chi2_square(
            [&](int k) -> std::optional<Vec2f> {
                sampler.start_pixel_sample(Vec2i(k % 1000, k / 1000), index, 5);
                return sampler.get_2d_multijittered();
            },
            [](const Vec2f &) { return 1.0; });
        EXPECT_TRUE(r.passed) << "index " << index << ": " << r.message;
    }
}

TEST(Sampler, MultijitteredValuesArePureFunctionsOfPosition) {
    // The same (pixel, index, dimension, seed, count) gives the same bits in any order; the
    // seed, the pixel and the dimension each change the pattern; it advances the stream by
    // two dimensions; the independent kind draws get_2d() instead.
    Sampler a(SamplerKind::Sobol, 5, 64), b(SamplerKind::Sobol, 5, 64);
    a.start_pixel_sample(Vec2i(3, 4), 10, 5);
    const Vec2f first = a.get_2d_multijittered();
    const Vec2f after = a.get_2d();
    b.start_pixel_sample(Vec2i(9, 9), 2, 11);
    b.get_2d_multijittered();
    b.start_pixel_sample(Vec2i(3, 4), 10, 5);
    EXPECT_EQ(b.get_2d_multijittered(), first);
    b.start_pixel_sample(Vec2i(3, 4), 10, 7);
    EXPECT_EQ(b.get_2d(), after);
    Sampler other_seed(SamplerKind::Sobol, 6, 64);
    other_seed.start_pixel_sample(Vec2i(3, 4), 10, 5);
    EXPECT_NE(other_seed.get_2d_multijittered(), first);
    b.start_pixel_sample(Vec2i(4, 4), 10, 5);
    EXPECT_NE(b.get_2d_multijittered(), first);
    b.start_pixel_sample(Vec2i(3, 4), 10, 6);
    EXPECT_NE(b.get_2d_multijittered(), first);

    Sampler ind(SamplerKind::Independent, 5, 64), ind2(SamplerKind::Independent, 5, 64);
    ind.start_pixel_sample(Vec2i(3, 4), 10, 5);
    ind2.start_pixel_sample(Vec2i(3, 4), 10, 5);
    EXPECT_EQ(ind.get_2d_multijittered(), ind2.get_2d());
}

TEST(Sampler, MultijitteredBeatsIndependentOnASmoothIntegrand) {
    // The Gaussian bump of SobolBeatsIndependentOnASmoothIntegrand through the
    // multi-jittered pattern of 64 samples.
    const double mj = gaussian_rms_error(SamplerKind::Sobol, true);
    const double independent = gaussian_rms_error(SamplerKind::Independent, true);
    std::printf(
        "[sampler] Gaussian bump, multi-jittered 64: rms %.3e, independent %.3e, ratio %.1f\n", mj,
        independent, independent / mj);
    EXPECT_GT(independent / mj, 6.0);
}

}  // namespace
}  // namespace microsculpt
