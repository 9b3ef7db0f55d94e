// tests/core/test_bake_texture_field.cpp — baking a mesh whose field is a texture field
// (edit/tangent_map.h): at its own size and encoding the bake copies every texel — inside and
// outside the UV islands — and pads only texels that hold no value outside every island; UDIM
// tiles are each copied; so is the texture a glTF export (`sculpt -o`) writes, once reloaded;
// another size, encoding or rotation still resamples the field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <tuple>
#include <vector>

#include "edit/tangent_map.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/procedural.h"
#include "stats/test_support.h"

using namespace microsculpt;

namespace {

constexpr int kSize = 16;

/// A distinct KHR texel for texel i of a tile (`salt` varies it between tiles): a unit
/// direction at an angle that walks the circle, strength in (0, 1].
Vec3f distinct_rgb(size_t i, int salt = 0) {
    const Float a = Float(i * 37 + size_t(salt) * 11) * 0.0123f;
    return encode_khr(Vec2f(std::cos(a), std::sin(a)),
                      Float((i * 7 + size_t(salt)) % 251 + 4) / 255.f);
}

/// The KHR texel that holds no value (no direction, no strength).
const Vec3f kNoValue(0.5f, 0.5f, 0.f);

/// The texels of a tile that hold no value: a 3×3 block in the top-left corner (outside the
/// island) and texel (8, 8) inside the island.
bool no_value_at(int x, int y) { return (x < 3 && y < 3) || (x == 8 && y == 8); }

/// A 2×2-quad plane whose uvs are the island [0.25, 0.75]² of tile `udim` (its texels 4..11
/// in both directions), material 0 with anisotropyRotation `rotation`.
Scene island_scene(Float rotation, const std::vector<int> &udims = {kUdimFirst}) {
    Scene s;
    Mesh merged;
    for (int udim : udims) {
        Mesh m = make_plane(2.f, 2);
        const Vec2f origin = udim_origin(udim);
        for (Vec2f &uv : m.uv0) uv = origin + Vec2f(0.25f) + 0.5f * uv;
        const uint32_t base = uint32_t(merged.positions.size());
        auto append = [](auto &to, const auto &from) {
            to.insert(to.end(), from.begin(), from.end());
        };
        append(merged.positions, m.positions);
        append(merged.normals, m.normals);
        append(merged.uv0, m.uv0);
        append(merged.tangents, m.tangents);
        append(merged.direction, m.direction);
        append(merged.strength, m.strength);
        for (uint32_t i : m.indices) merged.indices.push_back(base + i);
    }
    merged.name = "island";
    merged.material = 0;
    s.meshes.push_back(std::move(merged));
    Material mat;
    mat.has_anisotropy = true;
    mat.anisotropy_rotation = rotation;
    s.materials.push_back(mat);
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    return s;
}

/// The KHR source image of one tile: distinct texels, no value where no_value_at says.
std::shared_ptr<Image> source_image(int salt) {
    auto img = std::make_shared<Image>(kSize, kSize, 3);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x)
            img->set_rgb(
                x, y,
                no_value_at(x, y) ? kNoValue : distinct_rgb(size_t(y) * kSize + size_t(x), salt));
    return img;
}

/// Gives mesh 0 the texture field of a KHR texture (as a loaded asset has it): one tile, or
/// one per UDIM number of `udims`.
void load_field(Scene *s, const std::vector<int> &udims = {kUdimFirst}) {
    Texture tex;
    tex.image = source_image(0);
    TextureRef ref;
    ref.index = 0;
    TextureField f = texture_field_from_khr(tex, ref);
    if (udims.size() > 1) {
        TextureField u;
        u.width = u.height = kSize;
        u.udim = true;
        u.wrap_s = u.wrap_t = WrapMode::ClampToEdge;
        for (size_t k = 0; k < udims.size(); ++k) {
            std::shared_ptr<Image> img = source_image(int(k));
            std::vector<Vec3f> texels(size_t(kSize) * kSize);
            for (int y = 0; y < kSize; ++y)
                for (int x = 0; x < kSize; ++x)
                    texels[u.index(x, y)] = khr_texel_to_field(img->rgb(x, y));
            u.add_tile(udims[k], std::move(texels), img);
        }
        f = std::move(u);
    }
    s->meshes[0].texture_field = std::move(f);
    s->meshes[0].field_source = FieldSource::KhrAnisotropy;
}

