// field/uv_raster.h — the one UV-space rasteriser (DESIGN §5, §6): a mesh's triangles on a
// W × H texel grid of the uv square, shared by the texture field's texel mapping (texel
// centres → surface points: field/texel_samples.h, the baker of a texture field) and the
// baker's k×k-supersampled coverage (edit/tangent_map.h).
//
// Texel (x, y) covers uv [x/W, (x+1)/W) × [y/H, (y+1)/H); its centre is at ((x + 0.5)/W,
// (y + 0.5)/H) and its k×k samples at the sub-texel centres (x + (i + 0.5)/k, y + (j + 0.5)/k)
// in texel units, row j outer, column i inner (subsample()).
// Placements: a triangle is rasterised as it is (parts outside the square are cut off), or
// — REPEAT — once per whole-period shift (sx, sy) of its uvs that brings part of it into the
// square (place_repeat; a triangle spanning more than 16 periods, or with a uv that is not
// finite, is not placed), or — UDIM — in the tile of its uv centroid, shifted into the square
// (place_udim, field/udim.h).
// Rules, in texel units (coordinates relative to an integer origin near the triangle keep
// the edge functions precise): a sample lies inside a triangle when its three edge functions
// are > 0, or = 0 on a top-left edge (TriangleEdges::covers: the two triangles of a shared
// edge have exactly negated functions, so a sample on it counts once); a texel whose centre
// has E_e + R_e < 0 for some edge does not touch the triangle (conservative coverage); a texel
// a triangle touches without covering a sample of it maps to the triangle's point nearest to
// its centre (nearest_point_barycentrics).
// Bins: placements are binned into 64 × 64-texel bins (UvBins; counting sort, so a bin lists
// its placements in placement order, i.e. triangle order) and bins run in parallel (TBB);
// every texel lies in one bin and sees the triangles in the same order for any thread count.
// Texel mapping (map_texel_centres): each texel maps to at most one point — the first
// triangle (in index order) that covers its centre, else the first that touches it. The
// result is sorted by texel.
// Charts: triangles that share a vertex index are in one chart (glTF splits vertices at
// UV seams, so charts end at seams); triangle_charts numbers them in order of their first
// triangle.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "util/math.h"

namespace microsculpt {

// ---- placements --------------------------------------------------------------------------

/// One placement of a triangle: its index and the whole-period shift added to its uvs.
struct UvPlacement {
    uint32_t triangle = 0;
    int32_t sx = 0, sy = 0;
};

/// What place_repeat did with a triangle.
enum class UvPlaceResult { Placed, NotFinite, TooWide };

/// The REPEAT placements of a triangle with uvs uv[0..2]: f(sx, sy) for every whole-period
/// shift under which it overlaps the unit square, sy outer, sx inner (ascending). Nothing is
/// placed when a uv is not finite or the triangle spans more than 16 periods.
template <typename F>
UvPlaceResult place_repeat(const Vec2f uv[3], F &&f) {
    if (!is_finite(uv[0]) || !is_finite(uv[1]) || !is_finite(uv[2]))
        return UvPlaceResult::NotFinite;
    const Float umin = std::min({uv[0].x, uv[1].x, uv[2].x}),
                umax = std::max({uv[0].x, uv[1].x, uv[2].x});
    const Float vmin = std::min({uv[0].y, uv[1].y, uv[2].y}),
                vmax = std::max({uv[0].y, uv[1].y, uv[2].y});
    const double sx0 = std::floor(-double(umax)) + 1, sx1 = std::ceil(1.0 - umin) - 1;
    const double sy0 = std::floor(-double(vmax)) + 1, sy1 = std::ceil(1.0 - vmin) - 1;
    if (sx1 - sx0 > 16 || sy1 - sy0 > 16) return UvPlaceResult::TooWide;
    for (double sy = sy0; sy <= sy1; ++sy)
        for (double sx = sx0; sx <= sx1; ++sx) f(int32_t(sx), int32_t(sy));
    return UvPlaceResult::Placed;
}

/// The UDIM placement of triangle `triangle` with uvs uv[0..2]: its centroid's tile
/// (field/udim.h), shifted by −udim_origin into the unit square. Returns the tile number, or
/// 0 (nothing placed) when the centroid lies in no UDIM tile.
int place_udim(const Vec2f uv[3], uint32_t triangle, UvPlacement *out);

/// Placement pl's corners in texel coordinates of a W × H grid: ((uv + (sx, sy)) · (W, H)).
inline void placement_corners(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &indices,
                              const UvPlacement &pl, int width, int height, Vec2f q[3]) {
    const Float W = Float(width), H = Float(height);
    for (int k = 0; k < 3; ++k) {
        const Vec2f &uv = uvs[indices[3 * size_t(pl.triangle) + size_t(k)]];
        q[k] = Vec2f((uv.x + Float(pl.sx)) * W, (uv.y + Float(pl.sy)) * H);
    }
}

// ---- edge functions and coverage ---------------------------------------------------------

/// The edge functions of a 2D triangle q[0..2] in texel units: E_e(p) = A[e]·x + B[e]·y +
/// C[e] for the edge opposite vertex e, ≥ 0 inside whatever the winding; R[e] = (|A[e]| +
/// |B[e]|)/2 is the touch radius of a texel; inv_area = 1 / |twice the signed area|.
struct TriangleEdges {
    Float A[3], B[3], C[3], R[3];
    bool top_left[3];
    Float inv_area;

