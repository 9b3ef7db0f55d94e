// util/sampling_spherical.h — uniform sampling of the solid angle a triangle subtends.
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
// SphericalTriangle holds those unit vectors and Ω for one (ref, triangle): a light that
// needs both the solid angle and a sample prepares it once (the two free functions are
// the same arithmetic, bit for bit, each preparing its own). sample_spherical_triangles()
// does both for many (ref, triangle, u) in SIMD lanes, with the same bits.
// The arithmetic is written once for one double and for the lanes (core/util/src/
// spherical_lanes.h); its atan2, sin and cos are polynomials accurate to about 1e-16, not
// libm's, so that the lanes and the scalar code agree.
#pragma once

#include <cstddef>
#include <optional>

#include "util/math.h"

namespace microsculpt {

/// Triangle p0 p1 p2 as seen from a point: unit directions toward its vertices and the
/// solid angle they span, in double precision.
class SphericalTriangle {
  public:
    /// nullopt when ref coincides with a vertex.
    static std::optional<SphericalTriangle> from(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                                 const Vec3f &p2);
    /// Ω in steradians, [0, 2π]; 0 when ref is in the triangle's plane outside it.
    Float solid_angle() const { return Float(m_area); }
    /// A unit direction uniform over Ω (density 1 / solid_angle()); nullopt when Ω is 0.
    std::optional<Vec3f> sample(Vec2f u) const;

  private:
    glm::dvec3 m_a{0.0}, m_b{0.0}, m_c{0.0};
    double m_area = 0;
};

/// One request of sample_spherical_triangles().
struct SphericalTriangleQuery {
    Vec3f ref, p0, p1, p2;
    Vec2f u;
};
/// Its answer: SphericalTriangle::from(ref, p0, p1, p2)'s solid angle (0 where from()
/// gives nullopt) and sample(u)'s direction where it has one (has_direction).
struct SphericalTriangleSample {
    Vec3f direction{0.f};
    Float solid_angle = 0;
    bool has_direction = false;
};
/// The n requests in 8 (AVX2) or 4 (SSE2) double lanes, two registers of each, bit for
/// bit what SphericalTriangle gives for each.
void sample_spherical_triangles(const SphericalTriangleQuery *q, size_t n,
                                SphericalTriangleSample *out);

/// Solid angle (steradians, in [0, 2π]) of triangle p0 p1 p2 seen from ref; 0 when ref
/// is on a vertex or in the triangle's plane outside it.
Float spherical_triangle_solid_angle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                     const Vec3f &p2);

/// A unit direction from ref, uniform over the solid angle of the triangle (density
/// 1 / spherical_triangle_solid_angle). nullopt when that solid angle is 0. `u` in [0,1)².
std::optional<Vec3f> sample_spherical_triangle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                               const Vec3f &p2, Vec2f u);

}  // namespace microsculpt
