// bench/bench_common.h — what the benchmarks share: wall clocks, the thread count they
// report, the studio environment map they light with, and a scratch folder.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>

namespace microsculpt::bench {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The thread count a run with `threads` (0 = all cores) uses.
int effective_threads(int threads);

/// ../shared/data/env/studio_small_03_1k.hdr found beside the working directory or the
/// source tree, or "" when absent.
std::string shared_studio_map();

/// A fresh folder under the system temp dir, removed at the end of the scope.
class ScratchDir {
  public:
    explicit ScratchDir(const std::string &tag);
    ~ScratchDir();
    ScratchDir(const ScratchDir &) = delete;
    ScratchDir &operator=(const ScratchDir &) = delete;
    const std::filesystem::path &path() const { return m_path; }

  private:
    std::filesystem::path m_path;
};

}  // namespace microsculpt::bench
