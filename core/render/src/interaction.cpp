// core/render/src/interaction.cpp — hit → SurfaceInteraction.
#include "render/interaction.h"

#include "field/line_field.h"
#include "field/tangent.h"
#include "field/tangent_frame.h"

namespace microsculpt {

namespace {

Vec4f sample_texture(const Scene &scene, const TextureRef &ref, const Vec2f &uv0,
                     const Vec2f &uv1) {
    const Texture &tex = scene.textures[ref.index];
    return tex.sample(ref.transform(ref.texcoord == 1 ? uv1 : uv0));
}

}  // namespace

void compute_interaction(const Scene &scene, const InstanceGeometry &geom, int prim, Float b1,
                         Float b2, const Vec3f &ray_d, SurfaceInteraction *si) {
    const Mesh &mesh = scene.meshes[geom.mesh];
    const Material &mat = scene.material_of(mesh);
    const uint32_t i0 = mesh.indices[3 * prim], i1 = mesh.indices[3 * prim + 1],
                   i2 = mesh.indices[3 * prim + 2];
    const Vec3f b(1.f - b1 - b2, b1, b2);
    si->instance = geom.instance;
    si->mesh = geom.mesh;
    si->primitive = prim;
    si->wo = -glm::normalize(ray_d);

    // Geometry: position and geometric normal, facing the viewer.
    const Vec3f &p0 = geom.positions[i0], &p1 = geom.positions[i1], &p2 = geom.positions[i2];
    si->p = b.x * p0 + b.y * p1 + b.z * p2;
    Vec3f ng = glm::cross(p1 - p0, p2 - p0);
    Float ngl = glm::length(ng);
    ng = ngl > 0 ? ng / ngl : Vec3f(0, 1, 0);
    if (glm::dot(ng, si->wo) < 0) ng = -ng;
    si->ng = ng;

    // Interpolated shading normal on the same side as ng.
    Vec3f ns = b.x * geom.normals[i0] + b.y * geom.normals[i1] + b.z * geom.normals[i2];
    Float nsl = glm::length(ns);
    ns = nsl > 0 ? ns / nsl : ng;
    if (glm::dot(ns, ng) < 0) ns = -ns;

    Vec2f uv0(0.f), uv1(0.f);
    if (!mesh.uv0.empty()) uv0 = b.x * mesh.uv0[i0] + b.y * mesh.uv0[i1] + b.z * mesh.uv0[i2];
    if (!mesh.uv1.empty()) uv1 = b.x * mesh.uv1[i0] + b.y * mesh.uv1[i1] + b.z * mesh.uv1[i2];
    si->uv = uv0;

    // Tangent frame (T, B = cross(N, T)·w) at the hit, then the normal map
    // (field/tangent_frame.h owns both).
    TangentFrame frame;
    bool has_frame = false;
    Float w = 1.f;
    if (!geom.tangents.empty()) {
        Vec3f t = b.x * Vec3f(geom.tangents[i0]) + b.y * Vec3f(geom.tangents[i1]) +
                  b.z * Vec3f(geom.tangents[i2]);
        w = geom.tangents[i0].w;
        has_frame = make_tangent_frame(ns, t, w, &frame);
    }
    if (mat.normal_texture.valid() && has_frame) {
        Vec4f t = sample_texture(scene, mat.normal_texture, uv0, uv1);
        apply_normal_map(Vec3f(t), mat.normal_scale, ng, w, &frame);
        ns = frame.n;
    }
    si->ns = ns;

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
            Vec4f a = sample_texture(scene, mat.anisotropy_texture, uv0, uv1);
            dir = decode_khr_direction(Vec2f(a.x, a.y));
            strength *= a.z;
        }
        have_groove =
            khr_direction_to_groove(dir, KhrRotation(mat.anisotropy_rotation), frame, &groove);
    } else {
        have_groove = interpolate_line_field(geom.direction[i0], geom.direction[i1],
                                             geom.direction[i2], b, ns, &groove);
        if (!mesh.strength.empty())
            strength *= b.x * mesh.strength[i0] + b.y * mesh.strength[i1] + b.z * mesh.strength[i2];
    }
    if (!have_groove) groove = has_frame ? frame.t : arbitrary_tangent(ns);
    si->groove = groove;
    si->anisotropy_strength = std::clamp(strength, 0.f, 1.f);
}

}  // namespace microsculpt
