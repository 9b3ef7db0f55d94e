// util/texture.h — glTF textures: an image plus sampler state.
//
// Texture coordinates follow glTF: (0,0) is the top-left of the image, u to the right,
// v down, so texel (x, y) has centre ((x + 0.5)/W, (y + 0.5)/H). Lookups are bilinear
// between texel centres (or nearest, from the glTF sampler's magFilter), with REPEAT,
// CLAMP_TO_EDGE or MIRRORED_REPEAT per axis. Mip-mapping is not done (the path tracer
// antialiases by supersampling).
// The image is shared (several glTF textures may use one image) and stored linear: the
// scene loader decodes sRGB images (baseColor, emissive) once when it builds them.
#pragma once

#include <memory>

#include "util/image.h"
#include "util/math.h"

namespace microsculpt {

enum class WrapMode { Repeat, ClampToEdge, MirroredRepeat };

struct Texture {
    std::shared_ptr<const Image> image;
    WrapMode wrap_s = WrapMode::Repeat;
    WrapMode wrap_t = WrapMode::Repeat;
    bool nearest = false;

    /// RGBA at uv (missing channels: G = B = R for grey images, A = 1).
    Vec4f sample(Vec2f uv) const;
};

/// The texels a glTF sampler reads at uv from a w × h image: the 2×2 block (x0, y0),
/// (x1, y1) with bilinear weights (fx, fy) toward x1 / y1, or — `nearest` — the one texel
/// containing uv (x0 = x1, y0 = y1, fx = fy = 0). Indices are wrapped per axis.
struct TexelLookup {
    int x0, y0, x1, y1;
    Float fx, fy;
};
TexelLookup texel_lookup(Vec2f uv, int w, int h, WrapMode wrap_s, WrapMode wrap_t, bool nearest);

/// A material's reference to a texture: index into Scene::textures (−1: none), the
/// TEXCOORD set it reads, and the KHR_texture_transform, if any (offset, rotation, scale).
struct TextureRef {
    int index = -1;
    int texcoord = 0;
    Vec2f offset{0, 0};
    Float rotation = 0;
    Vec2f scale{1, 1};
    bool valid() const { return index >= 0; }
    /// True when it has a KHR_texture_transform (offset, rotation or scale not neutral).
    bool has_transform() const {
        return offset != Vec2f(0.f) || rotation != 0 || scale != Vec2f(1.f);
    }
    /// The uv after KHR_texture_transform.
    Vec2f transform(Vec2f uv) const;
};

}  // namespace microsculpt
