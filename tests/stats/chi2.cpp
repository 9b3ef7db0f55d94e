// tests/stats/chi2.cpp — the chi² goodness-of-fit harness declared in chi2.h. It owns the
// binning of samples (sphere: cosθ × φ with φ at twice the resolution; square: u × v),
// the numerical integration of the pdf over every cell (midpoint sub-sampling with
// `integration_res`² points per cell, accumulated in double), the pooling of cells that
// expect fewer than `min_expected` samples, the χ² upper-tail probability through the
// regularized incomplete gamma function Q (power series below a + 1, Lentz continued
// fraction above), the Šidák-corrected decision, the zero-density and integral checks,
// and the observed / expected table dumps written on failure.
//
// Failed samples (nullopt) are part of the sampler's distribution: a sampler that fails
// with probability q must have a pdf that integrates to 1 − q. The integral check
// therefore compares ∫pdf with the observed success fraction (which is 1 when no sample
// failed), and expected counts are N · ∫cell pdf with N the total sample count.
// A sample in a cell whose integration points all saw pdf 0 is re-checked against the pdf
// at the sample itself: only pdf(sample) = 0 is a zero-density failure, so a density
// discontinuity that cuts a sliver off a cell does not fail the test spuriously.
#include "stats/chi2.h"

#include <cstdio>
#include <numeric>
#include <sstream>
#include <vector>

namespace microsculpt::stats {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;

/// Regularized lower incomplete gamma P(a, x) by its power series; converges fast for
/// x < a + 1.  P = x^a e^−x / Γ(a) · Σ_n x^n / (a (a+1) ... (a+n)).
double gamma_p_series(double a, double x) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 100000; ++n) {
        term *= x / (a + n);
        sum += term;
        if (std::abs(term) <= std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(a * std::log(x) - x - std::lgamma(a));
}

/// Regularized upper incomplete gamma Q(a, x) by its continued fraction
///   Q = x^a e^−x / Γ(a) · 1 / (x + 1 − a − 1(1 − a) / (x + 3 − a − 2(2 − a) / ...)),
/// evaluated with the modified Lentz method; converges fast for x ≥ a + 1.
double gamma_q_fraction(double a, double x) {
    const double tiny = 1e-300;
    double b = x + 1.0 - a;
    double c = 1.0 / tiny;
    double d = 1.0 / b;
    double h = d;
    for (int i = 1; i < 100000; ++i) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < tiny) d = tiny;
        c = b + an / c;
        if (std::abs(c) < tiny) c = tiny;
        d = 1.0 / d;
        double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) <= 1e-16) break;
    }
    return h * std::exp(a * std::log(x) - x - std::lgamma(a));
}

/// Regularized upper incomplete gamma function Q(a, x) = Γ(a, x) / Γ(a), a > 0.
double gamma_q(double a, double x) {
    if (x <= 0) return 1.0;
    if (x < a + 1.0) return std::clamp(1.0 - gamma_p_series(a, x), 0.0, 1.0);
    return std::clamp(gamma_q_fraction(a, x), 0.0, 1.0);
}

/// Observed and expected counts on a rows × cols grid plus what the sampling loop saw.
struct Tables {
    int rows = 0, cols = 0;
    std::vector<double> observed, expected;  // row-major
    long long sample_count = 0, failed = 0;
    long long bad_samples = 0;  // non-finite, non-unit or out-of-domain samples
    long long bad_pdf = 0;      // pdf evaluations that were negative or not finite
    long long zero_hits = 0;    // samples where the pdf itself is 0
    long long sliver_hits = 0;  // samples in cells integrating to 0 where the pdf is > 0
    std::string row_label, col_label;
};

void dump_tables(const Tables &t, const Chi2Result &r, const std::string &path) {
    std::FILE *f = std::fopen(path.c_str(), "w");
    if (!f) return;
    std::fprintf(f, "# chi2 test: %s\n", r.message.c_str());
    std::fprintf(f, "# rows: %d %s bins, columns: %d %s bins\n", t.rows, t.row_label.c_str(),
                 t.cols, t.col_label.c_str());
    const char *names[2] = {"observed", "expected"};
    const std::vector<double> *tables[2] = {&t.observed, &t.expected};
    for (int k = 0; k < 2; ++k) {
        std::fprintf(f, "# %s\n", names[k]);
        for (int i = 0; i < t.rows; ++i) {
            for (int j = 0; j < t.cols; ++j)
                std::fprintf(f, j ? " %.6g" : "%.6g", (*tables[k])[size_t(i) * t.cols + j]);
            std::fprintf(f, "\n");
        }
    }
    std::fclose(f);
}

