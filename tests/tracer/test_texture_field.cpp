// tests/tracer/test_texture_field.cpp — texture-space direction fields end to end (issue 8's
// "must show"): a thin stroke on a coarse mesh, a local stroke on a Khronos asset that
// keeps every other texel bit for bit through save and reload, erase back to the loaded
// texels, texture and vertex fields agreeing where both can hold the field (render and
// bake), and thread-count independence of texel edits. Renders are the specular-only AOV
// from the stroke's own view, with Embree visibility (tracer/prepared_scene.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "edit/brush.h"
#include "edit/field_setup.h"
#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "field/tangent_frame.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "tracer/prepared_scene.h"
#include "tracer/render.h"
#include "tracer_support.h"

namespace microsculpt {
namespace {

using test::brushed_metal;
using test::distance_to;
using test::one_view;
using test::plane_camera;
using test::sculpt;
using test::stroke_along;

/// A 2-unit plane of n × n quads (UVs [0,1]²; grooves along ∂p/∂u = +X) under a point
/// light, seen obliquely from +Z.
Scene plane_scene(int n) {
    Scene s;
    s.meshes.push_back(make_plane(2.f, n));
    s.meshes[0].material = 0;
    s.materials.push_back(brushed_metal(0.25f));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.lights.push_back(Light::point(Vec3f(1.2f, 1.5f, 1.0f), Color3f(6.f)));
    return s;
}

/// The specular-only AOV at this file's 4 spp.
Image specular(const Scene &s, const Camera &cam, int w, int h) {
    return test::specular_aov(s, cam, w, h, 4);
}

struct StrokeEffect {
    double core_before = 0, core_after = 0;      ///< mean specular within radius/2 of the stroke
    double increase_near = 0, increase_all = 0;  ///< Σ max(0, after − before)
    double ratio() const { return core_after / std::max(core_before, 1e-12); }
    double share_near() const { return increase_all > 0 ? increase_near / increase_all : 0; }
};

StrokeEffect measure(const Image &before, const Image &after, const std::vector<Vec2f> &pts,
                     Float radius) {
    StrokeEffect e;
    int core = 0;
    for (int y = 0; y < before.height(); ++y)
        for (int x = 0; x < before.width(); ++x) {
            double b = luminance(before.rgb(x, y)), a = luminance(after.rgb(x, y));
            Float d = distance_to(pts, x, y);
            if (d <= 0.5f * radius) {
                e.core_before += b;
                e.core_after += a;
                ++core;
            }
            double inc = std::max(0.0, a - b);
            e.increase_all += inc;
            if (d <= radius + 2.f) e.increase_near += inc;
        }
    e.core_before /= std::max(core, 1);
    e.core_after /= std::max(core, 1);
    return e;
}

/// Angle between two lines (degrees), in double precision (acos of a float dot product
/// cannot resolve angles below ~0.02°).
double line_angle(const Vec3f &a, const Vec3f &b) {
    glm::dvec3 x(a), y(b);
    double c = std::abs(glm::dot(x, y)), s = glm::length(glm::cross(x, y));
    return std::atan2(s, c) * 180.0 / 3.14159265358979323846;
}

TEST(TextureField, ThinStrokeOnACoarseMesh) {
    constexpr int kW = 256, kH = 256;
    const std::vector<Vec2f> pts = {Vec2f(150, 120), Vec2f(200, 132)};
    const Float radius = 2.5f;  // a 5-pixel-wide highlight stroke
    const Camera cam = plane_camera();
    const StrokeFile file = one_view(cam, kW, kH, {stroke_along(Tool::Highlight, pts, radius)});
    auto run = [&](int quads, const FieldChoice &choice) {
        Scene s = plane_scene(quads);
        apply_field_choice(s, choice);
        Image before = specular(s, cam, kW, kH);
        std::vector<StrokeReport> rep = sculpt(s, file);
        Image after = specular(s, cam, kW, kH);
        StrokeEffect e = measure(before, after, pts, radius);
        std::printf(
            "[ thin stroke ] %d quads, %s field: %zu vertices, %zu texels touched; core "
            "specular %.5f -> %.5f (x%.1f), %.1f %% of the increase within r + 2 px\n",
            quads * quads, choice.mode == FieldChoice::Mode::Texture ? "texture" : "vertex",
            rep[0].vertices_touched, rep[0].texels_touched, e.core_before, e.core_after, e.ratio(),
            100 * e.share_near());
        return e;
    };
    FieldChoice vertex, texture;
    vertex.mode = FieldChoice::Mode::Vertex;
    texture.mode = FieldChoice::Mode::Texture;
    texture.size = 1024;
    StrokeEffect coarse = run(2, vertex), dense = run(256, vertex), tex = run(2, texture);
    EXPECT_LT(coarse.ratio(), 1.5) << "a 9-vertex plane cannot hold a 5-px stroke";
    EXPECT_GE(dense.ratio(), 10.0) << "the dense reference";
    EXPECT_GE(tex.ratio(), 10.0);
    EXPECT_GE(tex.ratio(), 0.5 * dense.ratio());
    EXPECT_GE(tex.share_near(), 0.9);
}

TEST(TextureField, SameTexelBitsWithOneTwoAndFourThreads) {
    // 1 thread against 2 and 4 real ones (Threads raises TBB's limit, so a 1-core runner
    // interleaves them instead of running 1 against 1).
    microsculpt::test::Threads four(4);
    ASSERT_TRUE(four.all_ran());
    constexpr int kW = 192, kH = 192;
    const Camera cam = plane_camera();
    std::vector<Stroke> strokes = {
        stroke_along(Tool::Highlight, {Vec2f(60, 80), Vec2f(140, 100)}, 12.f),
        stroke_along(Tool::Comb, {Vec2f(50, 120), Vec2f(150, 90)}, 10.f),
        stroke_along(Tool::Smooth, {Vec2f(70, 90), Vec2f(130, 110)}, 14.f),
        stroke_along(Tool::Suppress, {Vec2f(100, 60), Vec2f(110, 140)}, 6.f),
        stroke_along(Tool::Erase, {Vec2f(90, 100)}, 8.f, 0.3f)};
    Stroke st = stroke_along(Tool::Strength, {Vec2f(80, 70), Vec2f(120, 75)}, 9.f);
    st.value = 0.3f;
    strokes.push_back(st);
    const StrokeFile file = one_view(cam, kW, kH, strokes);
    FieldChoice texture;
    texture.mode = FieldChoice::Mode::Texture;
    texture.size = 512;
    Scene a = plane_scene(4), b = plane_scene(4), c = plane_scene(4);
    for (Scene *s : {&a, &b, &c}) apply_field_choice(*s, texture);
    sculpt(a, file, 1);
    sculpt(b, file, 2);
    sculpt(c, file, 4);
    const TextureField &fa = a.meshes[0].texture_field, &fb = b.meshes[0].texture_field,
                       &fc = c.meshes[0].texture_field;
    ASSERT_EQ(fa.tile_texels(0).size(), fb.tile_texels(0).size());
    size_t changed = 0;
    for (size_t i = 0; i < fa.tile_texels(0).size(); ++i)
        changed += std::memcmp(&fa.tile_texels(0)[i], &fa.tile_loaded(0)[i], sizeof(Vec3f)) != 0;
    EXPECT_GT(changed, 1000u);
    EXPECT_EQ(std::memcmp(fa.tile_texels(0).data(), fb.tile_texels(0).data(),
                          fa.tile_texels(0).size() * sizeof(Vec3f)),
              0);
    EXPECT_EQ(std::memcmp(fb.tile_texels(0).data(), fc.tile_texels(0).data(),
                          fb.tile_texels(0).size() * sizeof(Vec3f)),
              0);
}

TEST(TextureField, MaskedAlignAllSetsEveryTexelInsideToTheIdealGrooveAndNoOther) {
    // Align-all under a mask that is 1 on the view's left half and 0 on its right, on the
    // plane's 64² texture field, against this suite's own oracle (PlaneAlignOracle) at each
    // texel's point p = (2u − 1, 0, 2v − 1), u, v at its centre: every texel whose point lands
    // on the left half more than half a pixel from its edges holds u* = n × h; every texel
    // more than half a pixel outside that half is the loaded texel bit for bit; the
    // half-pixel band between may go either way (the brush's film position is float, the
    // oracle's double). Tolerance 0.01°: the brush computes n × h and the doubled angle in
    // float (relative error ~1e-7, a few 1e-5 degrees after normalisation and atan2), far
    // below an error in the point, light, eye or frame (degrees).
    constexpr int kW = 96, kH = 96, kTex = 64;
    Scene s = plane_scene(4);
    FieldChoice texture;
    texture.mode = FieldChoice::Mode::Texture;
    texture.size = kTex;
    apply_field_choice(s, texture);
    ASSERT_EQ(s.meshes[0].texture_field.width, kTex);
    const TextureField before = s.meshes[0].texture_field;
    Stroke all;
    all.tool = Tool::AlignAll;
    all.light.kind = StrokeLight::Kind::Index;
    all.light.index = 0;
    all.mask = Image(kW, kH, 1, 0.f);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW / 2; ++x) all.mask.at(x, y, 0) = 1.f;
    sculpt(s, one_view(plane_camera(), kW, kH, {all}));
    const TextureField &f = s.meshes[0].texture_field;
    const test::PlaneAlignOracle oracle{glm::dvec3(1.2, 1.5, 1.0), kW, kH};
    double worst = 0;
    size_t aligned = 0, kept = 0, band = 0, differ_outside = 0;
    for (int y = 0; y < kTex; ++y)
        for (int x = 0; x < kTex; ++x) {
            const glm::dvec3 p(2 * (x + 0.5) / kTex - 1, 0, 2 * (y + 0.5) / kTex - 1);
            const Vec3f &t = f.tile_texels(0)[f.index(x, y)];
            const Vec3f &t0 = before.tile_texels(0)[before.index(x, y)];
            if (oracle.inside(p, 0, kW / 2, 0, kH, 0.5)) {
                worst = std::max(worst, oracle.line_angle(oracle.texel_groove(t), oracle.ideal(p)));
                EXPECT_EQ(t.z, t0.z) << "strength of texel " << x << "," << y;
                ++aligned;
            } else if (oracle.outside(p, 0, kW / 2, 0, kH, 0.5)) {
                differ_outside += std::memcmp(&t, &t0, sizeof(Vec3f)) != 0;
                ++kept;
            } else {
                ++band;
            }
        }
    std::printf(
        "[ masked align ] %zu texels aligned (worst %.5f deg from n x h), %zu kept (%zu "
        "differ), %zu in the half-pixel band\n",
        aligned, worst, kept, differ_outside, band);
    EXPECT_GT(aligned, 1000u);
    EXPECT_GT(kept, 1000u);
    EXPECT_LT(worst, 0.01);
    EXPECT_EQ(differ_outside, 0u);
}

TEST(TextureField, KhronosLocalStrokeKeepsEveryOtherTexelThroughSaveAndReload) {
    MICROSCULPT_REQUIRE_SHARED_DATA();
    const std::string glb =
        test::shared_data_path("gltf/AnisotropyDiscTest/AnisotropyDiscTest.glb");
    Scene s = load_gltf(glb);
    s.lights.push_back(Light::directional(glm::normalize(Vec3f(0.3f, 0.4f, 1.f)), Color3f(3.f)));
    int mi = -1;
    for (size_t i = 0; i < s.meshes.size(); ++i)
        if (s.meshes[i].field_kind() == FieldKind::Texture) mi = int(i);
    ASSERT_GE(mi, 0) << "the disc test loads with a texture field";
    const TextureField original = s.meshes[size_t(mi)].texture_field;
    // Its texels are the KHR texture's, value for value (khr_texel_to_field of each).
    ASSERT_TRUE(original.tile_source(0));
    EXPECT_EQ(original.width, original.tile_source(0)->width());
    for (int k = 0; k < 1000; ++k) {
        int x = (k * 7919) % original.width, y = (k * 104729) % original.height;
        Vec3f want = khr_texel_to_field(original.tile_source(0)->rgb(x, y));
        ASSERT_EQ(std::memcmp(&want, &original.tile_texels(0)[original.index(x, y)], sizeof(Vec3f)),
                  0);
    }
    Bounds3f b = s.bounds();
    const Camera cam = Camera::look_at(Vec3f(b.center().x, b.center().y, 8.f), b.center(),
                                       Vec3f(0, 1, 0), radians(45));
    const std::vector<Vec2f> pts = {Vec2f(100, 60), Vec2f(130, 70)};
    std::vector<StrokeReport> rep =
        sculpt(s, one_view(cam, 256, 128, {stroke_along(Tool::Highlight, pts, 6.f)}));
    const TextureField &edited = s.meshes[size_t(mi)].texture_field;
    std::vector<uint8_t> changed(edited.tile_texels(0).size(), 0);
    size_t n_changed = 0;
    for (size_t i = 0; i < edited.tile_texels(0).size(); ++i) {
        changed[i] =
            std::memcmp(&edited.tile_texels(0)[i], &original.tile_texels(0)[i], sizeof(Vec3f)) != 0;
        n_changed += changed[i];
    }
    size_t touched = 0;
    for (const StrokeReport &r : rep) touched += r.texels_touched;
    std::printf("[ khronos local ] %zu texels touched, %zu changed of %zu\n", touched, n_changed,
                edited.tile_texels(0).size());
    ASSERT_GT(n_changed, 50u);
    EXPECT_LE(n_changed, touched);

    test::TempDir dir("texfield");
    save_gltf(s, dir.file("edited.gltf"));
    Scene back = load_gltf(dir.file("edited.gltf"));
    const TextureField &rf = back.meshes[size_t(mi)].texture_field;
    ASSERT_EQ(rf.tile_texels(0).size(), edited.tile_texels(0).size());
    size_t differ_outside = 0;
    double worst_inside = 0;
    for (size_t i = 0; i < rf.tile_texels(0).size(); ++i) {
        if (!changed[i]) {
            differ_outside +=
                std::memcmp(&rf.tile_texels(0)[i], &original.tile_texels(0)[i], sizeof(Vec3f)) != 0;
            continue;
        }
        Vec2f d0 = field_texel_direction(edited.tile_texels(0)[i]),
              d1 = field_texel_direction(rf.tile_texels(0)[i]);
        worst_inside = std::max(worst_inside, line_angle(Vec3f(d0, 0), Vec3f(d1, 0)));
        EXPECT_NEAR(rf.tile_texels(0)[i].z, edited.tile_texels(0)[i].z, 1e-4f);
    }
    std::printf(
        "[ khronos local ] reloaded: %zu texels outside the stroke differ; edited "
        "texels within %.4f deg\n",
        differ_outside, worst_inside);
    EXPECT_EQ(differ_outside, 0u);
    EXPECT_LT(worst_inside, 0.02);  // 16-bit PNG precision (8-bit texels would be ~0.2°)

    // Erase at weight 1 over the same footprint restores the loaded texels bit for bit.
    sculpt(s, one_view(cam, 256, 128, {stroke_along(Tool::Erase, pts, 6.f, 1.f)}));
    EXPECT_EQ(
        std::memcmp(s.meshes[size_t(mi)].texture_field.tile_texels(0).data(),
                    original.tile_texels(0).data(), original.tile_texels(0).size() * sizeof(Vec3f)),
        0);
}

TEST(TextureField, AgreesWithTheVertexFieldOnTheBevySphere) {
    MICROSCULPT_REQUIRE_SHARED_DATA();
    const std::string path = test::shared_data_path("gltf/Sphere/sphere.gltf");
    auto load = [&](FieldChoice::Mode mode) {
        Scene s = load_gltf(path);
        for (Material &m : s.materials) m = brushed_metal(0.3f, 0.9f);
        if (s.materials.empty()) s.materials.push_back(brushed_metal(0.3f, 0.9f));
        for (Mesh &m : s.meshes) m.material = 0;
        s.lights.push_back(Light::point(Vec3f(2.f, 2.f, 3.f), Color3f(20.f)));
        FieldChoice c;
        c.mode = mode;
        c.size = 1024;
        apply_field_choice(s, c);
        return s;
    };
    Scene v = load(FieldChoice::Mode::Vertex), t = load(FieldChoice::Mode::Texture);
    ASSERT_EQ(t.meshes[0].field_kind(), FieldKind::Texture);
    ASSERT_EQ(v.meshes[0].field_kind(), FieldKind::Vertex);
    Bounds3f b = v.bounds();
    const Camera cam =
        Camera::look_at(b.center() + Vec3f(0, 0, 3.5f * glm::length(b.diagonal()) / 2), b.center(),
                        Vec3f(0, 1, 0), radians(35));
    Stroke all;
    all.tool = Tool::AlignAll;
    all.light.kind = StrokeLight::Kind::Index;
    all.light.index = 0;
    const StrokeFile file = one_view(cam, 128, 128, {all});
    sculpt(v, file);
    sculpt(t, file);
    auto mean = [](const Image &img) {
        double s = 0;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x) s += luminance(img.rgb(x, y));
        return s / (img.width() * img.height());
    };
    double mv = mean(specular(v, cam, 128, 128)), mt = mean(specular(t, cam, 128, 128));
    std::printf("[ bevy sphere ] align_all mean specular: vertex %.5f, texture %.5f (%.2f %%)\n",
                mv, mt, 100 * std::abs(mt - mv) / mv);
    EXPECT_NEAR(mt, mv, 0.02 * mv);
}

