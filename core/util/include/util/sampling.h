// util/sampling.h — warps from [0,1)² to other domains and tabulated distributions.
//
// Warps come in threes (pbrt-v4 / Mitsuba 3): sample_x(u) maps uniform numbers to the
// domain, x_pdf(v) is the density of that map *with respect to the domain's own measure*
// (area for disks, solid angle for directions), and invert_x(v) maps back to [0,1)².
// Directions use the shading-frame convention: +z is the pole / normal.
//
// Distribution1D is piecewise constant over [0,1) with n cells; Distribution2D is a
// marginal over rows (v) times one conditional per row (u), both piecewise constant over
// [0,1)². Both accept non-negative finite weights; an all-zero table becomes uniform (so
// sampling never fails) and integral() reports 0. A NaN sample number is read as 0. Their
// batch forms give the one-at-a-time bits (in AVX2 lanes where simd::level() is AVX2).
#pragma once

#include <algorithm>
#include <vector>

#include "util/math.h"

namespace microsculpt {

/// Clamps x into [0, 1), the range every sample and every inverse lives in (NaN stays NaN).
inline Float clamp_unit(Float x) { return std::clamp(x, Float(0), kOneMinusEpsilon); }

// ---- warps ----------------------------------------------------------------------------
/// Concentric map of the square onto the unit disk (Shirley–Chiu). Density 1/π on area.
Vec2f sample_uniform_disk_concentric(Vec2f u);
Vec2f invert_uniform_disk_concentric(Vec2f p);

/// Uniform direction on the unit sphere; pdf 1/(4π) per steradian.
Vec3f sample_uniform_sphere(Vec2f u);
inline Float uniform_sphere_pdf() { return kInv4Pi; }
Vec2f invert_uniform_sphere(const Vec3f &w);

/// Uniform direction on the +z hemisphere; pdf 1/(2π).
Vec3f sample_uniform_hemisphere(Vec2f u);
inline Float uniform_hemisphere_pdf() { return kInv2Pi; }
Vec2f invert_uniform_hemisphere(const Vec3f &w);

/// Cosine-weighted direction on the +z hemisphere (Malley); pdf cosθ/π (0 below).
Vec3f sample_cosine_hemisphere(Vec2f u);
inline Float cosine_hemisphere_pdf(Float cos_theta) {
    return cos_theta > 0 ? cos_theta * kInvPi : 0.f;
}
Vec2f invert_cosine_hemisphere(const Vec3f &w);

/// Uniform direction in the cone of half-angle acos(cos_max) around +z;
/// pdf 1/(2π(1 − cos_max)).
Vec3f sample_uniform_cone(Vec2f u, Float cos_max);
Float uniform_cone_pdf(Float cos_max);

/// Uniform barycentrics (b0, b1) on a triangle (b2 = 1 − b0 − b1); pdf 1/area.
Vec2f sample_uniform_triangle(Vec2f u);

/// Power heuristic with β = 2 for nf samples of pdf f against ng samples of pdf g.
inline Float power_heuristic(int nf, Float f_pdf, int ng, Float g_pdf) {
    Float f = nf * f_pdf, g = ng * g_pdf;
    if (std::isinf(f * f)) return 1.f;
    if (f == 0 && g == 0) return 0.f;
    return (f * f) / (f * f + g * g);
}

// ---- tabulated distributions ----------------------------------------------------------
/// The arrays of one piecewise-constant distribution over n cells (Distribution1D's own, or
/// one row of Distribution2D's), not owned. The algorithms of both classes are its members,
/// so that a row of the 2D table samples exactly as a 1D table (core/util/src/distribution.cpp).
struct DistributionTable {
    const Float *func = nullptr;  // n weights
    const double *cdf = nullptr;  // n + 1 entries, cdf[0] = 0, cdf[n] = 1
    const int *guide = nullptr;   // n + 1 entries: the cell of u = j / n
    size_t n = 0;
    Float integral = 0;  // mean weight; 0 for an all-zero table (sampled uniformly)

