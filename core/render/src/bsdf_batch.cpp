// core/render/src/bsdf_batch.cpp — sample_bsdfs and eval_pdf_bsdfs of render/bsdf.h: BSDF::sample
// and BSDF::eval_pdf over arrays of queries in SIMD lanes, with the same bits as the scalar calls.
// The kernels are those of core/render/src/bsdf_lanes.h; this unit (baseline x86-64) runs them four
// at a time in SSE2 lanes, or hands the groups of eight to bsdf_batch_avx2.cpp where
// simd::level() chose AVX2. The queries left over by the widest groups go through the 4-lane
// kernel, the last n mod 4 through the scalar calls themselves, as does everything on targets
// without SSE2.
#include "render/bsdf.h"

#include "bsdf_lanes.h"
#include "util/simd.h"

namespace microsculpt {

#if defined(__SSE2__)

namespace {

/// How many of the first n queries the AVX2 kernels take (a multiple of 8; 0 where the
/// level is lower or the build has no AVX2 units).
size_t avx2_share(size_t n) {
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (simd::level() == simd::Level::Avx2) return n - n % 8;
#endif
    return 0;
}

}  // namespace

void sample_bsdfs(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out) {
    size_t k = avx2_share(n);
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (k > 0) bsdf_avx2::sample_bsdfs(q, k, out);
#endif
    const size_t m = k + (n - k) / 4 * 4;
    bsdf_lanes::sample_groups<simd::Sse2>(q + k, m - k, out + k);
    for (k = m; k < n; ++k) out[k] = q[k].bsdf.sample(q[k].wo, q[k].u_lobe, q[k].u);
}

void eval_pdf_bsdfs(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular, Float *pdf) {
    size_t k = avx2_share(n);
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (k > 0) bsdf_avx2::eval_pdf_bsdfs(q, k, f, f_specular, pdf);
#endif
    const size_t m = k + (n - k) / 4 * 4;
    bsdf_lanes::eval_pdf_groups<simd::Sse2>(q + k, m - k, f + k, f_specular + k, pdf + k);
    for (k = m; k < n; ++k) f[k] = q[k].bsdf->eval_pdf(q[k].wo, q[k].wi, &f_specular[k], &pdf[k]);
}

#else

void sample_bsdfs(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out) {
    for (size_t k = 0; k < n; ++k) out[k] = q[k].bsdf.sample(q[k].wo, q[k].u_lobe, q[k].u);
}

void eval_pdf_bsdfs(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular, Float *pdf) {
    for (size_t k = 0; k < n; ++k)
        f[k] = q[k].bsdf->eval_pdf(q[k].wo, q[k].wi, &f_specular[k], &pdf[k]);
}

#endif

}  // namespace microsculpt