BakeOptions own_size_khr(int padding) {
    BakeOptions o;
    o.size = kSize;
    o.encoding = TangentEncoding::Khr;
    o.padding = padding;
    o.relative_to_material_rotation = true;
    return o;
}

/// Chebyshev distance of (x, y) to the nearest texel with a value outside the corner block.
int ring_of_corner(int x, int y) { return 3 - std::max(x, y); }

/// Checks one baked tile against its field tile k: every texel with a value (and the island's
/// no-value texel) bit for bit the source, the corner block padded ring by ring up to
/// `padding` and neutral beyond. Returns the number of texels that matched.
size_t check_tile(const BakedTile &t, const TextureField &f, int k, int padding) {
    const Image &src = *f.tile_source(k);
    size_t matched = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t i = f.index(x, y);
            const Vec3f got = t.image.rgb(x, y);
            if (!(x < 3 && y < 3)) {
                const Vec3f want = src.rgb(x, y);
                EXPECT_EQ(std::memcmp(&got, &want, sizeof(Vec3f)), 0)
                    << "tile " << t.udim << " texel (" << x << ", " << y << "): (" << got.x << ", "
                    << got.y << ", " << got.z << ") instead of (" << want.x << ", " << want.y
                    << ", " << want.z << ")";
                EXPECT_EQ(t.mask[i], kTexelCovered) << "texel (" << x << ", " << y << ")";
                matched += std::memcmp(&got, &want, sizeof(Vec3f)) == 0;
                continue;
            }
            const int ring = ring_of_corner(x, y);
            if (ring <= padding) {
                EXPECT_EQ(int(t.mask[i]), int(kTexelCovered) + ring)
                    << "texel (" << x << ", " << y << ")";
                EXPECT_GT(got.z, 0.f) << "a padded texel takes its neighbours' strength";
            } else {
                EXPECT_EQ(t.mask[i], kTexelEmpty) << "texel (" << x << ", " << y << ")";
                EXPECT_EQ(got, kNoValue) << "texel (" << x << ", " << y << ")";
            }
        }
    return matched;
}

}  // namespace

TEST(TangentMapTextureField, OwnSizeAndEncodingCopiesEveryTexel) {
    Scene s = island_scene(0.3f);
    load_field(&s);
    const BakeOptions o = own_size_khr(2);
    ASSERT_TRUE(bake_copies_texels(s, 0, o));
    const BakeResult r = bake_tangent_map(s, 0, o);
    ASSERT_EQ(r.tiles.size(), 1u);
    const size_t valued = size_t(kSize) * kSize - 9;
    EXPECT_EQ(check_tile(r.tiles[0], s.meshes[0].texture_field, 0, 2), valued)
        << "every texel with a value (and the island's own no-value texel) comes back as it is";
    EXPECT_EQ(r.covered_texels, valued);
    EXPECT_EQ(r.padded_texels, 8u);

    // The material's rotation is zero and the texture meant for rotation 0: a copy as well.
    Scene z = island_scene(0.f);
    load_field(&z);
    BakeOptions oz = own_size_khr(0);
    oz.relative_to_material_rotation = false;
    ASSERT_TRUE(bake_copies_texels(z, 0, oz));
    EXPECT_EQ(check_tile(bake_tangent_map(z, 0, oz).tiles[0], z.meshes[0].texture_field, 0, 0),
              valued);
}

