// field/uv_raster.h — texel centres mapped to surface points (DESIGN §5: a texture field's
// samples are its texel centres on the surface).
//
// The mesh's triangles are rasterised in the field's uv space (uvs given per vertex,
// already through the field's texcoord set and KHR_texture_transform) at texel centres
// ((x + 0.5)/W, (y + 0.5)/H), with the baker's rules (edit/tangent_map.h): a centre on a
// shared edge belongs to the triangle for which it is a top-left edge; with `repeat` a
// triangle is also placed shifted by whole periods so every texel it covers modulo 1 is
// found (REPEAT sampler); a texel that a triangle's footprint touches without covering its
// centre (chart borders, slivers) maps to that triangle's point nearest to the centre
// (conservative coverage), unless some triangle covers the centre. Each texel maps to at
// most one point: the first triangle (in index order) that covers its centre, else the
// first that touches it. The result is sorted by texel and does not depend on threads.
// Charts: triangles that share a vertex index are in one chart (glTF splits vertices at
// UV seams, so charts end at seams); `chart` numbers them in order of their first
// triangle.
#pragma once

#include <cstdint>
#include <vector>

#include "util/math.h"

namespace microsculpt {

struct TexelPoint {
    uint32_t texel = 0;     ///< y · W + x
    uint32_t triangle = 0;  ///< index into the mesh's triangles
    Vec3f bary{1, 0, 0};    ///< barycentrics of the triangle's vertices 0, 1, 2
    bool covered = true;    ///< the centre lies inside (false: nearest point of a touch)
};

/// The texel points of a W × H field over a mesh's triangles (see above).
std::vector<TexelPoint> map_texel_centres(const std::vector<Vec2f> &uvs,
                                          const std::vector<uint32_t> &indices, int width,
                                          int height, bool repeat);

/// How much of a mesh's uv layout (modulo 1; with `repeat` off, the unit square only, the
/// parts of triangles outside it ignored) is covered by more than one triangle, measured
/// at the centres of a resolution² grid.
struct UvOverlap {
    size_t covered = 0;      ///< grid centres covered by some triangle
    size_t overlapping = 0;  ///< grid centres covered by two or more
    double fraction() const { return covered ? double(overlapping) / double(covered) : 0.0; }
};
UvOverlap measure_uv_overlap(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &indices,
                             int resolution = 256, bool repeat = true);

/// The edge functions of a 2D triangle q[0..2] in texel units (coordinates relative to an
/// origin near the triangle keep them precise), shared by this rasteriser and the baker's:
/// E_e(p) = A[e]·x + B[e]·y + C[e] for the edge opposite vertex e, >= 0 inside whatever the
/// winding; a texel whose centre has E_e + R[e] < 0 for some e does not touch the
/// triangle (R[e] = (|A[e]| + |B[e]|) / 2); a sample exactly on edge e belongs to the
/// triangle when top_left[e] (the two triangles of a shared edge have exactly negated
/// functions, so such a sample counts once); inv_area = 1 / |twice the signed area|.
struct TriangleEdges {
    Float A[3], B[3], C[3], R[3];
    bool top_left[3];
    Float inv_area;
};
/// The edges of q; false for a degenerate triangle (|twice the area| <= 1e-12).
bool triangle_edges(const Vec2f q[3], TriangleEdges *edges);

/// Barycentrics (of p[0], p[1], p[2]) of the point of the triangle nearest to q (2D).
Vec3f nearest_point_barycentrics(const Vec2f p[3], const Vec2f &q);

/// Chart id of every triangle (triangles sharing a vertex index share a chart).
std::vector<uint32_t> triangle_charts(const std::vector<uint32_t> &indices, size_t vertex_count);

}  // namespace microsculpt
