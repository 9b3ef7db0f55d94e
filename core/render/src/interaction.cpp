// core/render/src/interaction.cpp — hit → SurfaceInteraction.
#include "render/interaction.h"

#include "field/line_field.h"
#include "field/surface_point.h"
#include "field/tangent_codec.h"

namespace microsculpt {

namespace {

Vec4f sample_texture(const Scene &scene, const TextureRef &ref, const Vec2f &uv0,
                     const Vec2f &uv1) {
    const Texture &tex = scene.textures[ref.index];
    return tex.sample(ref.transform(ref.texcoord == 1 ? uv1 : uv0));
}

}  // namespace

SurfaceMesh local_surface(const Mesh &mesh, const std::vector<Vec4f> *tangents) {
    return surface_mesh(mesh.positions, mesh.normals, tangents ? *tangents : mesh.tangents,
                        mesh.uv0, mesh.uv1, mesh.indices);
}

NormalMapRef normal_map_of(const Scene &scene, const Material &mat) {
    NormalMapRef nm;
    if (mat.normal_texture.valid()) {
        nm.texture = &scene.textures[size_t(mat.normal_texture.index)];
        nm.ref = mat.normal_texture;
        nm.scale = mat.normal_scale;
    }
    return nm;
}

void compute_interaction(const Scene &scene, const InstanceGeometry &geom, int prim, Float b1,
                         Float b2, const Vec3f &ray_d, SurfaceInteraction *si) {
    const Mesh &mesh = scene.meshes[geom.mesh];
    const Material &mat = scene.material_of(mesh);
    si->instance = geom.instance;
    si->mesh = geom.mesh;
    si->primitive = prim;
    si->wo = -glm::normalize(ray_d);

    // The surface point (field/surface_point.h): world-space geometry, mesh uvs, the normal
    // map; ng faces wo and ns is on its side.
    const SurfaceMesh sm =
        surface_mesh(geom.positions, geom.normals, geom.tangents, mesh.uv0, mesh.uv1, mesh.indices);
    const NormalMapRef normal_map = normal_map_of(scene, mat);
    const SurfaceTriangle tri = surface_triangle(sm, size_t(prim));
    const uint32_t i0 = tri.v[0], i1 = tri.v[1], i2 = tri.v[2];
    const Vec3f b(1.f - b1 - b2, b1, b2);
    const SurfacePoint sp = surface_point(sm, tri, b, &si->wo, &normal_map);
    si->p = sp.p;
    si->ng = sp.ng;
    const TangentFrame &frame = sp.frame;
    const Vec3f &ns = frame.n;
    const bool has_frame = sp.has_frame;
    si->ns = ns;
    const Vec2f &uv0 = sp.uv0, &uv1 = sp.uv1;
    si->uv = uv0;

    // Material values.
    Vec4f bc = mat.base_color_factor;
    if (mat.base_color_texture.valid())
        bc *= sample_texture(scene, mat.base_color_texture, uv0, uv1);
    si->base_color = Color3f(bc);
    si->metallic = mat.metallic_factor;
    si->roughness = mat.roughness_factor;
    if (mat.metallic_roughness_texture.valid()) {
        Vec4f mr = sample_texture(scene, mat.metallic_roughness_texture, uv0, uv1);
        si->roughness *= mr.y;
        si->metallic *= mr.z;
    }
    si->metallic = std::clamp(si->metallic, 0.f, 1.f);
    si->specular_weight = mat.specular_factor;
    si->roughness = std::clamp(si->roughness, 0.f, 1.f);
    si->emission = mat.emissive_factor * mat.emissive_strength;
    if (mat.emissive_texture.valid() && !is_black(si->emission))
        si->emission *= Color3f(sample_texture(scene, mat.emissive_texture, uv0, uv1));

    // Groove direction and anisotropy strength.
    Vec3f groove;
    bool have_groove = false;
    Float strength = mat.anisotropy_strength;
    if (!mesh.texture_field.empty() && has_frame) {
        // Texture field: read like the KHR texture it stands for (field/texture_field.h).
        Vec2f dir;
        Float s;
        mesh.texture_field.sample(uv0, uv1, &dir, &s);
        strength *= s;
        have_groove =
            khr_direction_to_groove(dir, KhrRotation(mat.anisotropy_rotation), frame, &groove);
    } else if (mat.has_anisotropy && has_frame && mesh.field_source == FieldSource::KhrAnisotropy &&
               !mesh.field_edited) {
        // Unedited KHR field: evaluate the anisotropy texture at the hit (DESIGN §4).
        Vec2f dir(1.f, 0.f);
        if (mat.anisotropy_texture.valid()) {
            Float s;
            decode_khr(Vec3f(sample_texture(scene, mat.anisotropy_texture, uv0, uv1)), &dir, &s);
            strength *= s;
        }
        have_groove =
            khr_direction_to_groove(dir, KhrRotation(mat.anisotropy_rotation), frame, &groove);
    } else {
        have_groove = interpolate_line_field(geom.direction[i0], geom.direction[i1],
                                             geom.direction[i2], b, ns, &groove);
        if (!mesh.strength.empty())
            strength *= b.x * mesh.strength[i0] + b.y * mesh.strength[i1] + b.z * mesh.strength[i2];
    }
    if (!have_groove) groove = sp.fallback_groove();
    si->groove = groove;
    si->anisotropy_strength = std::clamp(strength, 0.f, 1.f);
}

}  // namespace microsculpt
