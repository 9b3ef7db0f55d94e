// core/render/src/bsdf_batch_avx2.cpp — the 8-lane AVX2 instantiation of the kernels of
// core/render/src/bsdf_lanes.h (bsdf_avx2:: there). Built alone with -mavx2, without FMA and with
// -ffp-contract=off (core/CMakeLists.txt microsculpt_avx2_sources); bsdf_batch.cpp calls it
// only where simd::level() is AVX2. Nothing here calls scalar code: the caller does the tails.
#include "bsdf_lanes.h"

#if !defined(__AVX2__)
#error "bsdf_batch_avx2.cpp must be built with -mavx2"
#endif

namespace microsculpt::bsdf_avx2 {

void sample_bsdfs(const BSDFSampleQuery *q, size_t n, std::optional<BSDFSample> *out) {
    bsdf_lanes::sample_groups<simd::Avx2>(q, n, out);
}

void eval_pdf_bsdfs(const BSDFEvalQuery *q, size_t n, Color3f *f, Color3f *f_specular, Float *pdf) {
    bsdf_lanes::eval_pdf_groups<simd::Avx2>(q, n, f, f_specular, pdf);
}

}  // namespace microsculpt::bsdf_avx2
