// core/scene/src/envmap_batch.cpp — EnvironmentMap::eval_pdf over an array of directions in SIMD
// lanes, with the same bits as the scalar eval_pdf() (and uv_to_direction over an array of map
// coordinates, alike). The kernel is that of
// core/scene/src/envmap_lanes.h; this unit (baseline x86-64) runs it four directions at a time in
// SSE2 lanes, or hands the groups of eight to envmap_batch_avx2.cpp where simd::level() chose
// AVX2. The directions left over by the widest groups go through the 4-lane kernel, the last
// n mod 4 through eval_pdf(), as does everything on targets without SSE2.
#include "envmap_lanes.h"
#include "scene/envmap.h"
#include "util/simd.h"

namespace microsculpt {

#if defined(__SSE2__)

EnvmapLanesInput EnvironmentMap::lanes_input() const {
    return EnvmapLanesInput{this,
                            m_texels.data(),
                            m_image.width(),
                            m_image.height(),
                            m_distribution.integral() == 0,
                            m_cos_rot,
                            m_sin_rot,
                            m_intensity};
}

void EnvironmentMap::uv_to_direction(const Vec2f *uv, size_t n, Vec3f *wi) const {
    const EnvmapLanesInput in = lanes_input();
    size_t k = 0;
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (simd::level() == simd::Level::Avx2) {
        k = n - n % 8;
        if (k > 0) envmap_avx2::uv_to_direction(in, uv, k, wi);
    }
#endif
    const size_t m = k + (n - k) / 4 * 4;
    envmap_lanes::uv_to_direction<simd::Sse2>(in, uv + k, m - k, wi + k);
    for (k = m; k < n; ++k) wi[k] = uv_to_direction(uv[k]);
}

void EnvironmentMap::eval_pdf(const Vec3f *d, size_t n, Color3f *L, Float *pdf) const {
    const EnvmapLanesInput in = lanes_input();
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

void EnvironmentMap::uv_to_direction(const Vec2f *uv, size_t n, Vec3f *wi) const {
    for (size_t k = 0; k < n; ++k) wi[k] = uv_to_direction(uv[k]);
}

void EnvironmentMap::eval_pdf(const Vec3f *d, size_t n, Color3f *L, Float *pdf) const {
    for (size_t k = 0; k < n; ++k) L[k] = eval_pdf(d[k], &pdf[k]);
}

#endif

}  // namespace microsculpt
