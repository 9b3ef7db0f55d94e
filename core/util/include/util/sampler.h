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
//    get_2d_multijittered() instead draws the pair from a correlated multi-jittered
//    pattern of the pixel's sample_count samples (Kensler 2013, "Correlated
//    Multi-Jittered Sampling"): an m × n grid with m n = sample_count (m the largest
//    divisor ≤ √sample_count), one sample per cell, the cells' offsets permuted by column
//    and by row so that both 1D projections are stratified into sample_count strata too,
//    each sample jittered within its sub-cell; the sample order shuffled by a permutation
//    per (pixel, dimension). The integrator draws the BSDF's direction with it: through the
//    visible-normal warp that pattern integrates better than the Sobol' pair (13 % less
//    variance on the env-lit anisotropic sphere at 64 spp, docs/performance.md). It is not
//    used where a coordinate is split (the light choice remaps its x): a half of the grid
//    keeps only half of the row offsets, where a half of a (0,2)-net is still a net.
//  - SamplerKind::Independent: PCG32 seeded by (pixel, index, seed): the baseline.
//    get_2d_multijittered() is get_2d() for it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "util/math.h"

namespace microsculpt {

enum class SamplerKind { Sobol, Independent };

class Sampler {
  public:
    /// `sample_count`: the samples per pixel, the size of get_2d_multijittered()'s pattern
    /// (clamped to at least 1).
    explicit Sampler(SamplerKind kind = SamplerKind::Sobol, uint32_t seed = 0,
                     uint32_t sample_count = 1);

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
    /// Two dimensions, like get_2d(), from the correlated multi-jittered pattern of the
    /// pixel's sample_count samples (Sobol kind; see the header). A sample index at or
    /// beyond sample_count takes the value of index % sample_count.
    Vec2f get_2d_multijittered();
    uint32_t sample_count() const { return m_sample_count; }
    /// The sample position inside the pixel (offset in [0,1)²); always dimensions 0–1
    /// of the stream, so it is the same for every integrator.
    Vec2f get_pixel_2d();
    /// get_pixel_2d() of n paths at once: out[k] is that of sample indices[k] of the pixel
    /// whose seeds are seeds[pixels[k]] (pixel_seeds() of this sampler's seed), bit for bit.
    /// The Sobol' pairs run in 8 integer lanes where AVX2 is in use (util/simd.h).
    void get_pixel_2d(const PixelSeeds *seeds, const int *pixels, const uint32_t *indices, size_t n,
                      Vec2f *out) const;
    /// get_1d() (count 1) or get_2d() (count 2) at dimension `dim` of n streams at once
    /// (all of one kind): out[count·k …] takes streams[k]'s value(s), bit for bit. The
    /// streams keep their position. The Sobol' values run in 8 integer lanes where AVX2 is in
    /// use (util/simd.h).
    static void values_at(const Sampler *const *streams, size_t n, uint32_t dim, int count,
                          Float *out);
    /// get_2d_multijittered() at dimension `dim` of n streams at once (of one sampler's
    /// copies: the same kind and sample count), bit for bit; in 8 integer lanes where AVX2 is
    /// in use and the pattern's grid is of powers of two.
    static void multijittered_at(const Sampler *const *streams, size_t n, uint32_t dim, Vec2f *out);

  private:
    SamplerKind m_kind;
    uint32_t m_seed;
    uint32_t m_sample_count = 1;
    uint32_t m_grid_x = 1, m_grid_y = 1;  ///< the multi-jittered grid, m_grid_x · m_grid_y = count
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
/// A pseudo-random permutation of [0, n) chosen by `seed` (Kensler's hash-based
/// permutation: a bijective mix of the smallest power-of-two range holding n, repeated
/// until the value falls inside [0, n)); i must be < n, n ≥ 1.
uint32_t permute_index(uint32_t i, uint32_t n, uint32_t seed);
/// Sample `s` (< count) of the correlated multi-jittered pattern of `count` samples on a
/// grid_x × grid_y grid (grid_x · grid_y = count) chosen by `seed`, as two floats in [0,1).
Vec2f multijittered_2d(uint32_t s, uint32_t count, uint32_t grid_x, uint32_t grid_y, uint64_t seed);

}  // namespace microsculpt
