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

/// Runs f(i) for every node in parallel over fixed blocks and returns Σ_i f(i), summed in
/// node order within each block and then block by block: the same bits for any thread count.
template <typename F>
double sum_over_nodes(size_t n, F &&f) {
    const size_t blocks = (n + kBlock - 1) / kBlock;
    std::vector<double> partial(blocks, 0.0);
    tbb::parallel_for(size_t(0), blocks, [&](size_t k) {
        double s = 0;
        const size_t end = std::min(n, (k + 1) * kBlock);
        for (size_t i = k * kBlock; i < end; ++i) s += f(i);
        partial[k] = s;
    });
    double s = 0;
    for (double p : partial) s += p;
    return s;
}

/// re(conj(a) b).
inline double real_dot(const C &a, const C &b) { return a.real() * b.real() + a.imag() * b.imag(); }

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

/// (A x)_i (diag: the diagonal of A).
inline C row_times(const CurveSystem &sys, const std::vector<double> &diag, const std::vector<C> &x,
                   size_t i) {
    C s = diag[i] * x[i];
    if (sys.adj_weight.empty()) {
        for (uint32_t k = sys.adj_start[i]; k < sys.adj_start[i + 1]; ++k) s -= x[sys.adj[k]];
    } else {
        for (uint32_t k = sys.adj_start[i]; k < sys.adj_start[i + 1]; ++k)
            s -= sys.adj_weight[k] * x[sys.adj[k]];
    }
    return s;
}

/// The aggregation coarse system of `fine`: nodes are taken in order, and each node not yet
/// in an aggregate starts one with its neighbours not yet in one. With z constant on each
/// aggregate the fine objective is the coarse one: edges between aggregates weigh the fine
/// edges they stand for, and λ, λ·t and the boundary add up. *children lists each
/// aggregate's nodes ascending (CSR in *child_start). The aggregation is serial (it depends
/// on the order); the coarse rows are built in parallel, each from its children in order.
CurveSystem coarsen(const CurveSystem &fine, std::vector<uint32_t> *parent,
                    std::vector<uint32_t> *child_start, std::vector<uint32_t> *children) {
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
    child_start->assign(size_t(m) + 1, 0);
    for (uint32_t I : *parent) ++(*child_start)[I + 1];
    for (size_t I = 0; I < m; ++I) (*child_start)[I + 1] += (*child_start)[I];
    children->resize(n);
    {
        std::vector<uint32_t> fill(child_start->begin(), child_start->end() - 1);
        for (size_t i = 0; i < n; ++i) (*children)[fill[(*parent)[i]]++] = uint32_t(i);
    }
    CurveSystem coarse;
    coarse.lambda.assign(m, 0.0);
    coarse.boundary.assign(m, 0.0);
    coarse.target.assign(m, C(0, 0));
    // Rows in blocks of aggregates; each block's links (to, weight) sorted by `to` with equal
    // ones summed, then the blocks joined in order.
    struct Link {
        uint32_t to;
        double weight;
    };
    const size_t blocks = (size_t(m) + kBlock - 1) / kBlock;
    std::vector<std::vector<uint32_t>> block_adj(blocks), block_count(blocks);
    std::vector<std::vector<double>> block_weight(blocks);
    tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
        std::vector<Link> links;
        const size_t end = std::min(size_t(m), (b + 1) * kBlock);
        for (size_t I = b * kBlock; I < end; ++I) {
            links.clear();
            double lambda = 0, boundary = 0;
            C target(0, 0);
            for (uint32_t c = (*child_start)[I]; c < (*child_start)[I + 1]; ++c) {
                const uint32_t i = (*children)[c];
                lambda += fine.lambda[i];
                target += fine.lambda[i] * fine.target[i];
                boundary += fine.boundary[i];
                for (uint32_t k = fine.adj_start[i]; k < fine.adj_start[i + 1]; ++k) {
                    const uint32_t J = (*parent)[fine.adj[k]];
                    if (J != I)
                        links.push_back({J, fine.adj_weight.empty() ? 1.0 : fine.adj_weight[k]});
                }
            }
            coarse.lambda[I] = lambda;
            coarse.boundary[I] = boundary;
            coarse.target[I] = lambda > 0 ? target / lambda : C(1, 0);
            std::stable_sort(links.begin(), links.end(),
                             [](const Link &a, const Link &b) { return a.to < b.to; });
            uint32_t count = 0;
            for (size_t k = 0; k < links.size(); ++k) {
                if (k > 0 && links[k].to == links[k - 1].to) {
                    block_weight[b].back() += links[k].weight;
                    continue;
                }
                block_adj[b].push_back(links[k].to);
                block_weight[b].push_back(links[k].weight);
                ++count;
            }
            block_count[b].push_back(count);
        }
    });
    coarse.adj_start.assign(1, 0);
    for (size_t b = 0; b < blocks; ++b) {
        coarse.adj.insert(coarse.adj.end(), block_adj[b].begin(), block_adj[b].end());
        coarse.adj_weight.insert(coarse.adj_weight.end(), block_weight[b].begin(),
                                 block_weight[b].end());
        for (uint32_t c : block_count[b]) coarse.adj_start.push_back(coarse.adj_start.back() + c);
    }
    return coarse;
}

