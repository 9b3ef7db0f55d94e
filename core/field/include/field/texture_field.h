// field/texture_field.h — a mesh's direction field stored in UV space (DESIGN §3, "Where the
// field lives").
//
// A TextureField holds what a KHR_materials_anisotropy texture holds, at full precision:
// per texel the doubled angle (cos 2θ, sin 2θ) of the texture-space STRETCH direction
// d = (cos θ, sin θ) in the mesh's tangent frame (T, B) — before the material's
// anisotropyRotation, exactly like the texture's RG — and the strength multiplier (the
// texture's B channel). Texel (x, y) is row-major, y = 0 the top row (glTF's v runs down),
// its centre at uv ((x + 0.5)/W, (y + 0.5)/H).
// Lookups read it the way the renderer reads a KHR texture (util/texture.h): the uv of the
// field's texcoord set through its KHR_texture_transform, the sampler's wrap modes and
// filter; a bilinear blend is taken in doubled-angle space, so the result does not depend
// on the signs the texels would have in an RG texture, and the direction is its half
// angle. A doubled angle of zero (a KHR texel whose RG is the zero direction, or a blend
// that cancels) has no direction and decodes to the KHR default (1, 0), as
// field/tangent_codec.h decodes a zero RG everywhere.
// `loaded` keeps the texels as loaded (the erase tool restores them bit for bit) and
// `source` the RGB texels of the KHR image the field was made from, so an export writes an
// untouched texel back with the very value it was read with.
// UDIM (`udim` true): one image of width × height per UDIM tile (numbers and tile-local
// uvs: field/udim.h). A lookup reads the tile of its uv at the tile-local uv, bilinear as
// above but CLAMP_TO_EDGE at the tile's borders (the next tile holds other charts, so
// nothing wraps); a uv exactly on the right or top edge
// of a tile (u or 1 − v a whole number, e.g. vertices of a chart that touches the tile
// border) reads the tile it borders when its own tile has no image; a uv in a tile the
// field has no image for reads the empty texel (0, 0, 0). The tiles are one plain vector in
// ascending tile number; a single-tile field (the common case, and every KHR-loaded field) has
// exactly one, numbered 1001. Address them through the tile_*() accessors.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "field/tangent_codec.h"
#include "field/udim.h"
#include "util/image.h"
#include "util/math.h"
#include "util/texture.h"

namespace microsculpt {

/// Where a mesh's field lives (DESIGN §3).
enum class FieldKind { Vertex, Texture };
const char *to_string(FieldKind k);

/// One tile of a texture field (see TextureField): width × height texels, row-major.
struct TextureFieldTile {
    int udim = 1001;                      ///< its UDIM number (1001 for a single-tile field)
    std::vector<Vec3f> texels;            ///< (cos 2θ, sin 2θ, strength)
    std::vector<Vec3f> loaded;            ///< the texels as loaded
    std::shared_ptr<const Image> source;  ///< RGB of the KHR texture it came from, or null
};

/// The key, in the `extras` of a KHR anisotropyTexture textureInfo, of the list of a UDIM
/// field's tiles: [{"udim": 1001, "index": <texture>}, ...] (docs/conventions.md).
constexpr const char *kUdimExtrasKey = "microsculpt_udim";

struct TextureField {
    int width = 0, height = 0;            ///< of every tile
    bool udim = false;                    ///< tiles addressed by UDIM number (see above)
    std::vector<TextureFieldTile> tiles;  ///< ascending tile number; empty: no texture field
    /// The texcoord set and KHR_texture_transform the field is addressed through (index
    /// unused).
    TextureRef mapping;
    WrapMode wrap_s = WrapMode::Repeat, wrap_t = WrapMode::Repeat;
    bool nearest = false;

    bool empty() const { return tiles.empty(); }
    /// Texels of one tile (width × height).
    size_t texel_count() const { return tiles.empty() ? 0 : tiles.front().texels.size(); }
    size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }

    int tile_count() const { return int(tiles.size()); }
    /// Tile k's UDIM number (1001 for a single-tile field).
    int tile_udim(int k) const { return tiles[size_t(k)].udim; }
    std::vector<Vec3f> &tile_texels(int k) { return tiles[size_t(k)].texels; }
    const std::vector<Vec3f> &tile_texels(int k) const { return tiles[size_t(k)].texels; }
    std::vector<Vec3f> &tile_loaded(int k) { return tiles[size_t(k)].loaded; }
    const std::vector<Vec3f> &tile_loaded(int k) const { return tiles[size_t(k)].loaded; }
    const std::shared_ptr<const Image> &tile_source(int k) const { return tiles[size_t(k)].source; }
    /// Index of the tile numbered `udim_number`, or −1 (a single-tile field has only 1001).
    int find_tile(int udim_number) const;
    /// Appends a tile of width × height texels (loaded = texels). A field's first tile may
    /// have any number (a single-tile field's is 1001); later ones need `udim` and must
    /// ascend.
    void add_tile(int udim_number, std::vector<Vec3f> tile_texels_,
                  std::shared_ptr<const Image> tile_source_ = nullptr);
    /// "1001,1002,1011".
    std::string tile_list() const;

    /// The field at a hit with mesh uvs (uv0, uv1): unit texture-space stretch direction
    /// (before anisotropyRotation) and the strength multiplier.
    void sample(const Vec2f &uv0, const Vec2f &uv1, Vec2f *direction, Float *strength) const;
    /// The field of tile k at its tile-local uv (a single-tile field: the field's uv).
    void sample_tile(int k, const Vec2f &local_uv, Vec2f *direction, Float *strength) const;
    /// The uv in the field's own space (texcoord set and transform applied).
    Vec2f field_uv(const Vec2f &uv0, const Vec2f &uv1) const {
        return mapping.transform(mapping.texcoord == 1 ? uv1 : uv0);
    }
};

/// The field of a KHR anisotropy texture, value for value at its own size (its sampler
/// and the material's texcoord / transform kept). `tex.image` must be non-empty.
TextureField texture_field_from_khr(const Texture &tex, const TextureRef &ref);

/// `f` resampled to w × h, tile by tile: each new texel the doubled-angle box filter of the old
/// texels whose centres fall in it when shrinking, the bilinear lookup at its centre when
/// enlarging (UDIM tiles clamp at their borders); the result's loaded texels are its texels.
TextureField resample_texture_field(const TextureField &f, int w, int h);

/// The KHR texture of tile `tile` of a field: RGB = (d × 0.5 + 0.5, strength), texel for texel.
/// Texels equal to their loaded value are written as their `source` value (when there is one), bit
/// for bit; the others take the sign that agrees with the source texel, else with their left or
/// upper neighbour, so bilinear filtering in other viewers does not cancel.
Image texture_field_to_khr_image(const TextureField &field, int tile = 0);

}  // namespace microsculpt
