// core/util/src/sampler.cpp — the per-pixel sample streams: padded Owen-scrambled Sobol' (Burley
// 2020, "Practical Hash-based Owen Scrambling"; the semantics of pbrt-v4's
// PaddedSobolSampler) and an independent PCG32 baseline. Both hand out values that are a
// pure function of (pixel, sample index, dimension, seed). The Sobol' building blocks are
// here too, on the integer steps of sampler_bits.h: the first two Sobol' dimensions (bit
// reversal, and the Pascal matrix of dimension 1 as a superset transform of the index's
// bits), the hash-based nested uniform scramble of a 32-bit fraction, and the matching
// shuffle of the sample index. The film positions of many paths at once run in 8 integer
// lanes in sampler_avx2.cpp where AVX2 is in use.
#include "util/sampler.h"

#include "sampler_bits.h"
#include "util/rng.h"
#include "util/simd.h"

namespace microsculpt {

namespace {

using sampler_bits::laine_karras;
using sampler_bits::reverse_bits;

inline uint32_t nested_uniform_scramble(uint32_t x, uint32_t seed) {
    return reverse_bits(laine_karras(reverse_bits(x), seed));
}

/// The top 24 bits of v as a float in [0,1): exact (floats hold 24 bits), so a value never
/// moves up into the next stratum and never reaches 1.
Float u32_to_unit_float(uint32_t v) { return Float(v >> 8) * 0x1p-24f; }

}  // namespace

uint32_t sobol_u32(uint32_t a, int dimension) {
    if (dimension == 0) return reverse_bits(a);
    return reverse_bits(sampler_bits::sobol1_reversed(a));
}

uint32_t owen_scramble(uint32_t v, uint32_t seed) { return nested_uniform_scramble(v, seed); }

uint32_t nested_uniform_scramble_index(uint32_t index, uint32_t seed) {
    return nested_uniform_scramble(index, seed);
}

namespace {

/// The Sobol' value(s) of one 1D (n = 1) or 2D (n = 2) request from its seeds: `seed` =
/// hash_combine(pixel_hash, dim) (its halves seed the two coordinates' scrambles),
/// `shuffle` = shuffle_seed(seed) (the index shuffle), `index_reversed` =
/// reverse_bits(index), with pixel_hash = hash(pixel.x, pixel.y, sampler seed).
/// x_d = owen_scramble(sobol_u32(shuffled, d), seed_d) with shuffled =
/// nested_uniform_scramble_index(index, shuffle). Each scramble is reverse ∘ LK ∘ reverse,
/// and Sobol' dimension 0 is itself a bit reversal, so the adjacent reversals cancel:
///   shuffled = reverse(LK(reverse(index), shuffle)),
///   x_0 = reverse(LK(shuffled, seed_0)),
///   x_1 = reverse(LK(reverse(sobol_u32(shuffled, 1)), seed_1)) (sobol1_reversed),
/// the same bits as composing the exported building blocks (tested), with three bit
/// reversals per 2D request instead of seven.
inline void sobol_values(uint64_t seed, uint32_t shuffle, uint32_t index_reversed, int n,
                         Float *out) {
    if (n == 2) {
        uint32_t x, y;
        sampler_bits::sobol_pair_bits(uint32_t(seed), uint32_t(seed >> 32), shuffle, index_reversed,
                                      &x, &y);
        out[0] = u32_to_unit_float(x);
        out[1] = u32_to_unit_float(y);
        return;
    }
    out[0] =
        u32_to_unit_float(sampler_bits::sobol_1d_bits(uint32_t(seed), shuffle, index_reversed));
}

/// Tag mixed into a request's seed for the multi-jittered pattern.
constexpr uint64_t kMultijitterTag = 0x6d6a6974746572ULL;  // "mjitter"

/// The index-shuffle seed of a request's seed.
inline uint32_t shuffle_seed(uint64_t seed) { return uint32_t(sampler_bits::shuffle_seed64(seed)); }

/// The value(s) of one request at dimension `dim` for either kind.
inline void stream_values(SamplerKind kind, uint64_t pixel_hash, uint32_t index,
                          uint32_t index_reversed, uint32_t dim, int n, Float *out) {
    if (kind == SamplerKind::Independent) {
        PCG32 rng;
        rng.seed(hash_combine(pixel_hash, index), dim);
        for (int k = 0; k < n; ++k) out[k] = rng.next_float();
        return;
    }
    // One 64-bit hash per request; its halves and a remix seed the three scrambles.
    const uint64_t seed = sampler_bits::request_seed(pixel_hash, uint64_t(dim));
    sobol_values(seed, shuffle_seed(seed), index_reversed, n, out);
}

}  // namespace

uint32_t permute_index(uint32_t i, uint32_t n, uint32_t seed) {
    // Kensler 2013: each step below is a bijection of the integers modulo the power of two
    // w + 1 (xor with a shifted copy of the masked value, multiplication by an odd
    // constant, the seed's bits), so a value outside [0, n) is sent round again until it
    // lands inside: a permutation of [0, n), then rotated by the seed.
    uint32_t w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {
        i = sampler_bits::kensler_round(i, w, seed);
    } while (i >= n);
    // The rotation modulo n; a power-of-two n takes the mask (the same value, no division).
    if ((n & (n - 1)) == 0) return (i + seed) & (n - 1);
    return uint32_t((uint64_t(i) + seed) % n);
}

Vec2f multijittered_2d(uint32_t s, uint32_t count, uint32_t grid_x, uint32_t grid_y,
                       uint64_t seed) {
    const uint32_t p = uint32_t(seed);
    // The sample's cell (column, row), in an order shuffled per (pixel, dimension).
    s = permute_index(s, count, p * 0x51633e2du);
    // (A power-of-two grid takes shifts and masks: the same values, no divisions.)
    const bool pow2 = (grid_x & (grid_x - 1)) == 0;
    const uint32_t col = pow2 ? s & (grid_x - 1) : s % grid_x;
    const uint32_t row = pow2 ? s >> __builtin_ctz(grid_x) : s / grid_x;
    // Within its cell, the sub-cell: grid_y sub-columns and grid_x sub-rows. The cells of
    // one row share a sub-column, each row another (a permutation of the rows), and the
    // cells of one column share a sub-row, each column another (the correlation): so x
    // and y are each stratified into `count` strata.
    const uint32_t sub_x = permute_index(row, grid_y, p * 0x63d83595u);
    const uint32_t sub_y = permute_index(col, grid_x, p * 0xa511e9b3u);
    // Jittered within the sub-cell: the two halves of one more hash, of the cell.
    const uint64_t h = hash_combine(seed, s);
    const double jx = double(uint32_t(h) >> 8) * 0x1p-24,
                 jy = double(uint32_t(h >> 32) >> 8) * 0x1p-24;
    // x = (col + (sub_x + jx) / grid_y) / grid_x: the stratum col · grid_y + sub_x of
    // `count` plus the jitter, and likewise y. Rounded to float, a value may reach the
    // next stratum's edge (or 1): then it takes the float just below.
    auto in_stratum = [count](uint32_t k, double jitter) {
        Float v = Float((double(k) + jitter) / double(count));
        if (double(v) * double(count) >= double(k) + 1.0) v = std::nextafter(v, 0.f);
        return v;
    };
    return Vec2f(in_stratum(col * grid_y + sub_x, jx), in_stratum(row * grid_x + sub_y, jy));
}

Sampler::Sampler(SamplerKind kind, uint32_t seed, uint32_t sample_count)
    : m_kind(kind), m_seed(seed), m_sample_count(std::max(sample_count, 1u)) {
    // The largest divisor of the count not above its square root: a square grid when the
    // count is a square, 4 × 8 for 32, 1 × count for a prime.
    uint32_t gx = 1;
    for (uint32_t d = 1; uint64_t(d) * d <= m_sample_count; ++d)
        if (m_sample_count % d == 0) gx = d;
    m_grid_x = gx;
    m_grid_y = m_sample_count / gx;
}

Sampler::PixelSeeds Sampler::pixel_seeds(Vec2i pixel) const {
    PixelSeeds p;
    p.pixel_hash = hash(uint32_t(pixel.x), uint32_t(pixel.y), m_seed);
    p.film_seed = hash_combine(p.pixel_hash, 0);
    p.film_shuffle = shuffle_seed(p.film_seed);
    return p;
}

void Sampler::start_pixel_sample(Vec2i pixel, uint32_t index, uint32_t dim) {
    start_pixel_sample(pixel_seeds(pixel), index, dim);
}

void Sampler::start_pixel_sample(const PixelSeeds &seeds, uint32_t index, uint32_t dim) {
    m_index = index;
    m_dim = dim;
    m_pixel_hash = seeds.pixel_hash;
    m_film_seed = seeds.film_seed;
    m_film_shuffle = seeds.film_shuffle;
    m_index_reversed = reverse_bits(index);
}

Float Sampler::get_1d() {
    Float v;
    stream_values(m_kind, m_pixel_hash, m_index, m_index_reversed, m_dim, 1, &v);
    m_dim += 1;
    return v;
}

Vec2f Sampler::get_2d() {
    Float v[2];
    stream_values(m_kind, m_pixel_hash, m_index, m_index_reversed, m_dim, 2, v);
    m_dim += 2;
    return Vec2f(v[0], v[1]);
}

Vec2f Sampler::get_2d_multijittered() {
    if (m_kind == SamplerKind::Independent) return get_2d();
    // The request's seed as the Sobol' values would take it, tagged apart from theirs.
    const uint64_t seed = hash_combine(m_pixel_hash, m_dim) ^ kMultijitterTag;
    const Vec2f v =
        multijittered_2d(m_index % m_sample_count, m_sample_count, m_grid_x, m_grid_y, seed);
    m_dim += 2;
    return v;
}

#if defined(MICROSCULPT_AVX2_KERNELS)
namespace sampler_avx2 {
void film_pairs(const Sampler::PixelSeeds *seeds, const int *pixels, const uint32_t *indices,
                size_t n, Float *xy);
}
#endif

#if defined(MICROSCULPT_AVX2_KERNELS)
namespace sampler_avx2 {
void sobol_values(const uint64_t *pixel_hash, const uint32_t *index_reversed, size_t n,
                  uint32_t dim, int count, Float *out);
}
#endif

#if defined(MICROSCULPT_AVX2_KERNELS)
namespace sampler_avx2 {
void multijittered(const uint64_t *pixel_hash, const uint32_t *s, size_t n, uint32_t dim,
                   uint64_t tag, uint32_t count, uint32_t grid_x, uint32_t grid_y, Float *xy,
                   uint8_t *fix_up);
}
#endif

void Sampler::multijittered_at(const Sampler *const *streams, size_t n, uint32_t dim, Vec2f *out) {
    size_t k = 0;
#if defined(MICROSCULPT_AVX2_KERNELS)
    const auto pow2 = [](uint32_t v) { return (v & (v - 1)) == 0; };
    if (n >= 8 && streams[0]->m_kind == SamplerKind::Sobol && simd::level() == simd::Level::Avx2 &&
        pow2(streams[0]->m_sample_count) && pow2(streams[0]->m_grid_x) &&
        pow2(streams[0]->m_grid_y)) {
        const Sampler &s0 = *streams[0];
        constexpr size_t kBlock = 64;
        uint64_t pixel_hash[kBlock];
        uint32_t cell[kBlock];
        uint8_t fix_up[kBlock];
        static_assert(sizeof(Vec2f) == 2 * sizeof(Float), "Vec2f is two packed floats");
        while (n - k >= 8) {
            const size_t m = std::min(kBlock, (n - k) / 8 * 8);
            for (size_t j = 0; j < m; ++j) {
                const Sampler &s = *streams[k + j];
                pixel_hash[j] = s.m_pixel_hash;
                cell[j] = s.m_index < s0.m_sample_count ? s.m_index : s.m_index % s0.m_sample_count;
            }
            sampler_avx2::multijittered(pixel_hash, cell, m, dim, kMultijitterTag,
                                        s0.m_sample_count, s0.m_grid_x, s0.m_grid_y, &out[k].x,
                                        fix_up);
            for (size_t j = 0; j < m; ++j) {
                if (fix_up[j] & 1) out[k + j].x = std::nextafter(out[k + j].x, 0.f);
                if (fix_up[j] & 2) out[k + j].y = std::nextafter(out[k + j].y, 0.f);
            }
            k += m;
        }
    }
#endif
    for (; k < n; ++k) {
        Sampler s = *streams[k];
        s.set_dimension(dim);
        out[k] = s.get_2d_multijittered();
    }
}

void Sampler::values_at(const Sampler *const *streams, size_t n, uint32_t dim, int count,
                        Float *out) {
    size_t k = 0;
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (n >= 8 && streams[0]->m_kind == SamplerKind::Sobol && simd::level() == simd::Level::Avx2) {
        // The streams' positions as plain arrays for the lanes, a block at a time.
        constexpr size_t kBlock = 64;
        uint64_t pixel_hash[kBlock];
        uint32_t index_reversed[kBlock];
        while (n - k >= 8) {
            const size_t m = std::min(kBlock, (n - k) / 8 * 8);
            for (size_t j = 0; j < m; ++j) {
                pixel_hash[j] = streams[k + j]->m_pixel_hash;
                index_reversed[j] = streams[k + j]->m_index_reversed;
            }
            sampler_avx2::sobol_values(pixel_hash, index_reversed, m, dim, count,
                                       out + size_t(count) * k);
            k += m;
        }
    }
#endif
    for (; k < n; ++k) {
        const Sampler &s = *streams[k];
        stream_values(s.m_kind, s.m_pixel_hash, s.m_index, s.m_index_reversed, dim, count,
                      out + size_t(count) * k);
    }
}

void Sampler::get_pixel_2d(const PixelSeeds *seeds, const int *pixels, const uint32_t *indices,
                           size_t n, Vec2f *out) const {
    size_t k = 0;
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (m_kind == SamplerKind::Sobol && simd::level() == simd::Level::Avx2) {
        k = n - n % 8;
        static_assert(sizeof(Vec2f) == 2 * sizeof(Float), "Vec2f is two packed floats");
        if (k > 0) sampler_avx2::film_pairs(seeds, pixels, indices, k, &out[0].x);
    }
#endif
    for (; k < n; ++k) {
        Sampler s = *this;
        s.start_pixel_sample(seeds[pixels[k]], indices[k], 0);
        out[k] = s.get_pixel_2d();
    }
}

Vec2f Sampler::get_pixel_2d() {
    // Dimensions 0–1 whatever the current position; the integrator calls this first, right
    // after start_pixel_sample(p, i, 0), so the stream then continues at dimension 2.
    Float v[2];
    if (m_kind == SamplerKind::Sobol)
        sobol_values(m_film_seed, m_film_shuffle, m_index_reversed, 2, v);
    else
        stream_values(m_kind, m_pixel_hash, m_index, m_index_reversed, 0, 2, v);
    m_dim = std::max(m_dim, 2u);
    return Vec2f(v[0], v[1]);
}

}  // namespace microsculpt
