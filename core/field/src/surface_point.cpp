// core/field/src/surface_point.cpp — the surface point at (triangle, barycentrics)
// (surface_point.h): interpolation, the one fallback rule, the tangent frame and the normal
// map, in the order the header states.
#include "field/surface_point.h"

#include "util/error.h"

namespace microsculpt {

SurfaceMesh surface_mesh(const std::vector<Vec3f> &positions, const std::vector<Vec3f> &normals,
                         const std::vector<Vec4f> &tangents, const std::vector<Vec2f> &uv0,
                         const std::vector<Vec2f> &uv1, const std::vector<uint32_t> &indices) {
    MICROSCULPT_CHECK(normals.size() == positions.size() && indices.size() % 3 == 0);
    const size_t n = positions.size();
    SurfaceMesh m;
    m.positions = positions.data();
    m.normals = normals.data();
    m.tangents = tangents.size() == n && n > 0 ? tangents.data() : nullptr;
    m.uv0 = uv0.size() == n && n > 0 ? uv0.data() : nullptr;
    m.uv1 = uv1.size() == n && n > 0 ? uv1.data() : nullptr;
    m.indices = indices.data();
    m.vertex_count = n;
    m.triangle_count = indices.size() / 3;
    return m;
}

SurfaceTriangle surface_triangle(const SurfaceMesh &mesh, size_t triangle) {
    SurfaceTriangle t;
    for (int k = 0; k < 3; ++k) t.v[k] = mesh.indices[3 * triangle + size_t(k)];
    const Vec3f &p0 = mesh.positions[t.v[0]], &p1 = mesh.positions[t.v[1]],
                &p2 = mesh.positions[t.v[2]];
    // Rule 1: the counter-clockwise side; +Y for a zero-area triangle.
    Vec3f ng = glm::cross(p1 - p0, p2 - p0);
    Float ngl = glm::length(ng);
    t.ng = ngl > 0 ? ng / ngl : Vec3f(0, 1, 0);
    return t;
}

SurfacePoint surface_point(const SurfaceMesh &mesh, const SurfaceTriangle &tri, const Vec3f &b,
                           const Vec3f *view, const NormalMapRef *normal_map) {
    const uint32_t i0 = tri.v[0], i1 = tri.v[1], i2 = tri.v[2];
    auto lerp3 = [&](const auto *v) { return b.x * v[i0] + b.y * v[i1] + b.z * v[i2]; };
    SurfacePoint sp;
    sp.p = lerp3(mesh.positions);

    // Rules 2 and 3: the shading normal and the sides.
    Vec3f ng = tri.ng;
    if (view && glm::dot(ng, *view) < 0) ng = -ng;
    Vec3f ns = lerp3(mesh.normals);
    Float nsl = glm::length(ns);
    ns = nsl > 0 ? ns / nsl : ng;
    if (view) {
        if (glm::dot(ns, ng) < 0) ns = -ns;
    } else if (glm::dot(ng, ns) < 0) {
        ng = -ng;
    }
    sp.ng = ng;
    if (mesh.uv0) sp.uv0 = lerp3(mesh.uv0);
    if (mesh.uv1) sp.uv1 = lerp3(mesh.uv1);

    // Rule 4: the tangent frame (T, B = cross(N, T)·w), or the fallback frame.
    if (mesh.tangents) {
        const Vec4f *t = mesh.tangents;
        Vec3f tt = b.x * Vec3f(t[i0]) + b.y * Vec3f(t[i1]) + b.z * Vec3f(t[i2]);
        sp.w = t[i0].w;
        sp.has_frame = make_tangent_frame(ns, tt, sp.w, &sp.frame);
    } else {
        make_tangent_frame(ns, Vec3f(0.f), 1.f, &sp.frame);
    }

    // Rule 5: the normal map, on a real frame only.
    if (sp.has_frame && normal_map && normal_map->texture) {
        const TextureRef &ref = normal_map->ref;
        Vec4f rgb = normal_map->texture->sample(ref.transform(ref.texcoord == 1 ? sp.uv1 : sp.uv0));
        apply_normal_map(Vec3f(rgb), normal_map->scale, ng, sp.w, &sp.frame);
    }
    return sp;
}

}  // namespace microsculpt
