// core/util/src/plugin_loader.h — finding and loading util's optional modules (the
// OpenImageIO plugin, oiio_plugin.h; the OpenColorIO plugin, ocio/ocio_plugin.cpp), the one
// place that decides where a module may be. In order: the environment variable `env_var`
// when set (a path, for relocated installs; then the only place tried); else the directory
// of the binary that holds util (the executable, or microsculpt/_core*.so in a wheel, where
// pip installs the modules beside it), the directory of the running executable, and the
// module's build-tree path (compiled in). Modules are never unloaded.
#pragma once

#include <string>

namespace microsculpt {

/// dlopen()s the first candidate file that exists (see above) and returns its handle, or
/// null with *error saying what was tried or why the file did not load; *path is the file.
void *load_plugin(const char *file_name, const char *env_var, const char *build_path,
                  std::string *path, std::string *error);

}  // namespace microsculpt