TEST(TangentMapTextureField, EditedTexelsAreReencodedTheOthersCopied) {
    Scene s = island_scene(0.f);
    load_field(&s);
    TextureField &f = s.meshes[0].texture_field;
    // An edit of two texels, one inside the island and one outside it.
    const Vec2f d = glm::normalize(Vec2f(0.6f, -0.8f));
    f.tile_texels(0)[f.index(6, 7)] = Vec3f(doubled_angle(d), 0.75f);
    f.tile_texels(0)[f.index(14, 1)] = Vec3f(doubled_angle(d), 0.25f);
    s.meshes[0].field_edited = true;
    const BakeResult r = bake_tangent_map(s, 0, own_size_khr(2));
    const Image want = texture_field_to_khr_image(f);
    size_t same = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            if (x < 3 && y < 3) continue;
            const Vec3f a = r.tiles[0].image.rgb(x, y), b = want.rgb(x, y);
            same += std::memcmp(&a, &b, sizeof(Vec3f)) == 0;
        }
    EXPECT_EQ(same, size_t(kSize) * kSize - 9) << "the texels the export writes, all of them";
    for (const auto &[x, y, strength] : {std::tuple{6, 7, 0.75f}, std::tuple{14, 1, 0.25f}}) {
        Vec2f got;
        Float st;
        ASSERT_TRUE(decode_khr(r.tiles[0].image.rgb(x, y), &got, &st));
        EXPECT_NEAR(std::abs(glm::dot(got, d)), 1.f, 1e-6f) << "(" << x << ", " << y << ")";
        EXPECT_FLOAT_EQ(st, strength);
    }
}

TEST(TangentMapTextureField, UdimTilesAreEachCopied) {
    const std::vector<int> udims = {1001, 1002, 1011};
    Scene s = island_scene(0.f, udims);
    load_field(&s, udims);
    BakeOptions o = own_size_khr(1);
    o.udim = true;
    ASSERT_TRUE(bake_copies_texels(s, 0, o));
    const BakeResult r = bake_tangent_map(s, 0, o);
    ASSERT_EQ(r.tiles.size(), udims.size());
    for (size_t k = 0; k < udims.size(); ++k) {
        EXPECT_EQ(r.tiles[k].udim, udims[k]);
        EXPECT_EQ(check_tile(r.tiles[k], s.meshes[0].texture_field, int(k), 1),
                  size_t(kSize) * kSize - 9);
    }
}

TEST(TangentMapTextureField, AnotherSizeEncodingOrRotationResamples) {
    Scene s = island_scene(0.3f);
    load_field(&s);
    const TextureField &f = s.meshes[0].texture_field;
    BakeOptions o = own_size_khr(0);
    o.size = 2 * kSize;
    EXPECT_FALSE(bake_copies_texels(s, 0, o));
    // Twice the size: each output texel centre inside the island reads the field there (the
    // bilinear lookup of the renderer); texels outside the island stay empty, as before.
    const BakeResult r = bake_tangent_map(s, 0, o);
    const int S = o.size;
    size_t inside = 0;
    for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) {
            const size_t i = size_t(y) * S + size_t(x);
            auto within = [&](int lo, int hi) { return x >= lo && x < hi && y >= lo && y < hi; };
            // (The texels along the island's border touch it without covering a sample.)
            if (!within(S / 4 - 1, 3 * S / 4 + 1)) {
                EXPECT_EQ(r.tiles[0].mask[i], kTexelEmpty) << "(" << x << ", " << y << ")";
                continue;
            }
            if (!within(S / 4, 3 * S / 4)) continue;
            ASSERT_EQ(r.tiles[0].mask[i], kTexelCovered) << "(" << x << ", " << y << ")";
            Vec2f want, got;
            Float ws, gs;
            f.sample(Vec2f((x + 0.5f) / S, (y + 0.5f) / S), Vec2f(0.f), &want, &ws);
            decode_khr(r.tiles[0].image.rgb(x, y), &got, &gs);
            EXPECT_NEAR(std::abs(glm::dot(got, want)), 1.f, 1e-4f) << "(" << x << ", " << y << ")";
            EXPECT_NEAR(gs, ws, 1e-5f);
            ++inside;
        }
    EXPECT_EQ(inside, size_t(S / 2) * size_t(S / 2));

    // Its own size but another encoding, grooves, or a rotation other than the material's.
    BakeOptions e = own_size_khr(0);
    e.encoding = TangentEncoding::Rotation;
    EXPECT_FALSE(bake_copies_texels(s, 0, e));
    e = own_size_khr(0);
    e.grooves = true;
    EXPECT_FALSE(bake_copies_texels(s, 0, e));
    e = own_size_khr(0);
    e.relative_to_material_rotation = false;  // meant for rotation 0, the material has 0.3
    EXPECT_FALSE(bake_copies_texels(s, 0, e));
    const BakeResult rr = bake_tangent_map(s, 0, e);
    // Resampled: the texels outside the island are not the source's.
    EXPECT_EQ(rr.tiles[0].mask[f.index(15, 15)], kTexelEmpty);
    // A field addressed through a KHR_texture_transform is not on the bake's texel grid.
    s.meshes[0].texture_field.mapping.offset = Vec2f(0.5f, 0.f);
    EXPECT_FALSE(bake_copies_texels(s, 0, own_size_khr(0)));
}

