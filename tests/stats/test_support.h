// tests/stats/test_support.h — what many test files need: temporary folders, access to
// the external assets in ../shared/data, and a capture of the warnings a call emits.
//
// Shared data lives in ../shared/data beside the project root (MICROSCULPT_SOURCE_DIR,
// defined for every test binary). When that folder is absent a test that needs it skips
// with a message, unless MICROSCULPT_REQUIRE_SHARED=1 (CI), where it fails.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "util/error.h"

namespace microsculpt::test {

/// Collects every warning (util/error.h) emitted while it lives, instead of printing it.
struct WarningCapture {
    std::vector<std::string> messages;
    WarningCapture() {
        set_warning_sink([this](const std::string &m) { messages.push_back(m); });
    }
    ~WarningCapture() { set_warning_sink(nullptr); }
    WarningCapture(const WarningCapture &) = delete;
    WarningCapture &operator=(const WarningCapture &) = delete;
    /// How many of the messages contain `needle`.
    int count(const std::string &needle) const {
        int n = 0;
        for (const std::string &m : messages) n += m.find(needle) != std::string::npos;
        return n;
    }
};

/// Absolute path of ../shared/data/<relative> (not checked).
inline std::string shared_data_path(const std::string &relative) {
    return std::string(MICROSCULPT_SOURCE_DIR) + "/../shared/data/" + relative;
}
inline bool shared_data_available() {
    return std::filesystem::is_directory(std::string(MICROSCULPT_SOURCE_DIR) + "/../shared/data");
}
inline bool shared_data_required() {
    const char *v = std::getenv("MICROSCULPT_REQUIRE_SHARED");
    return v && std::string(v) == "1";
}

/// A fresh folder under the system temp dir, removed with everything in it at the end of
/// the scope. `tag` names it for debugging.
class TempDir {
  public:
    explicit TempDir(const std::string &tag = "test") {
        static std::atomic<int> counter{0};
        m_path = std::filesystem::temp_directory_path() /
                 ("microsculpt_" + tag + "_" + std::to_string(getpid()) + "_" +
                  std::to_string(counter++));
        std::filesystem::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    TempDir(const TempDir &) = delete;
    TempDir &operator=(const TempDir &) = delete;

    const std::filesystem::path &path() const { return m_path; }
    std::string file(const std::string &name) const { return (m_path / name).string(); }

  private:
    std::filesystem::path m_path;
};

/// A real second thread for "1 thread vs 2 threads" tests. A bare task_arena(2) gets no
/// worker on a 1-core runner (TBB's default limit is the core count), so such a test
/// would compare 1 thread with 1. This raises the process-wide limit to 2 for its lifetime
/// (tbb::global_control) and second_thread_ran() proves it: two tasks of an arena of 2
/// each wait for the other, which only two threads running at once can satisfy (false
/// after 20 s).
class TwoThreads {
  public:
    bool second_thread_ran() {
        std::atomic<int> arrived{0};
        std::atomic<bool> both{true};
        auto meet = [&] {
            arrived.fetch_add(1);
            auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
            while (arrived.load() < 2)
                if (std::chrono::steady_clock::now() > until) {
                    both = false;
                    return;
                }
        };
        tbb::task_arena arena(2);
        arena.execute([&] { tbb::parallel_invoke(meet, meet); });
        return both.load() && arrived.load() == 2;
    }

  private:
    tbb::global_control m_control{tbb::global_control::max_allowed_parallelism, 2};
};

}  // namespace microsculpt::test

/// Skips the calling test when ../shared/data is absent (fails under
/// MICROSCULPT_REQUIRE_SHARED=1).
#define MICROSCULPT_REQUIRE_SHARED_DATA()                                              \
    do {                                                                               \
        if (!::microsculpt::test::shared_data_available()) {                           \
            if (::microsculpt::test::shared_data_required())                           \
                FAIL() << "../shared/data is required (MICROSCULPT_REQUIRE_SHARED=1)"; \
            GTEST_SKIP() << "../shared/data not found";                                \
        }                                                                              \
    } while (0)
