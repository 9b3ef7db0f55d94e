// core/texture_field.h — a mesh's direction field stored in UV space (DESIGN §3, "Where the
// field lives").
//
// A TextureField holds what a KHR_materials_anisotropy texture holds, at full precision:
// per texel the doubled angle (cos 2θ, sin 2θ) of the texture-space STRETCH direction
// d = (cos θ, sin θ) in the mesh's tangent frame (T, B) — before the material's
// anisotropyRotation, exactly like the texture's RG — and the strength multiplier (the
// texture's B channel). Texel (x, y) is row-major, y = 0 the top row (glTF's v runs down),
// its centre at uv ((x + 0.5)/W, (y + 0.5)/H).
// Lookups read it the way the renderer reads a KHR texture (core/texture.h): the uv of the
// field's texcoord set through its KHR_texture_transform, the sampler's wrap modes and
// filter; a bilinear blend is taken in doubled-angle space, so the result does not depend
// on the signs the texels would have in an RG texture, and the direction is its half
// angle. A doubled angle of zero (a KHR texel whose RG is the zero direction, or a blend
// that cancels) has no direction and decodes to the KHR default (1, 0), as
// core/tangent_frame.h decodes a zero RG everywhere.
// `loaded` keeps the texels as loaded (the erase tool restores them bit for bit) and
// `source` the RGB texels of the KHR image the field was made from, so an export writes an
// untouched texel back with the very value it was read with.
#pragma once

#include <memory>
#include <vector>

#include "core/image.h"
#include "core/math.h"
#include "core/texture.h"

namespace microsculpt {

/// Where a mesh's field lives (DESIGN §3).
enum class FieldKind { Vertex, Texture };
const char *to_string(FieldKind k);

struct TextureField {
    int width = 0, height = 0;
    std::vector<Vec3f> texels;  ///< (cos 2θ, sin 2θ, strength), row-major
    std::vector<Vec3f> loaded;  ///< the texels as loaded
    std::shared_ptr<const Image> source;  ///< RGB of the KHR texture it came from, or null
    /// The texcoord set and KHR_texture_transform the field is addressed through (index
    /// unused).
    TextureRef mapping;
    WrapMode wrap_s = WrapMode::Repeat, wrap_t = WrapMode::Repeat;
    bool nearest = false;

    bool empty() const { return texels.empty(); }
    size_t texel_count() const { return texels.size(); }
    size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }

    /// The field at a hit with mesh uvs (uv0, uv1): unit texture-space stretch direction
    /// (before anisotropyRotation) and the strength multiplier.
    void sample(const Vec2f &uv0, const Vec2f &uv1, Vec2f *direction, Float *strength) const;
    /// The uv in the field's own space (texcoord set and transform applied).
    Vec2f field_uv(const Vec2f &uv0, const Vec2f &uv1) const {
        return mapping.transform(mapping.texcoord == 1 ? uv1 : uv0);
    }
};

/// A KHR texel's RGB as a field texel: (doubled angle of the unit RG direction, B); the
/// zero direction gives (0, 0, B).
Vec3f khr_texel_to_field(const Vec3f &rgb);
/// The unit direction of a field texel (the KHR default (1, 0) when it has none), with its
/// sign chosen to agree with `sign_ref` (any 2D vector; zero: θ ∈ (−π/2, π/2]).
Vec2f field_texel_direction(const Vec3f &texel, const Vec2f &sign_ref = Vec2f(0.f));

/// The field of a KHR anisotropy texture, value for value at its own size (its sampler
/// and the material's texcoord / transform kept). `tex.image` must be non-empty.
TextureField texture_field_from_khr(const Texture &tex, const TextureRef &ref);

/// The KHR texture of a field: RGB = (d × 0.5 + 0.5, strength), texel for texel. Texels
/// equal to their loaded value are written as their `source` value (when there is one),
/// bit for bit; the others take the sign that agrees with the source texel, else with
/// their left or upper neighbour, so bilinear filtering in other viewers does not cancel.
Image texture_field_to_khr_image(const TextureField &field);

}  // namespace microsculpt
