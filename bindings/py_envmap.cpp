// bindings/py_envmap.cpp — microsculpt.Environment (scene/envmap.h): the importance-sampled
// lat-long environment, loaded from a file (what --env/--env-rotate/--env-intensity give),
// made from a float32 array or constant, with eval/pdf/sample for tests driven from Python.
#include <sstream>

#include "py_common.h"
#include "scene/envmap.h"

namespace microsculpt::python {

namespace {

using EnvPtr = std::shared_ptr<EnvironmentMap>;

void check_env_args(Float rotation_deg, Float intensity) {
    check_finite(rotation_deg, "Environment: rotation_deg");
    check_finite(intensity, "Environment: intensity");
    if (intensity < 0) throw py::value_error("Environment: intensity must be >= 0");
}

}  // namespace

void declare_envmap(py::module_ &m) {
    py::class_<EnvironmentMap, EnvPtr> cls(
        m, "Environment",
        "A lat-long environment map (DESIGN §2 mapping: v = 0 is +Y, the centre column looks "
        "along +Z), rotated about +Y by rotation_deg and scaled by intensity.");
    cls.def(
        py::init([](py::object path, Float rotation_deg, Float intensity, bool mis_compensation) {
            std::string p = path_string(path, "Environment: path");
            check_env_args(rotation_deg, intensity);
            return without_gil([&] {
                return std::make_shared<EnvironmentMap>(
                    EnvironmentMap::load(p, radians(rotation_deg), intensity, mis_compensation));
            });
        }),
        py::arg("path"), py::arg("rotation_deg") = 0.f, py::arg("intensity") = 1.f,
        py::arg("mis_compensation") = false,
        "Loads an .hdr/.exr lat-long map (as --env FILE --env-rotate DEG "
        "--env-intensity X).");
    cls.def_static(
        "from_array",
        [](py::handle image, Float rotation_deg, Float intensity, bool mis_compensation) {
            Image img = array_to_image(image, "Environment.from_array: image");
            check_env_args(rotation_deg, intensity);
            return without_gil([&] {
                return std::make_shared<EnvironmentMap>(std::move(img), radians(rotation_deg),
                                                        intensity, mis_compensation);
            });
        },
        py::arg("image"), py::arg("rotation_deg") = 0.f, py::arg("intensity") = 1.f,
        py::arg("mis_compensation") = false,
        "An environment from a float32 (H, W, C) lat-long array (finite, >= 0).");
    cls.def_static(
        "constant",
        [](const Color3f &radiance) {
            check_finite(radiance, "Environment.constant: radiance");
            if (radiance.x < 0 || radiance.y < 0 || radiance.z < 0)
                throw py::value_error("Environment.constant: radiance must be >= 0");
            return std::make_shared<EnvironmentMap>(EnvironmentMap::constant(radiance));
        },
        py::arg("radiance"), "The same radiance (linear RGB) from every direction.");

    cls.def_property_readonly("rotation", &EnvironmentMap::rotation, "radians about +Y");
    cls.def_property_readonly("rotation_deg",
                              [](const EnvironmentMap &e) { return degrees(e.rotation()); });
    cls.def_property_readonly("intensity", &EnvironmentMap::intensity);
    cls.def_property_readonly("width", [](const EnvironmentMap &e) { return e.image().width(); });
    cls.def_property_readonly("height", [](const EnvironmentMap &e) { return e.image().height(); });
    cls.def_property_readonly("power", &EnvironmentMap::power,
                              "integral of the luminance over the sphere");
    cls.def_property_readonly(
        "image", [](const EnvironmentMap &e) { return image_to_array(e.image()); },
        "the map as a read-only float32 (H, W, C) array (without intensity)");
    cls.def(
        "eval", [](const EnvironmentMap &e, const Vec3f &d) { return e.eval(glm::normalize(d)); },
        py::arg("d"), "Radiance arriving from direction d (world).");
    cls.def(
        "pdf", [](const EnvironmentMap &e, const Vec3f &d) { return e.pdf(glm::normalize(d)); },
        py::arg("d"), "Solid-angle density of sample() at direction d.");
    cls.def(
        "sample",
        [](const EnvironmentMap &e, const Vec2f &u) -> py::object {
            std::optional<EnvironmentSample> s = e.sample(u);
            if (!s) return py::none();
            return py::make_tuple(s->wi, s->L, s->pdf);
        },
        py::arg("u"), "(wi, L, pdf) for a uniform sample u in [0,1)^2, or None.");
    cls.def("direction_to_uv", &EnvironmentMap::direction_to_uv, py::arg("d"));
    cls.def("uv_to_direction",
            static_cast<Vec3f (EnvironmentMap::*)(Vec2f) const>(&EnvironmentMap::uv_to_direction),
            py::arg("uv"));
    cls.def("__repr__", [](const EnvironmentMap &e) {
        std::ostringstream s;
        s << "Environment(" << e.image().width() << "x" << e.image().height()
          << ", rotation_deg=" << degrees(e.rotation()) << ", intensity=" << e.intensity() << ")";
        return s.str();
    });
}

}  // namespace microsculpt::python