/// Pools, computes the statistic and p-value, runs every check and builds the result.
Chi2Result evaluate(const Tables &t, const Chi2Options &opts) {
    Chi2Result r;
    const double n = double(t.sample_count);
    const size_t cells = t.observed.size();

    double integral = 0;
    for (double e : t.expected) integral += e;
    integral /= n;
    r.pdf_integral = integral;

    // Pool every cell expecting fewer than min_expected samples into one cell; if that
    // pool is still too small, keep adding the next-smallest cells until it is not.
    // Cells integrating to 0 land in the pool too: a sample there was checked against
    // the pdf at its own position when it was binned (see bin_sample).
    std::vector<size_t> order(cells);
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return t.expected[a] < t.expected[b]; });
    double pool_obs = 0, pool_exp = 0, stat = 0;
    int used_cells = 0;
    for (size_t idx : order) {
        double o = t.observed[idx], e = t.expected[idx];
        if (e < opts.min_expected || (pool_exp > 0 && pool_exp < opts.min_expected)) {
            pool_obs += o;
            pool_exp += e;
        } else {
            stat += sqr(o - e) / e;
            ++used_cells;
        }
    }
    if (pool_exp > 0) {
        stat += sqr(pool_obs - pool_exp) / pool_exp;
        ++used_cells;
    }
    r.statistic = stat;
    r.dof = used_cells - 1;
    r.p_value = chi2_survival(stat, r.dof);

    const double alpha = opts.significance;
    const int tests = std::max(1, opts.test_count);
    const double alpha_corrected = -std::expm1(std::log1p(-alpha) / tests);

    std::ostringstream msg;
    msg.precision(6);
    msg << "chi2 = " << stat << ", dof = " << r.dof << ", p = " << r.p_value << " (threshold "
        << alpha_corrected << " = Sidak(" << alpha << ", " << tests
        << ")), pdf integral = " << integral << ", failed samples = " << t.failed << "/"
        << t.sample_count;

    bool ok = true;
    std::ostringstream why;
    if (t.bad_samples > 0) {
        ok = false;
        why << "; " << t.bad_samples << " samples were non-finite, not unit or outside the "
            << "domain";
    }
    if (t.bad_pdf > 0) {
        ok = false;
        why << "; the pdf was negative or not finite at " << t.bad_pdf << " points";
    }
    if (t.zero_hits > 0) {
        ok = false;
        why << "; " << t.zero_hits << " samples fell where the pdf is 0";
    }
    if (t.sliver_hits > 0)
        msg << ", " << t.sliver_hits << " samples in cells whose integration points all "
            << "had pdf 0 (pdf > 0 at the samples; raise integration_res if many)";
    const double success = 1.0 - double(t.failed) / n;
    if (opts.integral_tolerance >= 0 &&
        !(std::abs(integral - success) <= opts.integral_tolerance)) {
        ok = false;
        why << "; the pdf integrates to " << integral << " but " << success
            << " of the samples succeeded (tolerance " << opts.integral_tolerance << ")";
    }
    if (r.dof < 1) {
        ok = false;
        why << "; fewer than 2 cells after pooling: refine the grid";
    }
    if (!(r.p_value >= alpha_corrected)) {
        ok = false;
        why << "; p-value below the threshold: the samples do not follow the pdf";
    }
    r.passed = ok;
    r.message = msg.str() + why.str();
    if (!ok && !opts.dump_path.empty()) dump_tables(t, r, opts.dump_path);
    return r;
}

/// Counts a sample in `cell`. A cell whose integration points all saw pdf 0 can still
/// hold a sliver of positive density (a discontinuity crossing the cell); the pdf at the
/// sample itself decides whether the sample fell where the density is really 0.
template <typename PdfAtSample>
void bin_sample(Tables &t, size_t cell, const PdfAtSample &pdf_at_sample) {
    t.observed[cell] += 1.0;
    if (t.expected[cell] > 0) return;
    double p = pdf_at_sample();
    if (p > 0 && std::isfinite(p))
        ++t.sliver_hits;
    else
        ++t.zero_hits;
}

bool options_valid(const Chi2Options &opts, int rows, int cols, Chi2Result *r) {
    if (rows < 1 || cols < 1 || opts.sample_count < 1 || opts.integration_res < 1) {
        r->passed = false;
        r->message =
            "invalid chi2 options (resolutions, sample_count and integration_res "
            "must be positive)";
        return false;
    }
    return true;
}

}  // namespace

double chi2_survival(double statistic, int dof) {
    if (!(statistic > 0)) return 1.0;
    if (dof < 1) return 0.0;  // χ²₀ is a point mass at 0
    return gamma_q(0.5 * dof, 0.5 * statistic);
}