/// The aggregation hierarchy of a system and the V-cycle that preconditions its CG.
class Multigrid {
  public:
    explicit Multigrid(const CurveSystem &fine) {
        m_levels.emplace_back();
        m_levels.back().sys = &fine;
        while (m_levels.back().sys->size() > kCoarsestSize && m_levels.size() < 24) {
            Level &l = m_levels.back();
            auto coarse = std::make_unique<CurveSystem>(
                coarsen(*l.sys, &l.parent, &l.child_start, &l.children));
            if (coarse->size() * 10 > l.sys->size() * 9) {  // no longer shrinking
                l.parent.clear();
                l.child_start.clear();
                l.children.clear();
                break;
            }
            m_owned.push_back(std::move(coarse));
            m_levels.emplace_back();
            m_levels.back().sys = m_owned.back().get();
        }
        for (size_t li = 0; li < m_levels.size(); ++li) {
            Level &l = m_levels[li];
            const size_t n = l.sys->size();
            l.diag.resize(n);
            for_each_node(n, [&](size_t i) {
                l.diag[i] = edge_weight_sum(*l.sys, i) + l.sys->boundary[i] + l.sys->lambda[i];
            });
            l.t.resize(n);
            if (li > 0) {
                l.e_own.resize(n);
                l.r_own.resize(n);
            }
        }
    }
    const std::vector<double> &diagonal() const { return m_levels[0].diag; }
    int levels() const { return int(m_levels.size()); }

    /// *out = M⁻¹ r: one V-cycle from zero, symmetric (the same weighted-Jacobi sweeps before
    /// and after the coarse correction), so CG keeps its guarantees. Returns re(r · M⁻¹ r).
    double apply(const std::vector<C> &r, std::vector<C> *out) { return vcycle(0, r, out); }

  private:
    struct Level {
        const CurveSystem *sys = nullptr;
        std::vector<uint32_t> parent;                 ///< to the next level (empty on the coarsest)
        std::vector<uint32_t> child_start, children;  ///< the next level's nodes' children
        std::vector<double> diag;
        std::vector<C> t;             ///< scratch
        std::vector<C> e_own, r_own;  ///< a coarse level's correction and right-hand side
    };

