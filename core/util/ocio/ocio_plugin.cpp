// core/util/ocio/ocio_plugin.cpp — libmicrosculpt_ocio.so, the only code that links
// OpenColorIO. util/view_transform.cpp dlopens it on the first --ocio use, so a run without
// --ocio maps no OpenColorIO library. One C entry point:
//   microsculpt_ocio_apply(config, view, rgb, pixels, error, error_size)
// applies the processor from the scene-linear role ("scene_linear", else the config's
// reference space) to (default display, `view`) in place on `pixels` interleaved RGB
// floats (pixels = 0 only loads and checks). Returns 0, or 1 with one message in `error`
// naming the config file, or the view with the display's views listed. The last processor
// is cached (config path + view), guarded by a mutex.
#include <OpenColorIO/OpenColorIO.h>

#include <cstring>
#include <exception>
#include <mutex>
#include <string>

namespace OCIO = OCIO_NAMESPACE;

namespace {

std::mutex g_mutex;
std::string g_key;
OCIO::ConstCPUProcessorRcPtr g_cpu;

OCIO::ConstCPUProcessorRcPtr processor(const std::string &path, const std::string &view) {
    const std::string key = path + '\n' + view;
    if (g_cpu && key == g_key) return g_cpu;
    OCIO::ConstConfigRcPtr config;
    try {
        config = OCIO::Config::CreateFromFile(path.c_str());
    } catch (const std::exception &e) {
        std::string what = e.what();
        throw std::runtime_error(path + ": cannot load the OpenColorIO config: " + what);
    }
    const char *display = config->getDefaultDisplay();
    if (!display || !*display) throw std::runtime_error(path + ": the config has no display");
    std::string chosen = view.empty() ? config->getDefaultView(display) : view;
    std::string views;
    bool found = false;
    for (int i = 0; i < config->getNumViews(display); ++i) {
        const std::string v = config->getView(display, i);
        views += (views.empty() ? "" : ", ") + v;
        found = found || v == chosen;
    }
    if (!found)
        throw std::runtime_error(path + ": no view \"" + chosen + "\" in display \"" + display +
                                 "\" (views: " + views + ")");
    const char *linear = config->getColorSpace(OCIO::ROLE_SCENE_LINEAR) ? OCIO::ROLE_SCENE_LINEAR
                                                                        : OCIO::ROLE_REFERENCE;
    try {
        auto proc =
            config->getProcessor(linear, display, chosen.c_str(), OCIO::TRANSFORM_DIR_FORWARD);
        g_cpu = proc->getDefaultCPUProcessor();
    } catch (const std::exception &e) {
        std::string what = e.what();
        throw std::runtime_error(path + ": view \"" + chosen + "\": " + what);
    }
    g_key = key;
    return g_cpu;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int microsculpt_ocio_apply(
    const char *config, const char *view, float *rgb, long pixels, char *error, int error_size) {
    try {
        std::lock_guard<std::mutex> lock(g_mutex);
        auto cpu = processor(config, view);
        if (pixels > 0) {
            OCIO::PackedImageDesc desc(rgb, pixels, 1, 3);
            cpu->apply(desc);
        }
        return 0;
    } catch (const std::exception &e) {
        if (error && error_size > 0) {
            std::strncpy(error, e.what(), size_t(error_size) - 1);
            error[error_size - 1] = 0;
        }
        return 1;
    }
}
