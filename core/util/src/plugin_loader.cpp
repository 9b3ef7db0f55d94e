// core/util/src/plugin_loader.cpp — where util's optional modules are looked for
// (plugin_loader.h).
#include "plugin_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace microsculpt {

namespace {

/// The directory of the binary holding this function (the executable or a shared module).
std::filesystem::path this_binary_dir() {
    Dl_info info{};
    if (!dladdr(reinterpret_cast<const void *>(&this_binary_dir), &info) || !info.dli_fname)
        return {};
    std::error_code ec;
    std::filesystem::path p = std::filesystem::weakly_canonical(info.dli_fname, ec);
    return ec ? std::filesystem::path() : p.parent_path();
}

}  // namespace

void *load_plugin(const char *file_name, const char *env_var, const char *build_path,
                  std::string *path_out, std::string *error) {
    std::vector<std::filesystem::path> candidates;
    if (const char *env = std::getenv(env_var); env && *env) {
        candidates.emplace_back(env);  // named explicitly: the only place looked at
    } else {
        if (auto dir = this_binary_dir(); !dir.empty()) candidates.push_back(dir / file_name);
        std::error_code ec;
        auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
        if (!ec && std::find(candidates.begin(), candidates.end(), exe.parent_path() / file_name) ==
                       candidates.end())
            candidates.push_back(exe.parent_path() / file_name);
        if (build_path && *build_path) candidates.emplace_back(build_path);
    }
    std::string tried;
    for (const std::filesystem::path &path : candidates) {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) {
            tried += (tried.empty() ? "" : ", ") + path.string();
            continue;
        }
        *path_out = path.string();
        if (void *handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) return handle;
        const char *why = dlerror();
        *error = "cannot load " + path.string() + ": " + (why ? why : "unknown error");
        return nullptr;
    }
    *error = std::string(file_name) + " was not found (looked for " + tried + ")";
    return nullptr;
}

}  // namespace microsculpt
