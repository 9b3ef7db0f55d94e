// core/field/src/texture_field.cpp — texture-space direction fields (texture_field.h):
// doubled-angle lookups with glTF sampler semantics, the conversion from and to KHR anisotropy
// texels.
#include "field/texture_field.h"

#include <cmath>
#include <cstring>

#include "util/error.h"

namespace microsculpt {

const char *to_string(FieldKind k) { return k == FieldKind::Texture ? "texture" : "vertex"; }

int TextureField::find_tile(int udim_number) const {
    if (!udim) return !empty() && udim_number == kUdimFirst ? 0 : -1;
    for (size_t k = 0; k < tiles.size(); ++k)
        if (tiles[k].udim == udim_number) return int(k);
    return -1;
}

void TextureField::add_tile(int udim_number, std::vector<Vec3f> tile_texels_,
                            std::shared_ptr<const Image> tile_source_) {
    MICROSCULPT_CHECK(tile_texels_.size() == size_t(width) * size_t(height));
    MICROSCULPT_CHECK(empty() || (udim && udim_number > tile_udim(tile_count() - 1)));
    TextureFieldTile t;
    t.udim = udim_number;
    t.loaded = tile_texels_;
    t.texels = std::move(tile_texels_);
    t.source = std::move(tile_source_);
    tiles.push_back(std::move(t));
}

std::string TextureField::tile_list() const {
    std::string s;
    for (int k = 0; k < tile_count(); ++k) s += (k ? "," : "") + std::to_string(tile_udim(k));
    return s;
}

namespace {

Vec3f bilinear(const TextureField &f, const std::vector<Vec3f> &t, const TexelLookup &l) {
    const Vec3f &a = t[f.index(l.x0, l.y0)], &b = t[f.index(l.x1, l.y0)];
    const Vec3f &c = t[f.index(l.x0, l.y1)], &d = t[f.index(l.x1, l.y1)];
    Vec3f top = (1.f - l.fx) * a + l.fx * b;
    Vec3f bottom = (1.f - l.fx) * c + l.fx * d;
    return (1.f - l.fy) * top + l.fy * bottom;
}

void texel_to_sample(const Vec3f &v, Vec2f *direction, Float *strength) {
    if (!half_angle(Vec2f(v.x, v.y), direction)) *direction = Vec2f(1.f, 0.f);
    *strength = v.z;
}

}  // namespace

void TextureField::sample(const Vec2f &uv0, const Vec2f &uv1, Vec2f *direction,
                          Float *strength) const {
    MICROSCULPT_CHECK(!empty());
    const Vec2f uv = field_uv(uv0, uv1);
    if (!udim) {
        TexelLookup l = texel_lookup(uv, width, height, wrap_s, wrap_t, nearest);
        texel_to_sample(bilinear(*this, tiles.front().texels, l), direction, strength);
        return;
    }
    // The tile of the uv; a uv exactly on a tile's right or top edge (u or 1 − v an
    // integer: vertices of charts that touch the tile border) reads the tile it borders
    // when its own tile has no image.
    const double fu = std::floor(double(uv.x)), fv = std::floor(1.0 - double(uv.y));
    const bool on_u = fu == double(uv.x), on_v = fv == 1.0 - double(uv.y);
    for (int c = 0; c < 4; ++c) {
        if (((c & 1) && !on_u) || ((c & 2) && !on_v)) continue;
        const int udim_number = udim_tile(fu - (c & 1), fv - ((c >> 1) & 1));
        if (udim_number == 0) continue;
        const int k = find_tile(udim_number);
        if (k < 0) continue;
        sample_tile(k, uv - udim_origin(udim_number), direction, strength);
        return;
    }
    texel_to_sample(Vec3f(0.f), direction, strength);
}

void TextureField::sample_tile(int k, const Vec2f &local_uv, Vec2f *direction,
                               Float *strength) const {
    MICROSCULPT_CHECK(k >= 0 && k < tile_count());
    TexelLookup l = udim ? texel_lookup(local_uv, width, height, WrapMode::ClampToEdge,
                                        WrapMode::ClampToEdge, nearest)
                         : texel_lookup(local_uv, width, height, wrap_s, wrap_t, nearest);
    texel_to_sample(bilinear(*this, tile_texels(k), l), direction, strength);
}

TextureField texture_field_from_khr(const Texture &tex, const TextureRef &ref) {
    MICROSCULPT_CHECK(tex.image && !tex.image->empty());
    const Image &img = *tex.image;
    TextureField f;
    f.width = img.width();
    f.height = img.height();
    f.mapping = ref;
    f.wrap_s = tex.wrap_s;
    f.wrap_t = tex.wrap_t;
    f.nearest = tex.nearest;
    auto rgb = std::make_shared<Image>(f.width, f.height, 3);
    std::vector<Vec3f> texels(size_t(f.width) * size_t(f.height));
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            // Texture::sample's channel rules at the texel centre, without filtering.
            Vec4f t;
            int c = img.channels();
            if (c >= 3)
                t = Vec4f(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2), 1.f);
            else
                t = Vec4f(img.at(x, y, 0), img.at(x, y, 0), img.at(x, y, 0), 1.f);
            rgb->set_rgb(x, y, Vec3f(t));
            texels[f.index(x, y)] = khr_texel_to_field(Vec3f(t));
        }
    f.add_tile(kUdimFirst, std::move(texels), std::move(rgb));
    return f;
}

