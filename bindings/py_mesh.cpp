// bindings/py_mesh.cpp — microsculpt.Mesh (scene/mesh.h): one glTF primitive in its local space,
// its vertex data and direction field as float32 numpy arrays (read-only copies; assigning
// a whole checked array changes one), its texture field and UDIM tiles, and the flags of
// where the field lives and whether it was edited.
#include <cstring>
#include <sstream>

#include "field/line_field.h"
#include "py_common.h"

namespace microsculpt::python {

namespace {

using PyMesh = SceneItem<Mesh>;

std::string mesh_what(const PyMesh &m, const char *field) {
    return "Mesh '" + m.get().name + "'." + field;
}

std::vector<Vec3f> unit_vectors(std::vector<Vec3f> v, const std::string &what) {
    for (size_t i = 0; i < v.size(); ++i) {
        Float len = glm::length(v[i]);
        if (!(len > 0)) throw py::value_error(what + "[" + std::to_string(i) + "]: zero vector");
        v[i] /= len;
    }
    return v;
}

void set_direction(const PyMesh &pm, py::handle array) {
    Mesh &m = pm.get();
    const std::string what = mesh_what(pm, "direction");
    std::vector<Vec3f> d = array_to_vectors<3>(array, m.vertex_count(), what);
    // The field's invariant (mesh.h): unit and in the tangent plane of the normal. Vectors
    // that already are (to 1e-5) are kept bit for bit, the others projected and normalised.
    for (size_t i = 0; i < d.size(); ++i) {
        Vec3f n = glm::normalize(m.normals[i]);
        if (std::abs(glm::length(d[i]) - 1) <= 1e-5f && std::abs(glm::dot(d[i], n)) <= 1e-5f)
            continue;
        if (!project_to_tangent_plane(d[i], n, &d[i]))
            throw py::value_error(what + "[" + std::to_string(i) +
                                  "]: zero or parallel to the vertex normal");
    }
    m.direction = std::move(d);
    m.field_edited = true;
}

void set_strength(const PyMesh &pm, py::handle array) {
    Mesh &m = pm.get();
    const std::string what = mesh_what(pm, "strength");
    std::vector<float> s = checked_array(array, m.vertex_count(), 0, what);
    for (size_t i = 0; i < s.size(); ++i)
        if (s[i] < 0) throw py::value_error(what + "[" + std::to_string(i) + "]: must be >= 0");
    m.strength.assign(s.begin(), s.end());
    m.field_edited = true;
}

py::array indices_array(const Mesh &m) {
    py::array_t<uint32_t> a({py::ssize_t(m.triangle_count()), py::ssize_t(3)});
    if (!m.indices.empty())
        std::memcpy(a.mutable_data(), m.indices.data(), m.triangle_count() * 3 * sizeof(uint32_t));
    a.attr("flags").attr("writeable") = false;
    return a;
}

}  // namespace

void declare_mesh(py::module_ &m) {
    py::class_<PyMesh> cls(m, "Mesh",
                           "One glTF primitive in its local space, with its direction field. "
                           "Arrays read back as read-only float32 copies; assign a whole "
                           "array (same shape, float32) to change one.");
    cls.def_property_readonly("name", [](const PyMesh &p) { return p.get().name; });
    cls.def_property_readonly("index", &PyMesh::index, "position in scene.meshes");
    cls.def_property_readonly("gltf_mesh", [](const PyMesh &p) { return p.get().gltf_mesh; });
    cls.def_property_readonly("gltf_primitive",
                              [](const PyMesh &p) { return p.get().gltf_primitive; });
    cls.def_property(
        "material", [](const PyMesh &p) { return p.get().material; },
        [](const PyMesh &p, int v) {
            int n = int(p.scene()->materials.size());
            if (v < -1 || v >= n)
                throw py::value_error(mesh_what(p, "material") +
                                      ": must be -1 (default) or in "
                                      "0.." +
                                      std::to_string(n - 1));
            p.get().material = v;
        },
        "index into scene.materials, -1 for the glTF default material");
    cls.def_property_readonly("vertex_count",
                              [](const PyMesh &p) { return p.get().vertex_count(); });
    cls.def_property_readonly("triangle_count",
                              [](const PyMesh &p) { return p.get().triangle_count(); });
    cls.def_property(
        "positions", [](const PyMesh &p) { return vectors_to_array<3>(p.get().positions); },
        [](const PyMesh &p, py::handle a) {
            p.get().positions =
                array_to_vectors<3>(a, p.get().vertex_count(), mesh_what(p, "positions"));
        },
        "(N, 3) float32, local space");
    cls.def_property(
        "normals", [](const PyMesh &p) { return vectors_to_array<3>(p.get().normals); },
        [](const PyMesh &p, py::handle a) {
            std::string what = mesh_what(p, "normals");
            p.get().normals =
                unit_vectors(array_to_vectors<3>(a, p.get().vertex_count(), what), what);
        },
        "(N, 3) float32, unit (normalised on assignment)");
    cls.def_property(
        "uvs",
        [](const PyMesh &p) -> py::object {
            if (p.get().uv0.empty()) return py::none();
            return vectors_to_array<2>(p.get().uv0);
        },
        [](const PyMesh &p, py::handle a) {
            p.get().uv0 = array_to_vectors<2>(a, p.get().vertex_count(), mesh_what(p, "uvs"));
        },
        "TEXCOORD_0 as (N, 2) float32, or None");
    cls.def_property_readonly(
        "uv1",
        [](const PyMesh &p) -> py::object {
            if (p.get().uv1.empty()) return py::none();
            return vectors_to_array<2>(p.get().uv1);
        },
        "TEXCOORD_1 as (N, 2) float32, or None");
    cls.def_property_readonly(
        "tangents",
        [](const PyMesh &p) -> py::object {
            if (p.get().tangents.empty()) return py::none();
            return vectors_to_array<4>(p.get().tangents);
        },
        "(N, 4) float32: xyz = T, w = handedness (B = cross(N, T) * w), or None");
    cls.def_property_readonly(
        "indices", [](const PyMesh &p) { return indices_array(p.get()); },
        "(T, 3) uint32 triangle vertex indices");
    cls.def_property(
        "direction", [](const PyMesh &p) { return vectors_to_array<3>(p.get().direction); },
        &set_direction,
        "groove direction per vertex, (N, 3) float32 (a line field: d and -d are the same). "
        "Assigned vectors that are not unit and tangent (to 1e-5) are projected onto the "
        "tangent plane and normalised; assigning sets field_edited.");
    cls.def_property(
        "strength", [](const PyMesh &p) { return scalars_to_array(p.get().strength); },
        &set_strength,
        "anisotropy strength multiplier per vertex, (N,) float32 >= 0; assigning sets "
        "field_edited.");
    cls.def_property_readonly(
        "loaded_direction",
        [](const PyMesh &p) { return vectors_to_array<3>(p.get().loaded_direction); },
        "the field as loaded (what the erase tool restores)");
    cls.def_property_readonly("loaded_strength", [](const PyMesh &p) {
        return scalars_to_array(p.get().loaded_strength);
    });
    cls.def_property_readonly("field_source", [](const PyMesh &p) {
        return std::string(to_string(p.get().field_source));
    });
    cls.def_property_readonly(
        "field_kind", [](const PyMesh &p) { return std::string(to_string(p.get().field_kind())); },
        "where the field lives: 'vertex' (direction / strength) or 'texture' "
        "(texture_field)");
    cls.def_property_readonly(
        "texture_field",
        [](const PyMesh &p) -> py::object {
            const TextureField &f = p.get().texture_field;
            if (f.empty()) return py::none();
            py::array_t<float> a({py::ssize_t(f.height), py::ssize_t(f.width), py::ssize_t(3)});
            const std::vector<Vec3f> &t = f.tile_texels(0);
            std::memcpy(a.mutable_data(), t.data(), t.size() * sizeof(Vec3f));
            return std::move(a);
        },
        "the texture field, (H, W, 3) float32 copy of (cos 2θ, sin 2θ, strength) of the KHR "
        "texture-space stretch direction per texel (row 0 = top), or None for a vertex field "
        "(a UDIM field's tile 1001 or its lowest tile: see texture_field_tiles)");
    cls.def_property_readonly(
        "texture_field_tiles",
        [](const PyMesh &p) -> py::object {
            const TextureField &f = p.get().texture_field;
            if (f.empty()) return py::none();
            py::dict tiles;
            for (int k = 0; k < f.tile_count(); ++k) {
                const std::vector<Vec3f> &t = f.tile_texels(k);
                py::array_t<float> a({py::ssize_t(f.height), py::ssize_t(f.width), py::ssize_t(3)});
                std::memcpy(a.mutable_data(), t.data(), t.size() * sizeof(Vec3f));
                tiles[py::int_(f.tile_udim(k))] = std::move(a);
            }
            return std::move(tiles);
        },
        "every tile of the texture field: {UDIM number: (H, W, 3) float32 copy}, ascending; "
        "{1001: texture_field} for a single-tile field, None for a vertex field");
    cls.def_property_readonly(
        "field_edited", [](const PyMesh &p) { return p.get().field_edited; },
        "True once the field was changed: the renderer then uses the "
        "per-vertex field instead of the material's texture");
    cls.def_property_readonly("had_normals", [](const PyMesh &p) { return p.get().had_normals; });
    cls.def_property_readonly("had_tangents", [](const PyMesh &p) { return p.get().had_tangents; });
    cls.def(
        "bounds",
        [](const PyMesh &p) {
            Bounds3f b = p.get().bounds();
            return py::make_tuple(b.min, b.max);
        },
        "(min, max) in local space");
    cls.def("__repr__", [](const PyMesh &p) {
        const Mesh &mesh = p.get();
        std::ostringstream s;
        s << "Mesh('" << mesh.name << "', " << mesh.vertex_count() << " vertices, "
          << mesh.triangle_count() << " triangles, "
          << (mesh.field_kind() == FieldKind::Texture
                  ? "texture field " + std::to_string(mesh.texture_field.width) + "x" +
                        std::to_string(mesh.texture_field.height) + ", "
                  : std::string())
          << "field " << to_string(mesh.field_source) << (mesh.field_edited ? " (edited)" : "")
          << ")";
        return s.str();
    });
}

}  // namespace microsculpt::python