    /// E_0..2 at (x, y).
    void at(Float x, Float y, Float e[3]) const {
        for (int k = 0; k < 3; ++k) e[k] = A[k] * x + B[k] * y + C[k];
    }
    /// Whether a sample with edge values e lies inside (the top-left rule on edges).
    bool covers(const Float e[3]) const {
        for (int k = 0; k < 3; ++k)
            if (!(e[k] > 0 || (e[k] == 0 && top_left[k]))) return false;
        return true;
    }
    /// Whether a texel whose CENTRE has edge values e touches the triangle.
    bool touches(const Float e[3]) const {
        for (int k = 0; k < 3; ++k)
            if (e[k] + R[k] < 0) return false;
        return true;
    }
    /// Barycentrics of a point with edge values e, normalised to sum 1 (the point lies on the
    /// triangle even where the edge functions round): what the texel mapping uses.
    Vec3f barycentrics(const Float e[3]) const {
        Vec3f b(e[0], e[1], e[2]);
        Float sum = b.x + b.y + b.z;
        return sum > 0 ? b / sum : b * inv_area;
    }
    /// Barycentrics e · inv_area: the affine map of the edge functions themselves, what the
    /// supersampling baker uses (its plane equations interpolate with the same map).
    Vec3f plane_barycentrics(const Float e[3]) const {
        return Vec3f(e[0] * inv_area, e[1] * inv_area, e[2] * inv_area);
    }
};
/// The edges of q; false for a degenerate triangle (|twice the area| <= 1e-12).
bool triangle_edges(const Vec2f q[3], TriangleEdges *edges);

/// Barycentrics (of p[0], p[1], p[2]) of the point of the triangle nearest to q (2D).
Vec3f nearest_point_barycentrics(const Vec2f p[3], const Vec2f &q);

/// Calls f(x, y, centre, e) for every texel of [x0, x1] × [y0, y1] (texel coordinates in the
/// frame the edges were made in) that the triangle touches, rows in order: `centre` is
/// (x + 0.5, y + 0.5) and e the edge values there.
template <typename F>
void for_each_touched_texel(const TriangleEdges &te, int x0, int x1, int y0, int y1, F &&f) {
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const Vec2f centre(Float(x) + 0.5f, Float(y) + 0.5f);
            Float e[3];
            te.at(centre.x, centre.y, e);
            if (te.touches(e)) f(x, y, centre, e);
        }
}

/// Sample (i, j) of the k×k samples of texel (x, y), in texel units (inv_k = 1/k).
inline Vec2f subsample(int x, int y, int i, int j, Float inv_k) {
    return Vec2f(Float(x) + (Float(i) + 0.5f) * inv_k, Float(y) + (Float(j) + 0.5f) * inv_k);
}

// ---- bins ----------------------------------------------------------------------------------

/// A bin of UvBins: its texels [x0, x1) × [y0, y1) and its placements (indices, in order).
struct UvBin {
    size_t index = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    const uint32_t *list = nullptr;
    uint32_t count = 0;
};

/// Placements binned into kSize × kSize-texel bins of a W × H grid: a placement goes to every
/// bin that the texel bounding box of its corners (clipped to the grid) overlaps.
class UvBins {
  public:
    static constexpr int kSize = 64;
    UvBins(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &indices,
           const std::vector<UvPlacement> &placements, int width, int height);

    size_t bin_count() const { return size_t(m_nx) * size_t(m_ny); }
    /// Runs f(bin, scratch) for every bin that holds placements, bins in parallel (TBB), so f
    /// may write only the bin's own texels; `scratch` is a Scratch made once per task and
    /// reused by its bins.
    template <typename Scratch, typename F>
    void parallel_for_each(F &&f) const {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, bin_count(), 1),
                          [&](const tbb::blocked_range<size_t> &r) {
                              Scratch scratch{};
                              for (size_t b = r.begin(); b != r.end(); ++b) {
                                  if (m_start[b] == m_start[b + 1]) continue;
                                  f(bin(b), scratch);
                              }
                          });
    }

  private:
    UvBin bin(size_t b) const;
    int m_width, m_height, m_nx, m_ny;
    std::vector<uint32_t> m_start, m_list;
};

// ---- texel mapping -------------------------------------------------------------------------

struct TexelPoint {
    uint32_t texel = 0;     ///< y · W + x
    uint32_t triangle = 0;  ///< index into the mesh's triangles
    Vec3f bary{1, 0, 0};    ///< barycentrics of the triangle's vertices 0, 1, 2
    bool covered = true;    ///< the centre lies inside (false: nearest point of a touch)
};

/// The texel points of a W × H field over a mesh's triangles (see above): REPEAT placements
/// with `repeat`, the triangles as they are otherwise.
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

/// Chart id of every triangle (triangles sharing a vertex index share a chart).
std::vector<uint32_t> triangle_charts(const std::vector<uint32_t> &indices, size_t vertex_count);

}  // namespace microsculpt
