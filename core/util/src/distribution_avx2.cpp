// core/util/src/distribution_avx2.cpp — the tables' batch samples in 4 AVX2 lanes:
// Distribution2D's (DistributionTable::sample, core/util/src/distribution.cpp, on the
// marginal, then on each lane's row) and Distribution1D's discrete one
// (DistributionTable::sample_discrete), with the CDF, guide and weight loads as gathers. Built
// alone with -mavx2, without FMA and with -ffp-contract=off (core/CMakeLists.txt
// microsculpt_avx2_sources); distribution.cpp calls it only where simd::level() is AVX2.
//
// Every step is the scalar step's IEEE operation: the clamps as selects in std::clamp's
// order, the search for the upper bound of u between the guide entries as a linear scan
// (the CDF is non-decreasing, so the count of entries <= u from the first is the upper
// bound), the conversions with the scalar casts' rounding (truncation to int, nearest to
// float), a NaN u as 0. A lane the lanes cannot finish with the scalar bits is marked for
// the caller to redo with the scalar code: a search longer than kMaxScan cells, or an x that
// the rounding to float put in another cell (the scalar code then steps x back with nextafter;
// the discrete sample has no such step).
#include <immintrin.h>

#include "distribution_lanes.h"

#if !defined(__AVX2__)
#error "distribution_avx2.cpp must be built with -mavx2"
#endif

namespace microsculpt::distribution_avx2 {

namespace {

static_assert(sizeof(Vec2f) == 2 * sizeof(Float), "Vec2f must be two packed floats");

/// Longest scan of CDF entries a lane makes before it is left to the scalar search (the
/// guide table makes the expected scan about three entries).
constexpr int kMaxScan = 16;
/// The first entries of the scan, loaded at once.
constexpr int kUnrolled = 3;

/// Lane k's 32-bit one where bit k of `bits` is set.
alignas(16) constexpr int32_t kBitLanes[16][4] = {
    {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {1, 1, 0, 0}, {0, 0, 1, 0}, {1, 0, 1, 0},
    {0, 1, 1, 0}, {1, 1, 1, 0}, {0, 0, 0, 1}, {1, 0, 0, 1}, {0, 1, 0, 1}, {1, 1, 0, 1},
    {0, 0, 1, 1}, {1, 0, 1, 1}, {0, 1, 1, 1}, {1, 1, 1, 1}};

__m128i bit_lanes(int bits) {
    return _mm_load_si128(reinterpret_cast<const __m128i *>(kBitLanes[bits]));
}

/// 32-bit lane masks (all ones where set) from a 64-bit one.
__m128i narrow_mask(__m256d m) {
    const __m256i idx = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
    return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(m), idx));
}

/// base[idx[k]] in lane k (the masked form, whose source operand is defined: GCC 12 warns
/// on the unmasked one's undefined source).
__m256d gather(const double *base, __m128i idx) {
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, idx, all, 8);
}

/// double(clamp_unit(u)) in each lane. No lane of u is NaN: the callers replace a NaN by 0,
/// as DistributionTable's search value does.
__m256d search_values(__m128 u) {
    const __m128 one_minus = _mm_set1_ps(kOneMinusEpsilon);
    const __m128 uc = _mm_blendv_ps(u, one_minus, _mm_cmplt_ps(one_minus, u));
    return _mm256_cvtps_pd(_mm_blendv_ps(uc, _mm_setzero_ps(), _mm_cmplt_ps(u, _mm_setzero_ps())));
}

/// DistributionTable::guide_slot(uu) in each lane, for n cells.
__m128i guide_slots(__m256d uu, int n) {
    return _mm_min_epi32(_mm256_cvttpd_epi32(_mm256_mul_pd(uu, _mm256_set1_pd(double(n)))),
                         _mm_set1_epi32(n - 1));
}

