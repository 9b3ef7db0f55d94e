// core/scene/src/envmap_batch.cpp — EnvironmentMap::eval_pdf over an array of directions, four at a
// time in SSE2 lanes. Each lane computes exactly what the scalar path computes
// (core/scene/src/envmap.cpp: direction_to_uv with the fits of core/scene/src/envmap_fit.h, the
// bilinear eval_uv, pdf_uv), operation for operation and in the same order, so the results are the
// same bits; branches become lane selects. The texel addresses are formed per lane in
// scalar code (SSE2 has no 32-bit multiply or gather). Directions go in chunks of 64: all
// texel addresses of a chunk first, with prefetches, then all the loads. Groups that would take the
// scalar fallbacks (a zero or non-finite direction) and the last n mod 4 directions use eval_pdf().
// Other targets use eval_pdf() for everything.
#include "scene/envmap.h"

#include <algorithm>
#include <limits>

#include "envmap_fit.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace microsculpt {

#if defined(__SSE2__)

namespace {

inline __m128 splat(Float v) { return _mm_set1_ps(v); }

/// mask ? a : b per lane (mask lanes all ones or all zeros).
inline __m128 select(__m128 mask, __m128 a, __m128 b) {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}
inline __m128i select(__m128i mask, __m128i a, __m128i b) {
    return _mm_or_si128(_mm_and_si128(mask, a), _mm_andnot_si128(mask, b));
}

inline __m128 sign_bits(__m128 x) { return _mm_and_ps(x, splat(-0.f)); }
inline __m128 abs4(__m128 x) { return _mm_andnot_ps(splat(-0.f), x); }

/// floor(x) for |x| < 2^31 (truncate, then step down where that rounded up).
inline __m128 floor4(__m128 x) {
    const __m128 t = _mm_cvtepi32_ps(_mm_cvttps_epi32(x));
    return _mm_sub_ps(t, _mm_and_ps(_mm_cmplt_ps(x, t), splat(1.f)));
}

inline __m128 horner4(__m128 x, const Float (&c)[8]) { return envmap_fit::horner(x, c, splat); }

/// envmap_fit::fast_atan2 in lanes for finite (y, x) with max(|x|, |y|) > 0; *ok is false
/// in lanes where the scalar version takes its std::atan2 fallback.
inline __m128 atan2_4(__m128 y, __m128 x, __m128 *ok) {
    const __m128 ax = abs4(x), ay = abs4(y);
    const __m128 hi = _mm_max_ps(ax, ay), lo = _mm_min_ps(ax, ay);
    *ok = _mm_and_ps(_mm_cmpgt_ps(hi, _mm_setzero_ps()),
                     _mm_cmplt_ps(hi, splat(std::numeric_limits<Float>::infinity())));
    const __m128 t = _mm_div_ps(lo, hi);
    __m128 r = t * horner4(t * t, envmap_fit::kAtan);
    r = select(_mm_cmpgt_ps(ay, ax), splat(kPiOver2) - r, r);
    const __m128 x_negative = _mm_castsi128_ps(_mm_srai_epi32(_mm_castps_si128(x), 31));
    r = select(x_negative, splat(kPi) - r, r);
    return _mm_or_ps(abs4(r), sign_bits(y));  // copysign(r, y)
}

/// envmap_fit::fast_acos in lanes (finite x).
inline __m128 acos4(__m128 x) {
    const __m128 a = _mm_min_ps(abs4(x), splat(1.f));
    const __m128 r = _mm_sqrt_ps(splat(1.f) - a) * horner4(a, envmap_fit::kAcos);
    return select(_mm_cmplt_ps(x, _mm_setzero_ps()), splat(kPi) - r, r);
}

/// Lane-wise x < lo ? lo : (x > hi ? hi : x) on int32.
inline __m128i clamp4(__m128i x, int lo, int hi) {
    const __m128i l = _mm_set1_epi32(lo), h = _mm_set1_epi32(hi);
    x = select(_mm_cmplt_epi32(x, l), l, x);
    return select(_mm_cmpgt_epi32(x, h), h, x);
}

}  // namespace

