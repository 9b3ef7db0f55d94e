// core/util/src/error.cpp — the warning sink and the check-failure handler.
#include "util/error.h"

#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace microsculpt {

namespace {
std::mutex g_sink_mutex;
WarningSink g_sink;
}  // namespace

void set_warning_sink(WarningSink sink) {
    std::lock_guard<std::mutex> lock(g_sink_mutex);
    g_sink = std::move(sink);
}

void warning(const std::string &msg) {
    std::lock_guard<std::mutex> lock(g_sink_mutex);
    if (g_sink)
        g_sink(msg);
    else
        std::fprintf(stderr, "microsculpt: warning: %s\n", msg.c_str());
}

void check_failed(const char *expr, const char *file, int line) {
    std::fprintf(stderr, "microsculpt: internal check failed: %s (%s:%d)\n", expr, file, line);
    std::abort();
}

}  // namespace microsculpt
