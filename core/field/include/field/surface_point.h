// field/surface_point.h — the one builder of "the surface point at (triangle, barycentrics)":
// position, geometric and shading normals, uvs and the tangent frame with its handedness and
// the normal map (DESIGN §3, §6). The renderer's interaction (render/interaction.h), the
// brush's texel samples (field/texel_samples.h) and the baker (edit/tangent_map.h) all call
// it, so a point has the same frame wherever it is built (MikkTSpace contract).
//
// It works on plain vertex arrays (SurfaceMesh: positions, normals, tangents, uvs, indices,
// all in one space — a mesh's local space or an instance's world space); it knows no Mesh,
// Material or Scene. Barycentrics b weigh the triangle's vertices 0, 1, 2: p = b0·p0 + b1·p1 +
// b2·p2 (Embree's (u, v) are b1, b2).
//
// THE FALLBACK RULE (the only one; every consumer sees the same point):
//  1. ng = normalize((p1 − p0) × (p2 − p0)) — the counter-clockwise (glTF front) side; a
//     zero-area triangle gets ng = (0, 1, 0).
//  2. ns = normalize(b0·n0 + b1·n1 + b2·n2); where that sum is zero (normals that cancel),
//     ns = ng.
//  3. Sides: with a view direction (the renderer's wo) ng is flipped to face it and ns is
//     flipped onto ng's side (two-sided shading); without one ng is flipped onto ns's side
//     (ns stays as interpolated).
//  4. Frame: field/tangent_frame.h make_tangent_frame(ns, b0·t0 + b1·t1 + b2·t2, w) with w
//     the handedness of the triangle's FIRST vertex; without tangents, or with a tangent
//     (nearly) parallel to ns, it is the fallback frame T = arbitrary_tangent(ns),
//     B = cross(ns, T), has_frame = false and w = 1 without tangents.
//  5. Normal map: applied (tangent_frame.h apply_normal_map, refused below ng) only when
//     has_frame; frame.n is then the perturbed normal. frame.n is always THE shading normal.
//  6. A consumer that finds no groove at the point (degenerate interpolation, zero
//     direction) uses frame.t (fallback_groove()).
// Uvs the mesh lacks are (0, 0).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "field/tangent_frame.h"
#include "util/math.h"
#include "util/texture.h"

namespace microsculpt {

/// Views of a mesh's vertex arrays (all of vertex_count entries; null: the mesh has none).
struct SurfaceMesh {
    const Vec3f *positions = nullptr;
    const Vec3f *normals = nullptr;
    const Vec4f *tangents = nullptr;  ///< xyz tangent, w handedness; null: no tangents
    const Vec2f *uv0 = nullptr, *uv1 = nullptr;
    const uint32_t *indices = nullptr;  ///< 3 per triangle
    size_t vertex_count = 0, triangle_count = 0;
};

/// The SurfaceMesh of these arrays: tangents and uvs count only when they have one entry per
/// position (otherwise null); positions, normals and indices are required.
SurfaceMesh surface_mesh(const std::vector<Vec3f> &positions, const std::vector<Vec3f> &normals,
                         const std::vector<Vec4f> &tangents, const std::vector<Vec2f> &uv0,
                         const std::vector<Vec2f> &uv1, const std::vector<uint32_t> &indices);

/// A glTF normal map as the builder applies it (no texture: none).
struct NormalMapRef {
    const Texture *texture = nullptr;
    TextureRef ref;   ///< texcoord set and KHR_texture_transform
    Float scale = 1;  ///< normalTexture.scale
};

/// The per-triangle part of a surface point: its vertices and its unit geometric normal
/// (rule 1, not yet oriented).
struct SurfaceTriangle {
    uint32_t v[3] = {0, 0, 0};
    Vec3f ng{0, 1, 0};
};

/// The triangle's vertices and geometric normal (rule 1).
inline SurfaceTriangle surface_triangle(const SurfaceMesh &mesh, size_t triangle) {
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

struct SurfacePoint {
    Vec3f p{0.f};            ///< position
    Vec3f ng{0, 1, 0};       ///< unit geometric normal, oriented by rule 3
    TangentFrame frame;      ///< frame.n: the unit shading normal (normal map applied)
    Float w = 1;             ///< handedness of frame.b
    bool has_frame = false;  ///< false: the fallback frame (rule 4)
    Vec2f uv0{0.f}, uv1{0.f};
    /// The groove a consumer uses where it finds none (rule 6).
    const Vec3f &fallback_groove() const { return frame.t; }
};

/// The point at barycentrics b of triangle `tri` (see the fallback rule above, applied in
/// its order). `view`: the direction the renderer sees it from (wo), or null; `normal_map`:
/// null or a map.
inline SurfacePoint surface_point(const SurfaceMesh &mesh, const SurfaceTriangle &tri,
                                  const Vec3f &b, const Vec3f *view = nullptr,
                                  const NormalMapRef *normal_map = nullptr) {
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

/// surface_point() of triangle `triangle`.
inline SurfacePoint surface_point(const SurfaceMesh &mesh, size_t triangle, const Vec3f &b,
                                  const Vec3f *view = nullptr,
                                  const NormalMapRef *normal_map = nullptr) {
    return surface_point(mesh, surface_triangle(mesh, triangle), b, view, normal_map);
}

}  // namespace microsculpt
