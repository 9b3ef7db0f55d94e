// core/edit/src/curve_solve.cpp — the curve profile and the band system's conjugate-gradient
// solve (edit/curve_solve.h). Matrix products run in parallel over disjoint nodes; every dot
// product sums fixed blocks of nodes, then the blocks in order, so no result depends on how
// many threads ran.
#include "edit/curve_solve.h"

#include <algorithm>
#include <cmath>
#include <memory>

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
/// Systems at most this large are solved directly by CG, without a coarser start.
constexpr size_t kCoarsestSize = 2048;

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

/// f(i) for every node, in parallel over fixed blocks (each i written once: the same bits for
/// any thread count).
template <typename F>
void for_each_node(size_t n, F &&f) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kBlock),
                      [&](const tbb::blocked_range<size_t> &r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) f(i);
                      });
}

/// Σ of node i's edge weights.
double edge_weight_sum(const CurveSystem &sys, size_t i) {
    if (sys.adj_weight.empty()) return double(sys.adj_start[i + 1] - sys.adj_start[i]);
    double w = 0;
    for (uint32_t k = sys.adj_start[i]; k < sys.adj_start[i + 1]; ++k) w += sys.adj_weight[k];
    return w;
}

/// out = A x (diag: the diagonal of A).
void multiply(const CurveSystem &sys, const std::vector<double> &diag, const std::vector<C> &x,
              std::vector<C> *out) {
    const bool weighted = !sys.adj_weight.empty();
    for_each_node(sys.size(), [&](size_t i) {
        C s = diag[i] * x[i];
        for (uint32_t k = sys.adj_start[i]; k < sys.adj_start[i + 1]; ++k)
            s -= weighted ? sys.adj_weight[k] * x[sys.adj[k]] : x[sys.adj[k]];
        (*out)[i] = s;
    });
}

/// The aggregation coarse system of `fine`: nodes are taken in order, and each node not yet
/// in an aggregate starts one with its neighbours not yet in one. With z constant on each
/// aggregate the fine objective is the coarse one: edges between aggregates weigh the fine
/// edges they stand for, and λ, λ·t and the boundary add up.
CurveSystem coarsen(const CurveSystem &fine, std::vector<uint32_t> *parent) {
    const size_t n = fine.size();
    constexpr uint32_t kNone = ~0u;
    parent->assign(n, kNone);
    uint32_t m = 0;
    for (size_t i = 0; i < n; ++i) {
        if ((*parent)[i] != kNone) continue;
        (*parent)[i] = m;
        for (uint32_t k = fine.adj_start[i]; k < fine.adj_start[i + 1]; ++k)
            if ((*parent)[fine.adj[k]] == kNone) (*parent)[fine.adj[k]] = m;
        ++m;
    }
    CurveSystem coarse;
    coarse.lambda.assign(m, 0.0);
    coarse.boundary.assign(m, 0.0);
    coarse.target.assign(m, C(0, 0));
    struct Link {
        uint32_t from, to;
        double weight;
    };
    std::vector<Link> links;
    for (size_t i = 0; i < n; ++i) {
        const uint32_t I = (*parent)[i];
        coarse.lambda[I] += fine.lambda[i];
        coarse.target[I] += fine.lambda[i] * fine.target[i];
        coarse.boundary[I] += fine.boundary[i];
        for (uint32_t k = fine.adj_start[i]; k < fine.adj_start[i + 1]; ++k) {
            const uint32_t J = (*parent)[fine.adj[k]];
            if (J != I) links.push_back({I, J, fine.adj_weight.empty() ? 1.0 : fine.adj_weight[k]});
        }
    }
    for (uint32_t I = 0; I < m; ++I)
        coarse.target[I] = coarse.lambda[I] > 0 ? coarse.target[I] / coarse.lambda[I] : C(1, 0);
    std::sort(links.begin(), links.end(), [](const Link &a, const Link &b) {
        return a.from != b.from ? a.from < b.from : a.to < b.to;
    });
    coarse.adj_start.assign(m + 1, 0);
    for (size_t k = 0; k < links.size(); ++k) {
        if (k > 0 && links[k].from == links[k - 1].from && links[k].to == links[k - 1].to) {
            coarse.adj_weight.back() += links[k].weight;
            continue;
        }
        coarse.adj.push_back(links[k].to);
        coarse.adj_weight.push_back(links[k].weight);
        ++coarse.adj_start[links[k].from + 1];
    }
    for (uint32_t I = 0; I < m; ++I) coarse.adj_start[I + 1] += coarse.adj_start[I];
    return coarse;
}

