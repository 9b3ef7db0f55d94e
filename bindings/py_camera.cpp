// bindings/py_camera.cpp — microsculpt.Camera (scene/camera.h): the look-at pinhole camera,
// free-standing or an element of a scene's cameras, with projection helpers, and
// frame_bounds(). Angles are radians as in C++ (yfov), with yfov_deg beside it because
// look_at() takes degrees like the CLI's --fov.
#include <sstream>

#include "py_common.h"

namespace microsculpt::python {

namespace {

using PyCamera = SceneItem<Camera>;

Camera make_look_at(const Vec3f &eye, const Vec3f &target, const Vec3f &up, Float yfov_deg,
                    const std::string &name) {
    check_finite(eye, "Camera.look_at: eye");
    check_finite(target, "Camera.look_at: target");
    check_finite(up, "Camera.look_at: up");
    if (glm::length(target - eye) == 0)
        throw py::value_error("Camera.look_at: eye and target coincide");
    if (glm::length(up) == 0) throw py::value_error("Camera.look_at: up is the zero vector");
    if (!(yfov_deg > 0 && yfov_deg < 180))
        throw py::value_error("Camera.look_at: yfov_deg must be in (0, 180), got " +
                              std::to_string(yfov_deg));
    Camera c = Camera::look_at(eye, target, up, radians(yfov_deg));
    c.name = name;
    return c;
}

std::string camera_repr(const Camera &c) {
    std::ostringstream s;
    s << "Camera(name='" << c.name << "', eye=(" << c.eye.x << ", " << c.eye.y << ", " << c.eye.z
      << "), target=(" << c.target.x << ", " << c.target.y << ", " << c.target.z << "), up=("
      << c.up.x << ", " << c.up.y << ", " << c.up.z << "), yfov_deg=" << degrees(c.yfov) << ")";
    return s.str();
}

void check_size(int width, int height, const char *fn) {
    if (width < 1 || height < 1)
        throw py::value_error(std::string(fn) + ": width and height must be >= 1");
}

}  // namespace

void declare_camera(py::module_ &m) {
    py::class_<PyCamera> cls(m, "Camera",
                             "A perspective pinhole camera: eye, target, up and the vertical "
                             "field of view yfov (radians). Pixel (0,0) is the top-left.");
    cls.def(py::init([](const Vec3f &eye, const Vec3f &target, const Vec3f &up, Float yfov_deg,
                        const std::string &name) {
                return PyCamera(make_look_at(eye, target, up, yfov_deg, name));
            }),
            py::arg("eye") = Vec3f(0, 0, 3), py::arg("target") = Vec3f(0, 0, 0),
            py::arg("up") = Vec3f(0, 1, 0), py::arg("yfov_deg") = 40.f, py::arg("name") = "");
    cls.def_static(
        "look_at",
        [](const Vec3f &eye, const Vec3f &target, const Vec3f &up, Float yfov_deg) {
            return PyCamera(make_look_at(eye, target, up, yfov_deg, ""));
        },
        py::arg("eye"), py::arg("target"), py::arg("up") = Vec3f(0, 1, 0),
        py::arg("yfov_deg") = 40.f,
        "A camera at eye looking at target; yfov_deg is the vertical field of view in "
        "degrees (as --lookat/--fov on the command line).");

    cls.def_property(
        "name", [](const PyCamera &c) { return c.get().name; },
        [](const PyCamera &c, const std::string &v) { c.get().name = v; });
    cls.def_property(
        "eye", [](const PyCamera &c) { return c.get().eye; },
        [](const PyCamera &c, const Vec3f &v) { c.get().eye = check_finite(v, "Camera.eye"); });
    cls.def_property(
        "target", [](const PyCamera &c) { return c.get().target; },
        [](const PyCamera &c, const Vec3f &v) {
            c.get().target = check_finite(v, "Camera.target");
        });
    cls.def_property(
        "up", [](const PyCamera &c) { return c.get().up; },
        [](const PyCamera &c, const Vec3f &v) { c.get().up = check_finite(v, "Camera.up"); });
    cls.def_property(
        "yfov", [](const PyCamera &c) { return c.get().yfov; },
        [](const PyCamera &c, Float v) {
            if (!(v > 0 && v < kPi)) throw py::value_error("Camera.yfov: must be in (0, pi)");
            c.get().yfov = v;
        },
        "vertical field of view, radians");
    cls.def_property(
        "yfov_deg", [](const PyCamera &c) { return degrees(c.get().yfov); },
        [](const PyCamera &c, Float v) {
            if (!(v > 0 && v < 180)) throw py::value_error("Camera.yfov_deg: must be in (0, 180)");
            c.get().yfov = radians(v);
        },
        "vertical field of view, degrees");
    cls.def_property_readonly("in_scene", &PyCamera::in_scene,
                              "True for an element of a scene's cameras");

    cls.def(
        "basis",
        [](const PyCamera &c) {
            Vec3f r, u, f;
            c.get().basis(&r, &u, &f);
            return py::make_tuple(r, u, f);
        },
        "(right, up, forward), unit and right-handed.");
    cls.def(
        "project",
        [](const PyCamera &c, const Vec3f &p, int width, int height) -> py::object {
            check_size(width, height, "Camera.project");
            Vec2f film;
            Float depth;
            if (!c.get().project(p, width, height, &film, &depth)) return py::none();
            return py::make_tuple(film.x, film.y, depth);
        },
        py::arg("p"), py::arg("width"), py::arg("height"),
        "Film position (x, y) in pixels and the depth along the view axis of world point p, "
        "or None when p is behind the eye.");
    cls.def(
        "generate_ray",
        [](const PyCamera &c, const Vec2f &film, int width, int height) {
            check_size(width, height, "Camera.generate_ray");
            Ray r = c.get().generate_ray(film, width, height);
            return py::make_tuple(r.o, r.d);
        },
        py::arg("film"), py::arg("width"), py::arg("height"),
        "(origin, unit direction) of the primary ray through film position (pixels).");
    cls.def(
        "copy", [](const PyCamera &c) { return PyCamera(c.get()); }, "A free-standing copy.");
    cls.def("__repr__", [](const PyCamera &c) { return camera_repr(c.get()); });

    m.def(
        "frame_bounds",
        [](const Vec3f &bmin, const Vec3f &bmax, Float yfov_deg) {
            check_finite(bmin, "frame_bounds: bmin");
            check_finite(bmax, "frame_bounds: bmax");
            if (!(yfov_deg > 0 && yfov_deg < 180))
                throw py::value_error("frame_bounds: yfov_deg must be in (0, 180)");
            return PyCamera(frame_bounds(bmin, bmax, radians(yfov_deg)));
        },
        py::arg("bmin"), py::arg("bmax"), py::arg("yfov_deg") = 40.f,
        "A camera framing the box from the +Z side, slightly above (the default view).");
}

}  // namespace microsculpt::python