/// DistributionTable::find_cell(uu) in each lane, for n cells, lane k's table at
/// cdf + cbase[k] and guide + cbase[k] (n + 1 entries each). Sets bit k of *redo where lane
/// k's scan is longer than kMaxScan (its cell is then wrong).
__m128i find_cells(const double *cdf, const int *guide, __m128i cbase, int n, __m256d uu,
                   int *redo) {
    const __m128i at = _mm_add_epi32(cbase, guide_slots(uu, n));
    const __m128i g0 = _mm_i32gather_epi32(guide, at, 4);
    const __m128i g1 = _mm_i32gather_epi32(guide, _mm_add_epi32(at, _mm_set1_epi32(1)), 4);
    const __m128i first = _mm_max_epi32(g0, _mm_setzero_si128());
    const __m128i last = _mm_min_epi32(_mm_add_epi32(g1, _mm_set1_epi32(2)), _mm_set1_epi32(n + 1));
    auto masked_gather = [&](__m128i e, __m128i mask) {
        return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), cdf, _mm_add_epi32(cbase, e),
                                        _mm256_castsi256_pd(_mm256_cvtepi32_epi64(mask)), 8);
    };
    // The upper bound = first + the count of entries <= uu in [first, last): the first
    // kUnrolled entries' loads are independent, the rest (rare) a loop of dependent steps.
    __m128i pos = first;
    for (int s = 0; s < kUnrolled; ++s) {
        const __m128i e = _mm_add_epi32(first, _mm_set1_epi32(s));
        const __m128i inside = _mm_cmpgt_epi32(last, e);
        const __m256d c = masked_gather(e, inside);
        const __m128i le = _mm_and_si128(narrow_mask(_mm256_cmp_pd(c, uu, _CMP_LE_OQ)), inside);
        pos = _mm_sub_epi32(pos, le);  // le is -1 where the entry counts
    }
    for (int s = kUnrolled;; ++s) {
        // Lanes whose count reached s and whose range goes on.
        const __m128i active =
            _mm_and_si128(_mm_cmpgt_epi32(last, pos),
                          _mm_cmpeq_epi32(pos, _mm_add_epi32(first, _mm_set1_epi32(s))));
        const int active_bits = _mm_movemask_ps(_mm_castsi128_ps(active));
        if (active_bits == 0) break;
        const __m256d c = masked_gather(pos, active);
        const int step = _mm256_movemask_pd(_mm256_cmp_pd(c, uu, _CMP_LE_OQ)) & active_bits;
        if (step == 0) break;
        if (s == kMaxScan) {
            *redo |= step;
            break;
        }
        pos = _mm_add_epi32(pos, bit_lanes(step));
    }
    const __m128i i = _mm_sub_epi32(pos, _mm_set1_epi32(1));
    return _mm_min_epi32(_mm_max_epi32(i, _mm_setzero_si128()), _mm_set1_epi32(n - 1));
}

/// The result of DistributionTable::sample in 4 lanes.
struct Lanes1D {
    __m128i cell;
    __m128 x;
    __m128 pdf;
    int redo;  // bit k: lane k needs the scalar code
};

