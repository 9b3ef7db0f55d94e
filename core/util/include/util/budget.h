// util/budget.h — the memory budget for buffers whose size comes from input (declared
// image sizes, --res, bake --size): the size is checked against the budget BEFORE the
// allocation, so a hostile or mistyped size fails with one clear message instead of
// allocating gigabytes or being killed. One buffer may take at most kMemoryBudgetBytes
// (4 GiB: a 16k × 8k RGBA float environment map is 2 GiB).
#pragma once

#include <cstdint>
#include <string>

#include "util/error.h"

namespace microsculpt {

constexpr uint64_t kMemoryBudgetBytes = uint64_t(4) << 30;

/// Throws Error("<what> needs N MiB, more than the 4096 MiB memory budget") when
/// `count` elements of `element_bytes` bytes exceed the budget (overflow-safe).
inline void check_memory_budget(uint64_t count, uint64_t element_bytes, const std::string &what) {
    bool over = element_bytes != 0 && count > kMemoryBudgetBytes / element_bytes;
    if (!over) return;
    double mib = double(count) * double(element_bytes) / double(1 << 20);
    throw Error(what + " needs " + std::to_string(uint64_t(mib)) + " MiB, more than the " +
                std::to_string(kMemoryBudgetBytes >> 20) + " MiB memory budget");
}

}  // namespace microsculpt
