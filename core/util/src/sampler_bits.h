// core/util/src/sampler_bits.h — the integer steps of the samplers' values (util/sampler.h): the
// padded Owen-scrambled Sobol' values and the multi-jittered pattern's permutation, written
// once for a 32-bit word and for GCC/Clang vectors of them, so that the scalar sampler
// (sampler.cpp) and its 8-lane AVX2 batches (sampler_avx2.cpp) compute the same bits:
//   reverse_bits           the 32-bit reversal (a byte swap for the scalar word, five
//                          swap stages for vectors: the same permutation of the bits);
//   laine_karras           Burley's hash-based Laine–Karras permutation of a bit-reversed
//                          value (each step changes a bit only as a function of the bits
//                          below it);
//   sobol1_reversed        reverse_bits(Sobol' dimension 1 of a): the dimension's generator
//                          is the Pascal matrix mod 2, column j having digit i (weight
//                          2^−(i+1)) iff i ⊆ j as bit sets (Lucas' theorem), so bit i of the
//                          reversed value is the XOR of the index's bits j ⊇ i: a superset
//                          transform over the 5-bit bit positions, five shift-mask-XOR steps;
//   request_seed,          a request's 64-bit seed from the pixel hash and the dimension,
//   shuffle_seed64         and its index-shuffle seed (util/rng.h's hashes, on lanes too);
//   sobol_1d_bits,         the 32-bit fraction(s) of a 1D or 2D request from its seeds and
//   sobol_pair_bits        the reversed sample index;
//   kensler_round          one round of Kensler's hash-based permutation (permute_index
//                          repeats it until the value falls inside the range).
// An AVX2 unit includes this header and instantiates the templates with its vector type only
// (util/simd.h's rule for kernel headers).
#pragma once

#include <cstdint>
#include <type_traits>

#include "util/rng.h"

namespace microsculpt::sampler_bits {

template <typename T>
inline T reverse_bits(T v) {
    v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
    v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
    v = ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
    if constexpr (std::is_same_v<T, uint32_t>) {
        return __builtin_bswap32(v);
    } else {
        v = ((v >> 8) & 0x00ff00ffu) | ((v & 0x00ff00ffu) << 8);
        return (v >> 16) | (v << 16);
    }
}

template <typename T>
inline T laine_karras(T x, T seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

template <typename T>
inline T sobol1_reversed(T a) {
    // Bit i takes the bits i + 2^b for each b where bit b of i is clear (the masks).
    a ^= (a >> 1) & 0x55555555u;
    a ^= (a >> 2) & 0x33333333u;
    a ^= (a >> 4) & 0x0f0f0f0fu;
    a ^= (a >> 8) & 0x00ff00ffu;
    a ^= (a >> 16) & 0x0000ffffu;
    return a;
}

/// Tag mixed into a request's 64-bit seed to derive its index-shuffle seed.
constexpr uint64_t kIndexShuffleTag = 0x696e646578ULL;  // "index"

/// A request's 64-bit seed from its stream's pixel hash and its dimension, and the
/// index-shuffle seed from that (its low 32 bits are used), on 64-bit words or vectors.
template <typename T>
inline T request_seed(T pixel_hash, T dim) {
    return hash_combine_lanes(pixel_hash, dim);
}
template <typename T>
inline T shuffle_seed64(T seed) {
    return mix_bits_lanes(seed ^ kIndexShuffleTag);
}

/// The Sobol' fraction of a 1D request (see sobol_pair_bits).
template <typename T>
inline T sobol_1d_bits(T seed_lo, T shuffle, T index_reversed) {
    return reverse_bits(laine_karras(reverse_bits(laine_karras(index_reversed, shuffle)), seed_lo));
}

/// The Sobol' fractions of a 2D request: `seed_lo` and `seed_hi` the two
/// halves of its 64-bit seed, `shuffle` its index-shuffle seed, `index_reversed` the
/// reversed sample index (see sampler.cpp: the adjacent bit reversals of the scrambles and
/// of Sobol' dimension 0 cancel).
template <typename T>
inline void sobol_pair_bits(T seed_lo, T seed_hi, T shuffle, T index_reversed, T *x, T *y) {
    const T shuffled = reverse_bits(laine_karras(index_reversed, shuffle));
    *x = reverse_bits(laine_karras(shuffled, seed_lo));
    *y = reverse_bits(laine_karras(sobol1_reversed(shuffled), seed_hi));
}

/// One round of Kensler's permutation of [0, w + 1) (w + 1 a power of two) chosen by `seed`:
/// each step a bijection of the integers modulo w + 1 (see permute_index in sampler.cpp).
template <typename T>
inline T kensler_round(T i, T w, T seed) {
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
    return i;
}

}  // namespace microsculpt::sampler_bits