TEST(TangentMapTextureField, BakeOfTheExportedTextureIsThatTexture) {
    // What `sculpt -o` then `bake` does: the field exported as its 16-bit KHR texture,
    // reloaded, and baked at its own size and encoding gives that texture back texel for
    // texel, and the texels the field had (to 16-bit precision).
    Scene s = island_scene(0.f);
    load_field(&s);
    TextureField &f = s.meshes[0].texture_field;
    f.tile_texels(0)[f.index(6, 7)] = Vec3f(doubled_angle(glm::normalize(Vec2f(1.f, 2.f))), 0.5f);
    s.meshes[0].field_edited = true;
    test::TempDir dir("bake_texfield");
    save_gltf(s, dir.file("edited.gltf"));
    const Scene back = load_gltf(dir.file("edited.gltf"));
    ASSERT_EQ(back.meshes.size(), 1u);
    const TextureField &rf = back.meshes[0].texture_field;
    ASSERT_EQ(back.meshes[0].field_kind(), FieldKind::Texture);
    ASSERT_EQ(rf.width, kSize);
    ASSERT_TRUE(rf.tile_source(0));
    const BakeOptions o = own_size_khr(2);
    ASSERT_TRUE(bake_copies_texels(back, 0, o));
    const BakeResult r = bake_tangent_map(back, 0, o);
    size_t same = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const Vec3f a = r.tiles[0].image.rgb(x, y), b = rf.tile_source(0)->rgb(x, y);
            same += std::memcmp(&a, &b, sizeof(Vec3f)) == 0;
            // No value: no direction to compare (RG 0.5 is not a 16-bit value, so such a
            // texel comes back with a direction, and strength 0).
            if (no_value_at(x, y)) continue;
            Vec2f want = field_texel_direction(f.tile_texels(0)[f.index(x, y)]), got;
            Float st;
            decode_khr(a, &got, &st);
            // sin of the angle between the two lines: 16-bit precision, ~0.003°.
            EXPECT_LT(std::abs(got.x * want.y - got.y * want.x), 5e-5f)
                << "(" << x << ", " << y << ")";
            EXPECT_NEAR(st, f.tile_texels(0)[f.index(x, y)].z, 1e-4f);
        }
    EXPECT_EQ(same, size_t(kSize) * kSize) << "the exported texture, every texel bit for bit";
    EXPECT_EQ(r.padded_texels, 0u) << "every texel of a 16-bit KHR texture holds a value";
}
