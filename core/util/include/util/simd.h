// util/simd.h — the SIMD lanes of the batch kernels (core/render/src/bsdf_lanes.h,
// core/scene/src/envmap_lanes.h) and the run-time choice of their width.
//
// Conventions:
//   - Two lane sets with the same operations: 4 float lanes in SSE2 (__m128 / __m128i,
//     the x86-64 baseline, declared wherever __SSE2__ is) and 8 in AVX2 (__m256 /
//     __m256i, declared only where __AVX2__ is, i.e. in the translation units built with
//     -mavx2: core/CMakeLists.txt microsculpt_avx2_sources). A kernel is a template on a
//     traits struct (simd::Sse2, simd::Avx2: the vector types, kWidth, splat, zero, load,
//     store); the other operations are overloads on the vector types (v-prefixed so that
//     they do not meet util/math.h's names), so one kernel source serves both widths.
//   - Each operation is one instruction, or the fixed sequence the scalar code it mirrors
//     needs, with the same IEEE result in both widths: comparisons are the ordered
//     predicates of cmpps (vneq the unordered one, as _mm_cmpneq_ps), vmin / vmax return
//     their second operand when the two are unordered or both zero (minps / maxps), so a
//     kernel mirrors std::min / std::max by operand order. Masks are float lanes of all
//     ones or all zeros. Arithmetic uses the compilers' vector operators (+ − × ÷), which
//     are single IEEE operations: no fast-math, and the AVX2 units are built with
//     -ffp-contract=off and without -mfma, so no product is ever fused into a sum.
//   - A kernel header included by an AVX2 unit must use only the __m256 overloads there:
//     an inline function compiled with -mavx2 that another unit also emits could be the
//     copy the linker keeps, and the baseline path would then run AVX code.
//   - Double lanes (Double1, Sse2d, Avx2d and Twice<> of the last two, at the end): the
//     operations of the double-precision kernels (util/sampling_spherical.h) as static
//     members of a traits struct, for one scalar double (masks are bool), 2 SSE2 lanes,
//     4 AVX2 lanes, and 4 SSE2 or 8 AVX2 lanes in two registers (Sse2dx2, Avx2dx2: each
//     step issued twice, independent), with the same IEEE result lane by lane in all: a
//     kernel written once on the traits gives the scalar code and its batch the same bits.
//   - level() picks the lanes once per process: AVX2 where the CPU has it and the binary
//     was built with the AVX2 units (x86-64), else SSE2 (else scalar code, on other
//     targets). MICROSCULPT_SIMD=sse2 in the environment forces the baseline; tests switch
//     with set_level().
#pragma once

#include <cstdint>

#include "util/math.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace microsculpt::simd {

enum class Level { Scalar, Sse2, Avx2 };

/// The lanes the batch kernels use in this process (detected once, see the header).
Level level();
/// Forces `l` from now on (clamped to what the CPU and the build support; where SSE2 is,
/// the batches always use lanes, so Scalar means SSE2); returns the level in force before.
/// For tests and benchmarks that compare the widths in one process.
Level set_level(Level l);
/// "scalar", "sse2" or "avx2".
const char *level_name(Level l);

#if defined(__SSE2__)

/// 4 float lanes, SSE2.
struct Sse2 {
    using F = __m128;
    using I = __m128i;
    static constexpr int kWidth = 4;
    static F splat(Float v) { return _mm_set1_ps(v); }
    static F zero() { return _mm_setzero_ps(); }
    static I isplat(int32_t v) { return _mm_set1_epi32(v); }
    /// Aligned to 16 bytes.
    static F load(const Float *p) { return _mm_load_ps(p); }
    static void store(Float *p, F x) { _mm_store_ps(p, x); }
    static void store(int32_t *p, I x) { _mm_store_si128(reinterpret_cast<__m128i *>(p), x); }
    /// The first three floats of kWidth rows of four (unaligned) as lanes: (*r)[j] =
    /// rows[j][0], (*g)[j] = rows[j][1], (*b)[j] = rows[j][2].
    static void transpose_rgb(const Float *const *rows, F *r, F *g, F *b) {
        F t0 = _mm_loadu_ps(rows[0]), t1 = _mm_loadu_ps(rows[1]);
        F t2 = _mm_loadu_ps(rows[2]), t3 = _mm_loadu_ps(rows[3]);
        _MM_TRANSPOSE4_PS(t0, t1, t2, t3);
        *r = t0;
        *g = t1;
        *b = t2;
    }
};

