// field/tangent.h — tangent frames from UV gradients (DESIGN §6).
//
// The renderer (normal maps, KHR anisotropy) and the baker use this one frame
// construction, so that "bake = inverse(render)" holds (MikkTSpace contract).
// generate_tangents: per-vertex tangents from the UV gradient ∂p/∂u of the adjacent
// triangles (area-weighted accumulation of ∂p/∂u and ∂p/∂v), Gram–Schmidt against the
// vertex normal, handedness w = sign(dot(cross(N, T), −∂p/∂v)) so that B = cross(N, T)·w
// points toward DECREASING v. glTF's v runs down the image, so B is "up in the texture",
// the +Y of glTF normal maps and of KHR_materials_anisotropy directions; this is what
// MikkTSpace computes in the flipped (OpenGL) v that glTF exporters use, and what the
// Khronos sample files carry (w = +1 for an unmirrored map).
// Triangles with degenerate UVs contribute nothing; a vertex left without a tangent gets
// a stable arbitrary one orthogonal to N (w = +1).
#pragma once

#include <vector>

#include "util/math.h"

namespace microsculpt {

std::vector<Vec4f> generate_tangents(const std::vector<Vec3f> &positions,
                                     const std::vector<Vec3f> &normals,
                                     const std::vector<Vec2f> &uvs,
                                     const std::vector<uint32_t> &indices);

/// The per-vertex direction ∂p/∂u made orthogonal to N and unit (the "UvTangent" field
/// source); vertices without a usable gradient get a stable arbitrary tangent.
std::vector<Vec3f> uv_tangent_directions(const std::vector<Vec3f> &positions,
                                         const std::vector<Vec3f> &normals,
                                         const std::vector<Vec2f> &uvs,
                                         const std::vector<uint32_t> &indices);

/// A stable arbitrary unit tangent orthogonal to unit n (coordinate_system's first axis).
Vec3f arbitrary_tangent(const Vec3f &n);

}  // namespace microsculpt
