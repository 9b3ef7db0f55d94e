// tests/core/test_curve_solve.cpp — the curve solver's linear system (edit/curve_solve.h)
// against an exact answer: on a chain graph the system is tridiagonal, solved here directly
// by the Thomas algorithm (no code shared with the solver). The chain is long enough for the
// aggregation hierarchy to be used; the result must not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include <tbb/task_arena.h>

#include "edit/curve_solve.h"

namespace microsculpt {
namespace {

using C = std::complex<double>;

struct Chain {
    CurveSystem sys;
    std::vector<C> exact;
};

/// n nodes in a line, both ends next to a held neighbour; targets on two stretches.
Chain make_chain(size_t n) {
    Chain c;
    CurveSystem &s = c.sys;
    s.adj_start.assign(1, 0);
    s.lambda.assign(n, 0.0);
    s.boundary.assign(n, 0.0);
    s.target.assign(n, C(1, 0));
    s.boundary[0] = s.boundary[n - 1] = 1;
    for (size_t i = 0; i < n; ++i) {
        if (i > 0) s.adj.push_back(uint32_t(i - 1));
        if (i + 1 < n) s.adj.push_back(uint32_t(i + 1));
        s.adj_start.push_back(uint32_t(s.adj.size()));
        const bool first = i >= n / 5 && i < n / 5 + 40,
                   second = i >= 3 * n / 5 && i < 3 * n / 5 + 25;
        if (first || second) {
            s.lambda[i] = first ? 100.0 : 30.0;
            s.target[i] = std::polar(1.0, 0.02 * double(i % 97) + (first ? 2.0 : -1.0));
        }
    }
    // Thomas algorithm on a_i z_{i−1} + b_i z_i + c_i z_{i+1} = d_i.
    std::vector<C> cp(n), dp(n);
    for (size_t i = 0; i < n; ++i) {
        const double deg = double((i > 0) + (i + 1 < n)) + s.boundary[i];
        const double b = deg + s.lambda[i], a = i > 0 ? -1.0 : 0.0, cc = i + 1 < n ? -1.0 : 0.0;
        const C d = s.lambda[i] * s.target[i] + s.boundary[i];
        const C m = i > 0 ? b - a * cp[i - 1] : C(b);
        cp[i] = cc / m;
        dp[i] = (d - (i > 0 ? a * dp[i - 1] : C(0))) / m;
    }
    c.exact.resize(n);
    c.exact[n - 1] = dp[n - 1];
    for (size_t i = n - 1; i-- > 0;) c.exact[i] = dp[i] - cp[i] * c.exact[i + 1];
    return c;
}

double max_error(const std::vector<C> &a, const std::vector<C> &b) {
    double e = 0;
    for (size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
    return e;
}

TEST(CurveSolve, ChainMatchesTheTridiagonalSolution) {
    for (size_t n : {500u, 6000u}) {
        Chain c = make_chain(n);
        std::vector<C> z;
        CurveSolveOptions tight;
        tight.tolerance = 1e-11;
        CurveSolveStats st = solve_curve_system(c.sys, &z, tight);
        const double e_tight = max_error(z, c.exact);
        CurveSolveStats sd = solve_curve_system(c.sys, &z);
        const double e_default = max_error(z, c.exact);
        std::printf(
            "[ curve solve ] chain of %zu: %d levels; tolerance 1e-11: %d iterations, max "
            "error %.2e; default: %d iterations, max error %.2e\n",
            n, st.levels, st.iterations, e_tight, sd.iterations, e_default);
        EXPECT_TRUE(st.converged);
        EXPECT_LT(e_tight, 1e-7);
        // The default tolerance (1e-6 of the right-hand side) on this worst case, a 1-D graph
        // whose condition grows with n²: |Δz| < 0.03 is a line turned by under 0.9°.
        EXPECT_LT(e_default, 0.03);
        if (n > 2048) EXPECT_GT(st.levels, 1);
    }
}

TEST(CurveSolve, SameBitsWithOneAndTwoThreads) {
    Chain c = make_chain(9000);
    std::vector<C> z1, z2;
    tbb::task_arena(1).execute([&] { solve_curve_system(c.sys, &z1); });
    tbb::task_arena(2).execute([&] { solve_curve_system(c.sys, &z2); });
    ASSERT_EQ(z1.size(), z2.size());
    for (size_t i = 0; i < z1.size(); ++i) {
        EXPECT_EQ(z1[i].real(), z2[i].real()) << i;
        EXPECT_EQ(z1[i].imag(), z2[i].imag()) << i;
    }
}

}  // namespace
}  // namespace microsculpt
