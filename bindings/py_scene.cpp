// bindings/py_scene.cpp — microsculpt.Scene (scene/scene.h, gltf/gltf_import.h,
// scene/demo_scene.h): loading glTF, the scene's meshes, materials, lights and cameras as
// list views (py_item_list.h; the element classes are bound in py_mesh.cpp,
// py_material.cpp, py_light.cpp, py_camera.cpp), the environment, instances, copies, and
// write_demo_scene. Every setter checks its value completely before it changes anything
// (py_common.h).
#include "gltf/gltf_import.h"
#include "py_item_list.h"
#include "scene/demo_scene.h"

namespace microsculpt::python {

namespace {

using ScenePtr = std::shared_ptr<Scene>;
using PyMesh = SceneItem<Mesh>;
using PyMaterial = SceneItem<Material>;

std::string scene_repr(const Scene &s) {
    auto count = [](size_t n, const char *one, const char *many) {
        return std::to_string(n) + " " + (n == 1 ? one : many);
    };
    std::string r = "Scene('" + s.path + "', " + count(s.meshes.size(), "mesh", "meshes") + ", " +
                    count(s.materials.size(), "material", "materials") + ", " +
                    count(s.lights.size(), "light", "lights") + ", " +
                    count(s.cameras.size(), "camera", "cameras");
    if (s.environment)
        r += ", environment " + std::to_string(s.environment->image().width()) + "x" +
             std::to_string(s.environment->image().height());
    return r + ")";
}

}  // namespace

void declare_scene(py::module_ &m) {
    py::class_<Scene, ScenePtr> cls(
        m, "Scene",
        "A glTF scene: meshes (local space, placed by instances), materials, lights, cameras "
        "and an optional environment. World space is right-handed, +Y up.");
    cls.def(py::init([] { return std::make_shared<Scene>(); }), "An empty scene.");
    cls.def_static(
        "load",
        [](py::object path) {
            std::string p = path_string(path, "Scene.load: path");
            return without_gil([&] { return std::make_shared<Scene>(load_gltf(p)); });
        },
        py::arg("path"), "Loads a .gltf or .glb file (errors raise microsculpt.Error).");
    cls.def_property_readonly("path", [](const Scene &s) { return s.path; });
    cls.def_property_readonly(
        "meshes", [](const ScenePtr &s) { return ItemList<Mesh>{s}; },
        "the meshes (one per glTF primitive), indexable by position or name");
    cls.def_property_readonly("materials", [](const ScenePtr &s) { return ItemList<Material>{s}; });
    cls.def_property(
        "lights", [](const ScenePtr &s) { return ItemList<Light>{s}; },
        [](const ScenePtr &s, py::iterable items) { assign_list<Light>(*s, items); },
        "the punctual lights: a live list (append, insert, del, clear)");
    cls.def_property(
        "cameras", [](const ScenePtr &s) { return ItemList<Camera>{s}; },
        [](const ScenePtr &s, py::iterable items) { assign_list<Camera>(*s, items); },
        "the cameras: a live list (append, insert, del, clear)");
    cls.def_property(
        "environment",
        [](const Scene &s) { return std::const_pointer_cast<EnvironmentMap>(s.environment); },
        [](Scene &s, std::shared_ptr<EnvironmentMap> env) { s.environment = std::move(env); },
        "the Environment, or None (black background)");
    cls.def_property_readonly(
        "instances",
        [](const Scene &s) {
            py::list out;
            for (const Instance &inst : s.instances) {
                float rows[16];
                for (int r = 0; r < 4; ++r)
                    for (int c = 0; c < 4; ++c) rows[r * 4 + c] = inst.to_world[c][r];
                py::dict d;
                d["mesh"] = inst.mesh;
                d["node"] = inst.node;
                d["to_world"] = float_array(rows, {4, 4});
                out.append(d);
            }
            return out;
        },
        "[{'mesh': index, 'node': glTF node, 'to_world': (4, 4) float32}], one per placed "
        "mesh (world = to_world @ [local, 1])");
    cls.def_property_readonly("texture_count", [](const Scene &s) { return s.textures.size(); });
    cls.def(
        "bounds",
        [](const Scene &s) {
            Bounds3f b = s.bounds();
            return py::make_tuple(b.min, b.max);
        },
        "World-space (min, max) over all instances.");
    cls.def("find_camera", &Scene::find_camera, py::arg("name"),
            "Index of the camera with that name, or -1.");
    cls.def(
        "material_of",
        [](const ScenePtr &s, const PyMesh &mesh) -> py::object {
            int i = mesh.get().material;
            if (i < 0 || size_t(i) >= s->materials.size()) return py::none();
            return py::cast(PyMaterial(s, size_t(i)));
        },
        py::arg("mesh"), "The mesh's Material, or None for the glTF default material.");
    cls.def(
        "copy", [](const Scene &s) { return std::make_shared<Scene>(s); },
        "An independent copy (images and the glTF source are shared, read-only).");
    cls.def("__copy__", [](const Scene &s) { return std::make_shared<Scene>(s); });
    cls.def(
        "__deepcopy__", [](const Scene &s, py::dict) { return std::make_shared<Scene>(s); },
        py::arg("memo"));
    cls.def("__repr__", &scene_repr);

    m.def(
        "write_demo_scene",
        [](py::object dir) {
            std::string d = path_string(dir, "write_demo_scene: dir");
            DemoScenePaths p = without_gil([&] { return write_demo_scene(d); });
            py::dict out;
            out["gltf"] = p.gltf;
            out["environment"] = p.environment;
            return out;
        },
        py::arg("dir"),
        "Writes the built-in demo scene (demo.gltf + studio.exr) into dir; returns "
        "{'gltf': path, 'environment': path}.");
}

}  // namespace microsculpt::python
