// core/field/src/tangent_frame.cpp — tangent frames and the glTF normal map (tangent_frame.h).
// Every other file calls these; none repeats them.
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

}  // namespace microsculpt
