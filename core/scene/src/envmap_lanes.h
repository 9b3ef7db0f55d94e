// core/scene/src/envmap_lanes.h — the lane kernel of the batch EnvironmentMap::eval_pdf, one source
// for both widths of util/simd.h: envmap_batch.cpp instantiates it for SSE2 (4 lanes),
// envmap_batch_avx2.cpp for AVX2 (8 lanes, its own -mavx2 unit). Each lane computes exactly what
// the scalar path computes (core/scene/src/envmap.cpp: direction_to_uv with the fits of
// core/scene/src/envmap_fit.h, the bilinear eval_uv, pdf_uv), operation for operation and in the
// same order, so the results are the same bits; branches become lane selects. The texel addresses
// are formed per lane in scalar code. Directions go in chunks of 64: all texel addresses of a
// chunk first, with prefetches, then all the loads. A group with a zero or non-finite direction
// (where the scalar atan2 takes its library fallback) goes through the scalar eval_pdf().
//
// The kernel has internal linkage (an unnamed namespace), so that each unit compiles its own copy
// for its own instruction set (util/simd.h).
#pragma once

#include <algorithm>
#include <cstdint>

#include "envmap_fit.h"
#include "scene/envmap.h"
#include "util/poly_fit_lanes.h"
#include "util/simd.h"

