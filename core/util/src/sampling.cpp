// core/util/src/sampling.cpp — the warps of util/sampling.h and the piecewise-constant
// distributions. Each warp has its density and, where the renderer needs it, its inverse;
// Distribution1D keeps its CDF in double precision and maps every sample into the cell it
// was drawn from (so pdf(sample(u)) is exactly the pdf reported by sample()), skips cells
// of zero width and never returns 1.0. Distribution2D is a marginal over rows times one
// conditional per row built from those pieces.
#include "util/sampling.h"

#include <algorithm>
#include <string>

#include "util/error.h"
#include "util/poly_fit.h"

namespace microsculpt {

namespace {

/// Clamps a float into [0, 1), the range every sample and every inverse lives in.
Float clamp_unit(Float x) { return std::clamp(x, Float(0), kOneMinusEpsilon); }

/// Cell index of x in [0,1) for n cells, clamped to [0, n−1].
int cell_of(Float x, size_t n) {
    double t = double(x) * double(n);
    int i = t <= 0 ? 0 : int(t);
    return std::min(i, int(n) - 1);
}

}  // namespace

// ---- warps ----------------------------------------------------------------------------
Vec2f sample_uniform_disk_concentric(Vec2f u) {
    Vec2f o = 2.f * u - Vec2f(1.f);
    if (o.x == 0 && o.y == 0) return Vec2f(0.f);
    // θ = π/4 · o.y/o.x in the first wedge pair, π/2 − π/4 · o.x/o.y in the second,
    // where (cos θ, sin θ) = (sin, cos) of π/4 · o.x/o.y: the polynomial of
    // util/poly_fit.h on |angle| ≤ π/4 either way (the batch form in lanes,
    // core/render/src/bsdf_batch.cpp, evaluates it identically).
    const bool first = std::abs(o.x) > std::abs(o.y);
    const Float r = first ? o.x : o.y;
    const Float angle = kPiOver4 * (first ? o.y / o.x : o.x / o.y);
    Float s, c;
    poly_fit::sincos_eighth(angle, &s, &c);
    return first ? Vec2f(r * c, r * s) : Vec2f(r * s, r * c);
}

Vec2f invert_uniform_disk_concentric(Vec2f p) {
    Float r = std::sqrt(p.x * p.x + p.y * p.y);
    if (r == 0) return Vec2f(0.5f);
    Vec2f o;
    if (std::abs(p.x) >= std::abs(p.y)) {
        // First wedge pair: o.x carries the radius, o.y/o.x = θ/(π/4), θ ∈ [−π/4, π/4].
        o.x = std::copysign(r, p.x);
        o.y = o.x * std::atan(p.y / p.x) / kPiOver4;
    } else {
        // Second wedge pair: o.y carries the radius, o.x/o.y = (π/2 − θ) / (π/4).
        o.y = std::copysign(r, p.y);
        o.x = o.y * std::atan(p.x / p.y) / kPiOver4;
    }
    return Vec2f(clamp_unit(0.5f * (o.x + 1.f)), clamp_unit(0.5f * (o.y + 1.f)));
}

Vec3f sample_uniform_sphere(Vec2f u) {
    Float z = 1.f - 2.f * u.x;
    Float r = safe_sqrt(1.f - z * z);
    Float phi = 2.f * kPi * u.y;
    return Vec3f(r * std::cos(phi), r * std::sin(phi), z);
}

/// Azimuth of w about +z as a fraction of a turn in [0, 1).
static Float azimuth_fraction(const Vec3f &w) {
    Float f = std::atan2(w.y, w.x) * kInv2Pi;
    if (f < 0) f += 1.f;
    return clamp_unit(f);
}

Vec2f invert_uniform_sphere(const Vec3f &w) {
    return Vec2f(clamp_unit(0.5f * (1.f - w.z)), azimuth_fraction(w));
}

Vec3f sample_uniform_hemisphere(Vec2f u) {
    Float z = u.x;
    Float r = safe_sqrt(1.f - z * z);
    Float phi = 2.f * kPi * u.y;
    return Vec3f(r * std::cos(phi), r * std::sin(phi), z);
}

Vec2f invert_uniform_hemisphere(const Vec3f &w) {
    return Vec2f(clamp_unit(w.z), azimuth_fraction(w));
}

Vec3f sample_cosine_hemisphere(Vec2f u) {
    Vec2f d = sample_uniform_disk_concentric(u);
    Float z = safe_sqrt(1.f - d.x * d.x - d.y * d.y);
    return Vec3f(d.x, d.y, z);
}

Vec2f invert_cosine_hemisphere(const Vec3f &w) {
    return invert_uniform_disk_concentric(Vec2f(w.x, w.y));
}

Vec3f sample_uniform_cone(Vec2f u, Float cos_max) {
    Float cos_theta = (1.f - u.x) + u.x * cos_max;
    Float sin_theta = safe_sqrt(1.f - cos_theta * cos_theta);
    Float phi = 2.f * kPi * u.y;
    return spherical_direction(sin_theta, cos_theta, phi);
}

Float uniform_cone_pdf(Float cos_max) { return 1.f / (2.f * kPi * (1.f - cos_max)); }

Vec2f sample_uniform_triangle(Vec2f u) {
    // Heitz 2019, "A low-distortion map between triangle and square": the square is
    // folded along its diagonal, so neighbouring u stay neighbours on the triangle.
    Float b0, b1;
    if (u.x < u.y) {
        b0 = 0.5f * u.x;
        b1 = u.y - b0;
    } else {
        b1 = 0.5f * u.y;
        b0 = u.x - b1;
    }
    return Vec2f(b0, b1);
}

// ---- Distribution1D -------------------------------------------------------------------
Distribution1D::Distribution1D(std::vector<Float> weights) : m_func(std::move(weights)) {
    MICROSCULPT_CHECK(!m_func.empty());
    const size_t n = m_func.size();
    m_cdf.assign(n + 1, 0.0);
    for (size_t i = 0; i < n; ++i) {
        if (!(std::isfinite(m_func[i]) && m_func[i] >= 0))
            throw Error("sampling distribution: weight " + std::to_string(i) +
                        " is not finite and non-negative");
        m_cdf[i + 1] = m_cdf[i] + double(m_func[i]) / double(n);
    }
    double total = m_cdf[n];
    m_integral = Float(total);
    if (total == 0 || m_integral == 0) {
        m_integral = 0;
        for (size_t i = 0; i <= n; ++i) m_cdf[i] = double(i) / double(n);
    } else {
        for (size_t i = 1; i < n; ++i) m_cdf[i] /= total;
    }
    m_cdf[n] = 1.0;
    // Guide table: m_guide[j] = the cell of u = j/n, so that a search for u only scans
    // the cells between m_guide[j] and m_guide[j + 1] (usually one or two).
    m_guide.resize(n + 1);
    for (size_t j = 0; j <= n; ++j) {
        double u = double(j) / double(n);
        m_guide[j] = int(std::upper_bound(m_cdf.begin(), m_cdf.end(), u) - m_cdf.begin()) - 1;
    }
}

size_t Distribution1D::guide_slot(double u) const {
    const size_t n = m_func.size();
    return std::min(size_t(u * double(n)), n - 1);
}

void Distribution1D::prefetch_guide(Float u) const {
    if (m_func.empty()) return;
    __builtin_prefetch(&m_guide[guide_slot(double(clamp_unit(u)))]);
}

void Distribution1D::prefetch_cells(Float u) const {
    if (m_func.empty()) return;
    const int first = std::max(m_guide[guide_slot(double(clamp_unit(u)))], 0);
    __builtin_prefetch(&m_cdf[size_t(first)]);
    __builtin_prefetch(&m_func[size_t(first)]);
}

int Distribution1D::find_cell(double u) const {
    // Index i with cdf[i] <= u < cdf[i+1] (so the cell has non-zero width) for u in [0,1):
    // the upper bound of u, searched only between the guide entries around u (the cell is
    // monotone in u, so it lies between the cells of j/n and (j+1)/n).
    const size_t n = m_func.size();
    const size_t j = guide_slot(u);
    auto first = m_cdf.begin() + std::max(m_guide[j], 0);
    auto last = m_cdf.begin() + std::min(size_t(m_guide[j + 1]) + 2, n + 1);
    int i = int(std::upper_bound(first, last, u) - m_cdf.begin()) - 1;
    return std::clamp(i, 0, int(n) - 1);
}

Float Distribution1D::sample(Float u, Float *pdf, int *offset) const {
    const size_t n = m_func.size();
    double uu = double(clamp_unit(u));
    int i = find_cell(uu);
    double width = m_cdf[i + 1] - m_cdf[i];
    double du = width > 0 ? (uu - m_cdf[i]) / width : 0.0;
    du = std::clamp(du, 0.0, 1.0);
    Float x = clamp_unit(Float((double(i) + du) / double(n)));
    // Rounding to float may push x across a cell border; pull it back into cell i so
    // that pdf(x) agrees with the pdf reported here.
    while (cell_of(x, n) > i) x = std::nextafter(x, Float(0));
    while (cell_of(x, n) < i) x = std::nextafter(x, Float(1));
    if (pdf) *pdf = m_integral > 0 ? m_func[i] / m_integral : Float(1);
    if (offset) *offset = i;
    return x;
}

int Distribution1D::sample_discrete(Float u, Float *pmf, Float *u_remapped) const {
    double uu = double(clamp_unit(u));
    int i = find_cell(uu);
    double width = m_cdf[i + 1] - m_cdf[i];
    if (pmf) *pmf = Float(width);
    if (u_remapped) {
        double du = width > 0 ? (uu - m_cdf[i]) / width : 0.0;
        *u_remapped = clamp_unit(Float(du));
    }
    return i;
}

Float Distribution1D::pdf(Float x) const {
    if (m_func.empty() || !(x >= 0 && x < 1)) return 0;
    if (m_integral == 0) return 1;
    return m_func[cell_of(x, m_func.size())] / m_integral;
}

Float Distribution1D::pmf(int i) const {
    if (i < 0 || size_t(i) >= m_func.size()) return 0;
    return Float(m_cdf[i + 1] - m_cdf[i]);
}

Float Distribution1D::invert(Float x) const {
    const size_t n = m_func.size();
    if (n == 0) return 0;
    Float xc = clamp_unit(x);
    int i = cell_of(xc, n);
    double frac = std::clamp(double(xc) * double(n) - double(i), 0.0, 1.0);
    return clamp_unit(Float(m_cdf[i] + frac * (m_cdf[i + 1] - m_cdf[i])));
}

// ---- Distribution2D -------------------------------------------------------------------
Distribution2D::Distribution2D(const std::vector<Float> &weights, int nu, int nv)
    : m_nu(nu), m_nv(nv) {
    MICROSCULPT_CHECK(nu > 0 && nv > 0);
    MICROSCULPT_CHECK(weights.size() == size_t(nu) * size_t(nv));
    m_conditional.reserve(nv);
    std::vector<Float> row_integrals(nv);
    for (int v = 0; v < nv; ++v) {
        auto first = weights.begin() + ptrdiff_t(v) * nu;
        m_conditional.emplace_back(std::vector<Float>(first, first + nu));
        row_integrals[v] = m_conditional.back().integral();
    }
    m_marginal = Distribution1D(std::move(row_integrals));
}

Vec2f Distribution2D::sample(Vec2f u, Float *pdf) const {
    Float pdf_v, pdf_u;
    int row;
    Float v = m_marginal.sample(u.y, &pdf_v, &row);
    Float x = m_conditional[row].sample(u.x, &pdf_u);
    if (pdf) *pdf = pdf_v * pdf_u;
    return Vec2f(x, v);
}

void Distribution2D::sample(const Vec2f *u, size_t n, Vec2f *out, Float *pdf, int *rows) const {
    // The steps of sample(u) in three passes: the marginal (small, cached) for every
    // sample, with a hint for its row's guide entry; the hints for the row's CDF and
    // weights; then the row samples, whose loads have had the other samples' work to
    // arrive in.
    for (size_t k = 0; k < n; ++k) {
        out[k].y = m_marginal.sample(u[k].y, &pdf[k], &rows[k]);
        m_conditional[size_t(rows[k])].prefetch_guide(u[k].x);
    }
    for (size_t k = 0; k < n; ++k) m_conditional[size_t(rows[k])].prefetch_cells(u[k].x);
    for (size_t k = 0; k < n; ++k) {
        Float pdf_u;
        out[k].x = m_conditional[size_t(rows[k])].sample(u[k].x, &pdf_u);
        pdf[k] = pdf[k] * pdf_u;
    }
}

Float Distribution2D::pdf(Vec2f p) const {
    if (m_nv == 0 || !(p.x >= 0 && p.x < 1 && p.y >= 0 && p.y < 1)) return 0;
    int row = cell_of(p.y, size_t(m_nv));
    return m_marginal.pdf(p.y) * m_conditional[row].pdf(p.x);
}

Vec2f Distribution2D::invert(Vec2f p) const {
    if (m_nv == 0) return Vec2f(0.f);
    int row = cell_of(clamp_unit(p.y), size_t(m_nv));
    return Vec2f(m_conditional[row].invert(p.x), m_marginal.invert(p.y));
}

}  // namespace microsculpt