    /// e = smoothed from zero, then the coarse correction, then smoothed again. Returns
    /// re(r · e).
    double vcycle(size_t li, const std::vector<C> &r, std::vector<C> *e_out) {
        Level &l = m_levels[li];
        const size_t n = l.sys->size();
        std::vector<C> &e = *e_out;
        const std::vector<double> &d = l.diag;
        // The first sweep from e = 0 is e = ω D⁻¹ r.
        for_each_node(n, [&](size_t i) { e[i] = kOmega / d[i] * r[i]; });
        if (l.parent.empty()) {
            for (int k = 1; k < kCoarsestSweeps; ++k) sweep(l, r, &e);
            return sum_over_nodes(n, [&](size_t i) { return real_dot(r[i], e[i]); });
        }
        for (int k = 1; k < kSweeps; ++k) sweep(l, r, &e);
        for_each_node(n, [&](size_t i) { l.t[i] = r[i] - row_times(*l.sys, d, e, i); });
        Level &c = m_levels[li + 1];
        for_each_node(c.sys->size(), [&](size_t I) {
            C s(0, 0);
            for (uint32_t k = l.child_start[I]; k < l.child_start[I + 1]; ++k)
                s += l.t[l.children[k]];
            c.r_own[I] = s;
        });
        vcycle(li + 1, c.r_own, &c.e_own);
        for_each_node(n, [&](size_t i) { e[i] += kCoarseScale * c.e_own[l.parent[i]]; });
        for (int k = 1; k < kSweeps; ++k) sweep(l, r, &e);
        // The last sweep, with re(r · e) summed as it goes.
        for_each_node(n, [&](size_t i) { l.t[i] = r[i] - row_times(*l.sys, d, e, i); });
        return sum_over_nodes(n, [&](size_t i) {
            e[i] += kOmega / d[i] * l.t[i];
            return real_dot(r[i], e[i]);
        });
    }

    /// One weighted-Jacobi sweep: e += ω D⁻¹ (r − A e).
    void sweep(Level &l, const std::vector<C> &r, std::vector<C> *e_io) {
        std::vector<C> &e = *e_io;
        const size_t n = l.sys->size();
        for_each_node(n, [&](size_t i) { l.t[i] = r[i] - row_times(*l.sys, l.diag, e, i); });
        for_each_node(n, [&](size_t i) { e[i] += kOmega / l.diag[i] * l.t[i]; });
    }

    static constexpr double kOmega = 2.0 / 3.0;
    static constexpr int kSweeps = 1, kCoarsestSweeps = 40;
    /// The coarse correction is over-weighted: a piecewise-constant interpolation
    /// undershoots smooth errors, and 1.5 (a constant, so the V-cycle stays one symmetric
    /// operator) cut the demo's 3-curve run from 40 to 27 iterations (1.3: 28, 1.7: 29).
    static constexpr double kCoarseScale = 1.5;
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
    std::vector<C> r(n), p(n), q(n), y(n);
    const double b_norm = std::sqrt(sum_over_nodes(n, [&](size_t i) {
        const C b = sys.lambda[i] * sys.target[i] + sys.boundary[i];
        r[i] = b - row_times(sys, diag, z, i);
        return real_dot(b, b);
    }));
    double r_norm = std::sqrt(sum_over_nodes(n, [&](size_t i) { return real_dot(r[i], r[i]); }));
    const double goal = options.tolerance * (b_norm > 0 ? b_norm : 1.0);
    double ry = 0;
    if (r_norm > goal) {
        ry = mg.apply(r, &y);
        p = y;
    }
    while (r_norm > goal && stats.iterations < options.max_iterations) {
        const double pq = sum_over_nodes(n, [&](size_t i) {
            q[i] = row_times(sys, diag, p, i);
            return real_dot(p[i], q[i]);
        });
        if (!(pq > 0)) break;
        const double alpha = ry / pq;
        r_norm = std::sqrt(sum_over_nodes(n, [&](size_t i) {
            z[i] += alpha * p[i];
            r[i] -= alpha * q[i];
            return real_dot(r[i], r[i]);
        }));
        ++stats.iterations;
        if (r_norm <= goal) break;
        const double ry_next = mg.apply(r, &y);
        const double beta = ry_next / ry;
        ry = ry_next;
        for_each_node(n, [&](size_t i) { p[i] = y[i] + beta * p[i]; });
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