inline __m128 vand(__m128 a, __m128 b) { return _mm_and_ps(a, b); }
inline __m128 vor(__m128 a, __m128 b) { return _mm_or_ps(a, b); }
/// ~a & b.
inline __m128 vandnot(__m128 a, __m128 b) { return _mm_andnot_ps(a, b); }
inline __m128 vxor(__m128 a, __m128 b) { return _mm_xor_ps(a, b); }
inline __m128 vlt(__m128 a, __m128 b) { return _mm_cmplt_ps(a, b); }
inline __m128 vgt(__m128 a, __m128 b) { return _mm_cmpgt_ps(a, b); }
inline __m128 veq(__m128 a, __m128 b) { return _mm_cmpeq_ps(a, b); }
/// a != b, true where either is NaN.
inline __m128 vneq(__m128 a, __m128 b) { return _mm_cmpneq_ps(a, b); }
inline __m128 vmin(__m128 a, __m128 b) { return _mm_min_ps(a, b); }
inline __m128 vmax(__m128 a, __m128 b) { return _mm_max_ps(a, b); }
inline __m128 vsqrt(__m128 a) { return _mm_sqrt_ps(a); }
/// One bit per lane, lane 0 lowest.
inline int vmovemask(__m128 a) { return _mm_movemask_ps(a); }
/// Truncation toward zero to int32, and back.
inline __m128i vtrunc_int(__m128 a) { return _mm_cvttps_epi32(a); }
inline __m128 vto_float(__m128i a) { return _mm_cvtepi32_ps(a); }
inline __m128 vas_float(__m128i a) { return _mm_castsi128_ps(a); }
inline __m128i vas_int(__m128 a) { return _mm_castps_si128(a); }
inline __m128i vand(__m128i a, __m128i b) { return _mm_and_si128(a, b); }
inline __m128i vor(__m128i a, __m128i b) { return _mm_or_si128(a, b); }
inline __m128i vandnot(__m128i a, __m128i b) { return _mm_andnot_si128(a, b); }
inline __m128i vadd(__m128i a, __m128i b) { return _mm_add_epi32(a, b); }
inline __m128i vsub(__m128i a, __m128i b) { return _mm_sub_epi32(a, b); }
inline __m128i veq(__m128i a, __m128i b) { return _mm_cmpeq_epi32(a, b); }
inline __m128i vgt(__m128i a, __m128i b) { return _mm_cmpgt_epi32(a, b); }
inline __m128i vlt(__m128i a, __m128i b) { return _mm_cmplt_epi32(a, b); }
/// All ones where the int's sign bit is set.
inline __m128i vsign_mask(__m128i a) { return _mm_srai_epi32(a, 31); }

#endif

#if defined(__AVX2__)

/// 8 float lanes, AVX2 (only in the units built with -mavx2).
struct Avx2 {
    using F = __m256;
    using I = __m256i;
    static constexpr int kWidth = 8;
    static F splat(Float v) { return _mm256_set1_ps(v); }
    static F zero() { return _mm256_setzero_ps(); }
    static I isplat(int32_t v) { return _mm256_set1_epi32(v); }
    /// Aligned to 32 bytes.
    static F load(const Float *p) { return _mm256_load_ps(p); }
    static void store(Float *p, F x) { _mm256_store_ps(p, x); }
    static void store(int32_t *p, I x) { _mm256_store_si256(reinterpret_cast<__m256i *>(p), x); }
    /// As Sse2::transpose_rgb: rows j and j + 4 share a register, then the 4 × 4
    /// transpose runs in both 128-bit halves at once.
    static void transpose_rgb(const Float *const *rows, F *r, F *g, F *b) {
        F a[4];
        for (int j = 0; j < 4; ++j)
            a[j] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(rows[j])),
                                        _mm_loadu_ps(rows[j + 4]), 1);
        const F t0 = _mm256_unpacklo_ps(a[0], a[1]), t1 = _mm256_unpacklo_ps(a[2], a[3]);
        const F t2 = _mm256_unpackhi_ps(a[0], a[1]), t3 = _mm256_unpackhi_ps(a[2], a[3]);
        *r = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
        *g = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
        *b = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
    }
};

