// bindings/py_material.cpp — microsculpt.Material (scene/material.h): a glTF metallic-roughness
// material with KHR_materials_anisotropy, every factor editable with its range checked and
// texture references as indices into the scene's textures.
#include <limits>
#include <sstream>

#include "py_common.h"

namespace microsculpt::python {

namespace {

using PyMaterial = SceneItem<Material>;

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

}  // namespace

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

}  // namespace microsculpt::python
