// core/edit/src/bake_eval.cpp — the baker's field evaluation at a sample (bake_canvas.h): the
// surface point (field/surface_point.h) and the field there — the line-field interpolation of
// the vertex field, or the material's KHR anisotropy texture of an unedited mesh, what the
// renderer shades (render/interaction.h) — expressed through the codec (field/tangent_codec.h).
#include "bake_canvas.h"

#include "field/line_field.h"

namespace microsculpt {

namespace {

/// The fast form of evaluate() for tangent-space encodings: the surface point's frame in
/// unnormalised form — T = t − (t·n)n, B = cross(n, T)·w from the same interpolated normal,
/// tangent and handedness as field/surface_point.h — and the same codec conversions, without
/// the normalisations that do not change a direction (the tangent, the interpolated groove
/// and the stretch are only used through ratios). Returns false when a vector degenerates;
/// evaluate() then builds the surface point, so every fallback is the builder's.
inline bool evaluate_fast(const Evaluator &ev, const TriangleData &d, const Vec3f &b, Vec3f *out,
                          Float *strength) {
    Vec3f ns = b.x * d.n[0] + b.y * d.n[1] + b.z * d.n[2];
    Float n2 = glm::dot(ns, ns);
    if (!(n2 > 1e-20f)) return false;
    ns *= 1.f / std::sqrt(n2);
    Vec3f tt = b.x * d.t[0] + b.y * d.t[1] + b.z * d.t[2];
    Vec3f T = tt - glm::dot(tt, ns) * ns;  // ⟂ n, unnormalised
    Float tl2 = glm::dot(T, T);
    if (!(tl2 > 1e-12f * glm::dot(tt, tt)) || !(tl2 > 1e-30f)) return false;
    Vec3f B = glm::cross(ns, T) * d.w;  // |B| = |T|
    Vec3f groove;
    Float s;
    if (ev.khr) {
        Vec2f dir(1.f, 0.f);
        s = 1.f;
        if (ev.texture) {
            Vec2f uv = b.x * d.tuv[0] + b.y * d.tuv[1] + b.z * d.tuv[2];
            decode_khr(Vec3f(ev.texture->sample(ev.ref.transform(uv))), &dir, &s);
        }
        Vec2f r = apply_rotation(dir, ev.mat_rot);
        groove = stretch_to_groove(r.x * T + r.y * B, ns);
    } else {
        groove = b.x * d.u[0] + b.y * align_sign(d.u[1], d.u[0]) + b.z * align_sign(d.u[2], d.u[0]);
        s = b.x * d.s[0] + b.y * d.s[1] + b.z * d.s[2];
    }
    Vec3f v = ev.grooves ? groove : groove_to_stretch(groove, ns);
    Vec2f t2(glm::dot(v, T), glm::dot(v, B));
    Float l2 = glm::dot(t2, t2);
    if (!(l2 > 1e-12f * tl2 * glm::dot(groove, groove)) || !(l2 > 1e-30f)) return false;
    t2 = undo_rotation(t2 * (1.f / std::sqrt(l2)), ev.out_rot);
    *out = Vec3f(t2, 0.f);
    *strength = std::clamp(s, 0.f, 1.f);
    return true;
}

}  // namespace

void evaluate(const Evaluator &ev, const TriangleData &d, const Vec3f &b, Vec3f *out,
              Float *strength) {
    if (!ev.object && evaluate_fast(ev, d, b, out, strength)) return;
    const SurfacePoint sp = surface_point(ev.surface, d.tri, b);
    const TangentFrame &f = sp.frame;
    const Vec3f &ns = f.n;
    Vec3f groove;
    bool have = false;
    Float s = 1.f;
    if (ev.khr && sp.has_frame) {
        Vec2f dir(1.f, 0.f);
        if (ev.texture) {
            const Vec2f &uv = ev.ref.texcoord == 1 ? sp.uv1 : sp.uv0;
            decode_khr(Vec3f(ev.texture->sample(ev.ref.transform(uv))), &dir, &s);
        }
        have = khr_direction_to_groove(dir, ev.mat_rot, f, &groove);
    } else {
        have = interpolate_line_field(d.u[0], d.u[1], d.u[2], b, ns, &groove);
        s = b.x * d.s[0] + b.y * d.s[1] + b.z * d.s[2];
    }
    if (!have) groove = sp.fallback_groove();
    *strength = std::clamp(s, 0.f, 1.f);
    if (ev.object)
        *out = ev.grooves ? groove : groove_to_stretch(groove, ns);
    else
        *out = Vec3f(groove_to_stored_direction(groove, f, ev.grooves, ev.out_rot), 0.f);
}

}  // namespace microsculpt
