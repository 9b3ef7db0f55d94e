// util/error.h — user-facing errors, warnings and internal checks.
//
// microsculpt::Error is thrown for bad input (files, JSON, options). Its message is one
// line and names the file and the problem ("scene.gltf: accessor 3: index 812 out of
// range"). The CLI prints it and exits with 1; the Python bindings raise
// microsculpt.Error. Warnings go to a process-wide sink (stderr by default) so the
// library can be quiet inside tests or pipelines.
// MICROSCULPT_CHECK guards invariants in all builds; MICROSCULPT_DCHECK in debug only.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace microsculpt {

class Error : public std::runtime_error {
  public:
    explicit Error(const std::string &msg) : std::runtime_error(msg) {}
};

/// Where warnings go. The default prints "microsculpt: warning: <msg>" to stderr.
using WarningSink = std::function<void(const std::string &)>;
void set_warning_sink(WarningSink sink);
void warning(const std::string &msg);

[[noreturn]] void check_failed(const char *expr, const char *file, int line);

}  // namespace microsculpt

#define MICROSCULPT_CHECK(x) ((x) ? (void)0 : ::microsculpt::check_failed(#x, __FILE__, __LINE__))
#ifdef NDEBUG
#define MICROSCULPT_DCHECK(x) ((void)0)
#else
#define MICROSCULPT_DCHECK(x) MICROSCULPT_CHECK(x)
#endif
