// core/field/src/tangent_codec.cpp — groove ↔ texel conversions (tangent_codec.h): tangent
// space, the KHR direction and its zero-RG rule, doubled-angle field texels, and the khr,
// rotation and object encodings of a baked tangent map. Every other file calls these; none
// repeats them.
#include "field/tangent_codec.h"

#include "field/line_field.h"
#include "util/error.h"

namespace microsculpt {

Vec2f groove_to_tangent_space(const Vec3f &groove, const TangentFrame &f, bool grooves) {
    Vec3f s = grooves ? groove : groove_to_stretch(groove, f.n);
    Vec2f d(glm::dot(s, f.t), glm::dot(s, f.b));
    Float l2 = glm::dot(d, d);
    return l2 > 1e-20f ? d * (1.f / std::sqrt(l2)) : Vec2f(1, 0);
}

bool tangent_space_to_groove(const Vec2f &d, const TangentFrame &f, bool grooves, Vec3f *groove) {
    Vec3f s = d.x * f.t + d.y * f.b;
    return project_to_tangent_plane(grooves ? s : stretch_to_groove(s, f.n), f.n, groove);
}

Vec2f decode_khr_direction(const Vec2f &rg) {
    const Vec2f v = khr_rg_vector(rg);
    if (!khr_vector_has_direction(v)) return Vec2f(1.f, 0.f);
    return v * (1.f / std::sqrt(glm::dot(v, v)));
}

Vec3f khr_texel_to_field(const Vec3f &rgb) {
    Vec2f d;
    Float strength;
    if (!decode_khr(rgb, &d, &strength)) return Vec3f(0.f, 0.f, strength);
    return Vec3f(doubled_angle(d), strength);
}

Vec2f field_texel_direction(const Vec3f &texel, const Vec2f &sign_ref) {
    Vec2f d;
    if (!half_angle(Vec2f(texel.x, texel.y), &d)) d = Vec2f(1.f, 0.f);
    return glm::dot(d, sign_ref) < 0 ? -d : d;
}

const char *to_string(TangentEncoding e) {
    switch (e) {
    case TangentEncoding::Khr: return "khr";
    case TangentEncoding::Rotation: return "rotation";
    case TangentEncoding::Object: return "object";
    }
    return "?";
}

TangentEncoding parse_tangent_encoding(const std::string &name) {
    if (name == "khr") return TangentEncoding::Khr;
    if (name == "rotation") return TangentEncoding::Rotation;
    if (name == "object") return TangentEncoding::Object;
    throw Error("unknown tangent-map encoding '" + name + "' (expected khr, rotation or object)");
}

int encoding_channels(TangentEncoding e) { return e == TangentEncoding::Rotation ? 1 : 3; }

Vec4f neutral_texel(TangentEncoding e) {
    switch (e) {
    case TangentEncoding::Khr: return Vec4f(0.5f, 0.5f, 0.f, 0.f);
    case TangentEncoding::Rotation: return Vec4f(0.f);
    case TangentEncoding::Object: return Vec4f(0.5f, 0.5f, 0.5f, 0.f);
    }
    return Vec4f(0.f);
}

bool decode_khr(const Vec3f &rgb, Vec2f *d, Float *strength) {
    *strength = rgb.z;
    *d = decode_khr_direction(Vec2f(rgb.x, rgb.y));
    return khr_vector_has_direction(khr_rg_vector(Vec2f(rgb.x, rgb.y)));
}

Float encode_rotation(const Vec2f &d) {
    Float a = std::atan2(d.y, d.x) * kInv2Pi;
    if (a < 0) a += 1.f;
    return a >= 1.f ? 0.f : a;
}

Vec2f decode_rotation(Float value) {
    Float a = value * 2.f * kPi;
    return Vec2f(std::cos(a), std::sin(a));
}

bool decode_object(const Vec3f &rgb, Vec3f *s) {
    Vec3f v = rgb * 2.f - Vec3f(1.f);
    Float l2 = glm::dot(v, v);
    if (!(l2 > 1e-12f)) return false;
    *s = v * (1.f / std::sqrt(l2));
    return true;
}

Vec4f encode_texel(TangentEncoding e, const Vec3f &groove, Float strength, const TangentFrame &f,
                   bool grooves, Float rotation) {
    if (e == TangentEncoding::Object) {
        Vec3f s = grooves ? groove : groove_to_stretch(groove, f.n);
        return Vec4f(encode_object(s), 0.f);
    }
    Vec2f d = groove_to_stored_direction(groove, f, grooves, KhrRotation(rotation));
    if (e == TangentEncoding::Rotation) return Vec4f(encode_rotation(d), 0.f, 0.f, 0.f);
    return Vec4f(encode_khr(d, strength), 0.f);
}

bool decode_texel(TangentEncoding e, const Vec4f &texel, const TangentFrame &f, bool grooves,
                  Vec3f *groove, Float *strength, Float rotation) {
    *strength = 1.f;
    if (e == TangentEncoding::Object) {
        Vec3f s;
        if (!decode_object(Vec3f(texel), &s)) return false;
        return project_to_tangent_plane(grooves ? s : stretch_to_groove(s, f.n), f.n, groove);
    }
    Vec2f d;
    bool has_direction = true;
    if (e == TangentEncoding::Rotation)
        d = decode_rotation(texel.x);
    else
        has_direction = decode_khr(Vec3f(texel), &d, strength);
    return stored_direction_to_groove(d, f, grooves, KhrRotation(rotation), groove) &&
           has_direction;
}

}  // namespace microsculpt
