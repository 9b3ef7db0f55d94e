// bindings/py_light.cpp — microsculpt.Light (scene/lights.h): punctual lights (point, spot,
// directional) with radiometric intensities, checked setters, and parse_light_spec (the
// CLI's --light SPEC).
#include <sstream>

#include "py_common.h"

namespace microsculpt::python {

namespace {

using PyLight = SceneItem<Light>;

const char *light_type_name(LightType t) {
    switch (t) {
    case LightType::Point: return "point";
    case LightType::Spot: return "spot";
    case LightType::Directional: return "directional";
    }
    return "?";
}

Color3f check_colour(const Color3f &c, const std::string &what) {
    check_finite(c, what);
    if (c.x < 0 || c.y < 0 || c.z < 0) throw py::value_error(what + ": must be >= 0");
    return c;
}

Vec3f check_direction(const Vec3f &d, const std::string &what) {
    check_finite(d, what);
    if (glm::dot(d, d) == 0) throw py::value_error(what + ": zero vector");
    return d;
}

}  // namespace

void declare_light(py::module_ &m) {
    py::class_<PyLight> cls(m, "Light",
                            "A punctual light. Intensities are radiometric: point and spot in "
                            "W/sr, directional irradiance in W/m^2, linear RGB.");
    cls.def_static(
        "point",
        [](const Vec3f &p, const Color3f &intensity) {
            return PyLight(Light::point(check_finite(p, "Light.point: p"),
                                        check_colour(intensity, "Light.point: intensity")));
        },
        py::arg("p"), py::arg("intensity"), "A point light at p (intensity in W/sr).");
    cls.def_static(
        "directional",
        [](const Vec3f &toward_light, const Color3f &irradiance) {
            return PyLight(
                Light::directional(check_direction(toward_light, "Light.directional: toward_light"),
                                   check_colour(irradiance, "Light.directional: irradiance")));
        },
        py::arg("toward_light"), py::arg("irradiance"),
        "A distant light; toward_light is the direction TOWARD the light.");
    cls.def_static(
        "spot",
        [](const Vec3f &p, const Vec3f &dir, Float inner_rad, Float outer_rad,
           const Color3f &intensity) {
            check_finite(p, "Light.spot: p");
            check_direction(dir, "Light.spot: dir");
            check_range(outer_rad, 0, kPiOver2, "Light.spot: outer_rad");
            check_range(inner_rad, 0, outer_rad, "Light.spot: inner_rad");
            return PyLight(Light::spot(p, dir, inner_rad, outer_rad,
                                       check_colour(intensity, "Light.spot: intensity")));
        },
        py::arg("p"), py::arg("dir"), py::arg("inner_rad"), py::arg("outer_rad"),
        py::arg("intensity"),
        "A spot light at p pointing along dir; cone angles in radians (0 <= inner <= outer "
        "<= pi/2).");
    cls.def_property_readonly(
        "type", [](const PyLight &l) { return light_type_name(l.get().type); },
        "'point', 'spot' or 'directional'");
    cls.def_property(
        "name", [](const PyLight &l) { return l.get().name; },
        [](const PyLight &l, const std::string &v) { l.get().name = v; });
    cls.def_property(
        "position", [](const PyLight &l) { return l.get().position; },
        [](const PyLight &l, const Vec3f &v) {
            l.get().position = check_finite(v, "Light.position");
        });
    cls.def_property(
        "direction", [](const PyLight &l) { return l.get().direction; },
        [](const PyLight &l, const Vec3f &v) {
            l.get().direction = glm::normalize(check_direction(v, "Light.direction"));
        },
        "spot: where it points; directional: toward the light (unit)");
    cls.def_property(
        "intensity", [](const PyLight &l) { return l.get().intensity; },
        [](const PyLight &l, const Color3f &v) {
            l.get().intensity = check_colour(v, "Light.intensity");
        });
    cls.def_property(
        "cos_inner", [](const PyLight &l) { return l.get().cos_inner; },
        [](const PyLight &l, Float v) {
            l.get().cos_inner = check_range(v, l.get().cos_outer, 1, "Light.cos_inner");
        });
    cls.def_property(
        "cos_outer", [](const PyLight &l) { return l.get().cos_outer; },
        [](const PyLight &l, Float v) {
            l.get().cos_outer = check_range(v, 0, l.get().cos_inner, "Light.cos_outer");
        });
    cls.def_property_readonly("in_scene", &PyLight::in_scene,
                              "True for an element of a scene's lights");
    cls.def(
        "copy", [](const PyLight &l) { return PyLight(l.get()); }, "A free-standing copy.");
    cls.def("__repr__", [](const PyLight &l) {
        const Light &x = l.get();
        std::ostringstream s;
        s << "Light('" << light_type_name(x.type) << "'";
        if (!x.name.empty()) s << ", name='" << x.name << "'";
        if (x.type != LightType::Directional)
            s << ", position=(" << x.position.x << ", " << x.position.y << ", " << x.position.z
              << ")";
        if (x.type != LightType::Point)
            s << ", direction=(" << x.direction.x << ", " << x.direction.y << ", " << x.direction.z
              << ")";
        s << ", intensity=(" << x.intensity.x << ", " << x.intensity.y << ", " << x.intensity.z
          << "))";
        return s.str();
    });

    m.def(
        "parse_light_spec", [](const std::string &spec) { return PyLight(parse_light_spec(spec)); },
        py::arg("spec"),
        "A light from a --light SPEC: point:X,Y,Z[:R,G,B], dir:DX,DY,DZ[:R,G,B] or "
        "spot:X,Y,Z:DX,DY,DZ:INNER_DEG,OUTER_DEG[:R,G,B].");
}

}  // namespace microsculpt::python
