// core/util/src/texture.cpp — texture lookups with glTF sampler semantics and the
// KHR_texture_transform uv mapping. A lookup first reduces the coordinate to one period
// of its wrap mode in floating point (so huge or negative uvs cannot overflow integer
// texel indices), then finds the texel or the 2×2 texel block around it and wraps each
// integer index on its own, the way a GPU sampler does: REPEAT is index mod size,
// CLAMP_TO_EDGE clamps the index, MIRRORED_REPEAT reflects it with period 2·size (texel
// −1 is texel 0).
#include "util/texture.h"

#include <cmath>

#include "util/error.h"

namespace microsculpt {

namespace {

/// Reduces a texture coordinate to one period of the wrap mode; non-finite values map to
/// 0. Clamping keeps a margin of one period on each side: beyond it every lookup is the
/// edge.
Float reduce_coordinate(Float u, WrapMode mode) {
    if (!std::isfinite(u)) return 0.f;
    switch (mode) {
    case WrapMode::Repeat: return u - std::floor(u);
    case WrapMode::MirroredRepeat: return u - 2.f * std::floor(0.5f * u);
    case WrapMode::ClampToEdge: break;
    }
    return std::clamp(u, Float(-1), Float(2));
}

/// Maps an integer texel index (possibly outside [0, n)) into the image.
int wrap_index(int i, int n, WrapMode mode) {
    switch (mode) {
    case WrapMode::Repeat: {
        int m = i % n;
        return m < 0 ? m + n : m;
    }
    case WrapMode::MirroredRepeat: {
        int period = 2 * n;
        int m = i % period;
        if (m < 0) m += period;
        return m < n ? m : period - 1 - m;
    }
    case WrapMode::ClampToEdge: break;
    }
    return std::clamp(i, 0, n - 1);
}

/// RGBA of one texel: grey replicated to RGB, missing alpha = 1.
Vec4f texel(const Image &img, int x, int y) {
    switch (img.channels()) {
    case 1: {
        Float v = img.at(x, y, 0);
        return Vec4f(v, v, v, 1.f);
    }
    case 2: {
        Float v = img.at(x, y, 0);
        return Vec4f(v, v, v, img.at(x, y, 1));
    }
    case 3: return Vec4f(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2), 1.f);
    default: return Vec4f(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2), img.at(x, y, 3));
    }
}

}  // namespace

TexelLookup texel_lookup(Vec2f uv, int w, int h, WrapMode wrap_s, WrapMode wrap_t, bool nearest) {
    Float u = reduce_coordinate(uv.x, wrap_s);
    Float v = reduce_coordinate(uv.y, wrap_t);
    TexelLookup l;
    if (nearest) {
        // The texel that contains (u, v).
        l.x0 = l.x1 = wrap_index(int(std::floor(u * Float(w))), w, wrap_s);
        l.y0 = l.y1 = wrap_index(int(std::floor(v * Float(h))), h, wrap_t);
        l.fx = l.fy = 0.f;
        return l;
    }
    // Bilinear between texel centres: texel (x, y) has its centre at continuous
    // coordinate (x + 0.5, y + 0.5), so shift by half a texel before splitting.
    Float s = u * Float(w) - 0.5f, t = v * Float(h) - 0.5f;
    Float s0 = std::floor(s), t0 = std::floor(t);
    l.fx = s - s0;
    l.fy = t - t0;
    int x0 = int(s0), y0 = int(t0);
    l.x0 = wrap_index(x0, w, wrap_s);
    l.x1 = wrap_index(x0 + 1, w, wrap_s);
    l.y0 = wrap_index(y0, h, wrap_t);
    l.y1 = wrap_index(y0 + 1, h, wrap_t);
    return l;
}

Vec4f Texture::sample(Vec2f uv) const {
    MICROSCULPT_CHECK(image && !image->empty());
    const Image &img = *image;
    TexelLookup l = texel_lookup(uv, img.width(), img.height(), wrap_s, wrap_t, nearest);
    if (nearest) return texel(img, l.x0, l.y0);
    // (1 − f)·a + f·b returns a or b exactly at f = 0 or 1.
    Vec4f top = (1.f - l.fx) * texel(img, l.x0, l.y0) + l.fx * texel(img, l.x1, l.y0);
    Vec4f bottom = (1.f - l.fx) * texel(img, l.x0, l.y1) + l.fx * texel(img, l.x1, l.y1);
    return (1.f - l.fy) * top + l.fy * bottom;
}

/// KHR_texture_transform: uv' = T(offset) · R(rotation) · S(scale) · uv, i.e. scale
/// first, then rotate, then offset. The rotation is
///     u' =  cos(r)·u + sin(r)·v
///     v' = −sin(r)·u + cos(r)·v
/// which turns the uvs counter-clockwise as drawn in glTF's u-right, v-down uv space (the
/// image appears turned clockwise). That is the convention of the extension's prose and
/// its examples (offset [0, 1], rotation π/2, scale 0.5 selects the lower-left quadrant),
/// and of Babylon.js, three.js, Blender and the TextureTransformTest sample; the GLSL
/// listing in the extension's README has the transposed matrix (KhronosGroup/glTF issue
/// #1563).
Vec2f TextureRef::transform(Vec2f uv) const {
    if (!has_transform()) return uv;
    Vec2f s = uv * scale;
    Float c = std::cos(rotation), sn = std::sin(rotation);
    return Vec2f(c * s.x + sn * s.y, -sn * s.x + c * s.y) + offset;
}

}  // namespace microsculpt
