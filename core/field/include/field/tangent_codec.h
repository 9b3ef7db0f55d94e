// field/tangent_codec.h — the one owner of every conversion between a groove direction at a
// surface point and what a texel stores: the KHR_materials_anisotropy direction, the
// tangent-space and object-space encodings of a baked tangent map, and the texture field's
// doubled-angle texels (DESIGN §3, §6).
//
// The renderer (render/interaction.h), the loader (gltf/), the texture field
// (field/texture_field.h), the brush and the baker (edit/) convert through these functions
// and nothing else, so "bake = inverse(render)" holds by construction (MikkTSpace contract).
//
// Frame: (T, B, N) of field/tangent_frame.h. A TANGENT-SPACE direction is the unit
// d = (s·T, s·B) of a 3D direction s ⟂ N, where s is the STRETCH direction t = N × u of
// the groove u (KHR, Blender, OpenPBR) or, when `grooves` asks for it, u itself
// (field/line_field.h groove_to_stretch / stretch_to_groove convert; nowhere else).
// Rotation: a texture meant for anisotropyRotation r STORES R(−r)·d — the rotation is undone
// when encoding and applied (R(r)) when decoding, for every tangent-space encoding; the KHR
// direction of a texel is such a stored direction (it shades as R(r)·d).
// The zero-RG rule: a KHR texel's RG holds the vector v = 2·RG − 1; when |v|² ≤ 1e-12 (RG
// = 0.5, 0.5: the neutral texel the baker writes outside charts) it holds no direction and
// decodes to the extension's default (1, 0) — the value a material without a texture has —
// everywhere: renderer, loader, texture field, baker. In a texture field such a texel is the
// doubled angle (0, 0), which never biases a bilinear blend.
// Encodings of a baked texel (what encode_texel writes; channels as encoding_channels):
//  - khr: RGB = (d × 0.5 + 0.5, strength), the KHR_materials_anisotropy texture;
//  - rotation: one channel, angle of d CCW from T (toward B), [0,1) = 0–360°;
//  - object: RGB = s in the mesh's local (object) space × 0.5 + 0.5 (no rotation).
// Neutral texels (no direction, no strength): khr (0.5, 0.5, 0), rotation 0, object
// (0.5, 0.5, 0.5).
// Doubled angle: a texture-field texel stores (cos 2θ, sin 2θ) of d = (cos θ, sin θ), so a
// line (d ≡ −d) has one value and blends of texels are sign-free.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "field/tangent_frame.h"
#include "util/math.h"

