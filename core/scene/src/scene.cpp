// core/scene/src/scene.cpp — scene-level queries: world bounds over all instances, the material of
// a mesh (with the glTF default material as fallback) and camera lookup by name.
#include "scene/scene.h"

namespace microsculpt {

/// Exact world-space bounds: every vertex of every instance, transformed.
Bounds3f Scene::bounds() const {
    Bounds3f b;
    for (const Instance &inst : instances) {
        if (inst.mesh < 0 || size_t(inst.mesh) >= meshes.size()) continue;
        for (const Vec3f &p : meshes[size_t(inst.mesh)].positions) {
            b.expand(Vec3f(inst.to_world * Vec4f(p, 1.f)));
        }
    }
    return b;
}

const Material &Scene::material_of(const Mesh &mesh) const {
    if (mesh.material >= 0 && size_t(mesh.material) < materials.size())
        return materials[size_t(mesh.material)];
    return default_material();
}

int Scene::find_camera(const std::string &name) const {
    for (size_t i = 0; i < cameras.size(); ++i)
        if (cameras[i].name == name) return int(i);
    return -1;
}

const Material &default_material() {
    static const Material m = [] {
        Material d;
        d.name = "default";
        d.base_color_factor = Vec4f(1.f);
        d.metallic_factor = 1.f;
        d.roughness_factor = 1.f;
        return d;
    }();
    return m;
}

}  // namespace microsculpt
