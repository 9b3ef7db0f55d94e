// core/edit/src/bake_raster.cpp — the baker's supersampled coverage of a canvas
// (bake_canvas.h) on the one uv rasteriser (field/uv_raster.h: its bins, edge functions,
// top-left and touch rules, sub-sample positions and nearest points): per bin, every
// placement's touched texels, their k×k samples evaluated (bake_eval.cpp) and averaged as a
// line field, the conservative nearest-point fallback. The common case — tangent-space
// encodings of a per-vertex field, or KHR data without a texture — evaluates four samples at a
// time (GCC/Clang vector extensions) with evaluate_fast's formulas on plane equations; lanes
// that degenerate take evaluate(), so their fallbacks are the surface point's.
#include <algorithm>

#include "bake_canvas.h"
#include "field/line_field.h"

namespace microsculpt {

void Canvas::clear(int size) {
    const size_t n = size_t(size) * size_t(size);
    dir.assign(n, Vec3f(0.f));
    strength.assign(n, 0.f);
    mask.assign(n, kTexelEmpty);
}

namespace {

constexpr int kBin = UvBins::kSize;

/// The per-task scratch of the bins: sample and fallback accumulators of one bin.
struct BinScratch {
    std::vector<Accum> prim, fb;
};

class CanvasRaster {
  public:
    CanvasRaster(const Evaluator &ev, const BakeOptions &o) : m_ev(ev), m_o(o), m_size(o.size) {}

    uint64_t rasterize(Canvas &cv) const {
        const Mesh &mesh = *m_ev.mesh;
        cv.clear(m_size);
        const UvBins bins(mesh.uv0, mesh.indices, cv.placements, m_size, m_size);
        std::vector<uint64_t> bin_samples(bins.bin_count(), 0);
        bins.parallel_for_each<BinScratch>([&](const UvBin &bin, BinScratch &scratch) {
            bin_samples[bin.index] = bake_bin(cv, bin, scratch.prim, scratch.fb);
        });
        uint64_t samples = 0;
        for (uint64_t s : bin_samples) samples += s;
        return samples;
    }

  private:
    /// Plane equations Q(x, y) = c + dx·x + dy·y (tile texel coordinates) of one
    /// triangle's interpolated normal (0–2), tangent (3–5), sign-aligned groove sum
    /// (6–8, aligned to vertex 0 as interpolate_line_field aligns) and strength (9).
    struct Planes {
        Float c[10], dx[10], dy[10];
    };

    static void make_planes(const TriangleData &td, const Float A[3], const Float B[3],
                            const Float C[3], Float inv_area, Planes *p) {
        const Vec3f g[3] = {td.u[0], align_sign(td.u[1], td.u[0]), align_sign(td.u[2], td.u[0])};
        for (int j = 0; j < 10; ++j) {
            p->c[j] = p->dx[j] = p->dy[j] = 0;
            for (int e = 0; e < 3; ++e) {
                Float q = j < 3   ? td.n[e][j]
                          : j < 6 ? td.t[e][j - 3]
                          : j < 9 ? g[e][j - 6]
                                  : td.s[e];
                p->c[j] += q * C[e] * inv_area;
                p->dx[j] += q * A[e] * inv_area;
                p->dy[j] += q * B[e] * inv_area;
            }
        }
    }