Image texture_field_to_khr_image(const TextureField &field, int tile) {
    MICROSCULPT_CHECK(tile >= 0 && tile < field.tile_count());
    Image img(field.width, field.height, 3);
    const std::vector<Vec3f> &texels = field.tile_texels(tile), &loaded = field.tile_loaded(tile);
    const std::shared_ptr<const Image> &source = field.tile_source(tile);
    const bool have_source = source && source->width() == field.width &&
                             source->height() == field.height && loaded.size() == texels.size();
    for (int y = 0; y < field.height; ++y)
        for (int x = 0; x < field.width; ++x) {
            size_t i = field.index(x, y);
            const Vec3f &t = texels[i];
            if (have_source && std::memcmp(&t, &loaded[i], sizeof(Vec3f)) == 0) {
                img.set_rgb(x, y, source->rgb(x, y));
                continue;
            }
            // Sign: the source texel's direction, else the left, else the upper neighbour.
            Vec2f ref(0.f);
            if (have_source) ref = khr_rg_vector(Vec2f(source->rgb(x, y)));
            if (!khr_vector_has_direction(ref) && x > 0)
                ref = khr_rg_vector(Vec2f(img.rgb(x - 1, y)));
            if (!khr_vector_has_direction(ref) && y > 0)
                ref = khr_rg_vector(Vec2f(img.rgb(x, y - 1)));
            img.set_rgb(x, y, encode_khr(field_texel_direction(t, ref), t.z));
        }
    return img;
}

namespace {

/// One tile's texels resampled from f's size to w × h.
std::vector<Vec3f> resample_tile(const TextureField &f, const std::vector<Vec3f> &src, int w,
                                 int h) {
    std::vector<Vec3f> out(size_t(w) * size_t(h));
    const WrapMode ws = f.udim ? WrapMode::ClampToEdge : f.wrap_s;
    const WrapMode wt = f.udim ? WrapMode::ClampToEdge : f.wrap_t;
    const double sx = double(f.width) / w, sy = double(f.height) / h;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Vec3f v(0.f);
            if (sx > 1 || sy > 1) {
                // Box filter over the old texels whose centres fall in this texel.
                int x0 = int(std::floor(x * sx)),
                    x1 = std::max(x0 + 1, int(std::floor((x + 1) * sx)));
                int y0 = int(std::floor(y * sy)),
                    y1 = std::max(y0 + 1, int(std::floor((y + 1) * sy)));
                x1 = std::min(x1, f.width);
                y1 = std::min(y1, f.height);
                for (int j = y0; j < y1; ++j)
                    for (int i = x0; i < x1; ++i) v += src[f.index(i, j)];
                v /= Float((x1 - x0) * (y1 - y0));
            } else {
                Vec2f uv((x + 0.5f) / Float(w), (y + 0.5f) / Float(h));
                TexelLookup l = texel_lookup(uv, f.width, f.height, ws, wt, f.nearest);
                Vec3f top =
                    (1.f - l.fx) * src[f.index(l.x0, l.y0)] + l.fx * src[f.index(l.x1, l.y0)];
                Vec3f bottom =
                    (1.f - l.fx) * src[f.index(l.x0, l.y1)] + l.fx * src[f.index(l.x1, l.y1)];
                v = (1.f - l.fy) * top + l.fy * bottom;
            }
            Vec2f d;
            Vec2f dv(v.x, v.y);
            out[size_t(y) * size_t(w) + size_t(x)] =
                half_angle(dv, &d) ? Vec3f(doubled_angle(d), v.z) : Vec3f(0.f, 0.f, v.z);
        }
    return out;
}

}  // namespace

TextureField resample_texture_field(const TextureField &f, int w, int h) {
    MICROSCULPT_CHECK(!f.empty() && w > 0 && h > 0);
    TextureField out;
    out.width = w;
    out.height = h;
    out.mapping = f.mapping;
    out.wrap_s = f.wrap_s;
    out.wrap_t = f.wrap_t;
    out.nearest = f.nearest;
    out.udim = f.udim;
    for (int k = 0; k < f.tile_count(); ++k)
        out.add_tile(f.tile_udim(k), resample_tile(f, f.tile_texels(k), w, h));
    return out;
}

}  // namespace microsculpt
