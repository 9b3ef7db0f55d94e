// core/util/src/overwrite_guard.cpp — outputs that are inputs (util/overwrite_guard.h).
#include "util/overwrite_guard.h"

#include <filesystem>

#include "util/error.h"

namespace microsculpt {

void refuse_overwriting_inputs(const std::string &output, const std::vector<std::string> &inputs) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (output.empty() || !fs::exists(output, ec)) return;
    for (const std::string &in : inputs) {
        if (in.empty()) continue;
        if (fs::equivalent(output, in, ec) && !ec)
            throw Error(output + ": the output is an input of this command (" + in +
                        "); choose another output path");
    }
}

}  // namespace microsculpt
