// fuzz/fuzz_selftest.cpp — the fuzz lane's self-test (scripts/fuzz_ci.sh runs it first): a
// target with a heap-buffer overflow on inputs that start with "crash me", which the lane
// feeds it and must see fail with AddressSanitizer's report, so that a lane which stopped
// noticing crashes fails instead of passing. Links nothing of microsculpt.
#include <cstddef>
#include <cstdint>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const char kCrash[] = "crash me";
    if (size < sizeof(kCrash) - 1 || std::memcmp(data, kCrash, sizeof(kCrash) - 1) != 0) return 0;
    volatile char *buffer = new char[4];
    buffer[size] = 1;  // size >= 8: past the end
    delete[] buffer;
    return 0;
}
