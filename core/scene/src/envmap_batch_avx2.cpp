// core/scene/src/envmap_batch_avx2.cpp — the 8-lane AVX2 instantiation of the kernel of
// core/scene/src/envmap_lanes.h (envmap_avx2:: there). Built alone with -mavx2, without FMA and
// with -ffp-contract=off (core/CMakeLists.txt microsculpt_avx2_sources); envmap_batch.cpp calls
// it only where simd::level() is AVX2. Its scalar fallbacks are calls into envmap.cpp.
#include "envmap_lanes.h"

#if !defined(__AVX2__)
#error "envmap_batch_avx2.cpp must be built with -mavx2"
#endif

namespace microsculpt::envmap_avx2 {

void eval_pdf(const EnvmapLanesInput &m, const Vec3f *d, size_t n, Color3f *L, Float *pdf) {
    envmap_lanes::eval_pdf<simd::Avx2>(m, d, n, L, pdf);
}

void uv_to_direction(const EnvmapLanesInput &m, const Vec2f *uv, size_t n, Vec3f *wi) {
    envmap_lanes::uv_to_direction<simd::Avx2>(m, uv, n, wi);
}

}  // namespace microsculpt::envmap_avx2
