// core/util/src/oiio_loader.cpp — loads the OpenImageIO plugin (libmicrosculpt_oiio.so,
// oiio_plugin.h) the first time util needs it: where it looks is plugin_loader.h's rule, with
// $MICROSCULPT_OIIO_PLUGIN as the override and MICROSCULPT_OIIO_PLUGIN_BUILD_PATH compiled in.
// A failure is remembered and reported the same way on every later call.
#include "oiio_plugin.h"

#include <dlfcn.h>

#include <mutex>
#include <string>

#include "plugin_loader.h"
#include "util/error.h"

namespace microsculpt::oiio {

namespace {

constexpr const char *kPluginFile = "libmicrosculpt_oiio.so";

struct Loaded {
    const Plugin *plugin = nullptr;
    std::string error;  ///< why it could not be loaded (when plugin is null)
};

Loaded load() {
    Loaded out;
#ifdef MICROSCULPT_OIIO_PLUGIN_BUILD_PATH
    const char *build_path = MICROSCULPT_OIIO_PLUGIN_BUILD_PATH;
#else
    const char *build_path = nullptr;
#endif
    std::string path, why;
    void *handle = load_plugin(kPluginFile, "MICROSCULPT_OIIO_PLUGIN", build_path, &path, &why);
    if (!handle) {
        out.error = "the OpenImageIO plugin: " + why;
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

}  // namespace

const Plugin &plugin(const std::string &name, const char *what) {
    static std::once_flag once;
    static Loaded loaded;
    std::call_once(once, [] { loaded = load(); });
    if (!loaded.plugin) throw Error(name + ": cannot " + what + ": " + loaded.error);
    return *loaded.plugin;
}

}  // namespace microsculpt::oiio
