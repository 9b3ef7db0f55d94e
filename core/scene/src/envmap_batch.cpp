// core/scene/src/envmap_batch.cpp — EnvironmentMap::eval_pdf over an array of directions in SIMD
// lanes, with the same bits as the scalar eval_pdf(). The kernel is that of
// core/scene/src/envmap_lanes.h; this unit (baseline x86-64) runs it four directions at a time in
// SSE2 lanes, or hands the groups of eight to envmap_batch_avx2.cpp where simd::level() chose
// AVX2. The directions left over by the widest groups go through the 4-lane kernel, the last
// n mod 4 through eval_pdf(), as does everything on targets without SSE2.
#include "envmap_lanes.h"
#include "scene/envmap.h"
#include "util/simd.h"

namespace microsculpt {

#if defined(__SSE2__)

void EnvironmentMap::eval_pdf(const Vec3f *d, size_t n, Color3f *L, Float *pdf) const {
    const EnvmapLanesInput in{this,
                              m_texels.data(),
                              m_image.width(),
                              m_image.height(),
                              m_distribution.integral() == 0,
                              m_cos_rot,
                              m_sin_rot,
                              m_intensity};
    size_t k = 0;
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (simd::level() == simd::Level::Avx2) {
        k = n - n % 8;
        if (k > 0) envmap_avx2::eval_pdf(in, d, k, L, pdf);
    }
#endif
    const size_t m = k + (n - k) / 4 * 4;
    envmap_lanes::eval_pdf<simd::Sse2>(in, d + k, m - k, L + k, pdf + k);
    for (k = m; k < n; ++k) L[k] = eval_pdf(d[k], &pdf[k]);
}

#else

void EnvironmentMap::eval_pdf(const Vec3f *d, size_t n, Color3f *L, Float *pdf) const {
    for (size_t k = 0; k < n; ++k) L[k] = eval_pdf(d[k], &pdf[k]);
}

#endif

}  // namespace microsculpt
