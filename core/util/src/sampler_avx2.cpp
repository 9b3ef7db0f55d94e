// core/util/src/sampler_avx2.cpp — Sobol' values of 8 streams at once (the batches of
// Sampler::get_pixel_2d and Sampler::values_at): the integer steps of sampler_bits.h on
// GCC/Clang vectors of eight 32-bit words (eight 64-bit words for the request seeds). Built
// alone with -mavx2 (core/CMakeLists.txt microsculpt_avx2_sources): the shifts, masks, XORs
// and multiplies become AVX2 instructions (the 64-bit multiplies as 32-bit partial products).
// sampler.cpp calls it only where simd::level() is AVX2, for whole groups of eight; every step
// is exact integer arithmetic and the float conversion is exact, so the values are the
// scalar sampler's bits.

// The 64-byte vectors of eight 64-bit words pass only between the inline templates this unit
// instantiates (sampler_bits.h, util/rng.h), never across a library boundary, so Clang's
// note that their calling convention differs without AVX-512 does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#include "sampler_bits.h"
#include "util/sampler.h"

#if !defined(__AVX2__)
#error "sampler_avx2.cpp must be built with -mavx2"
#endif

namespace microsculpt::sampler_avx2 {

namespace {
typedef uint32_t U8 __attribute__((vector_size(32)));
typedef int32_t I8 __attribute__((vector_size(32)));
typedef float F8 __attribute__((vector_size(32)));
typedef uint64_t U64x8 __attribute__((vector_size(64)));
typedef double D8 __attribute__((vector_size(64)));

/// The top 24 bits as floats in [0, 1): an exact conversion (below 2^24) and an exact
/// scaling, as the scalar u32_to_unit_float.
F8 unit_floats(U8 v) { return __builtin_convertvector((I8)(v >> 8), F8) * 0x1p-24f; }

/// Streams k … k + 7: their pixel hashes and one 32-bit word each.
void load_streams(const uint64_t *pixel_hash, const uint32_t *words, size_t k, U64x8 *hash,
                  U8 *word) {
    for (int j = 0; j < 8; ++j) {
        (*hash)[j] = pixel_hash[k + size_t(j)];
        (*word)[j] = words[k + size_t(j)];
    }
}

/// xy[2(k + j)], xy[2(k + j) + 1] = x[j], y[j] for j < 8.
void store_pairs(Float *xy, size_t k, F8 x, F8 y) {
    for (int j = 0; j < 8; ++j) {
        xy[2 * (k + size_t(j))] = x[j];
        xy[2 * (k + size_t(j)) + 1] = y[j];
    }
}
}  // namespace

/// out[count·k …]: the value(s) at dimension `dim` of the stream with pixel hash
/// pixel_hash[k] at reversed sample index index_reversed[k] (see Sampler::values_at); n a
/// multiple of 8.
void sobol_values(const uint64_t *pixel_hash, const uint32_t *index_reversed, size_t n,
                  uint32_t dim, int count, Float *out) {
    for (size_t k = 0; k + 8 <= n; k += 8) {
        U64x8 hash;
        U8 index;
        load_streams(pixel_hash, index_reversed, k, &hash, &index);
        const U64x8 seed = sampler_bits::request_seed(hash, U64x8{} + uint64_t(dim));
        const U8 shuffle = __builtin_convertvector(sampler_bits::shuffle_seed64(seed), U8);
        const U8 lo = __builtin_convertvector(seed, U8);
        if (count == 1) {
            const F8 x = unit_floats(sampler_bits::sobol_1d_bits(lo, shuffle, index));
            for (int j = 0; j < 8; ++j) out[k + size_t(j)] = x[j];
            continue;
        }
        const U8 hi = __builtin_convertvector(seed >> 32, U8);
        U8 x, y;
        sampler_bits::sobol_pair_bits(lo, hi, shuffle, index, &x, &y);
        store_pairs(out, k, unit_floats(x), unit_floats(y));
    }
}

/// xy[2k], xy[2k + 1]: multijittered_2d(s[k], count, grid_x, grid_y, seed) (see sampler.cpp)
/// with seed = hash_combine(pixel_hash[k], dim) ^ tag, for a power-of-two count and grid; n a
/// multiple of 8. A value that rounds onto its stratum's upper edge is left to the caller
/// to step down (bit 0 of fix_up[k] for x, bit 1 for y).
void multijittered(const uint64_t *pixel_hash, const uint32_t *s, size_t n, uint32_t dim,
                   uint64_t tag, uint32_t count, uint32_t grid_x, uint32_t grid_y, Float *xy,
                   uint8_t *fix_up) {
    const uint32_t shift = uint32_t(__builtin_ctz(grid_x));
    for (size_t k = 0; k + 8 <= n; k += 8) {
        U64x8 hash;
        U8 cell;
        load_streams(pixel_hash, s, k, &hash, &cell);
        const U64x8 seed = sampler_bits::request_seed(hash, U64x8{} + uint64_t(dim)) ^ tag;
        const U8 p = __builtin_convertvector(seed, U8);
        // Kensler's permutation of a power-of-two range is one round, then the rotation.
        auto permute = [](U8 i, uint32_t range, U8 key) {
            return (sampler_bits::kensler_round(i, U8{} + (range - 1), key) + key) & (range - 1);
        };
        cell = permute(cell, count, p * 0x51633e2du);
        const U8 col = cell & (grid_x - 1), row = cell >> shift;
        const U8 sub_x = permute(row, grid_y, p * 0x63d83595u);
        const U8 sub_y = permute(col, grid_x, p * 0xa511e9b3u);
        const U64x8 h = hash_combine_lanes(seed, __builtin_convertvector(cell, U64x8));
        const D8 jx = __builtin_convertvector(__builtin_convertvector(h, U8) >> 8, D8) * 0x1p-24;
        const D8 jy =
            __builtin_convertvector(__builtin_convertvector(h >> 32, U8) >> 8, D8) * 0x1p-24;
        const D8 kx = __builtin_convertvector(col * grid_y + sub_x, D8);
        const D8 ky = __builtin_convertvector(row * grid_x + sub_y, D8);
        const D8 dc = D8{} + double(count);
        const F8 x = __builtin_convertvector((kx + jx) / dc, F8);
        const F8 y = __builtin_convertvector((ky + jy) / dc, F8);
        // A value rounded up onto its stratum's upper edge: the caller steps it down.
        const auto over_x = __builtin_convertvector(x, D8) * dc >= kx + 1.0;
        const auto over_y = __builtin_convertvector(y, D8) * dc >= ky + 1.0;
        store_pairs(xy, k, x, y);
        for (int j = 0; j < 8; ++j)
            fix_up[k + size_t(j)] = uint8_t((over_x[j] ? 1 : 0) | (over_y[j] ? 2 : 0));
    }
}

/// xy[2k], xy[2k + 1]: the film offset of path k (see Sampler::get_pixel_2d); n a multiple of 8.
void film_pairs(const Sampler::PixelSeeds *seeds, const int *pixels, const uint32_t *indices,
                size_t n, Float *xy) {
    for (size_t k = 0; k + 8 <= n; k += 8) {
        U8 lo, hi, shuffle, index;
        for (int j = 0; j < 8; ++j) {
            const Sampler::PixelSeeds &p = seeds[pixels[k + size_t(j)]];
            lo[j] = uint32_t(p.film_seed);
            hi[j] = uint32_t(p.film_seed >> 32);
            shuffle[j] = p.film_shuffle;
            index[j] = indices[k + size_t(j)];
        }
        U8 x, y;
        sampler_bits::sobol_pair_bits(lo, hi, shuffle, sampler_bits::reverse_bits(index), &x, &y);
        store_pairs(xy, k, unit_floats(x), unit_floats(y));
    }
}

}  // namespace microsculpt::sampler_avx2
