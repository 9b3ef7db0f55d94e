// util/sampler.h — the per-pixel sample streams of the renderer.
//
// A Sampler is positioned with start_pixel_sample(pixel, index, dim) and then hands out
// 1D and 2D values in [0,1). Every value is a pure function of (pixel, sample index,
// dimension, seed): no state is carried between pixels, so an image does not depend on
// the thread count, the tile order, or whether a crop window is rendered (DESIGN §7).
//
// Kinds:
//  - SamplerKind::Sobol: padded Owen-scrambled Sobol' (Burley 2020, "Practical hash-based
//    Owen scrambling"; pbrt-v4 PaddedSobolSampler). Each 1D/2D request uses Sobol'
//    dimensions 0 (and 1), the sample index shuffled by a per-(pixel, dimension) nested
//    uniform scramble, and the coordinates Owen-scrambled with a per-(pixel, dimension)
//    seed. Any spp works; powers of two stratify best.
//  - SamplerKind::Independent: PCG32 seeded by (pixel, index, seed): the baseline.
#pragma once

#include <cstdint>

#include "util/math.h"

namespace microsculpt {

enum class SamplerKind { Sobol, Independent };

class Sampler {
  public:
    explicit Sampler(SamplerKind kind = SamplerKind::Sobol, uint32_t seed = 0)
        : m_kind(kind), m_seed(seed) {}

    SamplerKind kind() const { return m_kind; }
    uint32_t seed() const { return m_seed; }

    /// The per-pixel part of start_pixel_sample (the pixel's hash and the seeds of its
    /// film position, dimensions 0–1), the same for every sample index of the pixel: a
    /// renderer computes it once per pixel instead of once per sample.
    struct PixelSeeds {
        uint64_t pixel_hash = 0;
        uint64_t film_seed = 0;     ///< hash_combine(pixel_hash, 0)
        uint32_t film_shuffle = 0;  ///< the index-shuffle seed of dimension 0
    };
    PixelSeeds pixel_seeds(Vec2i pixel) const;

    /// Positions the stream at sample `index` of `pixel`, dimension `dim`.
    void start_pixel_sample(Vec2i pixel, uint32_t index, uint32_t dim = 0);
    /// The same from the pixel's precomputed seeds (pixel_seeds(pixel) of this sampler's
    /// seed): the same stream, bit for bit.
    void start_pixel_sample(const PixelSeeds &seeds, uint32_t index, uint32_t dim = 0);
    /// Continues the current pixel sample at dimension `dim`: the same stream as
    /// start_pixel_sample(pixel, index, dim) without hashing the pixel again (a path
    /// keeps its sampler from vertex to vertex).
    void set_dimension(uint32_t dim) { m_dim = dim; }
    Float get_1d();
    Vec2f get_2d();
    /// The sample position inside the pixel (offset in [0,1)²); always dimensions 0–1
    /// of the stream, so it is the same for every integrator.
    Vec2f get_pixel_2d();

  private:
    SamplerKind m_kind;
    uint32_t m_seed;
    uint32_t m_index = 0;
    uint32_t m_dim = 0;
    uint64_t m_pixel_hash = 0;  ///< hash(pixel, seed), set by start_pixel_sample
    uint64_t m_film_seed = 0;   ///< PixelSeeds::film_seed of the current pixel
    uint32_t m_film_shuffle = 0;
    uint32_t m_index_reversed = 0;  ///< reverse of m_index's bits (every request starts there)
};

// Building blocks, exposed for tests.
/// Sobol' dimension 0 (van der Corput, bit reversal) or 1 of index a, as 32-bit fraction.
uint32_t sobol_u32(uint32_t a, int dimension);
/// Owen scrambling of a 32-bit fraction with a hash-based nested uniform scramble.
uint32_t owen_scramble(uint32_t v, uint32_t seed);
/// Nested uniform shuffle of an index (Burley's Laine–Karras-style permutation).
uint32_t nested_uniform_scramble_index(uint32_t index, uint32_t seed);

}  // namespace microsculpt