/// DistributionTable::sample(u) in each lane, for n cells, lane k's table at
/// cdf + cbase[k] and guide + cbase[k] (n + 1 entries each) and func + fbase[k], with
/// integral[k]. No lane of u is NaN.
Lanes1D sample_lanes(const double *cdf, const int *guide, const Float *func, __m128i cbase,
                     __m128i fbase, __m128 integral, int n, __m128 u) {
    const __m128 zero = _mm_setzero_ps(), one_minus = _mm_set1_ps(kOneMinusEpsilon);
    const __m256d dn = _mm256_set1_pd(double(n));
    Lanes1D r;
    r.redo = 0;
    const __m256d uu = search_values(u);
    const __m128i i = find_cells(cdf, guide, cbase, n, uu, &r.redo);
    r.cell = i;
    // The position within the cell, clamped as std::clamp(du, 0.0, 1.0).
    const __m128i ci = _mm_add_epi32(cbase, i);
    const __m256d c0 = gather(cdf, ci);
    const __m256d c1 = gather(cdf, _mm_add_epi32(ci, _mm_set1_epi32(1)));
    const __m256d width = _mm256_sub_pd(c1, c0);
    const __m256d zd = _mm256_setzero_pd(), oned = _mm256_set1_pd(1.0);
    __m256d du = _mm256_blendv_pd(zd, _mm256_div_pd(_mm256_sub_pd(uu, c0), width),
                                  _mm256_cmp_pd(width, zd, _CMP_GT_OQ));
    du = _mm256_blendv_pd(du, oned, _mm256_cmp_pd(oned, du, _CMP_LT_OQ));
    du = _mm256_blendv_pd(du, zd, _mm256_cmp_pd(du, zd, _CMP_LT_OQ));
    // x = clamp_unit(Float((i + du) / n)).
    __m128 x = _mm256_cvtpd_ps(_mm256_div_pd(_mm256_add_pd(_mm256_cvtepi32_pd(i), du), dn));
    const __m128 xc = _mm_blendv_ps(x, one_minus, _mm_cmplt_ps(one_minus, x));
    x = _mm_blendv_ps(xc, zero, _mm_cmplt_ps(x, zero));
    r.x = x;
    // cell_of(x, n) must be i, else the scalar code moves x.
    const __m256d t = _mm256_mul_pd(_mm256_cvtps_pd(x), dn);
    __m128i cell = _mm256_cvttpd_epi32(t);
    cell = _mm_andnot_si128(narrow_mask(_mm256_cmp_pd(t, zd, _CMP_LE_OQ)), cell);
    cell = _mm_min_epi32(cell, _mm_set1_epi32(n - 1));
    r.redo |= 0xf & ~_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(cell, i)));
    // pdf = integral > 0 ? func[i] / integral : 1.
    const __m128 f = _mm_i32gather_ps(func, _mm_add_epi32(fbase, i), 4);
    r.pdf = _mm_blendv_ps(_mm_set1_ps(1.f), _mm_div_ps(f, integral), _mm_cmpgt_ps(integral, zero));
    return r;
}

/// The x and y of 4 packed Vec2f.
void load_pairs(const Vec2f *u, __m128 *x, __m128 *y) {
    const __m256 v = _mm256_loadu_ps(reinterpret_cast<const float *>(u));
    const __m256 s = _mm256_permutevar8x32_ps(v, _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7));
    *x = _mm256_castps256_ps128(s);
    *y = _mm256_extractf128_ps(s, 1);
}

/// A NaN lane of u as 0 (DistributionTable's search value).
__m128 replace_nan(__m128 u) { return _mm_andnot_ps(_mm_cmpunord_ps(u, u), u); }

}  // namespace

