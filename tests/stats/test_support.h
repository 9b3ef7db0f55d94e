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
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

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

/// Real extra threads for "1 thread vs n threads" tests. A bare task_arena(n) gets no
/// worker on a 1-core runner (TBB's default limit is the core count), so such a test
/// would compare 1 thread with 1. This raises the process-wide limit to n for its lifetime
/// (tbb::global_control) and all_ran() proves it: n tasks of an arena of n each wait for
/// the others, which only n threads running at once can satisfy (false after 20 s). More
/// threads than cores is the point: it interleaves the workers on a small runner.
class Threads {
  public:
    explicit Threads(int n)
        : m_n(n), m_control(tbb::global_control::max_allowed_parallelism, size_t(n)) {}
    int count() const { return m_n; }
    bool all_ran() {
        std::atomic<int> arrived{0};
        std::atomic<bool> all{true};
        auto meet = [&] {
            arrived.fetch_add(1);
            auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
            while (arrived.load() < m_n)
                if (std::chrono::steady_clock::now() > until) {
                    all = false;
                    return;
                }
        };
        tbb::task_arena arena(m_n);
        arena.execute([&] {
            tbb::task_group g;
            for (int k = 0; k < m_n; ++k) g.run(meet);
            g.wait();
        });
        return all.load() && arrived.load() == m_n;
    }

  private:
    int m_n;
    tbb::global_control m_control;
};

/// Threads(2), as the older tests name it.
class TwoThreads : public Threads {
  public:
    TwoThreads() : Threads(2) {}
    bool second_thread_ran() { return all_ran(); }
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
