// bindings/py_bake.cpp — leaving microsculpt from Python: bake() (edit/tangent_map.h), a
// mesh's direction field as a tangent-map array, write_tangent_map() to write it as the CLI
// does, and Scene.save() (gltf/gltf_export.h), the glTF with _MICROSCULPT_* attributes and
// baked KHR_materials_anisotropy textures. Both run on a copy of the scene without the GIL.
#include <algorithm>

#include "edit/tangent_map.h"
#include "gltf/gltf_export.h"
#include "py_common.h"
#include "util/limits.h"

namespace microsculpt::python {

namespace {

int mesh_index(const Scene &scene, py::handle mesh) {
    if (py::isinstance<SceneItem<Mesh>>(mesh)) {
        const SceneItem<Mesh> &m = mesh.cast<const SceneItem<Mesh> &>();
        if (m.scene().get() != &scene)
            throw py::value_error("bake: the mesh belongs to another scene");
        m.get();  // IndexError if it no longer exists
        return int(m.index());
    }
    if (py::isinstance<py::str>(mesh)) return find_mesh(scene, mesh.cast<std::string>());
    if (py::isinstance<py::int_>(mesh)) {
        py::ssize_t i = mesh.cast<py::ssize_t>();
        return int(list_index(i, scene.meshes.size(), "mesh"));
    }
    throw py::type_error("bake: mesh must be a Mesh, a mesh name or an index, got " +
                         std::string(Py_TYPE(mesh.ptr())->tp_name));
}

BakeFieldSource field_source_from(const std::string &s) {
    if (s == "as_rendered") return BakeFieldSource::AsRendered;
    if (s == "vertices") return BakeFieldSource::Vertices;
    throw py::value_error("bake: field_source must be 'as_rendered' or 'vertices', got '" + s +
                          "'");
}

void check_int(int v, int lo, int hi, const char *what) {
    if (v < lo || v > hi)
        throw py::value_error(std::string(what) + " must be in " + std::to_string(lo) + ".." +
                              std::to_string(hi) + ", got " + std::to_string(v));
}

}  // namespace

void declare_bake(py::module_ &m) {
    m.def(
        "bake",
        [](const std::shared_ptr<Scene> &scene, py::object mesh, int size,
           const std::string &encoding, bool grooves, int padding, int supersample, bool udim,
           Float rotation, bool relative_to_material_rotation, const std::string &field_source,
           int threads) -> py::object {
            BakeOptions o;
            check_int(size, 1, kMaxImageSide, "bake: size");
            check_int(padding, 0, kMaxBakePadding, "bake: padding");
            check_int(supersample, 1, kMaxBakeSupersample, "bake: supersample");
            check_int(threads, 0, kMaxThreads, "bake: threads");
            o.size = size;
            o.encoding = parse_tangent_encoding(encoding);
            o.grooves = grooves;
            o.padding = padding;
            o.supersample = supersample;
            o.udim = udim;
            o.rotation = check_finite(rotation, "bake: rotation");
            o.relative_to_material_rotation = relative_to_material_rotation;
            o.field_source = field_source_from(field_source);
            o.threads = threads;
            int index = mesh_index(*scene, mesh);
            Scene copy = *scene;
            BakeResult r = without_gil([&] { return bake_tangent_map(copy, index, o); });
            if (!udim) return image_to_array(r.tiles.at(0).image);
            py::dict tiles;
            for (const BakedTile &t : r.tiles) tiles[py::int_(t.udim)] = image_to_array(t.image);
            return std::move(tiles);
        },
        py::arg("scene"), py::arg("mesh"), py::arg("size") = BakeOptions{}.size,
        py::arg("encoding") = to_string(BakeOptions{}.encoding), py::arg("grooves") = false,
        py::arg("padding") = BakeOptions{}.padding,
        py::arg("supersample") = BakeOptions{}.supersample, py::arg("udim") = false,
        py::arg("rotation") = 0.f, py::arg("relative_to_material_rotation") = false,
        py::arg("field_source") = "as_rendered", py::arg("threads") = 0,
        "Bakes a mesh's direction field (mesh: Mesh, name or index) into a tangent map: a "
        "float32 (size, size, C) array, linear (khr and object: C = 3, rotation: C = 1), or "
        "with udim a dict {udim tile number: array}. Equal to `microsculpt bake` with the "
        "same options.");

    m.def(
        "write_tangent_map",
        [](py::object path, py::object image, const std::string &exr_type, int png_bits) {
            std::string p = path_string(path, "write_tangent_map: path");
            TangentMapWriteOptions wo;
            if (exr_type == "half")
                wo.exr_type = ExrPixelType::Half;
            else if (exr_type == "float")
                wo.exr_type = ExrPixelType::Float;
            else
                throw py::value_error("write_tangent_map: exr_type must be 'half' or 'float'");
            if (png_bits != 8 && png_bits != 16)
                throw py::value_error("write_tangent_map: png_bits must be 8 or 16");
            BakeResult r;
            bool udim = py::isinstance<py::dict>(image);
            if (udim) {
                for (auto item : py::reinterpret_borrow<py::dict>(image)) {
                    BakedTile t;
                    t.udim = item.first.cast<int>();
                    t.image = array_to_image(item.second,
                                             "write_tangent_map: tile " + std::to_string(t.udim));
                    r.tiles.push_back(std::move(t));
                }
                std::sort(r.tiles.begin(), r.tiles.end(),
                          [](const BakedTile &a, const BakedTile &b) { return a.udim < b.udim; });
            } else {
                BakedTile t;
                t.image = array_to_image(image, "write_tangent_map: image");
                r.tiles.push_back(std::move(t));
            }
            return without_gil([&] { return write_tangent_map(p, r, udim, wo); });
        },
        py::arg("path"), py::arg("image"), py::arg("exr_type") = "half",
        py::arg("png_bits") = TangentMapWriteOptions{}.png_bits,
        "Writes what bake() returned as `microsculpt bake` does (.exr or .png, linear; a "
        "UDIM dict as path.<udim>.ext); returns the paths written.");

    auto scene_cls =
        py::reinterpret_borrow<py::class_<Scene, std::shared_ptr<Scene>>>(m.attr("Scene"));
    scene_cls.def(
        "save",
        [](const Scene &scene, py::object path, int texture_size, int supersample, int padding) {
            std::string p = path_string(path, "Scene.save: path");
            check_int(texture_size, 1, kMaxImageSide, "Scene.save: texture_size");
            check_int(supersample, 1, kMaxBakeSupersample, "Scene.save: supersample");
            check_int(padding, 0, kMaxBakePadding, "Scene.save: padding");
            GltfExportOptions o;
            o.texture_size = texture_size;
            o.supersample = supersample;
            o.padding = padding;
            Scene copy = scene;
            without_gil([&] { save_gltf(copy, p, o); });
        },
        py::arg("path"), py::arg("texture_size") = GltfExportOptions{}.texture_size,
        py::arg("supersample") = GltfExportOptions{}.supersample,
        py::arg("padding") = GltfExportOptions{}.padding,
        "Writes the scene as glTF (.gltf + .bin + textures, or .glb) with the edited "
        "direction field (_MICROSCULPT_DIRECTION/_STRENGTH) and baked "
        "KHR_materials_anisotropy textures, atomically.");
}

}  // namespace microsculpt::python
