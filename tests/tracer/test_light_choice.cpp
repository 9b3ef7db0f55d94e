// tests/tracer/test_light_choice.cpp — the light a stroke chooses (DESIGN §5, issue 8
// deliverable 6): "auto" picks the light that contributes most to the first stamp's region
// with the field as it is now, so a stroke started on a visible highlight spreads that
// highlight even when another light is 8× brighter; "brightest" picks the light whose
// aligned highlight would be brightest there. Both choices are checked against scorers
// that do not use core/light_select: a per-vertex sum written out from the lights and the
// material directly, and renders of the first stamp's footprint (specular AOV) with each
// light alone — as the field is now for "auto", after aligning the view to that light
// (align_all with its index) for "brightest".
#include <gtest/gtest.h>

#include <cstdio>

#include "edit/brush.h"
#include "scene/procedural.h"
#include "tracer/prepared_scene.h"
#include "tracer/render.h"
#include "tracer_support.h"

namespace microsculpt {
namespace {

using test::argmax;
using test::brushed_metal;

constexpr int kRes = 128;
constexpr Float kRadius = 6.f, kHardness = 0.5f;

// World layout: a 2×2 plane in XZ facing +Y, seen from straight above (screen right = +X,
// screen down = +Z). Light 0 ("weak") comes from −X, light 1 ("strong", 8× the irradiance)
// from −Z, both 45° up. Their half vectors lie in the XY and YZ planes, so the groove that
// shows light 0's highlight is Z (u* = n × h ∥ Z) and the one that shows light 1's is X.
const Vec3f kToWeak = glm::normalize(Vec3f(-1, 1, 0));
const Vec3f kToStrong = glm::normalize(Vec3f(0, 1, -1));
const Vec3f kNeutral = glm::normalize(Vec3f(1, 0, 1));  // shows neither highlight
const Vec3f kPatchCentre(-0.45f, 0.f, 0.f);
constexpr Float kPatchRadius = 0.2f;  // world units (≈ 11 px)

Camera top_camera() {
    return Camera::look_at(Vec3f(0, 3.2f, 0), Vec3f(0.f), Vec3f(0, 0, -1), radians(40.f));
}

/// The plane with a neutral field, except a disc around kPatchCentre whose grooves run
/// along Z: there (and only there) light 0's highlight is visible.
Scene two_light_scene() {
    Scene s;
    s.meshes.push_back(make_plane(2.f, 96));
    Mesh &m = s.meshes[0];
    m.material = 0;
    for (size_t v = 0; v < m.vertex_count(); ++v)
        m.direction[v] =
            glm::length(m.positions[v] - kPatchCentre) < kPatchRadius ? Vec3f(0, 0, 1) : kNeutral;
    m.loaded_direction = m.direction;
    m.field_source = FieldSource::MicrosculptAttribute;
    s.materials.push_back(brushed_metal(0.3f));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.lights.push_back(Light::directional(kToWeak, Color3f(1.f)));
    s.lights.push_back(Light::directional(kToStrong, Color3f(8.f)));
    return s;
}

Scene with_only_light(const Scene &s, size_t k) {
    Scene t = s;
    t.lights = {s.lights[k]};
    return t;
}

/// The specular-only AOV from top_camera at kRes × kRes.
Image specular(const Scene &scene, int spp = 16) {
    return test::specular_aov(scene, top_camera(), kRes, kRes, spp);
}

Vec2f film_of(const Vec3f &p) {
    Vec2f f;
    Float depth;
    EXPECT_TRUE(top_camera().project(p, kRes, kRes, &f, &depth));
    return f;
}

/// The stroke: from the patch centre to the right, across the neutral field.
std::vector<Vec2f> stroke_points() {
    Vec2f a = film_of(kPatchCentre);
    return {a, a + Vec2f(60.f, 0.f)};
}

Stroke stroke_with(StrokeLight::Kind kind) {
    Stroke s;
    s.tool = Tool::Highlight;
    s.radius = kRadius;
    s.hardness = kHardness;
    s.light.kind = kind;
    for (Vec2f p : stroke_points()) s.points.push_back({p, 1.f});
    s.where = "test.json: views[0].strokes[0]";
    return s;
}

StrokeView view_of(std::vector<Stroke> strokes) {
    StrokeView v;
    v.name = "top";
    v.camera = top_camera();
    v.width = kRes;
    v.height = kRes;
    v.strokes = std::move(strokes);
    v.where = "test.json: views[0]";
    return v;
}

StrokeFile file_of(std::vector<Stroke> strokes) {
    StrokeFile f;
    f.path = "test.json";
    f.views = {view_of(std::move(strokes))};
    return f;
}

/// Replays `file` on `scene`; *summary receives the first stroke's report line.
std::vector<StrokeReport> sculpt(Scene &scene, const StrokeFile &file,
                                 std::string *summary = nullptr) {
    PreparedScene queries(scene);
    BrushEngine engine(scene, queries);
    std::vector<StrokeReport> rep = engine.apply(file);
    if (summary && !rep.empty()) *summary = format_report(scene, engine.candidates(), rep[0]);
    return rep;
}

/// Σ over the pixels of the first stamp's footprint of falloff × luminance.
double footprint_sum(const Image &img) {
    Vec2f c = stroke_points()[0];
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            Float d = glm::length(Vec2f(x + 0.5f, y + 0.5f) - c);
            s += double(brush_falloff(d / kRadius, kHardness)) * luminance(img.rgb(x, y));
        }
    return s;
}

Image constant_image(Float value) {
    Image img(kRes, kRes, 3);
    for (int y = 0; y < kRes; ++y)
        for (int x = 0; x < kRes; ++x) img.set_rgb(x, y, Color3f(value));
    return img;
}

/// Mean luminance of the pixels within half a radius of the stroke's line, beyond the
/// patch (film x from patch edge + radius to 2 px before the stroke's end).
double along_stroke(const Image &img) {
    std::vector<Vec2f> pts = stroke_points();
    const Float x0 = film_of(kPatchCentre + Vec3f(kPatchRadius, 0, 0)).x + kRadius;
    const Float x1 = pts[1].x - 2.f;
    double s = 0;
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            Vec2f c(x + 0.5f, y + 0.5f);
            if (c.x < x0 || c.x > x1 || std::abs(c.y - pts[0].y) > 0.5f * kRadius) continue;
            s += luminance(img.rgb(x, y));
            ++n;
        }
    EXPECT_GT(n, 100);
    return s / std::max(n, 1);
}

