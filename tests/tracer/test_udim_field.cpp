// tests/tracer/test_udim_field.cpp — texture fields with one image per UDIM tile
// (field/texture_field.h): per-tile lookups, the default field choice on a mesh whose uvs
// span tiles, strokes that edit only the tile they touch, save → reload of every tile,
// align-all on both tiles and their bake against the plane oracle at every texel, bake
// --udim against a dense vertex field, thread-count independence, and triangles that
// cross a tile border (counted, warned about once, not taken for overlap). The mesh is
// built here: a 2-unit plane whose u runs 0–2, so x < 0 lies in tile 1001, x > 0 in 1002.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "edit/brush.h"
#include "edit/field_setup.h"
#include "edit/tangent_map.h"
#include "field/tangent_frame.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "tracer/prepared_scene.h"
#include "tracer_support.h"
#include "util/error.h"

namespace microsculpt {
namespace {

using test::brushed_metal;
using test::plane_camera;
using test::sculpt;
using test::stroke_along;
using test::WarningCapture;

/// A 2-unit plane of n × n quads in y = 0 whose uvs span [0,2] × [0,1] (tiles 1001 and
/// 1002; n even, so no triangle straddles u = 1), under a point light.
Scene udim_plane(int n) {
    Scene s;
    Mesh m = make_plane(2.f, n);
    for (Vec2f &uv : m.uv0) uv.x *= 2.f;
    m.tangents.clear();  // generated from the new uvs
    m.material = 0;
    s.meshes.push_back(std::move(m));
    s.materials.push_back(brushed_metal(0.25f));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.lights.push_back(Light::point(Vec3f(1.2f, 1.5f, 1.0f), Color3f(6.f)));
    return s;
}

constexpr int kW = 192, kH = 192;

/// Film position of a point on the plane.
Vec2f on_screen(const Vec3f &p) {
    Vec2f film;
    Float depth;
    EXPECT_TRUE(plane_camera().project(p, kW, kH, &film, &depth));
    return film;
}

/// A stroke file with one view of the plane: plane_camera at kW × kH.
StrokeFile one_view(std::vector<Stroke> strokes) {
    return test::one_view(plane_camera(), kW, kH, std::move(strokes));
}

FieldChoice texture_of(int size) {
    FieldChoice c;
    c.mode = FieldChoice::Mode::Texture;
    c.size = size;
    return c;
}

size_t count_changed(const std::vector<Vec3f> &a, const std::vector<Vec3f> &b) {
    EXPECT_EQ(a.size(), b.size());
    size_t n = 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
        n += std::memcmp(&a[i], &b[i], sizeof(Vec3f)) != 0;
    return n;
}

double line_angle(const Vec2f &a, const Vec2f &b) {
    glm::dvec2 x(a), y(b);
    double c = std::abs(glm::dot(x, y)), s = std::abs(x.x * y.y - x.y * y.x);
    return std::atan2(s, c) * 180.0 / 3.14159265358979323846;
}

TEST(UdimField, TileNumbersAndPerTileLookups) {
    EXPECT_EQ(udim_of_uv(Vec2f(0.5f, 0.5f)), 1001);
    EXPECT_EQ(udim_of_uv(Vec2f(1.5f, 0.5f)), 1002);
    EXPECT_EQ(udim_of_uv(Vec2f(0.5f, -0.5f)), 1011);  // 1 − v = 1.5: row 1
    EXPECT_EQ(udim_of_uv(Vec2f(9.5f, -98.5f)), 2000);
    EXPECT_EQ(udim_of_uv(Vec2f(-0.5f, 0.5f)), 0);
    EXPECT_EQ(udim_of_uv(Vec2f(10.5f, 0.5f)), 0);
    EXPECT_EQ(udim_origin(1012), Vec2f(1.f, -1.f));

    // Two 2×2 tiles of constant directions 0° and 90° (doubled: (1,0) and (−1,0)).
    TextureField f;
    f.width = f.height = 2;
    f.udim = true;
    f.wrap_s = f.wrap_t = WrapMode::ClampToEdge;
    f.add_tile(1001, std::vector<Vec3f>(4, Vec3f(1.f, 0.f, 0.25f)));
    f.add_tile(1002, std::vector<Vec3f>(4, Vec3f(-1.f, 0.f, 0.75f)));
    EXPECT_EQ(f.tile_count(), 2);
    EXPECT_EQ(f.find_tile(1002), 1);
    EXPECT_EQ(f.find_tile(1011), -1);
    EXPECT_EQ(f.tile_list(), "1001,1002");
    Vec2f d;
    Float s;
    // Near the shared border each tile clamps to its own texels: no blend across tiles.
    for (Float u : {0.01f, 0.5f, 0.999f}) {
        f.sample(Vec2f(u, 0.5f), Vec2f(0.f), &d, &s);
        EXPECT_EQ(s, 0.25f) << u;
        EXPECT_NEAR(std::abs(d.x), 1.f, 1e-6f) << u;
    }
    for (Float u : {1.0f, 1.001f, 1.5f, 1.999f}) {
        f.sample(Vec2f(u, 0.5f), Vec2f(0.f), &d, &s);
        EXPECT_EQ(s, 0.75f) << u;
        EXPECT_NEAR(std::abs(d.y), 1.f, 1e-6f) << u;
    }
    // The right edge of tile 1002 (u = 2, tile 1003 has no image) reads tile 1002; the top
    // edge of tile 1001 (v = 0, i.e. 1 − v = 1: tile 1011) reads tile 1001.
    f.sample(Vec2f(2.f, 0.5f), Vec2f(0.f), &d, &s);
    EXPECT_EQ(s, 0.75f);
    f.sample(Vec2f(0.5f, 0.f), Vec2f(0.f), &d, &s);
    EXPECT_EQ(s, 0.25f);
    f.sample(Vec2f(2.f, 0.f), Vec2f(0.f), &d, &s);
    EXPECT_EQ(s, 0.75f);
    // A tile the field has no image for reads the empty texel.
    f.sample(Vec2f(0.5f, -0.5f), Vec2f(0.f), &d, &s);
    EXPECT_EQ(s, 0.f);
}

TEST(UdimField, DefaultChoiceIsATextureFieldPerTile) {
    Scene s = udim_plane(4);
    FieldPlan p = plan_field(s, 0, FieldChoice());
    EXPECT_EQ(p.kind, FieldKind::Texture) << p.reason;
    EXPECT_EQ(p.udim_tiles, (std::vector<int>{1001, 1002}));
    EXPECT_EQ(p.size, kDefaultFieldSize);
    EXPECT_EQ(p.overlap.overlapping, 0u);
    apply_field_choice(s, texture_of(64));
    const TextureField &f = s.meshes[0].texture_field;
    ASSERT_TRUE(f.udim);
    ASSERT_EQ(f.tile_count(), 2);
    EXPECT_EQ(f.tile_list(), "1001,1002");
    EXPECT_EQ(f.width, 64);
    EXPECT_EQ(f.height, 64);
    // Each tile holds its half of the plane: grooves along +X everywhere, so every
    // covered texel holds the same direction in both tiles (stretch ⟂ groove).
    for (int k = 0; k < 2; ++k) {
        const Vec3f &t = f.tile_texels(k)[f.index(32, 32)];
        EXPECT_GT(t.z, 0.5f) << "tile " << k << " covered";
        Vec2f d = field_texel_direction(t);
        EXPECT_LT(line_angle(d, Vec2f(0.f, 1.f)), 1.0) << "tile " << k;
    }
    // A stacked layout (both halves in tile 1001) still overlaps; tiles are measured
    // separately, so two tiles side by side do not.
    Scene stacked = udim_plane(4);
    for (Vec2f &uv : stacked.meshes[0].uv0) uv.x = uv.x > 1.f ? uv.x - 1.f : uv.x;
    FieldPlan ps = plan_field(stacked, 0, FieldChoice());
    EXPECT_EQ(ps.kind, FieldKind::Vertex);
    EXPECT_TRUE(ps.overlap_forced_vertex);
}

// Triangles across a tile border belong to their centroid's tile: counted in the plan
// (`info` prints it), not taken for stacked charts (a UDIM tile does not wrap, so their
// part beyond the border is not measured on the tile's other side), and warned about
// once, when the UDIM field is made, not again after.
TEST(UdimField, StraddlingTrianglesAreCountedAndWarnedOnce) {
    Scene odd = udim_plane(3);  // the middle column of quads spans u in [2/3, 4/3]
    FieldPlan p = plan_field(odd, 0, FieldChoice());
    EXPECT_EQ(p.kind, FieldKind::Texture) << p.reason;
    EXPECT_EQ(p.udim_tiles, (std::vector<int>{1001, 1002}));
    EXPECT_EQ(p.overlap.overlapping, 0u);
    EXPECT_GT(p.overlap.covered, 0u);
    EXPECT_EQ(p.udim_straddling, 6u);
    {
        WarningCapture w;
        apply_field_choice(odd, texture_of(32));
        EXPECT_EQ(w.count("6 triangle(s) cross a UDIM tile border"), 1);
        EXPECT_EQ(w.messages.size(), 1u);
    }
    ASSERT_TRUE(odd.meshes[0].texture_field.udim);
    {
        WarningCapture w;
        apply_field_choice(odd, texture_of(32));  // the field exists: nothing is made
        EXPECT_EQ(w.count("UDIM"), 0);
    }
    Scene even = udim_plane(4);
    EXPECT_EQ(plan_field(even, 0, FieldChoice()).udim_straddling, 0u);
    WarningCapture w;
    apply_field_choice(even, texture_of(32));
    EXPECT_EQ(w.count("UDIM"), 0);
}

/// A highlight on the x > 0 half of the plane (tile 1002), away from the tile border.
StrokeFile tile_1002_stroke() {
    return one_view({stroke_along(
        Tool::Highlight, {on_screen(Vec3f(0.35f, 0.f, -0.1f)), on_screen(Vec3f(0.7f, 0.f, 0.2f))},
        6.f)});
}

TEST(UdimField, StrokeInTile1002ChangesOnlyTile1002AndEraseRestoresIt) {
    Scene s = udim_plane(4);
    apply_field_choice(s, texture_of(256));
    const TextureField before = s.meshes[0].texture_field;
    ASSERT_EQ(before.tile_count(), 2);
    std::vector<StrokeReport> rep = sculpt(s, tile_1002_stroke());
    const TextureField &after = s.meshes[0].texture_field;
    size_t c1001 = count_changed(after.tile_texels(0), before.tile_texels(0));
    size_t c1002 = count_changed(after.tile_texels(1), before.tile_texels(1));
    std::printf("[ udim stroke ] %zu texels touched; changed: tile 1001 %zu, tile 1002 %zu\n",
                rep[0].texels_touched, c1001, c1002);
    EXPECT_EQ(c1001, 0u);
    EXPECT_GT(c1002, 100u);
    EXPECT_LE(c1002, rep[0].texels_touched);

    // The same stroke mirrored to x < 0 edits tile 1001 only.
    Scene m = udim_plane(4);
    apply_field_choice(m, texture_of(256));
    sculpt(m,
           one_view({stroke_along(
               Tool::Highlight,
               {on_screen(Vec3f(-0.7f, 0.f, -0.1f)), on_screen(Vec3f(-0.35f, 0.f, 0.2f))}, 6.f)}));
    EXPECT_GT(count_changed(m.meshes[0].texture_field.tile_texels(0), before.tile_texels(0)), 100u);
    EXPECT_EQ(count_changed(m.meshes[0].texture_field.tile_texels(1), before.tile_texels(1)), 0u);

    // Erase at weight 1 over the stroke gives back the loaded texels bit for bit.
    StrokeFile erase = tile_1002_stroke();
    erase.views[0].strokes[0].tool = Tool::Erase;
    erase.views[0].strokes[0].light = StrokeLight();
    erase.views[0].strokes[0].radius = 14.f;
    erase.views[0].strokes[0].hardness = 1.f;
    sculpt(s, erase);
    EXPECT_EQ(count_changed(s.meshes[0].texture_field.tile_texels(1), before.tile_texels(1)), 0u);
    EXPECT_EQ(count_changed(s.meshes[0].texture_field.tile_texels(0), before.tile_texels(0)), 0u);
}

TEST(UdimField, SaveAndReloadGiveBackEveryTile) {
    Scene s = udim_plane(4);
    apply_field_choice(s, texture_of(128));
    sculpt(s, tile_1002_stroke());
    const TextureField &f = s.meshes[0].texture_field;
    test::TempDir dir("udimfield");
    save_gltf(s, dir.file("edited.gltf"));
    for (int udim : {1001, 1002})
        EXPECT_TRUE(std::filesystem::exists(
            dir.file("edited_anisotropy_0." + std::to_string(udim) + ".png")));
    Scene back = load_gltf(dir.file("edited.gltf"));
    ASSERT_EQ(back.meshes.size(), 1u);
    const TextureField &r = back.meshes[0].texture_field;
    ASSERT_TRUE(r.udim);
    ASSERT_EQ(r.tile_list(), "1001,1002");
    ASSERT_EQ(r.width, f.width);
    // Every texel of every tile at 16-bit PNG precision: the direction within 0.01°, the
    // strength within one code.
    double worst = 0, worst_strength = 0;
    size_t distinct = 0;
    for (int k = 0; k < 2; ++k)
        for (size_t i = 0; i < f.texel_count(); ++i) {
            const Vec3f &a = f.tile_texels(k)[i], &b = r.tile_texels(k)[i];
            worst = std::max(worst, line_angle(field_texel_direction(a), field_texel_direction(b)));
            worst_strength =
                std::max(worst_strength, double(std::abs(std::clamp(a.z, 0.f, 1.f) - b.z)));
            if (k == 1) distinct += std::memcmp(&a, &f.tile_texels(0)[i], sizeof(Vec3f)) != 0;
        }
    std::printf(
        "[ udim reload ] worst direction %.5f deg, strength %.2e; %zu texels of 1002 "
        "differ from 1001\n",
        worst, worst_strength, distinct);
    EXPECT_LT(worst, 0.01);
    EXPECT_LE(worst_strength, 1.0 / 65535 + 1e-7);
    EXPECT_GT(distinct, 100u) << "the tiles were written apart, not one twice";
    // The reloaded tiles written again and reloaded: the same texels bit for bit.
    save_gltf(back, dir.file("again.gltf"));
    Scene again = load_gltf(dir.file("again.gltf"));
    const TextureField &g = again.meshes[0].texture_field;
    ASSERT_EQ(g.tile_count(), 2);
    for (int k = 0; k < 2; ++k)
        EXPECT_EQ(count_changed(g.tile_texels(k), r.tile_texels(k)), 0u) << "tile " << k;
    // The vertex field the loader reads from the tiles: the vertices of the x > 0 half
    // read tile 1002 (grooves along +X there), not tile 1001 wrapped.
    const Mesh &mb = back.meshes[0];
    for (size_t v = 0; v < mb.vertex_count(); ++v)
        EXPECT_GT(std::abs(mb.direction[v].x), 0.9f) << v;
}

TEST(UdimField, MaskedAlignAllSetsEveryTexelOfBothTilesAndItsBake) {
    // Align-all under a mask that is 1 on the top half of the view and 0 below, on 64²
    // tiles, against the plane suites' own oracle (PlaneAlignOracle): texel (x, y) of tile
    // k (u = k + (x + 0.5)/64 on the mesh) sits at p = (u − 1, 0, 2v − 1). Every texel whose
    // point lands more than half a pixel inside the top half holds u* = n × h; every texel
    // more than half a pixel outside it is the loaded texel bit for bit (the band between
    // may go either way: float film positions in the brush). Then the --udim bake at the
    // field's size with one sample per texel (its centre, where the field's bilinear lookup
    // is the texel itself): every covered texel encodes (KHR: RG = stretch × 0.5 + 0.5 in
    // (T, B)) the groove its field texel holds by the oracle's decoding — u* inside, the
    // loaded direction outside. Tolerance 0.01°: float rounding in the brush's n × h, the
    // doubled angle and the encoding (measured below 0.004°); a wrong point, light, frame or
    // tile is degrees.
    constexpr int kTex = 64;
    Scene s = udim_plane(4);
    apply_field_choice(s, texture_of(kTex));
    ASSERT_EQ(s.meshes[0].texture_field.tile_count(), 2);
    const TextureField before = s.meshes[0].texture_field;
    Stroke all;
    all.tool = Tool::AlignAll;
    all.light.kind = StrokeLight::Kind::Index;
    all.light.index = 0;
    all.mask = Image(kW, kH, 1, 0.f);
    for (int y = 0; y < kH / 2; ++y)
        for (int x = 0; x < kW; ++x) all.mask.at(x, y, 0) = 1.f;
    sculpt(s, one_view({all}));
    const TextureField &f = s.meshes[0].texture_field;
    BakeOptions o;
    o.size = kTex;
    o.padding = 0;
    o.supersample = 1;
    o.udim = true;
    const BakeResult bake = bake_tangent_map(s, 0, o);
    ASSERT_EQ(bake.tiles.size(), 2u);
    const test::PlaneAlignOracle oracle{glm::dvec3(1.2, 1.5, 1.0), kW, kH};
    for (int k = 0; k < 2; ++k) {
        ASSERT_EQ(f.tile_udim(k), 1001 + k);
        ASSERT_EQ(bake.tiles[size_t(k)].udim, 1001 + k);
        const BakedTile &bt = bake.tiles[size_t(k)];
        double worst = 0, worst_bake = 0;
        size_t aligned = 0, kept = 0, differ = 0, baked = 0;
        for (int y = 0; y < kTex; ++y)
            for (int x = 0; x < kTex; ++x) {
                const glm::dvec3 p(k + (x + 0.5) / kTex - 1, 0, 2 * (y + 0.5) / kTex - 1);
                const size_t i = f.index(x, y);
                const Vec3f &t = f.tile_texels(k)[i], &t0 = before.tile_texels(k)[i];
                if (oracle.inside(p, 0, kW, 0, kH / 2, 0.5)) {
                    worst =
                        std::max(worst, oracle.line_angle(oracle.texel_groove(t), oracle.ideal(p)));
                    ++aligned;
                } else if (oracle.outside(p, 0, kW, 0, kH / 2, 0.5)) {
                    differ += std::memcmp(&t, &t0, sizeof(Vec3f)) != 0;
                    ++kept;
                }
                if (bt.mask[size_t(y) * kTex + size_t(x)] != kTexelCovered) continue;
                const Vec3f c = bt.image.rgb(x, y);
                const glm::dvec3 stretch =
                    (2.0 * c.x - 1) * glm::dvec3(1, 0, 0) + (2.0 * c.y - 1) * glm::dvec3(0, 0, -1);
                worst_bake = std::max(worst_bake, oracle.line_angle(glm::cross(stretch, oracle.n),
                                                                    oracle.texel_groove(t)));
                ++baked;
            }
        std::printf(
            "[ udim align ] tile %d: %zu texels aligned (worst %.5f deg), %zu kept (%zu "
            "differ), %zu baked (worst %.5f deg from the texel)\n",
            1001 + k, aligned, worst, kept, differ, baked, worst_bake);
        EXPECT_GT(aligned, 1000u) << k;
        EXPECT_GT(kept, 1000u) << k;
        EXPECT_EQ(baked, size_t(kTex) * kTex) << k;
        EXPECT_LT(worst, 0.01) << k;
        EXPECT_EQ(differ, 0u) << k;
        EXPECT_LT(worst_bake, 0.01) << k;
    }
}

TEST(UdimField, BakeUdimMatchesADenseVertexField) {
    auto scene = [](FieldChoice::Mode mode) {
        Scene s = udim_plane(128);
        FieldChoice c;
        c.mode = mode;
        c.size = 512;
        apply_field_choice(s, c);
        return s;
    };
    Scene v = scene(FieldChoice::Mode::Vertex), t = scene(FieldChoice::Mode::Texture);
    ASSERT_EQ(t.meshes[0].texture_field.tile_count(), 2);
    const StrokeFile file = one_view(
        {stroke_along(Tool::Comb,
                      {on_screen(Vec3f(-0.8f, 0.f, 0.3f)), on_screen(Vec3f(0.8f, 0.f, -0.2f))},
                      30.f),
         stroke_along(Tool::Highlight,
                      {on_screen(Vec3f(0.2f, 0.f, 0.5f)), on_screen(Vec3f(0.6f, 0.f, -0.5f))},
                      20.f)});
    sculpt(v, file);
    sculpt(t, file);
    BakeOptions o;
    o.padding = 0;
    o.udim = true;
    // Smaller than the 512² field (box-filtered tiles) and larger (bilinear in each tile).
    for (int size : {256, 1024}) {
        o.size = size;
        BakeResult bv = bake_tangent_map(v, 0, o), bt = bake_tangent_map(t, 0, o);
        ASSERT_EQ(bv.tiles.size(), 2u);
        ASSERT_EQ(bt.tiles.size(), 2u);
        for (size_t k = 0; k < 2; ++k) {
            ASSERT_EQ(bv.tiles[k].udim, bt.tiles[k].udim);
            std::vector<double> errors;
            const BakedTile &tv = bv.tiles[k], &tt = bt.tiles[k];
            for (int y = 0; y < size; ++y)
                for (int x = 0; x < size; ++x) {
                    size_t i = size_t(y) * size_t(size) + size_t(x);
                    if (tv.mask[i] != kTexelCovered || tt.mask[i] != kTexelCovered) continue;
                    Vec3f a = tv.image.rgb(x, y), c = tt.image.rgb(x, y);
                    errors.push_back(line_angle(Vec2f(2 * a.x - 1, 2 * a.y - 1),
                                                Vec2f(2 * c.x - 1, 2 * c.y - 1)));
                }
            ASSERT_GT(errors.size(), size_t(size) * size_t(size) * 3 / 4);
            std::sort(errors.begin(), errors.end());
            std::printf(
                "[ udim bake ] %d^2 tile %d: texture vs vertex field, %zu texels, median "
                "%.3f deg, p90 %.3f deg, max %.3f deg\n",
                size, tt.udim, errors.size(), errors[errors.size() / 2],
                errors[errors.size() * 9 / 10], errors.back());
            // Every covered texel, not a median: the two discretisations of the same strokes
            // (a 129² vertex grid interpolated over its triangles, a 512² texel field
            // filtered to the bake's size) part most where the comb's falloff turns the field
            // fastest; measured up to 0.86°, a wrong tile, frame or texel is tens of degrees.
            EXPECT_LT(errors.back(), 1.5);
        }
    }
    // Without --udim a UDIM texture field is an error, not a wrapped mix of tiles.
    o.udim = false;
    EXPECT_THROW(bake_tangent_map(t, 0, o), Error);
}

TEST(UdimField, SameTileBitsWithOneAndFourThreads) {
    // 1 thread against 4 real ones (Threads raises TBB's limit, so a 1-core runner
    // interleaves them instead of running 1 against 1).
    microsculpt::test::Threads four(4);
    ASSERT_TRUE(four.all_ran());
    // Strokes across the tile border with every tool.
    const Vec2f a = on_screen(Vec3f(-0.5f, 0.f, 0.f)), b = on_screen(Vec3f(0.5f, 0.f, 0.1f));
    std::vector<Stroke> strokes = {stroke_along(Tool::Highlight, {a, b}, 12.f),
                                   stroke_along(Tool::Comb, {b, a}, 10.f),
                                   stroke_along(Tool::Smooth, {a, b}, 14.f),
                                   stroke_along(Tool::Suppress, {a + Vec2f(0, 10), b}, 6.f),
                                   stroke_along(Tool::Erase, {on_screen(Vec3f(0.f))}, 8.f, 0.3f)};
    Stroke st = stroke_along(Tool::Strength, {a, b}, 9.f);
    st.value = 0.3f;
    strokes.push_back(st);
    const StrokeFile file = one_view(strokes);
    Scene s1 = udim_plane(4), s2 = udim_plane(4);
    apply_field_choice(s1, texture_of(256));
    apply_field_choice(s2, texture_of(256));
    const TextureField before = s1.meshes[0].texture_field;
    sculpt(s1, file, 1);
    sculpt(s2, file, 4);
    const TextureField &f1 = s1.meshes[0].texture_field, &f2 = s2.meshes[0].texture_field;
    for (int k = 0; k < 2; ++k) {
        EXPECT_GT(count_changed(f1.tile_texels(k), before.tile_texels(k)), 500u) << "tile " << k;
        EXPECT_EQ(count_changed(f1.tile_texels(k), f2.tile_texels(k)), 0u) << "tile " << k;
    }
    BakeOptions o;
    o.size = 128;
    o.udim = true;
    o.threads = 1;
    BakeResult r1 = bake_tangent_map(s1, 0, o);
    o.threads = 4;
    BakeResult r2 = bake_tangent_map(s1, 0, o);
    ASSERT_EQ(r1.tiles.size(), r2.tiles.size());
    for (size_t k = 0; k < r1.tiles.size(); ++k)
        EXPECT_EQ(r1.tiles[k].image.data(), r2.tiles[k].image.data()) << "tile " << k;
}

}  // namespace
}  // namespace microsculpt