    /// The k×k samples of texel (x, y) inside one triangle, four at a time: the
    /// computation of evaluate_fast in 4-wide vector arithmetic (GCC/Clang vector
    /// extensions) — the rasteriser's sub-sample positions and top-left rule (uv_raster.h)
    /// per lane, the groove/stretch conversions still done by field/line_field.h per lane.
    /// Lanes whose vectors degenerate take evaluate(). Samples are accumulated in sample
    /// order, as the scalar path does. Returns the number of samples inside.
    template <bool kKhr, bool kGrooves>
    int sample_texel4(const TriangleData &td, const Planes &p, const TriangleEdges &te, int x,
                      int y, Accum &acc) const {
        const Float *A = te.A, *B = te.B, *C = te.C;
        const bool *top_left = te.top_left;
        typedef float F4 __attribute__((vector_size(16)));
        typedef int I4 __attribute__((vector_size(16)));
        const int k = m_o.supersample, K = k * k;
        const Float inv_k = 1.f / Float(k);
        const Float rc = m_ev.out_rot.c, rs = -m_ev.out_rot.s;
        const Float rot_c2 = rc * rc - rs * rs, rot_s2 = 2.f * rc * rs;
        const Vec2f kd = apply_rotation(Vec2f(1.f, 0.f), m_ev.mat_rot);
        const Float w = td.w;
        int count = 0;
        for (int base = 0; base < K; base += 4) {
            F4 sx = F4{}, sy = F4{};
            I4 valid = I4{};
            for (int l = 0; l < 4; ++l) {
                const int idx = std::min(base + l, K - 1);
                const Vec2f at = subsample(x, y, idx % k, idx / k, inv_k);
                sx[l] = at.x;
                sy[l] = at.y;
                valid[l] = base + l < K ? -1 : 0;
            }
            F4 e0 = A[0] * sx + B[0] * sy + C[0];
            F4 e1 = A[1] * sx + B[1] * sy + C[1];
            F4 e2 = A[2] * sx + B[2] * sy + C[2];
            I4 in = valid & ((e0 > 0) | ((e0 == 0) & (top_left[0] ? -1 : 0))) &
                    ((e1 > 0) | ((e1 == 0) & (top_left[1] ? -1 : 0))) &
                    ((e2 > 0) | ((e2 == 0) & (top_left[2] ? -1 : 0)));
            if (!(in[0] | in[1] | in[2] | in[3])) continue;
            auto P = [&](int j) { return p.c[j] + p.dx[j] * sx + p.dy[j] * sy; };
            F4 nx = P(0), ny = P(1), nz = P(2), tx = P(3), ty = P(4), tz = P(5);
            F4 n2 = nx * nx + ny * ny + nz * nz;
            F4 inv_n = F4{1, 1, 1, 1};
            for (int l = 0; l < 4; ++l) inv_n[l] = 1.f / std::sqrt(std::max(n2[l], 1e-30f));
            F4 hx = nx * inv_n, hy = ny * inv_n, hz = nz * inv_n;
            F4 td_ = tx * hx + ty * hy + tz * hz;
            F4 Tx = tx - td_ * hx, Ty = ty - td_ * hy, Tz = tz - td_ * hz;
            // B = cross(N, T)·w, the surface point's frame (field/surface_point.h).
            F4 Bx = w * (hy * Tz - hz * Ty), By = w * (hz * Tx - hx * Tz),
               Bz = w * (hx * Ty - hy * Tx);
            F4 gx, gy, gz;
            if constexpr (kKhr) {
                F4 sx3 = kd.x * Tx + kd.y * Bx, sy3 = kd.x * Ty + kd.y * By,
                   sz3 = kd.x * Tz + kd.y * Bz;
                for (int l = 0; l < 4; ++l) {
                    Vec3f g = stretch_to_groove(Vec3f(sx3[l], sy3[l], sz3[l]),
                                                Vec3f(hx[l], hy[l], hz[l]));
                    gx[l] = g.x, gy[l] = g.y, gz[l] = g.z;
                }
            } else {
                gx = P(6), gy = P(7), gz = P(8);
            }
            F4 vx = gx, vy = gy, vz = gz;
            if constexpr (!kGrooves) {
                for (int l = 0; l < 4; ++l) {
                    Vec3f v =
                        groove_to_stretch(Vec3f(gx[l], gy[l], gz[l]), Vec3f(hx[l], hy[l], hz[l]));
                    vx[l] = v.x, vy[l] = v.y, vz[l] = v.z;
                }
            }
            F4 dx = vx * Tx + vy * Ty + vz * Tz, dy = vx * Bx + vy * By + vz * Bz;
            F4 l2 = dx * dx + dy * dy, tl2 = Tx * Tx + Ty * Ty + Tz * Tz;
            F4 tt2 = tx * tx + ty * ty + tz * tz, gg = gx * gx + gy * gy + gz * gz;
            I4 ok = in & (n2 > 1e-20f) & (tl2 > 1e-12f * tt2) & (tl2 > 1e-30f) &
                    (l2 > 1e-12f * tl2 * gg) & (l2 > 1e-30f);
            F4 inv_l2 = 1.f / (l2 > 1e-30f ? l2 : F4{1, 1, 1, 1});
            F4 a = (dx * dx - dy * dy) * inv_l2, b = 2.f * dx * dy * inv_l2;
            F4 c2 = rot_c2 * a - rot_s2 * b, s2 = rot_s2 * a + rot_c2 * b;
            F4 st;
            if constexpr (kKhr) {
                st = F4{1, 1, 1, 1};
            } else {
                st = P(9);
                st = st < 0.f ? F4{0, 0, 0, 0} : st;
                st = st > 1.f ? F4{1, 1, 1, 1} : st;
            }
            for (int l = 0; l < 4; ++l) {
                if (!in[l]) continue;
                ++count;
                if (ok[l]) {
                    acc.a += c2[l];
                    acc.b += s2[l];
                    acc.s += st[l];
                    acc.w += 1.f;
                    continue;
                }
                Vec3f v;
                Float s;
                const Float e[3] = {e0[l], e1[l], e2[l]};
                evaluate(m_ev, td, te.plane_barycentrics(e), &v, &s);
                accumulate(acc, false, v, s);
            }
        }
        return count;
    }

