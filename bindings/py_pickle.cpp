// bindings/py_pickle.cpp — pickling of Scene, Environment, Camera and Light (DESIGN §9: scenes
// travel to Dask workers as bytes that hold everything, so no file system is shared). The
// bytes are core's (gltf/scene_state.h: the scene's glTF document as a .glb made and read
// in memory, the in-memory state a save/load round trip does not give back exactly, the
// environment's texels); this file only turns them into Python objects and back:
//  - Scene: (kPickleVersion, bytes of serialize_scene). The internal export and load run
//    without the GIL, on a copy of the scene, and their warnings are dropped (they were
//    given when the scene was loaded).
//  - Environment: (bytes of serialize_environment,) — the map's texels, never a path.
//  - Camera, Light: (bytes,), free-standing values (a scene's element pickles as a copy,
//    like .copy()).
#include "gltf/scene_state.h"
#include "py_common.h"
#include "util/error.h"

namespace microsculpt::python {

namespace {

/// 3: the scene as one core scene state (gltf/scene_state.h), no longer {name: bytes} files
/// beside a state; 2: UDIM texture-field tiles.
constexpr int kPickleVersion = 3;

/// Runs f() without the GIL and drops the library's warnings it queued: the internal
/// save/load of a pickle repeats what the user was told when the scene was loaded.
template <typename F>
void quietly_without_gil(F &&f) {
    try {
        py::gil_scoped_release release;
        f();
    } catch (...) {
        discard_warnings();
        throw;
    }
    discard_warnings();
}

py::tuple scene_getstate(const Scene &scene) {
    Scene copy = scene;
    std::string bytes;
    quietly_without_gil([&] { bytes = serialize_scene(copy); });
    return py::make_tuple(kPickleVersion, py::bytes(bytes));
}

std::shared_ptr<Scene> scene_setstate(const py::tuple &t) {
    if (t.size() != 2 || !py::isinstance<py::int_>(t[0]) || t[0].cast<int>() != kPickleVersion ||
        !py::isinstance<py::bytes>(t[1]))
        throw py::value_error("unpickling a Scene: not a microsculpt " +
                              std::to_string(kPickleVersion) + " scene pickle");
    std::string bytes = t[1].cast<std::string>();
    std::shared_ptr<Scene> scene;
    quietly_without_gil([&] { scene = std::make_shared<Scene>(deserialize_scene(bytes)); });
    return scene;
}

/// The bytes of a one-element state tuple of a value pickle.
std::string value_bytes(const py::tuple &t, const char *what) {
    if (t.size() != 1 || !py::isinstance<py::bytes>(t[0]))
        throw py::value_error(std::string("unpickling ") + what + ": bad state");
    return t[0].cast<std::string>();
}

}  // namespace

void declare_pickle(py::module_ &m) {
    auto scene_cls =
        py::reinterpret_borrow<py::class_<Scene, std::shared_ptr<Scene>>>(m.attr("Scene"));
    scene_cls.def(py::pickle([](const Scene &s) { return scene_getstate(s); },
                             [](const py::tuple &t) { return scene_setstate(t); }));

    auto env_cls =
        py::reinterpret_borrow<py::class_<EnvironmentMap, std::shared_ptr<EnvironmentMap>>>(
            m.attr("Environment"));
    env_cls.def(py::pickle(
        [](const EnvironmentMap &e) { return py::make_tuple(py::bytes(serialize_environment(e))); },
        [](const py::tuple &t) {
            std::string bytes = value_bytes(t, "an Environment");
            return without_gil([&] { return deserialize_environment(bytes); });
        }));

    auto camera_cls = py::reinterpret_borrow<py::class_<SceneItem<Camera>>>(m.attr("Camera"));
    camera_cls.def(py::pickle(
        [](const SceneItem<Camera> &c) {
            return py::make_tuple(py::bytes(serialize_camera(c.get())));
        },
        [](const py::tuple &t) {
            return SceneItem<Camera>(deserialize_camera(value_bytes(t, "a Camera")));
        }));

    auto light_cls = py::reinterpret_borrow<py::class_<SceneItem<Light>>>(m.attr("Light"));
    light_cls.def(py::pickle(
        [](const SceneItem<Light> &l) {
            return py::make_tuple(py::bytes(serialize_light(l.get())));
        },
        [](const py::tuple &t) {
            return SceneItem<Light>(deserialize_light(value_bytes(t, "a Light")));
        }));
}

}  // namespace microsculpt::python