inline __m256 vand(__m256 a, __m256 b) { return _mm256_and_ps(a, b); }
inline __m256 vor(__m256 a, __m256 b) { return _mm256_or_ps(a, b); }
inline __m256 vandnot(__m256 a, __m256 b) { return _mm256_andnot_ps(a, b); }
inline __m256 vxor(__m256 a, __m256 b) { return _mm256_xor_ps(a, b); }
inline __m256 vlt(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_LT_OS); }
inline __m256 vgt(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_GT_OS); }
inline __m256 veq(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
inline __m256 vneq(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_NEQ_UQ); }
inline __m256 vmin(__m256 a, __m256 b) { return _mm256_min_ps(a, b); }
inline __m256 vmax(__m256 a, __m256 b) { return _mm256_max_ps(a, b); }
inline __m256 vsqrt(__m256 a) { return _mm256_sqrt_ps(a); }
inline int vmovemask(__m256 a) { return _mm256_movemask_ps(a); }
inline __m256i vtrunc_int(__m256 a) { return _mm256_cvttps_epi32(a); }
inline __m256 vto_float(__m256i a) { return _mm256_cvtepi32_ps(a); }
inline __m256 vas_float(__m256i a) { return _mm256_castsi256_ps(a); }
inline __m256i vas_int(__m256 a) { return _mm256_castps_si256(a); }
inline __m256i vand(__m256i a, __m256i b) { return _mm256_and_si256(a, b); }
inline __m256i vor(__m256i a, __m256i b) { return _mm256_or_si256(a, b); }
inline __m256i vandnot(__m256i a, __m256i b) { return _mm256_andnot_si256(a, b); }
inline __m256i vadd(__m256i a, __m256i b) { return _mm256_add_epi32(a, b); }
inline __m256i vsub(__m256i a, __m256i b) { return _mm256_sub_epi32(a, b); }
inline __m256i veq(__m256i a, __m256i b) { return _mm256_cmpeq_epi32(a, b); }
inline __m256i vgt(__m256i a, __m256i b) { return _mm256_cmpgt_epi32(a, b); }
inline __m256i vlt(__m256i a, __m256i b) { return _mm256_cmpgt_epi32(b, a); }
inline __m256i vsign_mask(__m256i a) { return _mm256_srai_epi32(a, 31); }

#endif

#if defined(__SSE2__)

// The operations built from those above, for either width (V: a float or an int vector).

/// mask ? a : b per lane.
template <typename V>
inline V vselect(V mask, V a, V b) {
    return vor(vand(mask, a), vandnot(mask, b));
}
/// The AND of masks (or of masks and a value: the value where all are set, else +0).
template <typename V>
inline V vall(V a) {
    return a;
}
template <typename V, typename... Rest>
inline V vall(V a, V b, Rest... rest) {
    return vall(vand(a, b), rest...);
}
template <typename S>
inline typename S::F vnegate(typename S::F x) {
    return vxor(x, S::splat(-0.f));
}
template <typename S>
inline typename S::F vabs(typename S::F x) {
    return vandnot(S::splat(-0.f), x);
}
template <typename S>
inline typename S::F vsign_bits(typename S::F x) {
    return vand(x, S::splat(-0.f));
}
/// |x| < ∞ (false for NaN).
template <typename S>
inline typename S::F vfinite(typename S::F x) {
    return vlt(vabs<S>(x), S::splat(kInfinity));
}
/// std::max(x, 0): x unless x < 0, so −0 and NaN pass through as in the scalar code.
template <typename S>
inline typename S::F vmax_zero(typename S::F x) {
    return vmax(S::zero(), x);
}
/// safe_sqrt of util/math.h.
template <typename S>
inline typename S::F vsafe_sqrt(typename S::F x) {
    return vsqrt(vmax_zero<S>(x));
}
/// std::clamp(v, lo, hi): (v < lo) ? lo : (hi < v) ? hi : v.
template <typename S>
inline typename S::F vclamp(typename S::F v, Float lo, Float hi) {
    const typename S::F l = S::splat(lo), h = S::splat(hi);
    return vselect(vlt(v, l), l, vselect(vlt(h, v), h, v));
}
/// x < lo ? lo : (x > hi ? hi : x) on int32 lanes.
template <typename S>
inline typename S::I vclamp_int(typename S::I x, int32_t lo, int32_t hi) {
    const typename S::I l = S::isplat(lo), h = S::isplat(hi);
    x = vselect(vlt(x, l), l, x);
    return vselect(vgt(x, h), h, x);
}
/// floor(x) for |x| < 2^31 (truncate, then step down where that rounded up).
template <typename S>
inline typename S::F vfloor(typename S::F x) {
    const typename S::F t = vto_float(vtrunc_int(x));
    return t - vand(vlt(x, t), S::splat(1.f));
}

