// tests/stats/simd_levels.h — the SIMD widths of the batch kernels (util/simd.h) for tests that
// compare them: a scoped override of simd::level(), the widths this build can run on this CPU,
// and the CPU's AVX2 flag asked of the compiler's builtin (an oracle independent of simd.cpp).
#pragma once

#include <vector>

#include "util/simd.h"

namespace microsculpt::test {

/// Forces the batch kernels' lanes (util/simd.h) while it lives, then restores the level
/// before. active(): whether `l` is in force (the CPU or the build may lack it).
class SimdLevel {
  public:
    explicit SimdLevel(simd::Level l)
        : m_before(simd::set_level(l)), m_active(simd::level() == l) {}
    ~SimdLevel() { simd::set_level(m_before); }
    SimdLevel(const SimdLevel &) = delete;
    SimdLevel &operator=(const SimdLevel &) = delete;
    bool active() const { return m_active; }

  private:
    simd::Level m_before;
    bool m_active;
};

/// The lane widths this build can run on this CPU, narrowest first: SSE2 and, where the CPU
/// has it, AVX2 (none on targets without SSE2). Tests of the batch kernels run over all.
inline std::vector<simd::Level> simd_levels() {
    std::vector<simd::Level> levels;
    for (simd::Level l : {simd::Level::Sse2, simd::Level::Avx2})
        if (SimdLevel(l).active()) levels.push_back(l);
    return levels;
}

/// Whether this CPU has AVX2, asked of the compiler's own builtin (not of util/simd.h).
inline bool cpu_has_avx2() {
#if defined(__x86_64__) || defined(__i386__)
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

}  // namespace microsculpt::test
