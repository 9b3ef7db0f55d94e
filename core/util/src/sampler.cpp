// core/util/src/sampler.cpp — the per-pixel sample streams: padded Owen-scrambled Sobol' (Burley
// 2020, "Practical Hash-based Owen Scrambling"; the semantics of pbrt-v4's
// PaddedSobolSampler) and an independent PCG32 baseline. Both hand out values that are a
// pure function of (pixel, sample index, dimension, seed). The Sobol' building blocks live
// here too: the first two Sobol' dimensions (bit reversal, and the Pascal-triangle
// generator matrix computed at start-up), the hash-based nested uniform scramble of a
// 32-bit fraction, and the matching shuffle of the sample index.
#include "util/sampler.h"

#include <array>

#include "util/rng.h"

namespace microsculpt {

namespace {

/// Tag mixed into the per-dimension seed to derive the index-shuffle seed.
constexpr uint64_t kIndexShuffleTag = 0x696e646578ULL;  // "index"

constexpr uint32_t reverse_bits(uint32_t v) {
    v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
    v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
    v = ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
    return __builtin_bswap32(v);
}

/// Columns of the generator matrix of Sobol' dimension 1, as 32-bit fractions: column j
/// (the matrix applied to bit j of the index) has digit i (weight 2^−(i+1)) set iff the
/// binomial coefficient C(j, i) is odd, which by Lucas' theorem is (i & j) == i. This is
/// the upper-triangular Pascal matrix mod 2 whose first columns are 0x80000000,
/// 0xc0000000, 0xa0000000, 0xf0000000, 0x88000000, ...
constexpr std::array<uint32_t, 32> make_sobol_dimension1() {
    std::array<uint32_t, 32> columns{};
    for (uint32_t j = 0; j < 32; ++j) {
        uint32_t c = 0;
        for (uint32_t i = 0; i <= j; ++i)
            if ((i & j) == i) c |= 1u << (31 - i);
        columns[j] = c;
    }
    return columns;
}

constexpr std::array<uint32_t, 32> kSobolDimension1 = make_sobol_dimension1();

/// The same matrix applied a byte at a time: entry [k][b] is the XOR of the columns
/// selected by the bits of byte value b at byte position k (4 lookups per point instead
/// of one XOR per index bit). With `reversed`, the columns are bit-reversed, so the tables
/// give reverse_bits(sobol_u32(a, 1)) directly: the form the Owen scramble starts from.
using SobolByteTables = std::array<std::array<uint32_t, 256>, 4>;
constexpr SobolByteTables make_sobol_byte_tables(bool reversed) {
    SobolByteTables t{};
    for (int k = 0; k < 4; ++k)
        for (uint32_t b = 0; b < 256; ++b) {
            uint32_t v = 0;
            for (int j = 0; j < 8; ++j)
                if (b & (1u << j)) v ^= kSobolDimension1[8 * k + j];
            t[k][b] = reversed ? reverse_bits(v) : v;
        }
    return t;
}
constexpr SobolByteTables kSobolDimension1Bytes = make_sobol_byte_tables(false);
constexpr SobolByteTables kSobolDimension1BytesReversed = make_sobol_byte_tables(true);

inline uint32_t apply_byte_tables(const SobolByteTables &t, uint32_t a) {
    return t[0][a & 0xffu] ^ t[1][(a >> 8) & 0xffu] ^ t[2][(a >> 16) & 0xffu] ^ t[3][a >> 24];
}

/// Burley's hash-based Laine–Karras permutation on bit-reversed values: each step
/// (adding a seed, x ^= x·even) changes a bit only as a function of the bits below it,
/// so reversing the bits around it gives a nested uniform (Owen) scramble.
inline uint32_t laine_karras_permutation(uint32_t x, uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

inline uint32_t nested_uniform_scramble(uint32_t x, uint32_t seed) {
    return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

/// The top 24 bits of v as a float in [0,1): exact (floats hold 24 bits), so a value never
/// moves up into the next stratum and never reaches 1.
Float u32_to_unit_float(uint32_t v) { return Float(v >> 8) * 0x1p-24f; }

}  // namespace

uint32_t sobol_u32(uint32_t a, int dimension) {
    if (dimension == 0) return reverse_bits(a);
    return apply_byte_tables(kSobolDimension1Bytes, a);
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
///   x_1 = reverse(LK(reverse(sobol_u32(shuffled, 1)), seed_1)) (reversed tables),
/// the same bits as composing the exported building blocks (tested), with three bit
/// reversals per 2D request instead of seven.
inline void sobol_values(uint64_t seed, uint32_t shuffle, uint32_t index_reversed, int n,
                         Float *out) {
    const uint32_t shuffled = reverse_bits(laine_karras_permutation(index_reversed, shuffle));
    out[0] = u32_to_unit_float(reverse_bits(laine_karras_permutation(shuffled, uint32_t(seed))));
    if (n == 2)
        out[1] = u32_to_unit_float(reverse_bits(laine_karras_permutation(
            apply_byte_tables(kSobolDimension1BytesReversed, shuffled), uint32_t(seed >> 32))));
}

/// Tag mixed into a request's seed for the multi-jittered pattern.
constexpr uint64_t kMultijitterTag = 0x6d6a6974746572ULL;  // "mjitter"

/// The index-shuffle seed of a request's seed.
inline uint32_t shuffle_seed(uint64_t seed) { return uint32_t(mix_bits(seed ^ kIndexShuffleTag)); }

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
    const uint64_t seed = hash_combine(pixel_hash, dim);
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
        i ^= seed;
        i *= 0xe170893du;
        i ^= seed >> 16;
        i ^= (i & w) >> 4;
        i ^= seed >> 8;
        i *= 0x0929eb3fu;
        i ^= seed >> 23;
        i ^= (i & w) >> 1;
        i *= 1u | seed >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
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
