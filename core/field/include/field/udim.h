// field/udim.h — the one "uv → UDIM tile" helper (DESIGN §6 "UDIM").
//
// UDIM tile 1001 + U + 10·V holds the uvs with U = ⌊u⌋ ∈ [0, 9] and V = ⌊1 − v⌋ ∈ [0, 99]
// (glTF's v runs down the image, UDIM rows count up). Its tile-local uv is uv − udim_origin
// = (u − U, v + V) ∈ [0, 1)². A triangle belongs to the tile of its uv centroid — the rule
// every UDIM consumer (the texture field's tiles, the brush, the baker) uses, so a triangle
// that crosses a tile border lies wholly in one tile. Every computation of a tile number goes
// through these functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "util/math.h"

namespace microsculpt {

/// The lowest and highest UDIM tile numbers (u in [0, 10), 1 − v in [0, 100)).
constexpr int kUdimFirst = 1001, kUdimLast = 2000;

/// Tile 1001 + U + 10·V of whole tile coordinates (U, V), or 0 when U ∉ [0, 9] or V ∉ [0, 99]
/// (or either is not finite).
inline int udim_tile(double U, double V) {
    if (!(U >= 0 && U <= 9 && V >= 0 && V <= 99)) return 0;
    return kUdimFirst + int(U) + 10 * int(V);
}
/// The UDIM tile of uv (udim_tile(⌊u⌋, ⌊1 − v⌋)), or 0 outside the UDIM range.
inline int udim_of_uv(const Vec2f &uv) {
    return udim_tile(std::floor(double(uv.x)), std::floor(1.0 - double(uv.y)));
}
/// The uv centroid (a + b + c)/3 of a triangle.
inline Vec2f uv_centroid(const Vec2f &a, const Vec2f &b, const Vec2f &c) {
    return (a + b + c) / 3.f;
}
/// The UDIM tile of a triangle: the tile of its uv centroid (0 outside the UDIM range).
inline int udim_of_triangle(const Vec2f &a, const Vec2f &b, const Vec2f &c) {
    return udim_of_uv(uv_centroid(a, b, c));
}
/// The uv of tile `udim`'s corner (U, −V): tile-local uv = uv − udim_origin(udim).
Vec2f udim_origin(int udim);
/// `uvs` in the tile-local coordinates of tile `udim` (each uv − udim_origin(udim)).
std::vector<Vec2f> tile_local_uvs(const std::vector<Vec2f> &uvs, int udim);

/// The number of triangles (indices into uv) whose uvs cross the border of the UDIM tile
/// of their uv centroid. A vertex on the tile's border is inside it; triangles whose
/// centroid lies in no UDIM tile are not counted.
size_t count_udim_straddling(const std::vector<Vec2f> &uv, const std::vector<uint32_t> &indices);

}  // namespace microsculpt
