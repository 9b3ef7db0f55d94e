// core/texture_field.cpp — texture-space direction fields (texture_field.h): doubled-angle
// lookups with glTF sampler semantics, the conversion from and to KHR anisotropy texels.
#include "core/texture_field.h"

#include <cstring>

#include "core/error.h"
#include "core/tangent_frame.h"

namespace microsculpt {

const char *to_string(FieldKind k) {
    return k == FieldKind::Texture ? "texture" : "vertex";
}

void TextureField::sample(const Vec2f &uv0, const Vec2f &uv1, Vec2f *direction,
                          Float *strength) const {
    MICROSCULPT_CHECK(!texels.empty());
    TexelLookup l = texel_lookup(field_uv(uv0, uv1), width, height, wrap_s, wrap_t, nearest);
    const Vec3f &a = texels[index(l.x0, l.y0)], &b = texels[index(l.x1, l.y0)];
    const Vec3f &c = texels[index(l.x0, l.y1)], &d = texels[index(l.x1, l.y1)];
    Vec3f top = (1.f - l.fx) * a + l.fx * b;
    Vec3f bottom = (1.f - l.fx) * c + l.fx * d;
    Vec3f v = (1.f - l.fy) * top + l.fy * bottom;
    if (!half_angle(Vec2f(v.x, v.y), direction)) *direction = Vec2f(1.f, 0.f);
    *strength = v.z;
}

Vec3f khr_texel_to_field(const Vec3f &rgb) {
    Vec2f v(2.f * rgb.x - 1.f, 2.f * rgb.y - 1.f);
    if (!(glm::dot(v, v) > 1e-12f)) return Vec3f(0.f, 0.f, rgb.z);
    return Vec3f(doubled_angle(decode_khr_direction(Vec2f(rgb.x, rgb.y))), rgb.z);
}

Vec2f field_texel_direction(const Vec3f &texel, const Vec2f &sign_ref) {
    Vec2f d;
    if (!half_angle(Vec2f(texel.x, texel.y), &d)) d = Vec2f(1.f, 0.f);
    return glm::dot(d, sign_ref) < 0 ? -d : d;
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
    f.texels.resize(size_t(f.width) * size_t(f.height));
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
            f.texels[f.index(x, y)] = khr_texel_to_field(Vec3f(t));
        }
    f.loaded = f.texels;
    f.source = std::move(rgb);
    return f;
}

Image texture_field_to_khr_image(const TextureField &field) {
    Image img(field.width, field.height, 3);
    const bool have_source = field.source && field.source->width() == field.width &&
                             field.source->height() == field.height &&
                             field.loaded.size() == field.texels.size();
    for (int y = 0; y < field.height; ++y)
        for (int x = 0; x < field.width; ++x) {
            size_t i = field.index(x, y);
            const Vec3f &t = field.texels[i];
            if (have_source && std::memcmp(&t, &field.loaded[i], sizeof(Vec3f)) == 0) {
                img.set_rgb(x, y, field.source->rgb(x, y));
                continue;
            }
            // Sign: the source texel's direction, else the left, else the upper neighbour.
            Vec2f ref(0.f);
            if (have_source) {
                Vec3f s = field.source->rgb(x, y);
                ref = Vec2f(2.f * s.x - 1.f, 2.f * s.y - 1.f);
            }
            if (!(glm::dot(ref, ref) > 1e-12f) && x > 0) {
                Vec3f s = img.rgb(x - 1, y);
                ref = Vec2f(2.f * s.x - 1.f, 2.f * s.y - 1.f);
            }
            if (!(glm::dot(ref, ref) > 1e-12f) && y > 0) {
                Vec3f s = img.rgb(x, y - 1);
                ref = Vec2f(2.f * s.x - 1.f, 2.f * s.y - 1.f);
            }
            Vec2f d = field_texel_direction(t, ref);
            img.set_rgb(x, y, Vec3f(d.x * 0.5f + 0.5f, d.y * 0.5f + 0.5f,
                                    std::clamp(t.z, 0.f, 1.f)));
        }
    return img;
}

}  // namespace microsculpt
