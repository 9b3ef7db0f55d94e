// core/util/src/simd.cpp — the run-time choice of the batch kernels' lanes (util/simd.h): the
// CPU's features and MICROSCULPT_SIMD read once, the test override kept in an atomic.
#include "util/simd.h"

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace microsculpt::simd {

namespace {

/// The widest level this binary and this CPU support.
Level supported() {
#if defined(__SSE2__) && defined(MICROSCULPT_AVX2_KERNELS) && \
    (defined(__x86_64__) || defined(__i386__))
    static const Level l = __builtin_cpu_supports("avx2") ? Level::Avx2 : Level::Sse2;
    return l;
#elif defined(__SSE2__)
    return Level::Sse2;
#else
    return Level::Scalar;
#endif
}

/// supported(), lowered to SSE2 by MICROSCULPT_SIMD=sse2 (other values change nothing).
Level detected() {
    static const Level l = [] {
        const char *v = std::getenv("MICROSCULPT_SIMD");
        if (v && std::strcmp(v, "sse2") == 0 && supported() != Level::Scalar) return Level::Sse2;
        return supported();
    }();
    return l;
}

/// −1: none; else the Level set_level() forced.
std::atomic<int> g_forced{-1};

}  // namespace

Level level() {
    const int f = g_forced.load(std::memory_order_relaxed);
    return f < 0 ? detected() : Level(f);
}

Level set_level(Level l) {
    if (int(l) > int(supported())) l = supported();
    if (l == Level::Scalar && supported() != Level::Scalar)
        l = Level::Sse2;  // no scalar batch there
    const Level before = level();
    g_forced.store(int(l), std::memory_order_relaxed);
    return before;
}

const char *level_name(Level l) {
    switch (l) {
    case Level::Avx2: return "avx2";
    case Level::Sse2: return "sse2";
    default: return "scalar";
    }
}

}  // namespace microsculpt::simd