namespace microsculpt {

/// What the batch eval_pdf reads of an EnvironmentMap (its private members, handed over by
/// envmap_batch.cpp), and the map itself for the scalar fallback.
struct EnvmapLanesInput {
    const EnvironmentMap *env;
    const Vec4f *texels;  ///< RGB and the cell's pdf, row-major
    int w, h;
    bool no_pdf;  ///< the table's integral is 0: every pdf is 0
    Float cos_rot, sin_rot, intensity;
};

/// The 8-lane kernel (envmap_batch_avx2.cpp, built where MICROSCULPT_AVX2_KERNELS is defined):
/// the directions [0, n) with n a multiple of 8, on a CPU with AVX2 only.
namespace envmap_avx2 {
void eval_pdf(const EnvmapLanesInput &m, const Vec3f *d, size_t n, Color3f *L, Float *pdf);
/// The same for uv_to_direction.
void uv_to_direction(const EnvmapLanesInput &m, const Vec2f *uv, size_t n, Vec3f *wi);
}  // namespace envmap_avx2

#if defined(__SSE2__)

namespace {
namespace envmap_lanes {

using namespace simd;

template <typename S>
inline typename S::F horner8(typename S::F x, const Float (&c)[8]) {
    return envmap_fit::horner(x, c, S::splat);
}

/// envmap_fit::fast_atan2 in lanes for finite (y, x) with max(|x|, |y|) > 0; *ok is false
/// in lanes where the scalar version takes its std::atan2 fallback.
template <typename S>
inline typename S::F atan2(typename S::F y, typename S::F x, typename S::F *ok) {
    using F = typename S::F;
    const F ax = vabs<S>(x), ay = vabs<S>(y);
    const F hi = vmax(ax, ay), lo = vmin(ax, ay);
    *ok = vand(vgt(hi, S::zero()), vlt(hi, S::splat(kInfinity)));
    const F t = lo / hi;
    F r = t * horner8<S>(t * t, envmap_fit::kAtan);
    r = vselect(vgt(ay, ax), S::splat(kPiOver2) - r, r);
    const F x_negative = vas_float(vsign_mask(vas_int(x)));
    r = vselect(x_negative, S::splat(kPi) - r, r);
    return vor(vabs<S>(r), vsign_bits<S>(y));  // copysign(r, y)
}

/// envmap_fit::fast_acos in lanes (finite x).
template <typename S>
inline typename S::F acos(typename S::F x) {
    using F = typename S::F;
    const F a = vmin(vabs<S>(x), S::splat(1.f));
    const F r = vsqrt(S::splat(1.f) - a) * horner8<S>(a, envmap_fit::kAcos);
    return vselect(vlt(x, S::zero()), S::splat(kPi) - r, r);
}

/// L[k], pdf[k] = m.env->eval_pdf(d[k], &pdf[k]) for k < n, n a multiple of S::kWidth.
template <typename S>
void eval_pdf(const EnvmapLanesInput &m, const Vec3f *d, size_t n, Color3f *L, Float *pdf) {
    using F = typename S::F;
    using I = typename S::I;
    constexpr int W = S::kWidth;
    const int w = m.w, h = m.h;
    const Float pdf_scale = 2.f * kPi * kPi;  // the constant of pdf_uv's denominator
    const F cos_rot = S::splat(m.cos_rot), sin_rot = S::splat(m.sin_rot);
    const F fw = S::splat(Float(w)), fh = S::splat(Float(h));
    const I iw = S::isplat(w), zero = S::isplat(0), w_minus_1 = S::isplat(w - 1);
    const Vec4f *texels = m.texels;

    // Two stages per chunk of kChunk directions: the first computes every direction's uv,
    // bilinear weights and texel indices and prefetches the texels' cache lines; the
    // second loads them. The map (W × H × 16 bytes) is larger than L2, so the loads of
    // one group would otherwise wait on misses one group at a time.
    constexpr size_t kChunk = 64, kGroups = kChunk / W;
    struct Group {
        F tx, ty, u, v, sin_theta, denominator;
        alignas(32) int32_t x0[W], x1[W], y0[W], y1[W];
        bool scalar;  ///< done by eval_pdf() in the first stage
    };
    Group groups[kGroups];
    // The texels of a bilinear row: x1 is x0's neighbour, in the same cache line unless
    // they straddle a line's end (or wrap): one prefetch per distinct line.
    auto prefetch_row = [&](int32_t xa, int32_t xb, int32_t y) {
        const char *a = reinterpret_cast<const char *>(&texels[size_t(y) * w + xa]);
        const char *b = reinterpret_cast<const char *>(&texels[size_t(y) * w + xb]);
        _mm_prefetch(a, _MM_HINT_T0);
        if ((reinterpret_cast<uintptr_t>(a) ^ reinterpret_cast<uintptr_t>(b)) >= 64)
            _mm_prefetch(b, _MM_HINT_T0);
    };

    for (size_t k = 0; k < n;) {
        const size_t chunk_end = std::min(n, k + kChunk);
        const size_t first = k;
        for (Group *g = groups; k < chunk_end; k += W, ++g) {
            alignas(32) Float xs[W], ys[W], zs[W];
            for (int j = 0; j < W; ++j) {
                xs[j] = d[k + j].x;
                ys[j] = d[k + j].y;
                zs[j] = d[k + j].z;
            }
            const F dx = S::load(xs), dy = S::load(ys), dz = S::load(zs);

            // direction_to_uv.
            const F lx = cos_rot * dx - sin_rot * dz;
            const F lz = sin_rot * dx + cos_rot * dz;
            F ok;
            F u = atan2<S>(lx, vnegate<S>(lz), &ok) * S::splat(kInv2Pi);
            const F finite = vall(vfinite<S>(dx), vfinite<S>(dy), vfinite<S>(dz));
            g->scalar = vmovemask(vand(ok, finite)) != (1 << W) - 1;
            if (g->scalar) {
                for (size_t j = k; j < k + W; ++j) L[j] = m.env->eval_pdf(d[j], &pdf[j]);
                continue;
            }
            u = u - vfloor<S>(u);
            u = vselect(vlt(u, S::splat(1.f)), u, S::zero());
            F v = acos<S>(dy) * S::splat(kInvPi);
            v = vmin(vmax(v, S::zero()), S::splat(1.f));

            // eval_uv: the four texel centres around uv, u wrapping and v clamping.
            const F x = u * fw - S::splat(0.5f), y = v * fh - S::splat(0.5f);
            const F xf = vfloor<S>(x), yf = vfloor<S>(y);
            g->tx = x - xf;
            g->ty = y - yf;
            I x0 = vtrunc_int(xf), y0 = vtrunc_int(yf);
            I x1 = vadd(x0, S::isplat(1));
            I y1 = vadd(y0, S::isplat(1));
            x0 =
                vselect(vlt(x0, zero), vadd(x0, iw), vselect(vgt(x0, w_minus_1), vsub(x0, iw), x0));
            x1 =
                vselect(vgt(x1, w_minus_1), vsub(x1, iw), vselect(vlt(x1, zero), vadd(x1, iw), x1));
            y0 = vclamp_int<S>(y0, 0, h - 1);
            y1 = vclamp_int<S>(y1, 0, h - 1);
            S::store(g->x0, x0);
            S::store(g->x1, x1);
            S::store(g->y0, y0);
            S::store(g->y1, y1);
            for (int j = 0; j < W; ++j) {
                prefetch_row(g->x0[j], g->x1[j], g->y0[j]);
                if (g->y1[j] != g->y0[j]) prefetch_row(g->x0[j], g->x1[j], g->y1[j]);
            }
            g->u = u;
            g->v = v;
            g->sin_theta = vsqrt(dx * dx + dz * dz);
            g->denominator = S::splat(pdf_scale) * g->sin_theta;
        }

        k = first;
        for (const Group *g = groups; k < chunk_end; k += W, ++g) {
            if (g->scalar) continue;
            auto gather = [&](const int32_t *xs, const int32_t *ys, F *r, F *gr, F *b) {
                const Float *rows[W];
                for (int j = 0; j < W; ++j) rows[j] = &texels[size_t(ys[j]) * w + xs[j]].x;
                S::transpose_rgb(rows, r, gr, b);
            };
            F r00, g00, b00, r10, g10, b10, r01, g01, b01, r11, g11, b11;
            gather(g->x0, g->y0, &r00, &g00, &b00);
            gather(g->x1, g->y0, &r10, &g10, &b10);
            gather(g->x0, g->y1, &r01, &g01, &b01);
            gather(g->x1, g->y1, &r11, &g11, &b11);
            const F tx = g->tx, ty = g->ty;
            const F sx = S::splat(1.f) - tx, sy = S::splat(1.f) - ty;
            const F intensity = S::splat(m.intensity);
            auto lerp2 = [&](F c00, F c10, F c01, F c11) {
                const F top = sx * c00 + tx * c10, bottom = sx * c01 + tx * c11;
                return intensity * (sy * top + ty * bottom);
            };
            alignas(32) Float lr[W], lg[W], lb[W];
            S::store(lr, lerp2(r00, r10, r01, r11));
            S::store(lg, lerp2(g00, g10, g01, g11));
            S::store(lb, lerp2(b00, b10, b01, b11));
            for (int j = 0; j < W; ++j) L[k + j] = Color3f(lr[j], lg[j], lb[j]);

            // pdf_uv: the density of the cell of uv (found as Distribution2D::pdf finds
            // it); the cell's texel is one of the four just read.
            alignas(32) Float us[W], vs[W], st[W], den[W];
            S::store(us, g->u);
            S::store(vs, g->v);
            S::store(st, g->sin_theta);
            S::store(den, g->denominator);
            for (int j = 0; j < W; ++j) {
                Float p = 0;
                if (!m.no_pdf && st[j] != 0 && us[j] >= 0 && us[j] < 1 && vs[j] >= 0 && vs[j] < 1) {
                    const int cx = std::min(int(double(us[j]) * double(w)), w - 1);
                    const int cy = std::min(int(double(vs[j]) * double(h)), h - 1);
                    p = texels[size_t(cy) * w + cx].w / den[j];
                }
                pdf[k + j] = p;
            }
        }
    }
}

/// uv_to_direction(uv[k]) into wi[k] for k < n, a multiple of S::kWidth: the same
/// operations as the scalar function (envmap.cpp), lane by lane.
template <typename S>
void uv_to_direction(const EnvmapLanesInput &m, const Vec2f *uv, size_t n, Vec3f *wi) {
    using F = typename S::F;
    constexpr int W = S::kWidth;
    const F cos_rot = S::splat(m.cos_rot), sin_rot = S::splat(m.sin_rot),
            neg_sin_rot = S::splat(-m.sin_rot), half = S::splat(0.5f);
    for (size_t k = 0; k < n; k += W) {
        alignas(32) Float us[W], vs[W], xs[W], ys[W], zs[W];
        for (int j = 0; j < W; ++j) {
            us[j] = uv[k + size_t(j)].x;
            vs[j] = uv[k + size_t(j)].y;
        }
        F sin_phi, cos_phi, sin_theta, cos_theta;
        poly_fit_lanes::sincos_turn<S>(S::load(us), &sin_phi, &cos_phi);
        poly_fit_lanes::sincos_turn<S>(half * S::load(vs), &sin_theta, &cos_theta);
        const F lx = sin_theta * sin_phi, lz = vnegate<S>(sin_theta) * cos_phi;
        S::store(xs, cos_rot * lx + sin_rot * lz);
        S::store(ys, cos_theta);
        S::store(zs, neg_sin_rot * lx + cos_rot * lz);
        for (int j = 0; j < W; ++j) wi[k + size_t(j)] = Vec3f(xs[j], ys[j], zs[j]);
    }
}

}  // namespace envmap_lanes
}  // namespace

#endif

}  // namespace microsculpt
