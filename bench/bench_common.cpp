// bench/bench_common.cpp — thread counts, the shared studio map and scratch folders.
#include "bench_common.h"

#include <unistd.h>

#include <tbb/info.h>

namespace microsculpt::bench {

int effective_threads(int threads) {
    return threads > 0 ? threads : tbb::info::default_concurrency();
}

std::string shared_studio_map() {
    const std::filesystem::path rel = "shared/data/env/studio_small_03_1k.hdr";
    for (const std::filesystem::path &base :
         {std::filesystem::path(".."), std::filesystem::path(MICROSCULPT_SOURCE_DIR) / ".."})
        if (std::filesystem::exists(base / rel)) return (base / rel).string();
    return "";
}

ScratchDir::ScratchDir(const std::string &tag)
    : m_path(std::filesystem::temp_directory_path() /
             ("microsculpt-bench-" + tag + "-" + std::to_string(getpid()))) {
    std::filesystem::create_directories(m_path);
}

ScratchDir::~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
}

}  // namespace microsculpt::bench