    /// Fills cdf and guide (n + 1 entries each) for the n weights w and returns the
    /// integral. Throws Error naming the first negative or non-finite weight.
    static Float build(const Float *w, size_t n, double *cdf, int *guide);

    Float sample(Float u, Float *pdf, int *offset) const;
    int sample_discrete(Float u, Float *pmf, Float *u_remapped) const;
    Float pdf(Float x) const;
    Float pmf(int i) const;
    Float invert(Float x) const;
    /// The cell i with cdf[i] <= u < cdf[i + 1] for u in [0, 1), found between the guide
    /// entries around u.
    int find_cell(double u) const;
    size_t guide_slot(double u) const;
};

class Distribution1D {
  public:
    Distribution1D() = default;
    /// Weights per cell (>= 0, finite). Cell i covers [i/n, (i+1)/n).
    explicit Distribution1D(std::vector<Float> weights);

    size_t size() const { return m_func.size(); }
    /// ∫ f over [0,1) = mean of the weights.
    Float integral() const { return m_integral; }
    /// Cell weights as given.
    const std::vector<Float> &weights() const { return m_func; }

    /// Continuous sample in [0,1). Returns x; sets *pdf (density on [0,1)) and *offset
    /// (cell index) when non-null.
    Float sample(Float u, Float *pdf = nullptr, int *offset = nullptr) const {
        return table().sample(u, pdf, offset);
    }
    /// Discrete sample: a cell index with probability weight_i / Σ weights.
    int sample_discrete(Float u, Float *pmf = nullptr, Float *u_remapped = nullptr) const {
        return table().sample_discrete(u, pmf, u_remapped);
    }
    /// index[k] = sample_discrete(u[k], &pmf[k], &u_remapped[k]) for k < n, the same bits
    /// (in AVX2 lanes where simd::level() is AVX2).
    void sample_discrete(const Float *u, size_t n, int *index, Float *pmf, Float *u_remapped) const;
    /// Density at x in [0,1) (0 outside).
    Float pdf(Float x) const { return table().pdf(x); }
    Float pmf(int i) const { return table().pmf(i); }
    /// Inverse of sample(): the u that maps to x.
    Float invert(Float x) const { return table().invert(x); }

    DistributionTable table() const {
        return {m_func.data(), m_cdf.data(), m_guide.data(), m_func.size(), m_integral};
    }

  private:
    std::vector<Float> m_func;
    std::vector<double> m_cdf;
    std::vector<int> m_guide;
    Float m_integral = 0;
};

class Distribution2D {
  public:
    Distribution2D() = default;
    /// Row-major weights: w[v * nu + u], nu columns (u), nv rows (v).
    Distribution2D(const std::vector<Float> &weights, int nu, int nv);

    int width() const { return m_nu; }
    int height() const { return m_nv; }
    Float integral() const { return m_marginal.integral(); }

    /// Sample p in [0,1)² with density *pdf on [0,1)² (when non-null).
    Vec2f sample(Vec2f u, Float *pdf = nullptr) const;
    /// out[k] = sample(u[k], &pdf[k]) for k < n, the same bits: in AVX2 lanes where
    /// simd::level() is AVX2, else one at a time with the row searches of all samples
    /// staged with prefetches (rows: n entries of working space).
    void sample(const Vec2f *u, size_t n, Vec2f *out, Float *pdf, int *rows) const;
    Float pdf(Vec2f p) const;
    Vec2f invert(Vec2f p) const;

  private:
    DistributionTable row(int v) const;

    int m_nu = 0, m_nv = 0;
    // The conditionals, one row of each array per v: nu weights, nu + 1 CDF and guide
    // entries, and the row's integral.
    std::vector<Float> m_func;
    std::vector<double> m_cdf;
    std::vector<int> m_guide;
    std::vector<Float> m_row_integral;
    Distribution1D m_marginal;  // over rows
};

}  // namespace microsculpt