void EnvironmentMap::eval_pdf(const Vec3f *d, size_t n, Color3f *L, Float *pdf) const {
    const int w = m_image.width(), h = m_image.height();
    const bool no_pdf = m_distribution.integral() == 0;
    const Float pdf_scale = 2.f * kPi * kPi;  // the constant of pdf_uv's denominator
    const __m128 cos_rot = splat(m_cos_rot), sin_rot = splat(m_sin_rot);
    const __m128 fw = splat(Float(w)), fh = splat(Float(h));
    const __m128i iw = _mm_set1_epi32(w);
    const __m128i zero = _mm_setzero_si128(), w_minus_1 = _mm_set1_epi32(w - 1);

    // Two stages per chunk of kChunk directions: the first computes every direction's uv,
    // bilinear weights and texel indices and prefetches the texels' cache lines; the
    // second loads them. The map (W × H × 16 bytes) is larger than L2, so the loads of
    // one group would otherwise wait on misses one group at a time.
    constexpr size_t kChunk = 64, kGroups = kChunk / 4;
    struct Group {
        __m128 tx, ty, u, v, sin_theta, denominator;
        alignas(16) int32_t x0[4], x1[4], y0[4], y1[4];
        bool scalar;  ///< done by eval_pdf() in the first stage
    };
    Group groups[kGroups];
    // The texels of a bilinear row: x1 is x0's neighbour, in the same cache line unless
    // they straddle a line's end (or wrap): one prefetch per distinct line.
    auto prefetch_row = [&](int32_t xa, int32_t xb, int32_t y) {
        const char *a = reinterpret_cast<const char *>(&m_texels[size_t(y) * w + xa]);
        const char *b = reinterpret_cast<const char *>(&m_texels[size_t(y) * w + xb]);
        _mm_prefetch(a, _MM_HINT_T0);
        if ((reinterpret_cast<uintptr_t>(a) ^ reinterpret_cast<uintptr_t>(b)) >= 64)
            _mm_prefetch(b, _MM_HINT_T0);
    };

    size_t k = 0;
    for (; k + 4 <= n;) {
        const size_t chunk_end = std::min(n - n % 4, k + kChunk);
        const size_t first = k;
        for (Group *g = groups; k < chunk_end; k += 4, ++g) {
            const __m128 dx = _mm_setr_ps(d[k].x, d[k + 1].x, d[k + 2].x, d[k + 3].x);
            const __m128 dy = _mm_setr_ps(d[k].y, d[k + 1].y, d[k + 2].y, d[k + 3].y);
            const __m128 dz = _mm_setr_ps(d[k].z, d[k + 1].z, d[k + 2].z, d[k + 3].z);

            // direction_to_uv.
            const __m128 lx = cos_rot * dx - sin_rot * dz;
            const __m128 lz = sin_rot * dx + cos_rot * dz;
            __m128 ok;
            __m128 u = atan2_4(lx, _mm_xor_ps(lz, splat(-0.f)), &ok) * splat(kInv2Pi);
            const __m128 inf = splat(std::numeric_limits<Float>::infinity());
            const __m128 finite =
                _mm_and_ps(_mm_cmplt_ps(abs4(dx), inf),
                           _mm_and_ps(_mm_cmplt_ps(abs4(dy), inf), _mm_cmplt_ps(abs4(dz), inf)));
            g->scalar = _mm_movemask_ps(_mm_and_ps(ok, finite)) != 0xf;
            if (g->scalar) {
                for (size_t j = k; j < k + 4; ++j) L[j] = eval_pdf(d[j], &pdf[j]);
                continue;
            }
            u = u - floor4(u);
            u = select(_mm_cmplt_ps(u, splat(1.f)), u, _mm_setzero_ps());
            __m128 v = acos4(dy) * splat(kInvPi);
            v = _mm_min_ps(_mm_max_ps(v, _mm_setzero_ps()), splat(1.f));

            // eval_uv: the four texel centres around uv, u wrapping and v clamping.
            const __m128 x = u * fw - splat(0.5f), y = v * fh - splat(0.5f);
            const __m128 xf = floor4(x), yf = floor4(y);
            g->tx = x - xf;
            g->ty = y - yf;
            __m128i x0 = _mm_cvttps_epi32(xf), y0 = _mm_cvttps_epi32(yf);
            __m128i x1 = _mm_add_epi32(x0, _mm_set1_epi32(1));
            __m128i y1 = _mm_add_epi32(y0, _mm_set1_epi32(1));
            x0 = select(_mm_cmplt_epi32(x0, zero), _mm_add_epi32(x0, iw),
                        select(_mm_cmpgt_epi32(x0, w_minus_1), _mm_sub_epi32(x0, iw), x0));
            x1 = select(_mm_cmpgt_epi32(x1, w_minus_1), _mm_sub_epi32(x1, iw),
                        select(_mm_cmplt_epi32(x1, zero), _mm_add_epi32(x1, iw), x1));
            y0 = clamp4(y0, 0, h - 1);
            y1 = clamp4(y1, 0, h - 1);
            _mm_store_si128(reinterpret_cast<__m128i *>(g->x0), x0);
            _mm_store_si128(reinterpret_cast<__m128i *>(g->x1), x1);
            _mm_store_si128(reinterpret_cast<__m128i *>(g->y0), y0);
            _mm_store_si128(reinterpret_cast<__m128i *>(g->y1), y1);
            for (int j = 0; j < 4; ++j) {
                prefetch_row(g->x0[j], g->x1[j], g->y0[j]);
                if (g->y1[j] != g->y0[j]) prefetch_row(g->x0[j], g->x1[j], g->y1[j]);
            }
            g->u = u;
            g->v = v;
            g->sin_theta = _mm_sqrt_ps(dx * dx + dz * dz);
            g->denominator = splat(pdf_scale) * g->sin_theta;
        }

        k = first;
        for (const Group *g = groups; k < chunk_end; k += 4, ++g) {
            if (g->scalar) continue;
            auto texels = [&](const int32_t *xs, const int32_t *ys, __m128 *r, __m128 *gr,
                              __m128 *b) {
                __m128 t0 = _mm_loadu_ps(&m_texels[size_t(ys[0]) * w + xs[0]].x);
                __m128 t1 = _mm_loadu_ps(&m_texels[size_t(ys[1]) * w + xs[1]].x);
                __m128 t2 = _mm_loadu_ps(&m_texels[size_t(ys[2]) * w + xs[2]].x);
                __m128 t3 = _mm_loadu_ps(&m_texels[size_t(ys[3]) * w + xs[3]].x);
                _MM_TRANSPOSE4_PS(t0, t1, t2, t3);
                *r = t0;
                *gr = t1;
                *b = t2;
            };
            __m128 r00, g00, b00, r10, g10, b10, r01, g01, b01, r11, g11, b11;
            texels(g->x0, g->y0, &r00, &g00, &b00);
            texels(g->x1, g->y0, &r10, &g10, &b10);
            texels(g->x0, g->y1, &r01, &g01, &b01);
            texels(g->x1, g->y1, &r11, &g11, &b11);
            const __m128 tx = g->tx, ty = g->ty;
            const __m128 sx = splat(1.f) - tx, sy = splat(1.f) - ty;
            const __m128 intensity = splat(m_intensity);
            auto lerp2 = [&](__m128 c00, __m128 c10, __m128 c01, __m128 c11) {
                const __m128 top = sx * c00 + tx * c10, bottom = sx * c01 + tx * c11;
                return intensity * (sy * top + ty * bottom);
            };
            alignas(16) Float lr[4], lg[4], lb[4];
            _mm_store_ps(lr, lerp2(r00, r10, r01, r11));
            _mm_store_ps(lg, lerp2(g00, g10, g01, g11));
            _mm_store_ps(lb, lerp2(b00, b10, b01, b11));
            for (int j = 0; j < 4; ++j) L[k + j] = Color3f(lr[j], lg[j], lb[j]);

            // pdf_uv: the density of the cell of uv (found as Distribution2D::pdf finds
            // it); the cell's texel is one of the four just read.
            alignas(16) Float us[4], vs[4], st[4], den[4];
            _mm_store_ps(us, g->u);
            _mm_store_ps(vs, g->v);
            _mm_store_ps(st, g->sin_theta);
            _mm_store_ps(den, g->denominator);
            for (int j = 0; j < 4; ++j) {
                Float p = 0;
                if (!no_pdf && st[j] != 0 && us[j] >= 0 && us[j] < 1 && vs[j] >= 0 && vs[j] < 1) {
                    const int cx = std::min(int(double(us[j]) * double(w)), w - 1);
                    const int cy = std::min(int(double(vs[j]) * double(h)), h - 1);
                    p = m_texels[size_t(cy) * w + cx].w / den[j];
                }
                pdf[k + j] = p;
            }
        }
    }
    for (; k < n; ++k) L[k] = eval_pdf(d[k], &pdf[k]);
}

#else

void EnvironmentMap::eval_pdf(const Vec3f *d, size_t n, Color3f *L, Float *pdf) const {
    for (size_t k = 0; k < n; ++k) L[k] = eval_pdf(d[k], &pdf[k]);
}

#endif

}  // namespace microsculpt