/// The DESIGN §5 score written out per vertex from the scene's lights and material (not
/// light_select's candidates or vertex_bxdf): footprint, facing, falloff; the plane casts
/// no shadow on itself, so V = 1. `aligned`: the groove is n × h, else the current one.
std::vector<double> per_vertex_scores(const Scene &scene, bool aligned) {
    const Camera cam = top_camera();
    const Mesh &mesh = scene.meshes[0];
    const Material &mat = scene.materials[0];
    GltfBxDF bxdf(Color3f(mat.base_color_factor), mat.metallic_factor, mat.roughness_factor,
                  mat.anisotropy_strength, mat.specular_factor);
    const Vec2f c = stroke_points()[0];
    std::vector<double> scores(scene.lights.size(), 0.0);
    for (size_t v = 0; v < mesh.vertex_count(); ++v) {
        Vec3f p = mesh.positions[v], n = glm::normalize(mesh.normals[v]);
        Vec2f film;
        Float depth;
        if (!cam.project(p, kRes, kRes, &film, &depth)) continue;
        Float d = glm::length(film - c);
        if (!(d < kRadius) || glm::dot(n, cam.eye - p) <= 0) continue;
        double w = brush_falloff(d / kRadius, kHardness);
        Vec3f wo = glm::normalize(cam.eye - p);
        for (size_t k = 0; k < scene.lights.size(); ++k) {
            const Light &l = scene.lights[k];
            Vec3f wi = l.direction;  // directional: toward the light
            Float cos_i = glm::dot(n, wi);
            if (cos_i <= 0) continue;
            Vec3f u = glm::normalize(mesh.direction[v] - glm::dot(mesh.direction[v], n) * n);
            if (aligned) u = glm::normalize(glm::cross(n, glm::normalize(wi + wo)));
            BSDF bsdf(Frame::from_xz(u, n), bxdf);
            scores[k] += w * luminance(l.intensity * bsdf.eval_specular(wo, wi)) * cos_i;
        }
    }
    return scores;
}