#endif

// Double lanes. Comparisons are ordered (false when either operand is NaN) except neq,
// which is true then, as the scalar operators are; select(m, a, b) is m ? a : b per lane.

/// One double, masks as bool: the scalar instance of a double kernel.
struct Double1 {
    using D = double;
    using M = bool;
    static constexpr int kWidth = 1;
    static D splat(double v) { return v; }
    static D load(const double *p) { return *p; }
    static void store(double *p, D x) { *p = x; }
    static D sqrt(D x) { return std::sqrt(x); }
    static D abs(D x) { return std::fabs(x); }
    static D neg(D x) { return -x; }
    static M lt(D a, D b) { return a < b; }
    static M le(D a, D b) { return a <= b; }
    static M gt(D a, D b) { return a > b; }
    static M eq(D a, D b) { return a == b; }
    static M neq(D a, D b) { return a != b; }
    static M mand(M a, M b) { return a && b; }
    static M mor(M a, M b) { return a || b; }
    static D select(M m, D a, D b) { return m ? a : b; }
    /// Bit k set where lane k's mask is.
    static int bits(M m) { return m ? 1 : 0; }
};

/// Two registers of the one-register traits T's type (Twice below). Parametrised by the
/// traits, not by the vector type, whose attributes a template argument would drop.
template <typename T>
struct RegisterPair {
    typename T::D a, b;
};
template <typename T>
inline RegisterPair<T> operator+(RegisterPair<T> x, RegisterPair<T> y) {
    return {x.a + y.a, x.b + y.b};
}
template <typename T>
inline RegisterPair<T> operator-(RegisterPair<T> x, RegisterPair<T> y) {
    return {x.a - y.a, x.b - y.b};
}
template <typename T>
inline RegisterPair<T> operator*(RegisterPair<T> x, RegisterPair<T> y) {
    return {x.a * y.a, x.b * y.b};
}
template <typename T>
inline RegisterPair<T> operator/(RegisterPair<T> x, RegisterPair<T> y) {
    return {x.a / y.a, x.b / y.b};
}

