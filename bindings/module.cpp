// bindings/module.cpp — the `microsculpt._core` extension module: its version, the
// exception and warning types, and the calls to every declare_<area>() (one py_*.cpp each,
// in the OpenImageIO style). The Python package `microsculpt` re-exports what is defined
// here (bindings/microsculpt/__init__.py).
#include "py_common.h"
#include "tracer/render.h"
#include "util/error.h"
#include "util/limits.h"

#ifndef MICROSCULPT_VERSION
#error "MICROSCULPT_VERSION must be defined by the build (bindings/CMakeLists.txt)"
#endif

PYBIND11_MODULE(_core, m) {
    using namespace microsculpt::python;
    m.doc() =
        "microsculpt: sculpt anisotropic highlights by editing a direction field "
        "(native core; import the `microsculpt` package instead).";
    m.attr("__version__") = MICROSCULPT_VERSION;
    // The limits every call checks its arguments against (util/limits.h,
    // tracer/render_options.h), for Python code that checks before it calls.
    m.attr("MAX_IMAGE_SIDE") = microsculpt::kMaxImageSide;
    m.attr("MAX_THREADS") = microsculpt::kMaxThreads;
    m.attr("MAX_SPP") = microsculpt::kMaxSpp;
    m.attr("MAX_DEPTH") = microsculpt::kMaxDepth;

    // microsculpt::Error (bad input: files, JSON, options) keeps its message and derives
    // from RuntimeError; bad Python arguments are ValueError / TypeError.
    py::register_exception<microsculpt::Error>(m, "Error", PyExc_RuntimeError);
    install_warning_queue(m);

    declare_image(m);
    declare_camera(m);
    declare_envmap(m);
    declare_mesh(m);
    declare_material(m);
    declare_light(m);
    declare_scene_lists(m);
    declare_scene(m);
    declare_render(m);
    declare_strokes(m);
    declare_bake(m);
    declare_pickle(m);
}
