// field/tangent_frame.h — the one owner of the tangent frame at a surface point and of the
// glTF normal map applied to it (DESIGN §3, §6).
//
// The surface-point builder (field/surface_point.h: renderer, brush, baker) and the loader's
// per-vertex frames (gltf/) build frames through these functions, so "bake = inverse(render)"
// holds by construction (MikkTSpace contract); directions are expressed in the frame by
// field/tangent_codec.h.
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

}  // namespace microsculpt
