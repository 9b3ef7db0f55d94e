// render/interaction.h — surface points as the shaders see them.
//
// compute_interaction() turns a ray hit (instance, triangle, Embree barycentrics b1, b2 with
// p = (1 − b1 − b2)·p0 + b1·p1 + b2·p2) into a SurfaceInteraction:
//  - p, ng, ns, uv and the tangent frame: the surface point of field/surface_point.h (its one
//    fallback rule) with the view wo — ng faces wo (all surfaces are shaded two-sided), ns is
//    on ng's side with the material's normal map applied (needs tangents);
//  - groove: from the mesh's texture field, else from the material's anisotropy texture per
//    hit when the mesh's field came from KHR_materials_anisotropy and has not been edited
//    (both in the frame, field/tangent_codec.h), else the line-field interpolation of the
//    per-vertex field (field/line_field.h), ⟂ ns; the point's fallback groove otherwise;
//  - material values with textures applied (material.h).
#pragma once

#include <vector>

#include "field/surface_point.h"
#include "render/bsdf.h"
#include "scene/scene.h"
#include "scene/world_geometry.h"

namespace microsculpt {

struct SurfaceInteraction {
    Vec3f p{0.f};
    Vec3f ng{0, 0, 1};  ///< geometric normal, facing wo
    Vec3f ns{0, 0, 1};  ///< shading normal (normal map applied), same side as ng
    Vec3f wo{0, 0, 1};
    Vec2f uv{0.f};
    Vec3f groove{1, 0, 0};  ///< world groove direction, unit, ⟂ ns
    Float anisotropy_strength = 0;
    Color3f base_color{1.f};
    Float metallic = 1, roughness = 1;
    Float specular_weight = 1;  ///< KHR_materials_specular specularFactor
    Color3f emission{0.f};
    int instance = -1, mesh = -1, primitive = -1;

    GltfBxDF bxdf() const {
        return GltfBxDF(base_color, metallic, roughness, anisotropy_strength, specular_weight);
    }
    BSDF bsdf() const { return BSDF(Frame::from_xz(groove, ns), bxdf()); }
};

/// The surface-point inputs (field/surface_point.h) of a mesh in its own space: its arrays,
/// with `tangents` instead of the mesh's own when given.
SurfaceMesh local_surface(const Mesh &mesh, const std::vector<Vec4f> *tangents = nullptr);
/// The normal map of a material (none when it has no normalTexture).
NormalMapRef normal_map_of(const Scene &scene, const Material &mat);

/// Fills *si for a hit on `prim` of `instance` seen along ray direction `ray_d`.
void compute_interaction(const Scene &scene, const InstanceGeometry &geom, int prim, Float b1,
                         Float b2, const Vec3f &ray_d, SurfaceInteraction *si);

}  // namespace microsculpt