/// The aggregation hierarchy of a system and the V-cycle that preconditions its CG.
class Multigrid {
  public:
    explicit Multigrid(const CurveSystem &fine) {
        m_levels.push_back({&fine, {}, {}, {}});
        while (m_levels.back().sys->size() > kCoarsestSize && m_levels.size() < 24) {
            Level &l = m_levels.back();
            auto coarse = std::make_unique<CurveSystem>(coarsen(*l.sys, &l.parent));
            if (coarse->size() * 10 > l.sys->size() * 9) {  // no longer shrinking
                l.parent.clear();
                break;
            }
            m_owned.push_back(std::move(coarse));
            m_levels.push_back({m_owned.back().get(), {}, {}, {}});
        }
        for (Level &l : m_levels) {
            const size_t n = l.sys->size();
            l.diag.resize(n);
            for_each_node(n, [&](size_t i) {
                l.diag[i] = edge_weight_sum(*l.sys, i) + l.sys->boundary[i] + l.sys->lambda[i];
            });
            l.e.resize(n);
            l.r.resize(n);
            l.t.resize(n);
        }
    }
    const std::vector<double> &diagonal() const { return m_levels[0].diag; }
    int levels() const { return int(m_levels.size()); }

    /// out = M⁻¹ r: one V-cycle from zero, symmetric (the same weighted-Jacobi sweeps before
    /// and after the coarse correction), so CG keeps its guarantees.
    void apply(const std::vector<C> &r, std::vector<C> *out) {
        m_levels[0].r = r;
        vcycle(0);
        *out = m_levels[0].e;
    }

  private:
    struct Level {
        const CurveSystem *sys;
        std::vector<uint32_t> parent;  ///< to the next level (empty on the coarsest)
        std::vector<double> diag;
        std::vector<C> e, r, t;  ///< correction, right-hand side, scratch
    };

    /// e += ω D⁻¹ (r − A e), `sweeps` times.
    void smooth(Level &l, int sweeps) {
        const size_t n = l.sys->size();
        for (int k = 0; k < sweeps; ++k) {
            multiply(*l.sys, l.diag, l.e, &l.t);
            for_each_node(n, [&](size_t i) { l.e[i] += kOmega / l.diag[i] * (l.r[i] - l.t[i]); });
        }
    }

    void vcycle(size_t li) {
        Level &l = m_levels[li];
        const size_t n = l.sys->size();
        std::fill(l.e.begin(), l.e.end(), C(0, 0));
        if (l.parent.empty()) {
            smooth(l, kCoarsestSweeps);
            return;
        }
        smooth(l, kSweeps);
        multiply(*l.sys, l.diag, l.e, &l.t);
        Level &c = m_levels[li + 1];
        std::fill(c.r.begin(), c.r.end(), C(0, 0));
        for (size_t i = 0; i < n; ++i) c.r[l.parent[i]] += l.r[i] - l.t[i];
        vcycle(li + 1);
        for_each_node(n, [&](size_t i) { l.e[i] += c.e[l.parent[i]]; });
        smooth(l, kSweeps);
    }

    static constexpr double kOmega = 2.0 / 3.0;
    static constexpr int kSweeps = 1, kCoarsestSweeps = 40;
    std::vector<Level> m_levels;
    std::vector<std::unique_ptr<CurveSystem>> m_owned;
};

/// CG on A z = b from the start in *z, preconditioned by the aggregation V-cycle.
CurveSolveStats conjugate_gradients(const CurveSystem &sys, std::vector<C> *z_io,
                                    const CurveSolveOptions &options) {
    const size_t n = sys.size();
    std::vector<C> &z = *z_io;
    Multigrid mg(sys);
    const std::vector<double> &diag = mg.diagonal();
    CurveSolveStats stats;
    stats.levels = mg.levels();
    std::vector<C> b(n), r(n), p(n), q(n), y(n);
    for_each_node(n, [&](size_t i) { b[i] = sys.lambda[i] * sys.target[i] + sys.boundary[i]; });
    const double b_norm = std::sqrt(dot(b, b));
    multiply(sys, diag, z, &q);
    for_each_node(n, [&](size_t i) { r[i] = b[i] - q[i]; });
    mg.apply(r, &y);
    p = y;
    double ry = dot(r, y);
    double r_norm = std::sqrt(dot(r, r));
    const double goal = options.tolerance * (b_norm > 0 ? b_norm : 1.0);
    while (r_norm > goal && stats.iterations < options.max_iterations) {
        multiply(sys, diag, p, &q);
        const double pq = dot(p, q);
        if (!(pq > 0)) break;
        const double alpha = ry / pq;
        for_each_node(n, [&](size_t i) {
            z[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        });
        mg.apply(r, &y);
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

}  // namespace

CurveSolveStats solve_curve_system(const CurveSystem &sys, std::vector<C> *z_out,
                                   const CurveSolveOptions &options) {
    const size_t n = sys.size();
    std::vector<C> &z = *z_out;
    z.assign(n, C(1.0, 0.0));
    if (n == 0) {
        CurveSolveStats stats;
        stats.converged = true;
        return stats;
    }
    for (size_t i = 0; i < n; ++i) {
        if (sys.lambda[i] > 0)
            z[i] = sys.target[i] / std::max(std::abs(sys.target[i]), 1e-300);
        else if (!sys.start.empty())
            z[i] = sys.start[i];
    }
    return conjugate_gradients(sys, &z, options);
}

}  // namespace microsculpt
