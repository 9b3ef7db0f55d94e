// field/tangent_frame.h — the one owner of the tangent frame at a surface point and of the
// KHR_materials_anisotropy texel ↔ groove conversion (DESIGN §3, §6).
//
// The renderer (core/render/src/interaction.cpp), the loader (core/gltf/src/gltf_import.cpp), the
// brush's scorer and texel samples, the texture field (field/texture_field.h) and the baker
// (core/edit/src/tangent_map.cpp) all build frames and decode KHR directions through these
// functions, so "bake = inverse(render)" holds by construction (MikkTSpace contract).
//
// Frame: N is the unit shading normal (interpolated vertex normal, on the side the caller
// chose); T is the interpolated vertex tangent projected onto N's plane and normalised;
// B = cross(N, T)·w with w = ±1 the handedness of the triangle's FIRST vertex (glTF /
// MikkTSpace: B points toward decreasing v, "up" in the texture; see field/tangent.h).
// When the tangent is missing or (nearly) parallel to N the frame is a fallback:
// T = arbitrary_tangent(N), B = cross(N, T), and the functions return false.
// Normal map (glTF): n' = normalize(x·T + y·B + z·N) with (x, y, z) = (2·rgb − 1) and x, y
// scaled by normalTexture.scale; it is used only when n' stays on the geometric normal's
// side; T is then re-orthogonalised against n' (Gram–Schmidt) and B = cross(n', T)·w.
//
// KHR direction: a texel's RG × 2 − 1 is the STRETCH direction d in (T, B) before the
// material's anisotropyRotation r; the direction that shades is R(r)·d. A zero direction
// (RG exactly 0.5, 0.5, e.g. the neutral texel the baker writes outside charts) decodes to
// the extension's default direction (1, 0) — the value a material without a texture has —
// everywhere: renderer, loader, texture field, baker. The groove is u = t × N of the
// stretch t (field/line_field.h converts; nowhere else).
#pragma once

#include "util/math.h"

namespace microsculpt {

/// The tangent frame at a surface point: unit n, unit t ⟂ n, b = cross(n, t)·w.
struct TangentFrame {
    Vec3f n{0, 0, 1}, t{1, 0, 0}, b{0, 1, 0};
};

/// The frame from a unit normal n, an (unnormalised) interpolated tangent and the
/// handedness w (sign used). False (fallback frame, w ignored) when the tangent is
/// (nearly) parallel to n.
bool make_tangent_frame(const Vec3f &n, const Vec3f &tangent, Float w, TangentFrame *out);

/// Applies a glTF normal-map texel (RGB in [0, 1]) with normalTexture.scale to frame f
/// built with handedness w. `ng` is the geometric normal on the viewer's side: a
/// perturbed normal below it is refused (f unchanged, false).
bool apply_normal_map(const Vec3f &rgb, Float scale, const Vec3f &ng, Float w, TangentFrame *f);

/// The unit texture-space stretch direction of a KHR texel's RG (in [0, 1]); the zero
/// direction gives (1, 0), the extension's default.
Vec2f decode_khr_direction(const Vec2f &rg);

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

/// The unit groove (⟂ f.n) of texture-space stretch direction d (not necessarily unit)
/// under rotation r: u = stretch_to_groove(R(r)·d in (T, B)). False when d is zero.
bool khr_direction_to_groove(const Vec2f &d, const KhrRotation &r, const TangentFrame &f,
                             Vec3f *groove);

/// Inverse of khr_direction_to_groove: the unit texture-space stretch direction (rotation
/// undone) of groove u (⟂ f.n). (1, 0) for a degenerate input.
Vec2f groove_to_khr_direction(const Vec3f &groove, const KhrRotation &r, const TangentFrame &f);

/// Doubled-angle form of a unit 2D direction: (cos 2θ, sin 2θ) of d = (cos θ, sin θ).
inline Vec2f doubled_angle(const Vec2f &d) { return Vec2f(d.x * d.x - d.y * d.y, 2.f * d.x * d.y); }
/// The unit direction (cos θ, sin θ), θ ∈ (−π/2, π/2], of a doubled-angle vector
/// (any length); false (and *d untouched) when it is zero.
bool half_angle(const Vec2f &doubled, Vec2f *d);

}  // namespace microsculpt
