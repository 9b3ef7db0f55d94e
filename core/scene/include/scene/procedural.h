// scene/procedural.h — procedural meshes for the demo scene, tests and benchmarks.
//
// Every generator returns a Mesh in its own local space with positions, unit normals,
// TEXCOORD_0 (glTF convention: v down the image), tangents (xyz + w, consistent with
// generate_tangents), indices, and the field initialised like a loaded mesh whose source is
// UvTangent (direction = ∂p/∂u made orthogonal to N, strength 1, loaded_* copies filled).
// No triangle has zero area (poles use fans of proper triangles).
#pragma once

#include "scene/mesh.h"
#include "scene/scene.h"

namespace microsculpt {

/// UV sphere of radius r centred at the origin; u runs with longitude (around +Y),
/// v from the north (+Y) pole (v = 0) to the south pole (v = 1).
Mesh make_uv_sphere(Float radius, int rings, int segments);
/// Disc of radius r in the XZ plane facing +Y; u = angle/(2π), v = radius/r, so the UV
/// tangent (and hence the default field) runs in concentric circles.
Mesh make_disc(Float radius, int rings, int segments);
/// Torus around +Y: major radius R, minor radius r; u along the major circle, v around the
/// tube.
Mesh make_torus(Float major_radius, Float minor_radius, int major_segments, int minor_segments);
/// The benchmarks' scene: one make_uv_sphere(1, rings, 2·rings) (2·rings·(2·rings − 1)
/// triangles: rings = 128 ≈ 65k, 500 ≈ 1M) of brushed silver metal (roughness 0.35,
/// KHR anisotropy strength 0.8) at the origin; no lights, no environment.
Scene make_anisotropic_sphere_scene(int rings);
/// Square plane of side `size` in the XZ plane facing +Y, n × n quads, UVs [0,1]².
Mesh make_plane(Float size, int n);

}  // namespace microsculpt