    int sample_texel(const TriangleData &td, const Planes &p, const TriangleEdges &te, int x, int y,
                     Accum &acc) const {
        if (m_ev.khr)
            return m_ev.grooves ? sample_texel4<true, true>(td, p, te, x, y, acc)
                                : sample_texel4<true, false>(td, p, te, x, y, acc);
        return m_ev.grooves ? sample_texel4<false, true>(td, p, te, x, y, acc)
                            : sample_texel4<false, false>(td, p, te, x, y, acc);
    }

    uint64_t bake_bin(Canvas &cv, const UvBin &bin, std::vector<Accum> &prim,
                      std::vector<Accum> &fb) const {
        const Mesh &mesh = *m_ev.mesh;
        const int S = m_size, ox = bin.x0, oy = bin.y0;
        const int tw = bin.x1 - bin.x0, th = bin.y1 - bin.y0;
        prim.assign(size_t(kBin) * kBin, Accum());
        fb.assign(size_t(kBin) * kBin, Accum());
        const int k = m_o.supersample;
        const Float inv_k = 1.f / Float(k);
        const bool object = m_ev.object;
        // The vector path covers the tangent-space encodings whose field needs no
        // texture lookup per sample; object space and textured KHR go sample by sample.
        const bool vector_path = !object && !(m_ev.khr && m_ev.texture);
        uint64_t nsamples = 0;
        for (uint32_t li = 0; li < bin.count; ++li) {
            const UvPlacement &pl = cv.placements[bin.list[li]];
            Vec2f q[3];
            placement_corners(mesh.uv0, mesh.indices, pl, S, S, q);
            // Bin-relative coordinates keep the edge functions precise.
            for (Vec2f &v : q) v -= Vec2f(Float(ox), Float(oy));
            TriangleEdges te;
            if (!triangle_edges(q, &te)) continue;
            Float xmin = std::min({q[0].x, q[1].x, q[2].x}),
                  xmax = std::max({q[0].x, q[1].x, q[2].x});
            Float ymin = std::min({q[0].y, q[1].y, q[2].y}),
                  ymax = std::max({q[0].y, q[1].y, q[2].y});
            int x0 = std::max(0, int(std::floor(xmin))),
                x1 = std::min(tw - 1, int(std::floor(xmax)));
            int y0 = std::max(0, int(std::floor(ymin))),
                y1 = std::min(th - 1, int(std::floor(ymax)));
            if (x0 > x1 || y0 > y1) continue;
            TriangleData td = gather(m_ev, pl.triangle);
            Planes planes;
            if (vector_path) make_planes(td, te.A, te.B, te.C, te.inv_area, &planes);
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    // The rasteriser's touch test at the texel centre (uv_raster.h).
                    const Vec2f centre(Float(x) + 0.5f, Float(y) + 0.5f);
                    Float ec[3];
                    te.at(centre.x, centre.y, ec);
                    if (!te.touches(ec)) continue;
                    Accum &acc = prim[size_t(y) * kBin + size_t(x)];
                    bool any = false;
                    if (vector_path) {
                        int n = sample_texel(td, planes, te, x, y, acc);
                        nsamples += uint64_t(n);
                        any = n > 0;
                    }
                    for (int j = 0; j < k && !vector_path; ++j)
                        for (int i = 0; i < k; ++i) {
                            const Vec2f sp = subsample(x, y, i, j, inv_k);
                            Float e[3];
                            te.at(sp.x, sp.y, e);
                            if (!te.covers(e)) continue;
                            Vec3f v;
                            Float s;
                            evaluate(m_ev, td, te.plane_barycentrics(e), &v, &s);
                            accumulate(acc, object, v, s);
                            any = true;
                            ++nsamples;
                        }
                    if (any || acc.w > 0) continue;
                    // Conservative coverage: touched, no sample inside.
                    Vec3f v;
                    Float s;
                    evaluate(m_ev, td, nearest_point_barycentrics(q, centre), &v, &s);
                    accumulate(fb[size_t(y) * kBin + size_t(x)], object, v, s);
                }
        }
        for (int y = 0; y < th; ++y)
            for (int x = 0; x < tw; ++x) {
                const Accum &p = prim[size_t(y) * kBin + size_t(x)];
                const Accum &f = fb[size_t(y) * kBin + size_t(x)];
                const Accum *a = p.w > 0 ? &p : f.w > 0 ? &f : nullptr;
                if (!a) continue;
                size_t idx = size_t(oy + y) * size_t(S) + size_t(ox + x);
                resolve(*a, object, &cv.dir[idx], &cv.strength[idx]);
                cv.mask[idx] = kTexelCovered;
            }
        return nsamples;
    }

    const Evaluator &m_ev;
    const BakeOptions &m_o;
    int m_size;
};

}  // namespace

uint64_t rasterize_canvas(const Evaluator &ev, const BakeOptions &opts, Canvas &cv) {
    return CanvasRaster(ev, opts).rasterize(cv);
}

}  // namespace microsculpt