void sample(const DistributionLanes &t, const Vec2f *u, size_t n, Vec2f *out, Float *pdf, int *rows,
            uint8_t *redo) {
    // Three passes, as the scalar batch: the marginal for every group (its table is small
    // and cached), with a hint for each sample's guide entry in its row; the hints for the
    // CDF and weight entries where each row search starts; then the rows, whose loads have
    // had the other groups' work to arrive in. A tail of fewer than 4 is left to the caller.
    const size_t groups = n / 4;
    alignas(16) Float xv[256], pv[256];
    alignas(16) int32_t guide_at[256];
    const size_t stride = size_t(t.nu) + 1;
    const __m128i vstride = _mm_set1_epi32(int(stride)), vnu = _mm_set1_epi32(t.nu);
    const __m128 marginal_integral = _mm_set1_ps(t.marginal_integral);
    for (size_t k = 0; k < n; ++k) redo[k] = k >= 4 * groups;
    for (size_t g = 0; g < groups; ++g) {
        __m128 ux, uy;
        load_pairs(u + 4 * g, &ux, &uy);
        uy = replace_nan(uy);
        ux = replace_nan(ux);
        const Lanes1D m =
            sample_lanes(t.marginal_cdf, t.marginal_guide, t.marginal_func, _mm_setzero_si128(),
                         _mm_setzero_si128(), marginal_integral, t.nv, uy);
        _mm_storeu_si128(reinterpret_cast<__m128i *>(rows + 4 * g), m.cell);
        _mm_store_ps(xv + 4 * g, m.x);
        _mm_store_ps(pv + 4 * g, m.pdf);
        const int bad = m.redo;
        // The guide entry each row search reads first, as find_cell computes its slot.
        const __m128i at =
            _mm_add_epi32(_mm_mullo_epi32(m.cell, vstride), guide_slots(search_values(ux), t.nu));
        _mm_store_si128(reinterpret_cast<__m128i *>(guide_at + 4 * g), at);
        for (int j = 0; j < 4; ++j) {
            redo[4 * g + size_t(j)] = uint8_t((bad >> j) & 1);
            __builtin_prefetch(t.guide + guide_at[4 * g + size_t(j)]);
        }
    }
    for (size_t k = 0; k < 4 * groups; ++k) {
        const int first = t.guide[guide_at[k]] > 0 ? t.guide[guide_at[k]] : 0;
        __builtin_prefetch(t.cdf + size_t(rows[k]) * stride + size_t(first));
        __builtin_prefetch(t.func + size_t(rows[k]) * size_t(t.nu) + size_t(first));
    }
    for (size_t g = 0; g < groups; ++g) {
        __m128 ux, uy;
        load_pairs(u + 4 * g, &ux, &uy);
        ux = replace_nan(ux);
        const __m128i r = _mm_loadu_si128(reinterpret_cast<const __m128i *>(rows + 4 * g));
        const __m128 integral = _mm_i32gather_ps(t.row_integral, r, 4);
        const Lanes1D c = sample_lanes(t.cdf, t.guide, t.func, _mm_mullo_epi32(r, vstride),
                                       _mm_mullo_epi32(r, vnu), integral, t.nu, ux);
        const int bad = c.redo;
        const __m128 p = _mm_mul_ps(_mm_load_ps(pv + 4 * g), c.pdf);
        const __m128 y = _mm_load_ps(xv + 4 * g);
        float *o = reinterpret_cast<float *>(out + 4 * g);
        _mm_storeu_ps(o, _mm_unpacklo_ps(c.x, y));
        _mm_storeu_ps(o + 4, _mm_unpackhi_ps(c.x, y));
        _mm_storeu_ps(pdf + 4 * g, p);
        for (int j = 0; j < 4; ++j) redo[4 * g + size_t(j)] |= uint8_t((bad >> j) & 1);
    }
}

void sample_discrete(const DistributionTable &t, const Float *u, size_t n, int *index, Float *pmf,
                     Float *u_remapped, uint8_t *redo) {
    const size_t groups = n / 4;
    const int cells = int(t.n);
    const __m256d zd = _mm256_setzero_pd();
    for (size_t k = 4 * groups; k < n; ++k) redo[k] = 1;
    for (size_t g = 0; g < groups; ++g) {
        const __m256d uu = search_values(replace_nan(_mm_loadu_ps(u + 4 * g)));
        int bad = 0;
        const __m128i i = find_cells(t.cdf, t.guide, _mm_setzero_si128(), cells, uu, &bad);
        // pmf = Float(width); u_remapped = clamp_unit(Float(width > 0 ? (uu − c0) / width : 0)).
        const __m256d c0 = gather(t.cdf, i);
        const __m256d width = _mm256_sub_pd(gather(t.cdf, _mm_add_epi32(i, _mm_set1_epi32(1))), c0);
        const __m256d du = _mm256_blendv_pd(zd, _mm256_div_pd(_mm256_sub_pd(uu, c0), width),
                                            _mm256_cmp_pd(width, zd, _CMP_GT_OQ));
        const __m128 one_minus = _mm_set1_ps(kOneMinusEpsilon);
        const __m128 r = _mm256_cvtpd_ps(du);
        const __m128 rc = _mm_blendv_ps(r, one_minus, _mm_cmplt_ps(one_minus, r));
        _mm_storeu_si128(reinterpret_cast<__m128i *>(index + 4 * g), i);
        _mm_storeu_ps(pmf + 4 * g, _mm256_cvtpd_ps(width));
        _mm_storeu_ps(u_remapped + 4 * g,
                      _mm_blendv_ps(rc, _mm_setzero_ps(), _mm_cmplt_ps(r, _mm_setzero_ps())));
        for (int j = 0; j < 4; ++j) redo[4 * g + size_t(j)] = uint8_t((bad >> j) & 1);
    }
}

}  // namespace microsculpt::distribution_avx2
