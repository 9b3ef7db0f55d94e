// core/util/src/oiio_loader.cpp — finds and loads the OpenImageIO plugin
// (libmicrosculpt_oiio.so, oiio_plugin.h) the first time util needs it. Where it looks, in
// order: $MICROSCULPT_OIIO_PLUGIN when set (a path, for relocated installs; then the only
// place tried); else the directory of the binary that holds this code (the executable, or
// microsculpt/_core*.so in a wheel, where the plugin is installed beside it), then the
// plugin's path in the build tree (compiled in as MICROSCULPT_OIIO_PLUGIN_BUILD_PATH).
// A failure is remembered and reported the same way on every later call.
#include "oiio_plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "util/error.h"

namespace microsculpt::oiio {

namespace {

constexpr const char *kPluginFile = "libmicrosculpt_oiio.so";

struct Loaded {
    const Plugin *plugin = nullptr;
    std::string error;  ///< why it could not be loaded (when plugin is null)
};

std::string this_binary_dir() {
    Dl_info info{};
    if (!dladdr(reinterpret_cast<const void *>(&this_binary_dir), &info) || !info.dli_fname)
        return {};
    std::error_code ec;
    std::filesystem::path p = std::filesystem::weakly_canonical(info.dli_fname, ec);
    return ec ? std::string() : p.parent_path().string();
}

Loaded load() {
    std::vector<std::string> candidates;
    if (const char *env = std::getenv("MICROSCULPT_OIIO_PLUGIN"); env && *env) {
        candidates.push_back(env);  // named explicitly: the only place looked at
    } else {
        if (std::string dir = this_binary_dir(); !dir.empty())
            candidates.push_back((std::filesystem::path(dir) / kPluginFile).string());
#ifdef MICROSCULPT_OIIO_PLUGIN_BUILD_PATH
        candidates.push_back(MICROSCULPT_OIIO_PLUGIN_BUILD_PATH);
#endif
    }
    Loaded out;
    std::string tried;
    for (const std::string &path : candidates) {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) {
            tried += (tried.empty() ? "" : ", ") + path;
            continue;
        }
        void *handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char *why = dlerror();
            out.error = "cannot load " + path + ": " + (why ? why : "unknown error");
            return out;
        }
        auto entry = reinterpret_cast<EntryPoint>(dlsym(handle, kEntryPoint));
        const Plugin *p = entry ? entry() : nullptr;
        if (!p || p->version != kOiioPluginVersion || !p->open || !p->encode) {
            out.error = path + " is not a matching microsculpt OpenImageIO plugin";
            return out;
        }
        out.plugin = p;  // never unloaded: OpenImageIO keeps threads and static state
        return out;
    }
    out.error = "the OpenImageIO plugin " + std::string(kPluginFile) +
                " was not found (looked for " + tried + ")";
    return out;
}

}  // namespace

const Plugin &plugin(const std::string &name, const char *what) {
    static std::once_flag once;
    static Loaded loaded;
    std::call_once(once, [] { loaded = load(); });
    if (!loaded.plugin) throw Error(name + ": cannot " + what + ": " + loaded.error);
    return *loaded.plugin;
}

}  // namespace microsculpt::oiio
