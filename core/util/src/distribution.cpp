// core/util/src/distribution.cpp — the piecewise-constant distributions of util/sampling.h.
// DistributionTable keeps its CDF in double precision and maps every sample into the cell it
// was drawn from (so pdf(sample(u)) is exactly the pdf reported by sample()), skips cells of
// zero width and never returns 1.0 (a NaN u samples as u = 0). Distribution1D owns one table;
// Distribution2D owns a marginal over rows and the rows' conditionals in flat arrays, one table per
// row, so that its batch sample can run in AVX2 lanes (distribution_avx2.cpp) with the scalar bits.
#include <algorithm>
#include <string>

#include "distribution_lanes.h"
#include "util/error.h"
#include "util/sampling.h"
#include "util/simd.h"

namespace microsculpt {

namespace {

/// u clamped into [0, 1), a NaN as 0: the number a table search starts from.
double search_value(Float u) { return u == u ? double(clamp_unit(u)) : 0.0; }

/// Cell index of x in [0,1) for n cells, clamped to [0, n−1].
int cell_of(Float x, size_t n) {
    double t = double(x) * double(n);
    int i = t <= 0 ? 0 : int(t);
    return std::min(i, int(n) - 1);
}

}  // namespace

// ---- DistributionTable ----------------------------------------------------------------
Float DistributionTable::build(const Float *w, size_t n, double *cdf, int *guide) {
    cdf[0] = 0.0;
    for (size_t i = 0; i < n; ++i) {
        if (!(std::isfinite(w[i]) && w[i] >= 0))
            throw Error("sampling distribution: weight " + std::to_string(i) +
                        " is not finite and non-negative");
        cdf[i + 1] = cdf[i] + double(w[i]) / double(n);
    }
    const double total = cdf[n];
    Float integral = Float(total);
    if (total == 0 || integral == 0) {
        integral = 0;
        for (size_t i = 0; i <= n; ++i) cdf[i] = double(i) / double(n);
    } else {
        for (size_t i = 1; i < n; ++i) cdf[i] /= total;
    }
    cdf[n] = 1.0;
    // Guide table: guide[j] = the cell of u = j/n, so that a search for u only scans the
    // cells between guide[j] and guide[j + 1] (usually one or two).
    for (size_t j = 0; j <= n; ++j) {
        const double u = double(j) / double(n);
        guide[j] = int(std::upper_bound(cdf, cdf + n + 1, u) - cdf) - 1;
    }
    return integral;
}

size_t DistributionTable::guide_slot(double u) const {
    return std::min(size_t(u * double(n)), n - 1);
}

int DistributionTable::find_cell(double u) const {
    // The upper bound of u, searched only between the guide entries around u (the cell is
    // monotone in u, so it lies between the cells of j/n and (j+1)/n).
    const size_t j = guide_slot(u);
    const double *first = cdf + std::max(guide[j], 0);
    const double *last = cdf + std::min(size_t(guide[j + 1]) + 2, n + 1);
    const int i = int(std::upper_bound(first, last, u) - cdf) - 1;
    return std::clamp(i, 0, int(n) - 1);
}

Float DistributionTable::sample(Float u, Float *pdf, int *offset) const {
    const double uu = search_value(u);
    const int i = find_cell(uu);
    const double width = cdf[i + 1] - cdf[i];
    double du = width > 0 ? (uu - cdf[i]) / width : 0.0;
    du = std::clamp(du, 0.0, 1.0);
    Float x = clamp_unit(Float((double(i) + du) / double(n)));
    // Rounding to float may push x across a cell border; pull it back into cell i so
    // that pdf(x) agrees with the pdf reported here.
    while (cell_of(x, n) > i) x = std::nextafter(x, Float(0));
    while (cell_of(x, n) < i) x = std::nextafter(x, Float(1));
    if (pdf) *pdf = integral > 0 ? func[i] / integral : Float(1);
    if (offset) *offset = i;
    return x;
}

int DistributionTable::sample_discrete(Float u, Float *pmf, Float *u_remapped) const {
    const double uu = search_value(u);
    const int i = find_cell(uu);
    const double width = cdf[i + 1] - cdf[i];
    if (pmf) *pmf = Float(width);
    if (u_remapped) {
        const double du = width > 0 ? (uu - cdf[i]) / width : 0.0;
        *u_remapped = clamp_unit(Float(du));
    }
    return i;
}

Float DistributionTable::pdf(Float x) const {
    if (n == 0 || !(x >= 0 && x < 1)) return 0;
    if (integral == 0) return 1;
    return func[cell_of(x, n)] / integral;
}

Float DistributionTable::pmf(int i) const {
    if (i < 0 || size_t(i) >= n) return 0;
    return Float(cdf[i + 1] - cdf[i]);
}

Float DistributionTable::invert(Float x) const {
    if (n == 0) return 0;
    const Float xc = clamp_unit(x);
    const int i = cell_of(xc, n);
    const double frac = std::clamp(double(xc) * double(n) - double(i), 0.0, 1.0);
    return clamp_unit(Float(cdf[i] + frac * (cdf[i + 1] - cdf[i])));
}

// ---- Distribution1D -------------------------------------------------------------------
Distribution1D::Distribution1D(std::vector<Float> weights) : m_func(std::move(weights)) {
    MICROSCULPT_CHECK(!m_func.empty());
    const size_t n = m_func.size();
    m_cdf.resize(n + 1);
    m_guide.resize(n + 1);
    m_integral = DistributionTable::build(m_func.data(), n, m_cdf.data(), m_guide.data());
}

void Distribution1D::sample_discrete(const Float *u, size_t n, int *index, Float *pmf,
                                     Float *u_remapped) const {
    const DistributionTable t = table();
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (simd::level() == simd::Level::Avx2 && m_cdf.size() < (size_t(1) << 31)) {
        // The lanes leave a long scan (and the tail) to the scalar code.
        uint8_t redo[256];
        for (size_t k0 = 0; k0 < n; k0 += sizeof redo) {
            const size_t m = std::min(n - k0, sizeof redo);
            distribution_avx2::sample_discrete(t, u + k0, m, index + k0, pmf + k0, u_remapped + k0,
                                               redo);
            for (size_t j = 0; j < m; ++j)
                if (redo[j])
                    index[k0 + j] = t.sample_discrete(u[k0 + j], &pmf[k0 + j], &u_remapped[k0 + j]);
        }
        return;
    }
#endif
    for (size_t k = 0; k < n; ++k) index[k] = t.sample_discrete(u[k], &pmf[k], &u_remapped[k]);
}

// ---- Distribution2D -------------------------------------------------------------------
Distribution2D::Distribution2D(const std::vector<Float> &weights, int nu, int nv)
    : m_nu(nu), m_nv(nv), m_func(weights) {
    MICROSCULPT_CHECK(nu > 0 && nv > 0);
    MICROSCULPT_CHECK(weights.size() == size_t(nu) * size_t(nv));
    const size_t stride = size_t(nu) + 1;
    m_cdf.resize(stride * size_t(nv));
    m_guide.resize(stride * size_t(nv));
    m_row_integral.resize(size_t(nv));
    for (int v = 0; v < nv; ++v)
        m_row_integral[size_t(v)] = DistributionTable::build(
            m_func.data() + size_t(v) * size_t(nu), size_t(nu), m_cdf.data() + size_t(v) * stride,
            m_guide.data() + size_t(v) * stride);
    m_marginal = Distribution1D(m_row_integral);
}

DistributionTable Distribution2D::row(int v) const {
    const size_t stride = size_t(m_nu) + 1;
    return {m_func.data() + size_t(v) * size_t(m_nu), m_cdf.data() + size_t(v) * stride,
            m_guide.data() + size_t(v) * stride, size_t(m_nu), m_row_integral[size_t(v)]};
}

Vec2f Distribution2D::sample(Vec2f u, Float *pdf) const {
    Float pdf_v, pdf_u;
    int r;
    const Float v = m_marginal.sample(u.y, &pdf_v, &r);
    const Float x = row(r).sample(u.x, &pdf_u, nullptr);
    if (pdf) *pdf = pdf_v * pdf_u;
    return Vec2f(x, v);
}

void Distribution2D::sample(const Vec2f *u, size_t n, Vec2f *out, Float *pdf, int *rows) const {
#if defined(MICROSCULPT_AVX2_KERNELS)
    // The lanes index the flat arrays with 32-bit offsets.
    if (simd::level() == simd::Level::Avx2 && m_cdf.size() < (size_t(1) << 31)) {
        // The lanes leave the rare sample they cannot finish with the scalar bits (a cell
        // border crossed by the rounding to float, a long search) to sample(u).
        const DistributionTable m = m_marginal.table();
        const DistributionLanes t{m.func,       m.cdf,          m.guide,
                                  m.integral,   m_nv,           m_func.data(),
                                  m_cdf.data(), m_guide.data(), m_row_integral.data(),
                                  m_nu};
        uint8_t redo[256];
        for (size_t k0 = 0; k0 < n; k0 += sizeof redo) {
            const size_t m_count = std::min(n - k0, sizeof redo);
            distribution_avx2::sample(t, u + k0, m_count, out + k0, pdf + k0, rows + k0, redo);
            for (size_t k = 0; k < m_count; ++k)
                if (redo[k]) out[k0 + k] = sample(u[k0 + k], &pdf[k0 + k]);
        }
        return;
    }
#endif
    // The steps of sample(u) in three passes: the marginal (small, cached) for every
    // sample, with a hint for its row's guide entry; the hints for the row's CDF and
    // weights; then the row samples, whose loads have had the other samples' work to
    // arrive in.
    for (size_t k = 0; k < n; ++k) {
        out[k].y = m_marginal.sample(u[k].y, &pdf[k], &rows[k]);
        const DistributionTable r = row(rows[k]);
        __builtin_prefetch(&r.guide[r.guide_slot(search_value(u[k].x))]);
    }
    for (size_t k = 0; k < n; ++k) {
        const DistributionTable r = row(rows[k]);
        const int first = std::max(r.guide[r.guide_slot(search_value(u[k].x))], 0);
        __builtin_prefetch(&r.cdf[size_t(first)]);
        __builtin_prefetch(&r.func[size_t(first)]);
    }
    for (size_t k = 0; k < n; ++k) {
        Float pdf_u;
        out[k].x = row(rows[k]).sample(u[k].x, &pdf_u, nullptr);
        pdf[k] = pdf[k] * pdf_u;
    }
}

Float Distribution2D::pdf(Vec2f p) const {
    if (m_nv == 0 || !(p.x >= 0 && p.x < 1 && p.y >= 0 && p.y < 1)) return 0;
    const int r = cell_of(p.y, size_t(m_nv));
    return m_marginal.pdf(p.y) * row(r).pdf(p.x);
}

Vec2f Distribution2D::invert(Vec2f p) const {
    if (m_nv == 0) return Vec2f(0.f);
    const int r = cell_of(clamp_unit(p.y), size_t(m_nv));
    return Vec2f(row(r).invert(p.x), m_marginal.invert(p.y));
}

}  // namespace microsculpt