Chi2Result chi2_sphere(const std::function<std::optional<Vec3f>(int)> &sample,
                       const std::function<double(const Vec3f &)> &pdf, const Chi2Options &opts) {
    Tables t;
    t.rows = opts.res_theta;
    t.cols = 2 * opts.res_theta;
    t.row_label = "cos(theta) in [-1,1]";
    t.col_label = "phi in [0,2pi)";
    Chi2Result invalid;
    if (!options_valid(opts, t.rows, t.cols, &invalid)) return invalid;
    const int rows = t.rows, cols = t.cols;
    t.observed.assign(size_t(rows) * cols, 0.0);
    t.expected.assign(size_t(rows) * cols, 0.0);
    t.sample_count = opts.sample_count;

    // Integrate the pdf over each cell: dω = dcosθ dφ, midpoint rule with ires² points.
    const int ires = opts.integration_res;
    const double dz = 2.0 / rows, dphi = kTwoPi / cols;
    std::vector<double> cos_phi(size_t(cols) * ires), sin_phi(size_t(cols) * ires);
    for (int c = 0; c < cols * ires; ++c) {
        double phi = (c + 0.5) * dphi / ires;
        cos_phi[c] = std::cos(phi);
        sin_phi[c] = std::sin(phi);
    }
    const double weight = dz * dphi / (double(ires) * ires) * double(opts.sample_count);
    for (int row = 0; row < rows; ++row) {
        double *expected_row = &t.expected[size_t(row) * cols];
        for (int k = 0; k < ires; ++k) {
            double z = -1.0 + (row + (k + 0.5) / ires) * dz;
            double sin_theta = std::sqrt(std::max(0.0, 1.0 - z * z));
            for (int c = 0; c < cols * ires; ++c) {
                Vec3f w(Float(sin_theta * cos_phi[c]), Float(sin_theta * sin_phi[c]), Float(z));
                double p = pdf(w);
                if (!std::isfinite(p) || p < 0) {
                    ++t.bad_pdf;
                    continue;
                }
                expected_row[c / ires] += p;
            }
        }
        for (int col = 0; col < cols; ++col) expected_row[col] *= weight;
    }

    // Bin the samples.
    for (int i = 0; i < opts.sample_count; ++i) {
        std::optional<Vec3f> s = sample(i);
        if (!s) {
            ++t.failed;
            continue;
        }
        double x = s->x, y = s->y, z = s->z;
        double len = std::sqrt(x * x + y * y + z * z);
        if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-3) {
            ++t.bad_samples;
            continue;
        }
        x /= len;
        y /= len;
        z = std::clamp(z / len, -1.0, 1.0);
        int row = std::clamp(int((z + 1.0) * 0.5 * rows), 0, rows - 1);
        double phi = std::atan2(y, x);
        if (phi < 0) phi += kTwoPi;
        int col = std::clamp(int(phi / kTwoPi * cols), 0, cols - 1);
        bin_sample(t, size_t(row) * cols + col, [&] { return pdf(*s); });
    }
    return evaluate(t, opts);
}

Chi2Result chi2_square(const std::function<std::optional<Vec2f>(int)> &sample,
                       const std::function<double(const Vec2f &)> &pdf, const Chi2Options &opts) {
    Tables t;
    t.rows = opts.res_v;
    t.cols = opts.res_u;
    t.row_label = "v in [0,1)";
    t.col_label = "u in [0,1)";
    Chi2Result invalid;
    if (!options_valid(opts, t.rows, t.cols, &invalid)) return invalid;
    const int rows = t.rows, cols = t.cols;
    t.observed.assign(size_t(rows) * cols, 0.0);
    t.expected.assign(size_t(rows) * cols, 0.0);
    t.sample_count = opts.sample_count;

    const int ires = opts.integration_res;
    const double du = 1.0 / cols, dv = 1.0 / rows;
    const double weight = du * dv / (double(ires) * ires) * double(opts.sample_count);
    for (int row = 0; row < rows; ++row) {
        double *expected_row = &t.expected[size_t(row) * cols];
        for (int k = 0; k < ires; ++k) {
            double v = (row + (k + 0.5) / ires) * dv;
            for (int c = 0; c < cols * ires; ++c) {
                double u = (c + 0.5) * du / ires;
                double p = pdf(Vec2f(Float(u), Float(v)));
                if (!std::isfinite(p) || p < 0) {
                    ++t.bad_pdf;
                    continue;
                }
                expected_row[c / ires] += p;
            }
        }
        for (int col = 0; col < cols; ++col) expected_row[col] *= weight;
    }

    for (int i = 0; i < opts.sample_count; ++i) {
        std::optional<Vec2f> s = sample(i);
        if (!s) {
            ++t.failed;
            continue;
        }
        double u = s->x, v = s->y;
        if (!(u >= 0 && u < 1 && v >= 0 && v < 1)) {
            ++t.bad_samples;
            continue;
        }
        int col = std::min(int(u * cols), cols - 1);
        int row = std::min(int(v * rows), rows - 1);
        bin_sample(t, size_t(row) * cols + col, [&] { return pdf(*s); });
    }
    return evaluate(t, opts);
}

}  // namespace microsculpt::stats
