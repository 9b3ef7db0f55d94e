// bindings/py_scene.cpp — microsculpt.Scene and its elements (scene/scene.h, mesh.h,
// material.h, lights.h, gltf_io.h, demo_scene.h): loading glTF, meshes with their vertex
// data and direction field as float32 numpy arrays, editable materials, lights and cameras
// as list-like views of the scene, and the environment. Every setter checks its value
// completely before it changes anything (py_common.h).
#include <cstring>
#include <sstream>

#include "field/line_field.h"
#include "gltf/gltf_import.h"
#include "py_common.h"
#include "scene/demo_scene.h"

namespace microsculpt::python {

namespace {

using ScenePtr = std::shared_ptr<Scene>;
using PyMesh = SceneItem<Mesh>;
using PyMaterial = SceneItem<Material>;
using PyLight = SceneItem<Light>;
using PyCamera = SceneItem<Camera>;

// ---- list-like views of a scene's vectors ------------------------------------------------

/// scene.meshes / materials / lights / cameras: a live view of the scene's vector whose
/// items are SceneItem handles. Lights and cameras can be appended, replaced and removed.
template <typename T>
struct ItemList {
    ScenePtr scene;
    std::vector<T> &items() const { return SceneMember<T>::of(*scene); }
};

template <typename T>
std::string item_name(const T &item) {
    return item.name;
}

template <typename T>
void declare_list(py::module_ &m, const char *name, bool mutable_list) {
    using List = ItemList<T>;
    const char *kind = SceneMember<T>::kind;
    py::class_<List> cls(m, name);
    cls.def("__len__", [](const List &l) { return l.items().size(); });
    cls.def("__getitem__", [kind](const List &l, py::ssize_t i) {
        return SceneItem<T>(l.scene, list_index(i, l.items().size(), kind));
    });
    cls.def(
        "__getitem__",
        [kind](const List &l, const std::string &key) {
            const std::vector<T> &v = l.items();
            std::string names;
            for (size_t i = 0; i < v.size(); ++i) {
                if (item_name(v[i]) == key) return SceneItem<T>(l.scene, i);
                names += (names.empty() ? "'" : ", '") + item_name(v[i]) + "'";
            }
            throw py::key_error(std::string("no ") + kind + " named '" + key + "' (" +
                                (names.empty() ? std::string("none") : names) + ")");
        },
        py::arg("name"));
    cls.def("__iter__", [](const List &l) {
        py::list out;
        for (size_t i = 0; i < l.items().size(); ++i) out.append(SceneItem<T>(l.scene, i));
        return py::iter(out);
    });
    cls.def("names", [](const List &l) {
        std::vector<std::string> out;
        for (const T &item : l.items()) out.push_back(item_name(item));
        return out;
    });
    cls.def("__repr__", [name](const List &l) {
        std::string s = std::string(name) + "([";
        for (size_t i = 0; i < l.items().size(); ++i)
            s += (i ? ", '" : "'") + item_name(l.items()[i]) + "'";
        return s + "])";
    });
    if (!mutable_list) return;
    cls.def(
        "append", [](const List &l, const SceneItem<T> &item) { l.items().push_back(item.get()); },
        py::arg("item"), "Appends a copy of item.");
    cls.def(
        "insert",
        [](const List &l, py::ssize_t i, const SceneItem<T> &item) {
            T value = item.get();
            py::ssize_t n = py::ssize_t(l.items().size());
            if (i < 0) i = std::max<py::ssize_t>(0, i + n);
            l.items().insert(l.items().begin() + std::min(i, n), std::move(value));
        },
        py::arg("index"), py::arg("item"));
    cls.def(
        "extend",
        [](const List &l, py::iterable items) {
            std::vector<T> values;
            for (py::handle h : items) values.push_back(h.cast<const SceneItem<T> &>().get());
            l.items().insert(l.items().end(), values.begin(), values.end());
        },
        py::arg("items"));
    cls.def("__setitem__", [kind](const List &l, py::ssize_t i, const SceneItem<T> &item) {
        T value = item.get();
        l.items()[list_index(i, l.items().size(), kind)] = std::move(value);
    });
    cls.def("__delitem__", [kind](const List &l, py::ssize_t i) {
        l.items().erase(l.items().begin() + py::ssize_t(list_index(i, l.items().size(), kind)));
    });
    cls.def("clear", [](const List &l) { l.items().clear(); });
}

/// Replaces a scene's vector from a Python iterable of items (all checked first).
template <typename T>
void assign_list(Scene &scene, py::iterable items) {
    std::vector<T> values;
    for (py::handle h : items) values.push_back(h.cast<const SceneItem<T> &>().get());
    SceneMember<T>::of(scene) = std::move(values);
}

// ---- meshes ------------------------------------------------------------------------------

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

// ---- materials ---------------------------------------------------------------------------

template <typename Get>
void material_factor(py::class_<PyMaterial> &cls, const char *name, Get get, Float lo, Float hi,
                     const char *doc) {
    cls.def_property(
        name, [get](const PyMaterial &p) { return get(p.get()); },
        [get, name, lo, hi](const PyMaterial &p, Float v) {
            get(p.get()) = check_range(v, lo, hi, "Material '" + p.get().name + "'." + name);
        },
        doc);
}

template <typename Get>
void material_texture(py::class_<PyMaterial> &cls, const char *name, Get get) {
    cls.def_property(
        name, [get](const PyMaterial &p) { return get(p.get()).index; },
        [get, name](const PyMaterial &p, int v) {
            int n = int(p.scene()->textures.size());
            if (v < -1 || v >= n)
                throw py::value_error("Material '" + p.get().name + "'." + name +
                                      ": must be -1 (none) or a texture index in 0.." +
                                      std::to_string(n - 1));
            get(p.get()).index = v;
        },
        "index into the scene's textures, -1 for none");
}

void declare_material(py::module_ &m) {
    py::class_<PyMaterial> cls(m, "Material",
                               "A glTF metallic-roughness material with "
                               "KHR_materials_anisotropy (fields editable, ranges checked).");
    constexpr Float kBig = std::numeric_limits<Float>::max();
    cls.def_property(
        "name", [](const PyMaterial &p) { return p.get().name; },
        [](const PyMaterial &p, const std::string &v) { p.get().name = v; });
    cls.def_property_readonly("index", &PyMaterial::index, "position in scene.materials");
    cls.def_property(
        "base_color_factor", [](const PyMaterial &p) { return p.get().base_color_factor; },
        [](const PyMaterial &p, const Vec4f &v) {
            for (int i = 0; i < 4; ++i)
                check_range(v[i], 0, 1, "Material '" + p.get().name + "'.base_color_factor");
            p.get().base_color_factor = v;
        },
        "linear RGBA, each in [0, 1]");
    material_factor(
        cls, "metallic_factor", [](Material &x) -> Float & { return x.metallic_factor; }, 0, 1,
        "[0, 1]");
    material_factor(
        cls, "roughness_factor", [](Material &x) -> Float & { return x.roughness_factor; }, 0, 1,
        "[0, 1]");
    material_factor(
        cls, "normal_scale", [](Material &x) -> Float & { return x.normal_scale; }, -kBig, kBig,
        "normal map scale");
    cls.def_property(
        "emissive_factor", [](const PyMaterial &p) { return p.get().emissive_factor; },
        [](const PyMaterial &p, const Vec3f &v) {
            for (int i = 0; i < 3; ++i)
                check_range(v[i], 0, 1, "Material '" + p.get().name + "'.emissive_factor");
            p.get().emissive_factor = v;
        },
        "linear RGB, each in [0, 1] (times emissive_strength)");
    material_factor(
        cls, "emissive_strength", [](Material &x) -> Float & { return x.emissive_strength; }, 0,
        kBig, "KHR_materials_emissive_strength, >= 0");
    cls.def_property(
        "has_anisotropy", [](const PyMaterial &p) { return p.get().has_anisotropy; },
        [](const PyMaterial &p, bool v) { p.get().has_anisotropy = v; },
        "the material carries KHR_materials_anisotropy");
    material_factor(
        cls, "anisotropy_strength", [](Material &x) -> Float & { return x.anisotropy_strength; }, 0,
        1, "[0, 1]");
    material_factor(
        cls, "anisotropy_rotation", [](Material &x) -> Float & { return x.anisotropy_rotation; },
        -kBig, kBig, "radians, CCW from the tangent");
    material_factor(
        cls, "specular_factor", [](Material &x) -> Float & { return x.specular_factor; }, 0, 1,
        "KHR_materials_specular weight, [0, 1]");
    cls.def_property(
        "double_sided", [](const PyMaterial &p) { return p.get().double_sided; },
        [](const PyMaterial &p, bool v) { p.get().double_sided = v; });
    material_texture(cls, "base_color_texture",
                     [](Material &x) -> TextureRef & { return x.base_color_texture; });
    material_texture(cls, "metallic_roughness_texture",
                     [](Material &x) -> TextureRef & { return x.metallic_roughness_texture; });
    material_texture(cls, "normal_texture",
                     [](Material &x) -> TextureRef & { return x.normal_texture; });
    material_texture(cls, "emissive_texture",
                     [](Material &x) -> TextureRef & { return x.emissive_texture; });
    material_texture(cls, "anisotropy_texture",
                     [](Material &x) -> TextureRef & { return x.anisotropy_texture; });
    cls.def("__repr__", [](const PyMaterial &p) {
        const Material &x = p.get();
        std::ostringstream s;
        s << "Material('" << x.name << "', base_color_factor=(" << x.base_color_factor.x << ", "
          << x.base_color_factor.y << ", " << x.base_color_factor.z << ", " << x.base_color_factor.w
          << "), metallic_factor=" << x.metallic_factor
          << ", roughness_factor=" << x.roughness_factor;
        if (x.has_anisotropy)
            s << ", anisotropy_strength=" << x.anisotropy_strength
              << ", anisotropy_rotation=" << x.anisotropy_rotation;
        s << ")";
        return s.str();
    });
}

// ---- lights ------------------------------------------------------------------------------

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

// ---- the scene ---------------------------------------------------------------------------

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

void declare_scene_class(py::module_ &m) {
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

}  // namespace

void declare_scene(py::module_ &m) {
    declare_mesh(m);
    declare_material(m);
    declare_light(m);
    declare_list<Mesh>(m, "MeshList", false);
    declare_list<Material>(m, "MaterialList", false);
    declare_list<Light>(m, "LightList", true);
    declare_list<Camera>(m, "CameraList", true);
    declare_scene_class(m);
}

}  // namespace microsculpt::python
