// core/edit/src/curve_solve.cpp — the curve profile and the band system's conjugate-gradient
// solve (edit/curve_solve.h). Matrix products run in parallel over disjoint nodes; every dot
// product sums fixed blocks of nodes, then the blocks in order, so no result depends on how
// many threads ran.
#include "edit/curve_solve.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace microsculpt {

Float curve_half_angle(Float alpha_u, Float alpha_t, Float cos_theta_h) {
    const double au = std::max(double(alpha_u), 1e-4), at = std::max(double(alpha_t), au);
    const double c2 = std::clamp(double(cos_theta_h) * cos_theta_h, 0.0, 1.0), s2 = 1.0 - c2;
    const double a = s2 * (1.0 / (au * au) - 1.0 / (at * at));
    const double b = s2 / (at * at) + c2;
    if (!(a > 0)) return Float(kPi / 2);
    const double sin2 = (std::sqrt(2.0) - 1.0) * b / a;
    if (!(sin2 < 1.0)) return Float(kPi / 2);
    return Float(std::asin(std::sqrt(sin2)));
}

Float curve_target_angle(Float x, Float half_angle) {
    const double ax = std::abs(double(x)), h = double(half_angle), quarter = kPi / 2;
    double g;
    if (ax <= 1.0) {
        g = h * ax;
    } else if (h * kCurveSaturation >= quarter) {
        g = std::min(h * ax, quarter);
    } else if (ax < kCurveSaturation) {
        // C¹ at |x| = 1 (the added term's slope is 0 there) and 90° at the saturation.
        const double c = (quarter - kCurveSaturation * h) /
                         ((kCurveSaturation - 1.0) * (kCurveSaturation - 1.0));
        g = h * ax + c * (ax - 1.0) * (ax - 1.0);
    } else {
        g = quarter;
    }
    return Float(x < 0 ? -g : g);
}

namespace {

using C = std::complex<double>;
constexpr size_t kBlock = 4096;

/// Σ_i re(conj(a_i) b_i) over fixed blocks, summed in block order.
double dot(const std::vector<C> &a, const std::vector<C> &b) {
    const size_t n = a.size(), blocks = (n + kBlock - 1) / kBlock;
    std::vector<double> partial(blocks, 0.0);
    tbb::parallel_for(size_t(0), blocks, [&](size_t k) {
        double s = 0;
        const size_t end = std::min(n, (k + 1) * kBlock);
        for (size_t i = k * kBlock; i < end; ++i)
            s += a[i].real() * b[i].real() + a[i].imag() * b[i].imag();
        partial[k] = s;
    });
    double s = 0;
    for (double p : partial) s += p;
    return s;
}

double diagonal(const CurveSystem &sys, size_t i) {
    return double(sys.adj_start[i + 1] - sys.adj_start[i]) + sys.boundary[i] + sys.lambda[i];
}

/// out = A x.
void multiply(const CurveSystem &sys, const std::vector<C> &x, std::vector<C> *out) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, sys.size(), kBlock),
                      [&](const tbb::blocked_range<size_t> &r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                              C s = diagonal(sys, i) * x[i];
                              for (uint32_t k = sys.adj_start[i]; k < sys.adj_start[i + 1]; ++k)
                                  s -= x[sys.adj[k]];
                              (*out)[i] = s;
                          }
                      });
}

/// f(i) for every node, in parallel over fixed blocks (each i written once: the same bits for
/// any thread count).
template <typename F>
void for_each_node(size_t n, F &&f) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kBlock),
                      [&](const tbb::blocked_range<size_t> &r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) f(i);
                      });
}

}  // namespace

CurveSolveStats solve_curve_system(const CurveSystem &sys, std::vector<C> *z_out,
                                   const CurveSolveOptions &options) {
    const size_t n = sys.size();
    CurveSolveStats stats;
    std::vector<C> &z = *z_out;
    z.assign(n, C(1.0, 0.0));
    if (n == 0) {
        stats.converged = true;
        return stats;
    }
    std::vector<C> b(n), r(n), p(n), q(n), y(n);
    std::vector<double> inv_diag(n);
    for (size_t i = 0; i < n; ++i) {
        b[i] = sys.lambda[i] * sys.target[i] + sys.boundary[i];
        inv_diag[i] = 1.0 / diagonal(sys, i);
        if (sys.lambda[i] > 0) z[i] = sys.target[i] / std::max(std::abs(sys.target[i]), 1e-300);
    }
    const double b_norm = std::sqrt(dot(b, b));
    multiply(sys, z, &q);
    for (size_t i = 0; i < n; ++i) r[i] = b[i] - q[i];
    auto precondition = [&](const std::vector<C> &in, std::vector<C> *out) {
        for_each_node(n, [&](size_t i) { (*out)[i] = inv_diag[i] * in[i]; });
    };
    precondition(r, &y);
    p = y;
    double ry = dot(r, y);
    double r_norm = std::sqrt(dot(r, r));
    const double goal = options.tolerance * (b_norm > 0 ? b_norm : 1.0);
    while (r_norm > goal && stats.iterations < options.max_iterations) {
        multiply(sys, p, &q);
        const double pq = dot(p, q);
        if (!(pq > 0)) break;
        const double alpha = ry / pq;
        for_each_node(n, [&](size_t i) {
            z[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        });
        precondition(r, &y);
        const double ry_next = dot(r, y);
        const double beta = ry_next / ry;
        ry = ry_next;
        for_each_node(n, [&](size_t i) { p[i] = y[i] + beta * p[i]; });
        r_norm = std::sqrt(dot(r, r));
        ++stats.iterations;
    }
    stats.relative_residual = b_norm > 0 ? r_norm / b_norm : r_norm;
    stats.converged = r_norm <= goal;
    return stats;
}

}  // namespace microsculpt