TEST(TextureField, BakeMatchesTheVertexFieldOfADenseMesh) {
    // The same strokes on a dense sphere's vertex field and on its texture field; both
    // baked at 512² (khr): median line angle between the two < 1°.
    auto scene = [](FieldChoice::Mode mode) {
        Scene s;
        s.meshes.push_back(make_uv_sphere(1.f, 160, 320));
        s.meshes[0].material = 0;
        s.materials.push_back(brushed_metal(0.25f));
        s.instances.push_back(Instance{0, Mat4f(1.f), -1});
        s.lights.push_back(Light::point(Vec3f(-2.f, 2.5f, 4.f), Color3f(25.f)));
        FieldChoice c;
        c.mode = mode;
        c.size = 1024;
        apply_field_choice(s, c);
        return s;
    };
    Scene v = scene(FieldChoice::Mode::Vertex), t = scene(FieldChoice::Mode::Texture);
    const Camera cam = Camera::look_at(Vec3f(0, 0, 4), Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
    Stroke all;
    all.tool = Tool::AlignAll;
    all.light.kind = StrokeLight::Kind::Index;
    all.light.index = 0;
    const Stroke comb = stroke_along(Tool::Comb, {Vec2f(40, 64), Vec2f(90, 50)}, 14.f);
    const StrokeFile file = one_view(cam, 128, 128, {all, comb});
    sculpt(v, file);
    sculpt(t, file);
    BakeOptions o;
    o.size = 512;
    o.padding = 0;
    BakeResult bv = bake_tangent_map(v, 0, o), bt = bake_tangent_map(t, 0, o);
    const BakedTile &tv = bv.tiles.front(), &tt = bt.tiles.front();
    std::vector<double> errors;
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x) {
            size_t i = size_t(y) * 512 + size_t(x);
            if (tv.mask[i] != kTexelCovered || tt.mask[i] != kTexelCovered) continue;
            Vec3f a = tv.image.rgb(x, y), c = tt.image.rgb(x, y);
            errors.push_back(
                line_angle(Vec3f(2 * a.x - 1, 2 * a.y - 1, 0), Vec3f(2 * c.x - 1, 2 * c.y - 1, 0)));
        }
    ASSERT_GT(errors.size(), 100000u);
    std::sort(errors.begin(), errors.end());
    std::printf(
        "[ bake ] texture vs vertex field: %zu texels, median %.3f deg, p90 %.3f deg, max %.3f "
        "deg\n",
        errors.size(), errors[errors.size() / 2], errors[errors.size() * 9 / 10], errors.back());
    EXPECT_LT(errors[errors.size() / 2], 1.0);
}

}  // namespace
}  // namespace microsculpt
