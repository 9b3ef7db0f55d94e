// core/scene/src/world_geometry.cpp — instances' vertex data carried to world space.
#include "scene/world_geometry.h"

#include "field/tangent.h"

namespace microsculpt {

std::vector<InstanceGeometry> build_world_geometry(const Scene &scene) {
    std::vector<InstanceGeometry> out(scene.instances.size());
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const Instance &inst = scene.instances[i];
        const Mesh &mesh = scene.meshes[inst.mesh];
        InstanceGeometry &g = out[i];
        g.instance = int(i);
        g.mesh = inst.mesh;
        Mat3f lin(inst.to_world);
        Mat3f nrm = glm::transpose(glm::inverse(lin));
        Float mirror = glm::determinant(lin) < 0 ? -1.f : 1.f;
        size_t n = mesh.vertex_count();
        g.positions.resize(n);
        g.normals.resize(n);
        g.direction.resize(n);
        for (size_t v = 0; v < n; ++v) {
            g.positions[v] = Vec3f(inst.to_world * Vec4f(mesh.positions[v], 1.f));
            Vec3f nw = nrm * mesh.normals[v];
            Float len = glm::length(nw);
            g.normals[v] = len > 0 ? nw / len : Vec3f(0, 1, 0);
            Vec3f dw = lin * mesh.direction[v];
            Float dl = glm::length(dw);
            g.direction[v] = dl > 0 ? dw / dl : arbitrary_tangent(g.normals[v]);
        }
        if (!mesh.tangents.empty()) {
            g.tangents.resize(n);
            for (size_t v = 0; v < n; ++v) {
                const Vec4f &t = mesh.tangents[v];
                Vec3f tw = lin * Vec3f(t);
                Float tl = glm::length(tw);
                g.tangents[v] = Vec4f(tl > 0 ? tw / tl : arbitrary_tangent(g.normals[v]),
                                      (t.w < 0 ? -1.f : 1.f) * mirror);
            }
        }
    }
    return out;
}

}  // namespace microsculpt
