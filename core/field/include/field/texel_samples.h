// field/texel_samples.h — a texture field's texel centres as surface samples (DESIGN §5: a
// texture field's samples are its texel centres on the surface).
//
// Every tile of the field is rasterised over the mesh (field/uv_raster.h map_texel_centres) in
// the field's own uv space — the uvs of its texcoord set through its KHR_texture_transform;
// REPEAT placements when both wrap modes repeat; a UDIM tile with the uvs moved to its corner
// (field/udim.h), without wrapping — and each mapped texel becomes one sample at its surface
// point (field/surface_point.h, no view: its position, its frame with the normal map applied,
// its uvs), with the chart of its triangle. Samples are ordered by tile, then texel; the
// result does not depend on the thread count. Positions and frames are in the mesh's space.
#pragma once

#include <cstdint>
#include <vector>

#include "field/surface_point.h"
#include "field/texture_field.h"

namespace microsculpt {

struct TexelSamples {
    std::vector<uint32_t> texel;  ///< y · W + x within its tile
    std::vector<uint32_t> chart;  ///< chart of its triangle (uv_raster.h triangle_charts)
    std::vector<uint16_t> tile;   ///< index into the field's tiles (0 for a single-tile field)
    std::vector<Vec3f> p;
    std::vector<TangentFrame> frame;  ///< frame.n: the sample's shading normal
    std::vector<Vec2f> uv0, uv1;      ///< the mesh's uvs at the sample ((0, 0) without them)
    std::vector<int32_t> of_texel;    ///< tile · W · H + texel → sample, −1 when unmapped
    size_t size() const { return texel.size(); }
};

/// The texel samples of `field` (non-empty) on `mesh`, whose uvs of the field's texcoord set
/// must exist.
TexelSamples map_texel_samples(const SurfaceMesh &mesh, const TextureField &field,
                               const NormalMapRef *normal_map = nullptr);

}  // namespace microsculpt