namespace microsculpt {

// ---- 2D rotation and the material's anisotropyRotation ---------------------------------

/// d rotated counter-clockwise by the angle whose cosine and sine are (c, s).
inline Vec2f rotate_2d(const Vec2f &d, Float c, Float s) {
    return Vec2f(c * d.x - s * d.y, s * d.x + c * d.y);
}

/// A material's anisotropyRotation as (cos r, sin r), computed once per material.
struct KhrRotation {
    Float c = 1, s = 0;
    KhrRotation() = default;
    explicit KhrRotation(Float radians) : c(std::cos(radians)), s(std::sin(radians)) {}
};

/// R(r)·d: a stored direction as it shades.
inline Vec2f apply_rotation(const Vec2f &d, const KhrRotation &r) { return rotate_2d(d, r.c, r.s); }
/// R(−r)·d: a shading direction as a texture meant for rotation r stores it.
inline Vec2f undo_rotation(const Vec2f &d, const KhrRotation &r) { return rotate_2d(d, r.c, -r.s); }

// ---- tangent space -----------------------------------------------------------------------

/// The tangent-space direction (unit) of groove u (unit, ⟂ f.n): of its stretch direction
/// N × u, or of u itself when `grooves`. Returns (1, 0) for a degenerate input.
Vec2f groove_to_tangent_space(const Vec3f &groove, const TangentFrame &f, bool grooves);
/// Inverse of groove_to_tangent_space: the unit groove ⟂ f.n. False (and *groove
/// untouched) when d is zero.
bool tangent_space_to_groove(const Vec2f &d, const TangentFrame &f, bool grooves, Vec3f *groove);

/// What a texture meant for rotation r stores for groove u: R(−r) of its tangent-space
/// direction (the default (1, 0) rotated likewise for a degenerate input).
inline Vec2f groove_to_stored_direction(const Vec3f &groove, const TangentFrame &f, bool grooves,
                                        const KhrRotation &r) {
    return undo_rotation(groove_to_tangent_space(groove, f, grooves), r);
}
/// Inverse of groove_to_stored_direction (d not necessarily unit); false when d is zero.
inline bool stored_direction_to_groove(const Vec2f &d, const TangentFrame &f, bool grooves,
                                       const KhrRotation &r, Vec3f *groove) {
    return tangent_space_to_groove(apply_rotation(d, r), f, grooves, groove);
}

// ---- KHR_materials_anisotropy directions --------------------------------------------------

/// The vector v = 2·rg − 1 a KHR texel's RG (in [0, 1]) holds (not normalised).
inline Vec2f khr_rg_vector(const Vec2f &rg) { return Vec2f(2.f * rg.x - 1.f, 2.f * rg.y - 1.f); }
/// The zero-RG rule: whether v = 2·RG − 1 holds a direction (|v|² > 1e-12).
inline bool khr_vector_has_direction(const Vec2f &v) { return glm::dot(v, v) > 1e-12f; }

/// The unit texture-space stretch direction of a KHR texel's RG (in [0, 1]); the zero
/// direction gives (1, 0), the extension's default.
Vec2f decode_khr_direction(const Vec2f &rg);

/// The unit groove (⟂ f.n) of texture-space stretch direction d (not necessarily unit)
/// under rotation r: u = stretch_to_groove(R(r)·d in (T, B)). False when d is zero.
inline bool khr_direction_to_groove(const Vec2f &d, const KhrRotation &r, const TangentFrame &f,
                                    Vec3f *groove) {
    return stored_direction_to_groove(d, f, false, r, groove);
}

/// Inverse of khr_direction_to_groove: the unit texture-space stretch direction (rotation
/// undone) of groove u (⟂ f.n); R(−r)·(1, 0) for a degenerate input.
inline Vec2f groove_to_khr_direction(const Vec3f &groove, const KhrRotation &r,
                                     const TangentFrame &f) {
    return groove_to_stored_direction(groove, f, false, r);
}

// ---- doubled angles (texture-field texels) -------------------------------------------------

/// Doubled-angle form of a unit 2D direction: (cos 2θ, sin 2θ) of d = (cos θ, sin θ).
inline Vec2f doubled_angle(const Vec2f &d) { return Vec2f(d.x * d.x - d.y * d.y, 2.f * d.x * d.y); }
/// The unit direction (cos θ, sin θ), θ ∈ (−π/2, π/2], of a doubled-angle vector
/// (any length); false (and *d untouched) when it is zero. (Inline: the baker resolves every
/// texel and the texture field every lookup through it.)
inline bool half_angle(const Vec2f &doubled, Vec2f *d) {
    Float r = std::sqrt(doubled.x * doubled.x + doubled.y * doubled.y);
    if (!(r > 0)) return false;
    Float c2 = doubled.x / r;
    Float c = std::sqrt(std::max(0.f, 0.5f * (1.f + c2)));
    Float s = std::sqrt(std::max(0.f, 0.5f * (1.f - c2)));
    *d = Vec2f(c, doubled.y < 0 ? -s : s);
    return true;
}

/// A KHR texel's RGB as a field texel: (doubled angle of the unit RG direction, B); the
/// zero direction gives (0, 0, B).
Vec3f khr_texel_to_field(const Vec3f &rgb);
/// The unit direction of a field texel (the KHR default (1, 0) when it has none), with its
/// sign chosen to agree with `sign_ref` (any 2D vector; zero: θ ∈ (−π/2, π/2]).
Vec2f field_texel_direction(const Vec3f &texel, const Vec2f &sign_ref = Vec2f(0.f));

// ---- baked texel encodings ---------------------------------------------------------------

enum class TangentEncoding { Khr, Rotation, Object };
const char *to_string(TangentEncoding e);
/// "khr" | "rotation" | "object"; throws Error otherwise.
TangentEncoding parse_tangent_encoding(const std::string &name);
/// Channels of a baked image: 3 (khr, object) or 1 (rotation).
int encoding_channels(TangentEncoding e);
/// The neutral texel of `e` (see above; unused channels 0).
Vec4f neutral_texel(TangentEncoding e);

/// khr texel pair: RGB = (d × 0.5 + 0.5, strength) for unit d; decode gives
/// decode_khr_direction(RG) and B as strength, and returns false when RG held the zero
/// direction.
inline Vec3f encode_khr(const Vec2f &d, Float strength) {
    return Vec3f(d.x * 0.5f + 0.5f, d.y * 0.5f + 0.5f, std::clamp(strength, 0.f, 1.f));
}
bool decode_khr(const Vec3f &rgb, Vec2f *d, Float *strength);
/// rotation texel pair: value = angle(d)/(2π) in [0,1), CCW from T; decode gives unit d.
Float encode_rotation(const Vec2f &d);
Vec2f decode_rotation(Float value);
/// object texel pair: RGB = s × 0.5 + 0.5 for unit object-space s; decode normalises
/// (false for the zero vector).
inline Vec3f encode_object(const Vec3f &s) { return s * 0.5f + Vec3f(0.5f); }
bool decode_object(const Vec3f &rgb, Vec3f *s);

/// Encodes groove u (unit, ⟂ f.n, object space) and strength into a texel of `e`
/// (channels as encoding_channels; unused ones 0). `rotation` (radians) is the
/// anisotropyRotation the texture is meant for: khr and rotation store d rotated by
/// −rotation (object ignores it).
Vec4f encode_texel(TangentEncoding e, const Vec3f &groove, Float strength, const TangentFrame &f,
                   bool grooves, Float rotation = 0);
/// Decodes a texel of `e` back to the groove (unit, ⟂ f.n) and strength (khr only; 1
/// otherwise). False when the texel holds no direction (khr: the zero direction, which
/// still decodes to the default direction as everywhere else; object: the zero vector,
/// *groove untouched).
bool decode_texel(TangentEncoding e, const Vec4f &texel, const TangentFrame &f, bool grooves,
                  Vec3f *groove, Float *strength, Float rotation = 0);

}  // namespace microsculpt
