// edit/curve_solve.h — the highlight-curve solver (DESIGN §5 `curve`; Raymond et al. 2014,
// "Optimizing BRDF orientations for the manipulation of anisotropic highlights"): the
// across-curve rotation profile that gives a highlight of a chosen half width, and the
// least-squares line-field system the brush engine (curve_run.cpp) fills and solves.
//
// Profile. At a surface point with half vector h at angle θ_h from the normal, a groove
// turned by φ from the ideal u* = n × h puts h at (−sin φ sin θ_h, cos φ sin θ_h, cos θ_h) in
// the shading frame, so GGX's D falls as 1 / (B + A sin²φ)² with
//   A = sin²θ_h (1/α_u² − 1/α_t²),  B = sin²θ_h / α_t² + cos²θ_h
// (α_u along the groove, α_t across it, DESIGN §3). Half the peak is reached at
//   sin²φ_½ = (√2 − 1) B / A
// (φ_½ = 90° when the lobe is too round to halve: the width cannot be narrower than the
// roughness allows). Across the curve, at signed screen distance d from it and x = d / width,
// the target rotation is odd in x (opposite on the two sides, so the field is smooth across
// the curve): g(x) = φ_½ · x for |x| ≤ 1 (the highlight is at half maximum at ±width), then
// C¹ to 90° at |x| = 3 and 90° beyond (the highlight is put out before the field blends
// back, so the way back to the field as it is never passes through u* again).
//
// System. The unknowns are the field samples of the bands (welded vertices or texels), each
// a complex number z_i = e^{2iψ_i}: the doubled rotation from the sample's field as it is
// (z = 1: unchanged; the doubled angle makes u and −u the same, DESIGN §3). The objective is
//   Σ_edges |z_i − z_j|² + Σ_i boundary_i |z_i − 1|² + Σ_i λ_i |z_i − t_i|²
// — the correction as smooth as possible over the band graph (vertex 1-rings, texel
// 4-neighbours of one chart), neighbours outside the bands fixed at z = 1 (nothing changes
// there), and the curves' targets t_i with weights λ_i (several strokes on one sample add
// up: least squares where bands overlap). Its minimum solves the SPD system
//   (deg_i + λ_i) z_i − Σ_j z_j = λ_i t_i + boundary_i    (deg_i counts boundary neighbours)
// by conjugate gradients on the real and imaginary parts at once, in double precision,
// until the residual norm is below `tolerance` × the right-hand side's (or
// `max_iterations`), from z = t_i where constrained and `start` (or 1) elsewhere (the engine
// starts each unconstrained sample from its strip edge's target blended toward 1 across the
// band). The preconditioner is one aggregation V-cycle: nodes taken in order each gather
// their neighbours not yet gathered, and with z constant per aggregate the objective keeps
// its form (edge weights = the fine edges between two aggregates; λ and boundary summed:
// the Galerkin coarse matrix), level after level down to ≤ 2048 unknowns; one weighted-
// Jacobi sweep (ω = 2/3) before and after each coarse correction, which is added with weight
// 1.5, and 40 sweeps on the coarsest level. It is the same linear symmetric operator at every
// iteration, so CG keeps its guarantees, and the iteration count no longer grows with the
// band's width in samples (a dense texture band of 248k texels: 22 iterations instead of 399
// with Jacobi alone). The new
// direction of a sample is its old one turned by arg(z_i) / 2. Reductions sum fixed blocks in
// order, so the result is the same bits for any thread count.
#pragma once

#include <complex>
#include <cstdint>
#include <vector>

#include "util/math.h"

namespace microsculpt {

/// The rotation from u* at which the specular lobe's D falls to half its peak (radians, in
/// (0, π/2]); alpha_u along the groove, alpha_t across it, cos_theta_h = n · h.
Float curve_half_angle(Float alpha_u, Float alpha_t, Float cos_theta_h);
/// The across-curve target rotation g(x) (radians, odd in x) for x = signed distance / width.
Float curve_target_angle(Float x, Float half_angle);
/// |x| beyond which g(x) is 90° (3).
constexpr Float kCurveSaturation = 3.f;

/// The band graph and the targets (see the top of this file). Nodes are in a fixed order
/// chosen by the caller; adjacency is CSR and symmetric.
struct CurveSystem {
    std::vector<uint32_t> adj_start{0};        ///< size nodes + 1
    std::vector<uint32_t> adj;                 ///< neighbour nodes
    std::vector<double> adj_weight;            ///< per adj entry (empty: every edge weighs 1)
    std::vector<double> boundary;              ///< per node: neighbours outside the bands
    std::vector<double> lambda;                ///< per node: Σ of the targets' weights
    std::vector<std::complex<double>> target;  ///< per node: Σ λ t / Σ λ (1 when λ = 0)
    /// Per node, the solve's start where λ = 0 (empty: 1 there).
    std::vector<std::complex<double>> start;
    size_t size() const { return lambda.size(); }
};

struct CurveSolveOptions {
    double tolerance = 1e-6;
    int max_iterations = 4000;
};

struct CurveSolveStats {
    int iterations = 0;
    int levels = 1;                ///< of the aggregation hierarchy (1: none coarser)
    double relative_residual = 0;  ///< ‖b − Az‖ / ‖b‖ at the end
    bool converged = false;
};

/// Solves the system into *z (resized to the node count). Deterministic at any thread count.
CurveSolveStats solve_curve_system(const CurveSystem &system, std::vector<std::complex<double>> *z,
                                   const CurveSolveOptions &options = {});

}  // namespace microsculpt
