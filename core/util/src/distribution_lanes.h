// core/util/src/distribution_lanes.h — the AVX2 lanes of the tables' batch samples
// (distribution_avx2.cpp): what Distribution2D hands them (the arrays of the marginal and of
// the conditionals, one row per v, laid out as util/sampling.h's Distribution2D keeps them,
// as plain pointers), and Distribution1D's discrete batch.
#pragma once

#include <cstddef>
#include <cstdint>

#include "util/math.h"
#include "util/sampling.h"

namespace microsculpt {

struct DistributionLanes {
    const Float *marginal_func;  // nv weights
    const double *marginal_cdf;  // nv + 1
    const int *marginal_guide;   // nv + 1
    Float marginal_integral;
    int nv;
    const Float *func;          // nv rows of nu weights
    const double *cdf;          // nv rows of nu + 1
    const int *guide;           // nv rows of nu + 1
    const Float *row_integral;  // nv
    int nu;
};

namespace distribution_avx2 {
/// Distribution2D::sample(u[k], &pdf[k]) for k < n (n <= 256) in groups of 4 lanes, the
/// same bits, except where redo[k] is set: there the caller runs the scalar sample.
/// rows: n entries of working space.
void sample(const DistributionLanes &t, const Vec2f *u, size_t n, Vec2f *out, Float *pdf, int *rows,
            uint8_t *redo);
/// t.sample_discrete(u[k], &pmf[k], &u_remapped[k]) into index[k] for k < n in groups of 4
/// lanes, the same bits, except where redo[k] is set (a long scan, or the tail of fewer
/// than 4): there the caller runs the scalar sample.
void sample_discrete(const DistributionTable &t, const Float *u, size_t n, int *index, Float *pmf,
                     Float *u_remapped, uint8_t *redo);
}  // namespace distribution_avx2

}  // namespace microsculpt
