// util/rng.h — small-state random numbers and integer hashing.
//
// PCG32 (O'Neill 2014, "PCG: A family of simple fast space-efficient statistically good
// algorithms"): 64-bit state, 32-bit output, selectable stream. `mix_bits` and `hash` give
// well-distributed 64-bit hashes of integers; the sampler and every fixed-seed consumer
// derive their seeds from them so results never depend on thread count or order.
#pragma once

#include <cstdint>
#include <cstring>

#include "util/math.h"

namespace microsculpt {

/// 64-bit finalizer (the SplitMix64 / MurmurHash3 fmix64 family of constants), for a
/// uint64_t or a GCC/Clang vector of them (the sampler's integer lanes); mix_bits is its
/// scalar form.
template <typename T>
inline T mix_bits_lanes(T v) {
    v ^= v >> 31;
    v *= 0x7fb5d329728ea185ULL;
    v ^= v >> 27;
    v *= 0x81dadef4bc2dd44dULL;
    v ^= v >> 33;
    return v;
}
inline uint64_t mix_bits(uint64_t v) { return mix_bits_lanes(v); }

/// Hash of any number of integer arguments (each widened to 64 bits); hash_combine_lanes
/// is the same step on vectors of 64-bit words.
template <typename T>
inline T hash_combine_lanes(T seed, T v) {
    return mix_bits_lanes(seed ^ (v + 0x9e3779b97f4a7c15ULL + (seed << 6) + (seed >> 2)));
}
inline uint64_t hash_combine(uint64_t seed, uint64_t v) { return hash_combine_lanes(seed, v); }
template <typename... Args>
uint64_t hash(Args... args) {
    uint64_t h = 0x2545f4914f6cdd1dULL;
    ((h = hash_combine(h, static_cast<uint64_t>(args))), ...);
    return h;
}

class PCG32 {
  public:
    PCG32() { seed(0x853c49e6748fea9bULL, 0xda3e39cb94b95bdbULL); }
    explicit PCG32(uint64_t seq_index, uint64_t offset = 0x853c49e6748fea9bULL) {
        seed(offset, seq_index);
    }

    /// Restarts the generator at `init_state` on stream `seq_index`.
    void seed(uint64_t init_state, uint64_t seq_index) {
        m_state = 0;
        m_inc = (seq_index << 1u) | 1u;
        next_u32();
        m_state += init_state;
        next_u32();
    }

    uint32_t next_u32() {
        uint64_t old = m_state;
        m_state = old * 0x5851f42d4c957f2dULL + m_inc;
        uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = static_cast<uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31));
    }
    /// Uniform integer in [0, bound).
    uint32_t next_u32(uint32_t bound) {
        uint32_t threshold = (~bound + 1u) % bound;
        for (;;) {
            uint32_t r = next_u32();
            if (r >= threshold) return r % bound;
        }
    }
    /// Uniform float in [0, 1).
    Float next_float() { return std::min(kOneMinusEpsilon, Float(next_u32()) * 0x1p-32f); }
    Vec2f next_2d() {
        Float a = next_float();
        return Vec2f(a, next_float());
    }

  private:
    uint64_t m_state = 0, m_inc = 0;
};

}  // namespace microsculpt