void print(const char *label, const std::vector<double> &v) {
    std::printf("[ light choice ] %-34s light 0 (weak) %.6g, light 1 (8x) %.6g\n", label, v[0],
                v[1]);
}

TEST(LightChoice, TheWeakLightsHighlightIsVisibleOnlyOnThePatch) {
    Scene s = two_light_scene();
    Image weak = specular(with_only_light(s, 0)), strong = specular(with_only_light(s, 1));
    double weights = footprint_sum(constant_image(1.f));
    double weak_patch = footprint_sum(weak) / weights;
    double strong_patch = footprint_sum(strong) / weights;
    double weak_along = along_stroke(weak), strong_along = along_stroke(strong);
    std::printf(
        "[ light choice ] before: light 0 alone, footprint mean %.5f, along the stroke "
        "%.5f; light 1 alone, footprint %.5f, along %.5f\n",
        weak_patch, weak_along, strong_patch, strong_along);
    // The patch shows light 0's highlight; the neutral field shows neither light's.
    EXPECT_GT(weak_patch, 10.0 * weak_along);
    EXPECT_GT(weak_patch, 4.0 * strong_patch);
    EXPECT_GT(weak_patch, 4.0 * strong_along);
}

TEST(LightChoice, AutoSpreadsTheVisibleHighlightOfTheWeakerLight) {
    Scene s = two_light_scene();
    Image weak_before = specular(with_only_light(s, 0));
    Image strong_before = specular(with_only_light(s, 1));

    // Scorers that do not use light_select: the per-vertex sum and the rendered footprint.
    std::vector<double> direct = per_vertex_scores(s, false);
    std::vector<double> rendered = {footprint_sum(weak_before), footprint_sum(strong_before)};

    Scene t = s;
    std::string line;
    std::vector<StrokeReport> rep =
        sculpt(t, file_of({stroke_with(StrokeLight::Kind::Auto)}), &line);
    ASSERT_EQ(rep.size(), 1u);
    const LightChoice &c = rep[0].choice;
    print("auto, engine scores:", c.scores);
    print("auto, per-vertex brute force:", direct);
    print("auto, rendered footprint (current):", rendered);
    ASSERT_EQ(c.scores.size(), 2u);
    EXPECT_EQ(rep[0].light, 0);
    EXPECT_EQ(c.best, 0);
    EXPECT_EQ(size_t(c.best), argmax(direct));
    EXPECT_EQ(size_t(c.best), argmax(rendered));
    for (size_t k = 0; k < 2; ++k)
        EXPECT_NEAR(c.scores[k], direct[k], 2e-3 * direct[argmax(direct)]) << k;
    // Light 0 wins by a wide margin although light 1 is 8× brighter.
    EXPECT_GT(c.score, 4.0 * c.runner_up_score);
    EXPECT_GT(rendered[0], 4.0 * rendered[1]);

    // The stroke spreads light 0's highlight along its path, not light 1's.
    double w0 = along_stroke(weak_before);
    double w1 = along_stroke(specular(with_only_light(t, 0)));
    double s0 = along_stroke(strong_before);
    double s1 = along_stroke(specular(with_only_light(t, 1)));
    std::printf(
        "[ light choice ] auto stroke, specular along the stroke: light 0 alone %.5f -> "
        "%.5f (x%.1f); light 1 alone %.5f -> %.5f (x%.2f)\n",
        w0, w1, w1 / w0, s0, s1, s1 / s0);
    EXPECT_GT(w1, 10.0 * w0);
    EXPECT_LT(s1, 2.0 * s0);
    EXPECT_GT(w1, 2.0 * s1);  // with both lights on, the spread highlight is light 0's

    std::printf("[ light choice ] %s\n", line.c_str());
    EXPECT_NE(line.find("light auto -> light 0"), std::string::npos) << line;
}

