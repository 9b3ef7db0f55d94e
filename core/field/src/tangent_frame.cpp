// core/field/src/tangent_frame.cpp — tangent frames, the glTF normal map and the KHR anisotropy
// direction decode (tangent_frame.h). Every other file calls these; none repeats them.
#include "field/tangent_frame.h"

#include "field/line_field.h"
#include "field/tangent.h"

namespace microsculpt {

bool make_tangent_frame(const Vec3f &n, const Vec3f &tangent, Float w, TangentFrame *out) {
    out->n = n;
    if (project_to_tangent_plane(tangent, n, &out->t)) {
        out->b = glm::cross(n, out->t) * (w < 0 ? -1.f : 1.f);
        return true;
    }
    out->t = arbitrary_tangent(n);
    out->b = glm::cross(n, out->t);
    return false;
}

bool apply_normal_map(const Vec3f &rgb, Float scale, const Vec3f &ng, Float w, TangentFrame *f) {
    Vec3f nt(2.f * rgb.x - 1.f, 2.f * rgb.y - 1.f, 2.f * rgb.z - 1.f);
    nt.x *= scale;
    nt.y *= scale;
    Vec3f n2 = nt.x * f->t + nt.y * f->b + nt.z * f->n;
    Float l = glm::length(n2);
    if (!(l > 0) || !(glm::dot(n2, ng) > 0)) return false;
    make_tangent_frame(n2 / l, f->t, w, f);
    return true;
}

Vec2f decode_khr_direction(const Vec2f &rg) {
    Vec2f v(2.f * rg.x - 1.f, 2.f * rg.y - 1.f);
    Float l2 = glm::dot(v, v);
    if (!(l2 > 1e-12f)) return Vec2f(1.f, 0.f);
    return v * (1.f / std::sqrt(l2));
}

bool khr_direction_to_groove(const Vec2f &d, const KhrRotation &r, const TangentFrame &f,
                             Vec3f *groove) {
    Vec2f rd = rotate_2d(d, r.c, r.s);
    Vec3f stretch = rd.x * f.t + rd.y * f.b;
    return project_to_tangent_plane(stretch_to_groove(stretch, f.n), f.n, groove);
}

Vec2f groove_to_khr_direction(const Vec3f &groove, const KhrRotation &r, const TangentFrame &f) {
    Vec3f s = groove_to_stretch(groove, f.n);
    Vec2f d(glm::dot(s, f.t), glm::dot(s, f.b));
    Float l2 = glm::dot(d, d);
    if (!(l2 > 1e-20f)) return Vec2f(1.f, 0.f);
    return rotate_2d(d * (1.f / std::sqrt(l2)), r.c, -r.s);
}

bool half_angle(const Vec2f &doubled, Vec2f *d) {
    Float r = std::sqrt(doubled.x * doubled.x + doubled.y * doubled.y);
    if (!(r > 0)) return false;
    Float c2 = doubled.x / r;
    Float c = std::sqrt(std::max(0.f, 0.5f * (1.f + c2)));
    Float s = std::sqrt(std::max(0.f, 0.5f * (1.f - c2)));
    *d = Vec2f(c, doubled.y < 0 ? -s : s);
    return true;
}

}  // namespace microsculpt
