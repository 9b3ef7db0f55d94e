// core/sampling_spherical.h — uniform sampling of the solid angle a triangle subtends.
//
// A triangle p0 p1 p2 seen from a point `ref` projects onto the unit sphere as a spherical
// triangle of area Ω (its solid angle). sample_spherical_triangle() draws a direction
// uniformly in that solid angle (Arvo 1995, "Stratified sampling of spherical triangles";
// pbrt-v4 SampleSphericalTriangle), so its density is 1/Ω per steradian wherever the
// triangle is seen. The arithmetic is done in double precision: the area is the small
// difference of two angles sums for a distant triangle, which float cannot resolve.
// spherical_triangle_solid_angle() uses Van Oosterom & Strackee's formula
//   tan(Ω/2) = |a·(b×c)| / (1 + a·b + b·c + c·a)
// on the unit vectors a, b, c toward the vertices, the same Ω the sampler divides into.
#pragma once

#include <optional>

#include "core/math.h"

namespace microsculpt {

/// Solid angle (steradians, in [0, 2π]) of triangle p0 p1 p2 seen from ref; 0 when ref
/// is on a vertex or in the triangle's plane outside it.
Float spherical_triangle_solid_angle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                     const Vec3f &p2);

/// A unit direction from ref, uniform over the solid angle of the triangle (density
/// 1 / spherical_triangle_solid_angle). nullopt when that solid angle is 0. `u` in [0,1)².
std::optional<Vec3f> sample_spherical_triangle(const Vec3f &ref, const Vec3f &p0,
                                               const Vec3f &p1, const Vec3f &p2, Vec2f u);

}  // namespace microsculpt
