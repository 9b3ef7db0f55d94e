// core/util/src/sampling_spherical_avx2.cpp — the 8-lane AVX2 instantiation of the kernel of
// core/util/src/spherical_lanes.h. Built alone with -mavx2, without FMA and with
// -ffp-contract=off (core/CMakeLists.txt microsculpt_avx2_sources); sampling_spherical.cpp
// calls it only where simd::level() is AVX2, for whole groups of eight: two registers of
// four doubles, because the kernel's chain of divisions and square roots is too long for
// the processor to overlap one group with the next.
#include "spherical_lanes.h"
#include "util/sampling_spherical.h"

#if !defined(__AVX2__)
#error "sampling_spherical_avx2.cpp must be built with -mavx2"
#endif

namespace microsculpt::spherical_avx2 {

void sample(const SphericalTriangleQuery *q, size_t n, SphericalTriangleSample *out) {
    using S = simd::Avx2dx2;
    for (size_t k = 0; k + S::kWidth <= n; k += S::kWidth)
        spherical_lanes::sample_group<S>(q + k, S::kWidth, out + k);
}

}  // namespace microsculpt::spherical_avx2