/// 2 × T::kWidth double lanes as two registers of the one-register traits T, each
/// operation issued on both: twice the independent work per step, for kernels whose
/// dependent chain of divisions and square roots is longer than the processor can overlap
/// across consecutive groups. The same instructions run in the same order as T's, so the
/// bits are T's lane by lane.
template <typename T>
struct Twice {
    using D = RegisterPair<T>;
    using M = D;
    static constexpr int kWidth = 2 * T::kWidth;
    static D splat(double v) { return {T::splat(v), T::splat(v)}; }
    /// Aligned as T::load needs.
    static D load(const double *p) { return {T::load(p), T::load(p + T::kWidth)}; }
    static void store(double *p, D x) {
        T::store(p, x.a);
        T::store(p + T::kWidth, x.b);
    }
    static D sqrt(D x) { return {T::sqrt(x.a), T::sqrt(x.b)}; }
    static D abs(D x) { return {T::abs(x.a), T::abs(x.b)}; }
    static D neg(D x) { return {T::neg(x.a), T::neg(x.b)}; }
    static M lt(D x, D y) { return {T::lt(x.a, y.a), T::lt(x.b, y.b)}; }
    static M le(D x, D y) { return {T::le(x.a, y.a), T::le(x.b, y.b)}; }
    static M gt(D x, D y) { return {T::gt(x.a, y.a), T::gt(x.b, y.b)}; }
    static M eq(D x, D y) { return {T::eq(x.a, y.a), T::eq(x.b, y.b)}; }
    static M neq(D x, D y) { return {T::neq(x.a, y.a), T::neq(x.b, y.b)}; }
    static M mand(M x, M y) { return {T::mand(x.a, y.a), T::mand(x.b, y.b)}; }
    static M mor(M x, M y) { return {T::mor(x.a, y.a), T::mor(x.b, y.b)}; }
    static D select(M m, D x, D y) { return {T::select(m.a, x.a, y.a), T::select(m.b, x.b, y.b)}; }
    static int bits(M m) { return T::bits(m.a) | (T::bits(m.b) << T::kWidth); }
};

#if defined(__SSE2__)

/// 2 double lanes, SSE2.
struct Sse2d {
    using D = __m128d;
    using M = __m128d;
    static constexpr int kWidth = 2;
    static D splat(double v) { return _mm_set1_pd(v); }
    /// Aligned to 16 bytes.
    static D load(const double *p) { return _mm_load_pd(p); }
    static void store(double *p, D x) { _mm_store_pd(p, x); }
    static D sqrt(D x) { return _mm_sqrt_pd(x); }
    static D abs(D x) { return _mm_andnot_pd(_mm_set1_pd(-0.0), x); }
    static D neg(D x) { return _mm_xor_pd(x, _mm_set1_pd(-0.0)); }
    static M lt(D a, D b) { return _mm_cmplt_pd(a, b); }
    static M le(D a, D b) { return _mm_cmple_pd(a, b); }
    static M gt(D a, D b) { return _mm_cmpgt_pd(a, b); }
    static M eq(D a, D b) { return _mm_cmpeq_pd(a, b); }
    static M neq(D a, D b) { return _mm_cmpneq_pd(a, b); }
    static M mand(M a, M b) { return _mm_and_pd(a, b); }
    static M mor(M a, M b) { return _mm_or_pd(a, b); }
    static D select(M m, D a, D b) { return _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b)); }
    static int bits(M m) { return _mm_movemask_pd(m); }
};

/// 4 double lanes as two SSE2 registers (see Twice above).
using Sse2dx2 = Twice<Sse2d>;

#endif

#if defined(__AVX2__)

/// 4 double lanes, AVX2 (only in the units built with -mavx2).
struct Avx2d {
    using D = __m256d;
    using M = __m256d;
    static constexpr int kWidth = 4;
    static D splat(double v) { return _mm256_set1_pd(v); }
    /// Aligned to 32 bytes.
    static D load(const double *p) { return _mm256_load_pd(p); }
    static void store(double *p, D x) { _mm256_store_pd(p, x); }
    static D sqrt(D x) { return _mm256_sqrt_pd(x); }
    static D abs(D x) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x); }
    static D neg(D x) { return _mm256_xor_pd(x, _mm256_set1_pd(-0.0)); }
    static M lt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OS); }
    static M le(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LE_OS); }
    static M gt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OS); }
    static M eq(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
    static M neq(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_NEQ_UQ); }
    static M mand(M a, M b) { return _mm256_and_pd(a, b); }
    static M mor(M a, M b) { return _mm256_or_pd(a, b); }
    static D select(M m, D a, D b) { return _mm256_blendv_pd(b, a, m); }
    static int bits(M m) { return _mm256_movemask_pd(m); }
};

/// 8 double lanes as two AVX2 registers (see Twice above).
using Avx2dx2 = Twice<Avx2d>;

#endif

}  // namespace microsculpt::simd
