// tests/stats/chi2.h — the chi² goodness-of-fit harness shared by every sampling test.
//
// Follows pbrt-v4's bsdfs_test.cpp and Mitsuba 3's chi2.py:
//  - Spherical domain: directions binned on a (cosθ ∈ [−1,1]) × (φ ∈ [0,2π)) grid with
//    φ at twice the resolution of θ (default 40 × 80 cells). Expected counts come from
//    integrating the pdf numerically over each cell (composite Simpson / sub-sampling,
//    `integration_res` points per axis per cell) times the sample count.
//  - Planar domain [0,1)²: same, binned on a res_u × res_v grid.
//  - Cells expecting fewer than 5 samples are pooled together.
//  - The p-value of the statistic (χ² with dof = pooled cells − 1) is compared against
//    the significance level after a Šidák correction over `test_count` tests:
//    α' = 1 − (1 − α)^(1/test_count).
//  - Also reports failure when a sample falls where the pdf integrates to 0, or when the
//    total integrated pdf differs from 1 by more than `integral_tolerance` (a pdf that
//    does not integrate to one is a bug even if the shape matches).
// On failure the observed and expected tables are written to `dump_path` (a text file,
// one row per θ or v bin) when it is non-empty.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "util/math.h"

namespace microsculpt::stats {

struct Chi2Options {
    int res_theta = 40;          ///< θ (or v) cells; φ (or u) gets 2× for spheres
    int res_u = 40, res_v = 40;  ///< planar grids
    int sample_count = 1000000;
    int integration_res = 6;  ///< pdf evaluations per axis per cell
    Float significance = 0.01f;
    int test_count = 1;  ///< for the Šidák correction
    Float min_expected = 5.f;
    Float integral_tolerance = 1e-2f;  ///< |∫pdf − 1|; negative disables the check
    std::string dump_path;
};

struct Chi2Result {
    bool passed = false;
    double statistic = 0, p_value = 0;
    int dof = 0;
    double pdf_integral = 0;
    std::string message;  ///< human-readable summary (why it failed)
};

/// `sample(i)` returns the i-th sampled unit direction, or nullopt for a failed sample
/// (failed samples are counted and must be accounted for by the pdf not integrating to 1).
/// `pdf(w)` is the solid-angle density.
Chi2Result chi2_sphere(const std::function<std::optional<Vec3f>(int)> &sample,
                       const std::function<double(const Vec3f &)> &pdf,
                       const Chi2Options &opts = {});

/// Same on [0,1)² with a density on the square.
Chi2Result chi2_square(const std::function<std::optional<Vec2f>(int)> &sample,
                       const std::function<double(const Vec2f &)> &pdf,
                       const Chi2Options &opts = {});

/// Upper tail probability Q(dof/2, x/2) of the χ² distribution.
double chi2_survival(double statistic, int dof);

}  // namespace microsculpt::stats