TEST(LightChoice, BrightestPicksTheLightWithTheStrongestAlignedHighlight) {
    Scene s = two_light_scene();
    std::vector<double> direct = per_vertex_scores(s, true);
    // Rendering brute force: align the whole view to light k, render light k alone.
    std::vector<double> rendered;
    for (int k = 0; k < 2; ++k) {
        Scene a = s;
        Stroke all;
        all.tool = Tool::AlignAll;
        all.light.kind = StrokeLight::Kind::Index;
        all.light.index = k;
        all.where = "test.json: views[0].strokes[0]";
        sculpt(a, file_of({all}));
        rendered.push_back(footprint_sum(specular(with_only_light(a, size_t(k)))));
    }

    Scene t = s;
    std::string line;
    std::vector<StrokeReport> rep =
        sculpt(t, file_of({stroke_with(StrokeLight::Kind::Brightest)}), &line);
    const LightChoice &c = rep[0].choice;
    print("brightest, engine scores:", c.scores);
    print("brightest, per-vertex brute force:", direct);
    print("brightest, rendered aligned footprint:", rendered);
    ASSERT_EQ(c.scores.size(), 2u);
    EXPECT_EQ(rep[0].light, 1);
    EXPECT_EQ(c.best, 1);
    EXPECT_EQ(size_t(c.best), argmax(direct));
    EXPECT_EQ(size_t(c.best), argmax(rendered));
    for (size_t k = 0; k < 2; ++k)
        EXPECT_NEAR(c.scores[k], direct[k], 2e-3 * direct[argmax(direct)]) << k;
    // Aligned, the 8× light gives roughly an 8× brighter highlight (same geometry turned
    // by 90°); the engine and the render agree on that ratio.
    double ratio_engine = c.scores[1] / c.scores[0], ratio_render = rendered[1] / rendered[0];
    std::printf(
        "[ light choice ] brightest: aligned ratio light 1 / light 0: engine %.3f, "
        "rendered %.3f\n",
        ratio_engine, ratio_render);
    EXPECT_GT(ratio_engine, 5.0);
    EXPECT_LT(ratio_engine, 11.0);
    EXPECT_NEAR(ratio_render, ratio_engine, 0.15 * ratio_engine);

    // The stroke spreads light 1's highlight.
    double s0 = along_stroke(specular(with_only_light(s, 1)));
    double s1 = along_stroke(specular(with_only_light(t, 1)));
    std::printf(
        "[ light choice ] brightest stroke, light 1 alone along the stroke %.5f -> %.5f "
        "(x%.1f)\n",
        s0, s1, s1 / s0);
    EXPECT_GT(s1, 10.0 * s0);
    std::printf("[ light choice ] %s\n", line.c_str());
    EXPECT_NE(line.find("light brightest -> light 1"), std::string::npos) << line;
}

TEST(LightChoice, AutoEachKeepsSpreadingTheHighlightItStartedOn) {
    Scene t = two_light_scene();
    std::vector<StrokeReport> rep = sculpt(t, file_of({stroke_with(StrokeLight::Kind::AutoEach)}));
    std::printf(
        "[ light choice ] auto_each: first choice %d, %zu of %zu stamps chose another "
        "light\n",
        rep[0].light, rep[0].light_switches, rep[0].stamps);
    EXPECT_EQ(rep[0].light, 0);
    EXPECT_EQ(rep[0].light_switches, 0u);
    EXPECT_GT(rep[0].stamps, 30u);
}

}  // namespace
}  // namespace microsculpt
