// tests/tracer/test_sculpt.cpp — the brush engine end to end with Embree visibility and the
// path tracer's specular-only AOV, measured from each stroke's own view (issue 3's
// "must show"): total alignment, the local brush, coloured lights, "brightest" against
// brute-force scorers (punctual lights and the studio environment; "auto" is tested in
// test_light_choice.cpp), erase, comb, smooth, suppress, multi-view editing, thread-count
// independence, the glTF round trip and bad input.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

#include "edit/brush.h"
#include "embree_scene.h"
#include "field/line_field.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "scene/mesh_topology.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "tracer/prepared_scene.h"
#include "tracer/render.h"
#include "tracer_support.h"
#include "util/error.h"
#include "util/rng.h"

namespace microsculpt {
namespace {

namespace fs = std::filesystem;

/// ../shared/data/<rel>, or "" after GTEST_SKIP (FAIL under MICROSCULPT_REQUIRE_SHARED=1).
std::string shared_data_path(const std::string &rel) {
    std::string p = std::string(MICROSCULPT_SOURCE_DIR) + "/../shared/data/" + rel;
    if (fs::exists(p)) return p;
    const char *req = std::getenv("MICROSCULPT_REQUIRE_SHARED");
    if (req && std::string(req) == "1") {
        ADD_FAILURE() << p << " is required (MICROSCULPT_REQUIRE_SHARED=1) but absent";
    }
    return "";
}

constexpr int kRes = 128;

using test::argmax;
using test::brushed_metal;
using test::distance_to;
using test::sculpt;

/// A unit sphere at the origin (UvTangent field: grooves along the parallels).
Scene sphere_scene(int rings = 128, const Material &mat = brushed_metal()) {
    Scene s;
    s.meshes.push_back(make_uv_sphere(1.f, rings, 2 * rings));
    s.meshes[0].material = 0;
    s.materials.push_back(mat);
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    return s;
}

Camera front_camera() {
    return Camera::look_at(Vec3f(0, 0, 4), Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
}

StrokeView make_view(const Camera &cam, std::vector<Stroke> strokes, int w = kRes, int h = kRes) {
    StrokeView v;
    v.name = "test";
    v.camera = cam;
    v.width = w;
    v.height = h;
    v.strokes = std::move(strokes);
    v.where = "test.json: views[0]";
    for (size_t i = 0; i < v.strokes.size(); ++i)
        v.strokes[i].where = v.where + ".strokes[" + std::to_string(i) + "]";
    return v;
}

StrokeFile make_file(std::vector<StrokeView> views) {
    StrokeFile f;
    f.path = "test.json";
    f.views = std::move(views);
    return f;
}

Stroke line_stroke(Tool tool, std::vector<Vec2f> pts, Float radius, Float hardness = 0.5f) {
    Stroke s;
    s.tool = tool;
    s.radius = radius;
    s.hardness = hardness;
    for (Vec2f p : pts) s.points.push_back({p, 1.f});
    return s;
}

Stroke with_light(Stroke s, int index) {
    s.light.kind = StrokeLight::Kind::Index;
    s.light.index = index;
    return s;
}

/// The specular-only AOV from `cam`, by default at 4 spp and kRes × kRes.
Image specular(const Scene &scene, const Camera &cam, int spp = 4, int w = kRes, int h = kRes) {
    return test::specular_aov(scene, cam, w, h, spp);
}

/// Mean (per channel) of the pixels within `radius` of the polyline.
Color3f mean_near(const Image &img, const std::vector<Vec2f> &pts, Float radius) {
    glm::dvec3 s(0.0);
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            if (distance_to(pts, x, y) <= radius) {
                s += glm::dvec3(img.rgb(x, y));
                ++n;
            }
    return n ? Color3f(s / double(n)) : Color3f(0.f);
}

double mean_lum(const Image &img) {
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) s += luminance(img.rgb(x, y));
    return s / (double(img.width()) * img.height());
}

void randomize_field(Mesh &m, uint64_t seed) {
    PCG32 rng(seed);
    for (size_t v = 0; v < m.vertex_count(); ++v) {
        Float a = 2.f * kPi * rng.next_float();
        Frame f = Frame::from_z(m.normals[v]);
        m.direction[v] = f.to_world(Vec3f(std::cos(a), std::sin(a), 0.f));
    }
    m.loaded_direction = m.direction;
}

TEST(Sculpt, TotalAlignmentLightsTheSphere) {
    Scene s = sphere_scene(96);
    randomize_field(s.meshes[0], 7);
    const Vec3f light_pos(2.5f, 2.f, 4.f);
    s.lights.push_back(Light::point(light_pos, Color3f(25.f)));
    Camera cam = front_camera();
    Image before = specular(s, cam);
    Stroke all;
    all.tool = Tool::AlignAll;
    all = with_light(all, 0);
    std::vector<StrokeReport> rep = sculpt(s, make_file({make_view(cam, {all})}));
    EXPECT_EQ(rep[0].stamps, 1u);
    EXPECT_GT(rep[0].vertices_touched, s.meshes[0].vertex_count() / 4);
    Image after = specular(s, cam);
    double mb = mean_lum(before), ma = mean_lum(after);
    std::printf("[ total alignment ] specular mean %.5f -> %.5f (x%.2f)\n", mb, ma, ma / mb);
    EXPECT_GE(ma, 5.0 * mb);

    // "Lights most of the lit pixels": of the sphere pixels facing the light, the share
    // whose specular reaches 10% of the image's 99th percentile.
    auto lit_share = [&](const Image &img) {
        std::vector<Float> vals;
        for (int y = 0; y < kRes; ++y)
            for (int x = 0; x < kRes; ++x) vals.push_back(luminance(img.rgb(x, y)));
        std::sort(vals.begin(), vals.end());
        Float p99 = vals[size_t(0.99 * double(vals.size()))];
        int lit = 0, bright = 0;
        for (int y = 0; y < kRes; ++y)
            for (int x = 0; x < kRes; ++x) {
                Ray r = cam.generate_ray(Vec2f(x + 0.5f, y + 0.5f), kRes, kRes);
                Float b = glm::dot(r.o, r.d), c = glm::dot(r.o, r.o) - 1.f;
                if (b * b - c <= 0) continue;
                Vec3f p = r.o + (-b - std::sqrt(b * b - c)) * r.d;
                if (glm::dot(p, glm::normalize(light_pos - p)) < 0.1f) continue;
                ++lit;
                bright += luminance(img.rgb(x, y)) >= 0.1f * p99;
            }
        return double(bright) / lit;
    };
    double sb = lit_share(before), sa = lit_share(after);
    std::printf("[ total alignment ] lit pixels with a highlight: %.1f%% -> %.1f%%\n", 100 * sb,
                100 * sa);
    EXPECT_GT(sa, 0.5);
}

TEST(Sculpt, LocalBrushRaisesTheFootprintAndLeavesTheRestBitIdentical) {
    Scene s = sphere_scene(128);
    s.lights.push_back(Light::point(Vec3f(-2.f, 2.5f, 4.f), Color3f(25.f)));
    Camera cam = front_camera();
    Image before = specular(s, cam);
    const std::vector<Vec2f> pts = {Vec2f(70, 50), Vec2f(82, 62), Vec2f(84, 78)};
    const Float radius = 8.f;
    Stroke st = with_light(line_stroke(Tool::Highlight, pts, radius, 0.5f), 0);
    std::vector<StrokeReport> rep = sculpt(s, make_file({make_view(cam, {st})}));
    EXPECT_GT(rep[0].vertices_touched, 100u);
    Image after = specular(s, cam);
    double in_b = luminance(mean_near(before, pts, radius)),
           in_a = luminance(mean_near(after, pts, radius));
    std::printf("[ local brush ] footprint specular mean %.5f -> %.5f (x%.2f)\n", in_b, in_a,
                in_a / in_b);
    EXPECT_GE(in_a, 3.0 * in_b);
    int far = 0, differ = 0, changed_near = 0;
    for (int y = 0; y < kRes; ++y)
        for (int x = 0; x < kRes; ++x) {
            bool same =
                std::memcmp(&before.at(x, y, 0), &after.at(x, y, 0), 3 * sizeof(Float)) == 0;
            if (distance_to(pts, x, y) > radius + 2.f) {
                ++far;
                differ += !same;
            } else {
                changed_near += !same;
            }
        }
    std::printf("[ local brush ] %d pixels farther than r+2: %d differ; %d changed near\n", far,
                differ, changed_near);
    EXPECT_EQ(differ, 0);
    EXPECT_GT(far, kRes * kRes / 2);
    EXPECT_GT(changed_near, 100);
}

TEST(Sculpt, RedAndBlueLightsGiveRedAndBlueHighlights) {
    Camera cam = front_camera();
    const std::vector<Vec2f> pts = {Vec2f(56, 58), Vec2f(72, 70)};
    Color3f region[2];
    for (int which = 0; which < 2; ++which) {
        Scene s = sphere_scene(96);
        s.lights.push_back(Light::point(Vec3f(-3.f, 2.f, 3.f), Color3f(20.f, 0.f, 0.f)));
        s.lights.push_back(Light::point(Vec3f(3.f, 2.f, 3.f), Color3f(0.f, 0.f, 20.f)));
        sculpt(s, make_file({make_view(
                      cam, {with_light(line_stroke(Tool::Highlight, pts, 10.f), which)})}));
        region[which] = mean_near(specular(s, cam), pts, 6.f);
    }
    std::printf("[ coloured lights ] light 0: R/B = %.2f; light 1: B/R = %.2f\n",
                region[0].x / region[0].z, region[1].z / region[1].x);
    EXPECT_GT(region[0].x, 3.f * region[0].z);
    EXPECT_GT(region[1].z, 3.f * region[1].x);
}

/// The brute-force score of DESIGN §5 for every candidate, written out directly: the
/// region is rebuilt from the camera (footprint, facing, Embree visibility from the eye,
/// falloff), the material comes from the BSDF wrapper, visibility from single occlusion
/// rays. `aligned` ("brightest"): the groove is u* = n × h of each candidate; else
/// ("auto") the field as it is.
std::vector<double> brute_force_scores(const Scene &scene, const std::vector<LightCandidate> &cands,
                                       const Camera &cam, Vec2f centre, Float radius,
                                       Float hardness, bool aligned = true) {
    std::vector<InstanceGeometry> geom = build_world_geometry(scene);
    EmbreeScene bvh(scene, geom);
    Bounds3f b = scene.bounds();
    Float eps = 1e-4f * glm::length(b.diagonal());
    std::vector<double> scores(cands.size(), 0.0);
    for (const InstanceGeometry &g : geom) {
        const Mesh &mesh = scene.meshes[size_t(g.mesh)];
        MeshTopology topo(mesh);
        for (uint32_t v : topo.representatives()) {
            Vec3f p = g.positions[v], n = g.normals[v];
            Vec2f film;
            Float depth;
            if (!cam.project(p, kRes, kRes, &film, &depth)) continue;
            Float d = glm::length(film - centre);
            if (!(d < radius) || glm::dot(n, cam.eye - p) <= 0) continue;
            RayQuery eye_ray;
            eye_ray.o = cam.eye;
            eye_ray.d = glm::normalize(p - cam.eye);
            eye_ray.tmax = glm::length(p - cam.eye) * (1 - 1e-4f);
            if (bvh.occluded1(eye_ray)) continue;
            Float w = brush_falloff(d / radius, hardness);
            Vec3f wo = glm::normalize(cam.eye - p);
            for (size_t k = 0; k < cands.size(); ++k) {
                std::optional<LightSample> ls = candidate_incident(scene, cands[k], p);
                if (!ls || glm::dot(n, ls->wi) <= 0) continue;
                Vec3f h = glm::normalize(ls->wi + wo);
                const Vec3f &cur = g.direction[v];
                Vec3f u = aligned ? glm::normalize(glm::cross(n, h))
                                  : glm::normalize(cur - glm::dot(cur, n) * n);
                BSDF bsdf(Frame::from_xz(u, n), vertex_bxdf(scene, mesh, v));
                Color3f f = bsdf.eval_specular(wo, ls->wi);
                RayQuery sh;
                sh.o = p + eps * n;
                sh.d = ls->wi;
                sh.tmax = std::isfinite(ls->dist) ? ls->dist - 2 * eps : kInfinity;
                if (bvh.occluded1(sh)) continue;
                scores[k] += w * luminance(ls->Li * f) * glm::dot(n, ls->wi);
            }
        }
    }
    return scores;
}

/// Two spheres: the region lies on the big one, the small one shadows part of it from
/// some lights, so visibility matters to the score.
Scene two_sphere_scene() {
    Scene s = sphere_scene(96);
    s.meshes.push_back(make_uv_sphere(0.35f, 32, 64));
    s.meshes[1].material = 0;
    s.instances.push_back(Instance{1, glm::translate(Mat4f(1.f), Vec3f(0.9f, 0.9f, 1.1f)), -1});
    return s;
}

TEST(Sculpt, BrightestAgreesWithBruteForceForPunctualLights) {
    Scene s = two_sphere_scene();
    // 0: bright but grazing for the region; 1: moderate, well placed; 2: blocked by the
    // small sphere; 3: a directional light from below-left.
    s.lights.push_back(Light::point(Vec3f(-4.f, 0.3f, -0.5f), Color3f(60.f)));
    s.lights.push_back(Light::point(Vec3f(1.f, 1.5f, 4.f), Color3f(12.f, 10.f, 8.f)));
    s.lights.push_back(Light::point(Vec3f(2.4f, 2.4f, 2.9f), Color3f(40.f)));
    s.lights.push_back(Light::directional(Vec3f(-0.5f, -0.3f, 1.f), Color3f(1.5f)));
    Camera cam = front_camera();
    const Vec2f centre(70, 58);
    const Float radius = 9.f;
    Stroke st = line_stroke(Tool::Highlight, {centre}, radius, 0.5f);
    st.light.kind = StrokeLight::Kind::Brightest;
    Scene auto_scene = s;
    PreparedScene queries(auto_scene);
    BrushEngine engine(auto_scene, queries);
    std::vector<StrokeReport> rep = engine.apply(make_file({make_view(cam, {st})}));
    const LightChoice &c = rep[0].choice;
    std::vector<double> brute =
        brute_force_scores(s, engine.candidates(), cam, centre, radius, 0.5f);
    std::printf("[ brightest, punctual ] engine scores:");
    for (double v : c.scores) std::printf(" %.5g", v);
    std::printf("\n[ brightest, punctual ] brute-force:  ");
    for (double v : brute) std::printf(" %.5g", v);
    ASSERT_EQ(brute.size(), c.scores.size());
    EXPECT_EQ(size_t(c.best), argmax(brute));
    for (size_t k = 0; k < brute.size(); ++k)
        EXPECT_NEAR(c.scores[k], brute[k], 2e-3 * std::max(brute[argmax(brute)], 1e-12)) << k;

    // Rendering brute force: align the region to each light in turn; the brightest
    // specular footprint comes from the light "brightest" picked.
    std::vector<double> rendered;
    for (size_t k = 0; k < s.lights.size(); ++k) {
        Scene t = s;
        sculpt(t, make_file({make_view(cam, {with_light(st, int(k))})}));
        rendered.push_back(luminance(mean_near(specular(t, cam), {centre}, 0.5f * radius)));
    }
    std::printf("\n[ brightest, punctual ] rendered footprint means:");
    for (double v : rendered) std::printf(" %.5g", v);
    std::printf("  -> brightest chose %d, runner-up %d\n", c.best, c.runner_up);
    EXPECT_EQ(size_t(c.best), argmax(rendered));
    EXPECT_GT(c.score, c.runner_up_score);
}

TEST(Sculpt, AutoAgreesWithBruteForceForPunctualLights) {
    // The same lights as above, scored with the sphere's own field (grooves along the
    // parallels) and with a random one: the contribution now, visibility included.
    for (int field = 0; field < 2; ++field) {
        Scene s = two_sphere_scene();
        if (field == 1) randomize_field(s.meshes[0], 11);
        s.lights.push_back(Light::point(Vec3f(-4.f, 0.3f, -0.5f), Color3f(60.f)));
        s.lights.push_back(Light::point(Vec3f(1.f, 1.5f, 4.f), Color3f(12.f, 10.f, 8.f)));
        s.lights.push_back(Light::point(Vec3f(2.4f, 2.4f, 2.9f), Color3f(40.f)));
        s.lights.push_back(Light::directional(Vec3f(-0.5f, -0.3f, 1.f), Color3f(1.5f)));
        Camera cam = front_camera();
        const Vec2f centre(70, 58);
        Scene t = s;
        PreparedScene queries(t);
        BrushEngine engine(t, queries);
        std::vector<StrokeReport> rep = engine.apply(
            make_file({make_view(cam, {line_stroke(Tool::Highlight, {centre}, 9.f, 0.5f)})}));
        const LightChoice &c = rep[0].choice;
        std::vector<double> brute =
            brute_force_scores(s, engine.candidates(), cam, centre, 9.f, 0.5f, false);
        std::printf("[ auto, punctual, %s field ] engine:", field ? "random" : "parallels");
        for (double v : c.scores) std::printf(" %.5g", v);
        std::printf("; brute force:");
        for (double v : brute) std::printf(" %.5g", v);
        std::printf(" -> chose %d\n", c.best);
        ASSERT_EQ(brute.size(), c.scores.size());
        EXPECT_EQ(size_t(c.best), argmax(brute));
        for (size_t k = 0; k < brute.size(); ++k)
            EXPECT_NEAR(c.scores[k], brute[k], 2e-3 * std::max(brute[argmax(brute)], 1e-12)) << k;
    }
}

TEST(Sculpt, AutoAndBrightestAgreeWithBruteForceWithTheStudioEnvironment) {
    std::string env = shared_data_path("env/studio_small_03_1k.hdr");
    if (env.empty()) GTEST_SKIP() << "../shared/data/env/studio_small_03_1k.hdr not present";
    Scene s = two_sphere_scene();
    s.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(env));
    s.lights.push_back(Light::point(Vec3f(-2.f, 2.f, 3.f), Color3f(3.f)));
    Camera cam = front_camera();
    const Float radius = 9.f;
    for (StrokeLight::Kind kind : {StrokeLight::Kind::Brightest, StrokeLight::Kind::Auto})
        for (Vec2f centre : {Vec2f(70, 58), Vec2f(45, 80), Vec2f(64, 40)}) {
            Scene t = s;
            PreparedScene queries(t);
            BrushEngine engine(t, queries);
            Stroke st = line_stroke(Tool::Highlight, {centre}, radius);
            st.light.kind = kind;
            std::vector<StrokeReport> rep = engine.apply(make_file({make_view(cam, {st})}));
            const LightChoice &c = rep[0].choice;
            std::vector<double> brute =
                brute_force_scores(s, engine.candidates(), cam, centre, radius, 0.5f,
                                   kind == StrokeLight::Kind::Brightest);
            std::printf(
                "[ %s, studio env ] at (%.0f, %.0f): %zu candidates, chose #%d %s "
                "(%.4g), runner-up #%d (%.4g); brute force picks #%zu (%.4g)\n",
                to_string(kind), double(centre.x), double(centre.y), engine.candidates().size(),
                c.best, describe_candidate(s, engine.candidates()[size_t(c.best)]).c_str(), c.score,
                c.runner_up, c.runner_up_score, argmax(brute), brute[argmax(brute)]);
            EXPECT_GT(engine.candidates().size(), 3u);
            EXPECT_EQ(engine.candidates()[0].kind, LightCandidate::Kind::Punctual);
            EXPECT_EQ(engine.candidates()[1].kind, LightCandidate::Kind::Environment);
            EXPECT_EQ(size_t(c.best), argmax(brute));
            for (size_t k = 0; k < brute.size(); ++k)
                EXPECT_NEAR(c.scores[k], brute[k], 2e-3 * brute[argmax(brute)]) << k;
        }
}

TEST(Sculpt, EraseRestoresTheLoadedFieldExactly) {
    Scene s = sphere_scene(96);
    s.lights.push_back(Light::point(Vec3f(2.f, 2.f, 4.f), Color3f(20.f)));
    Camera cam = front_camera();
    Stroke hl = with_light(line_stroke(Tool::Highlight, {Vec2f(40, 64), Vec2f(90, 64)}, 14.f), 0);
    Stroke er = line_stroke(Tool::Erase, {Vec2f(64, 64)}, 30.f, 0.6f);
    sculpt(s, make_file({make_view(cam, {hl, er})}));
    const Mesh &m = s.meshes[0];
    std::vector<InstanceGeometry> geom = build_world_geometry(s);
    EmbreeScene bvh(s, geom);
    size_t exact = 0, kept = 0;
    for (uint32_t v = 0; v < m.vertex_count(); ++v) {
        Vec2f film;
        Float depth;
        Vec3f p = geom[0].positions[v];
        if (!cam.project(p, kRes, kRes, &film, &depth)) continue;
        Float d = glm::length(film - Vec2f(64, 64));
        bool facing = glm::dot(geom[0].normals[v], cam.eye - p) > 1e-3f;
        if (d < 0.6f * 30.f - 0.01f && facing) {
            EXPECT_EQ(std::memcmp(&m.direction[v], &m.loaded_direction[v], sizeof(Vec3f)), 0) << v;
            ++exact;
        } else if (d > 30.f && glm::length(film - Vec2f(40, 64)) < 13.f) {
            kept += m.direction[v] != m.loaded_direction[v];  // the highlight outside
        }
    }
    std::printf("[ erase ] %zu vertices restored bit-exactly; %zu edits outside kept\n", exact,
                kept);
    EXPECT_GT(exact, 150u);
    EXPECT_GT(kept, 10u);
}

/// A plane of side 2 facing the camera (+Z) at the origin.
Scene facing_plane(int n = 96) {
    Scene s;
    s.meshes.push_back(make_plane(2.f, n));
    s.meshes[0].material = 0;
    s.materials.push_back(brushed_metal());
    s.instances.push_back(Instance{0, glm::rotate(Mat4f(1.f), radians(90.f), Vec3f(1, 0, 0)), -1});
    return s;
}

TEST(Sculpt, CombAlignsGroovesWithTheStroke) {
    Scene s = facing_plane();
    randomize_field(s.meshes[0], 3);
    Camera cam = Camera::look_at(Vec3f(0, 0, 3.2f), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
    const std::vector<Vec2f> pts = {Vec2f(30, 40), Vec2f(90, 75), Vec2f(100, 110)};
    const Float radius = 10.f, hardness = 0.6f;
    sculpt(s, make_file({make_view(cam, {line_stroke(Tool::Comb, pts, radius, hardness)})}));
    std::vector<InstanceGeometry> geom = build_world_geometry(s);
    double worst = 0;
    size_t checked = 0;
    for (uint32_t v = 0; v < s.meshes[0].vertex_count(); ++v) {
        Vec3f p = geom[0].positions[v];
        Vec3f u = glm::normalize(Mat3f(s.instances[0].to_world) * s.meshes[0].direction[v]);
        Vec2f f0, f1;
        Float depth;
        cam.project(p, kRes, kRes, &f0, &depth);
        // Fully combed: within hardness·radius of a segment's interior (not at corners).
        for (size_t i = 0; i + 1 < pts.size(); ++i) {
            Vec2f a = pts[i], b = pts[i + 1];
            Float t = glm::dot(f0 - a, b - a) / glm::dot(b - a, b - a);
            if (t < 0.2f || t > 0.8f) continue;
            if (glm::length(f0 - (a + t * (b - a))) > hardness * radius - 0.5f) continue;
            cam.project(p + 1e-3f * u, kRes, kRes, &f1, &depth);
            Vec2f su = glm::normalize(f1 - f0), sd = glm::normalize(b - a);
            double ang = degrees(std::acos(std::min(1.f, std::abs(glm::dot(su, sd)))));
            worst = std::max(worst, ang);
            ++checked;
        }
    }
    std::printf("[ comb ] %zu vertices, worst screen angle to the stroke %.4f deg\n", checked,
                worst);
    EXPECT_GT(checked, 200u);
    EXPECT_LT(worst, 2.0);
}

TEST(Sculpt, SmoothLowersTheDirichletEnergyEveryIteration) {
    Scene s = facing_plane(64);
    randomize_field(s.meshes[0], 5);
    Camera cam = Camera::look_at(Vec3f(0, 0, 3.2f), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
    Stroke sm = line_stroke(Tool::Smooth, {Vec2f(20, 30), Vec2f(108, 60), Vec2f(40, 100)}, 16.f);
    MeshTopology topo(s.meshes[0]);
    double e = dirichlet_energy(s.meshes[0], topo);
    std::printf("[ smooth ] energy %.2f", e);
    for (int it = 0; it < 6; ++it) {
        PreparedScene queries(s);
        BrushEngine engine(s, queries);
        engine.apply(make_file({make_view(cam, {sm})}));
        double next = dirichlet_energy(s.meshes[0], topo);
        std::printf(" -> %.2f", next);
        EXPECT_LT(next, e) << "iteration " << it;
        e = next;
    }
    std::printf("\n");
}

TEST(Sculpt, SuppressLowersTheHighlight) {
    Scene s = sphere_scene(96);
    s.lights.push_back(Light::point(Vec3f(1.5f, 1.5f, 4.f), Color3f(25.f)));
    Camera cam = front_camera();
    Stroke all;
    all.tool = Tool::AlignAll;
    all = with_light(all, 0);
    sculpt(s, make_file({make_view(cam, {all})}));
    Image before = specular(s, cam);
    const std::vector<Vec2f> pts = {Vec2f(66, 52), Vec2f(80, 64)};
    sculpt(s, make_file({make_view(cam, {line_stroke(Tool::Suppress, pts, 12.f)})}));
    Image after = specular(s, cam);
    double b = luminance(mean_near(before, pts, 6.f)), a = luminance(mean_near(after, pts, 6.f));
    std::printf("[ suppress ] footprint specular mean %.5f -> %.5f (x%.3f)\n", b, a, a / b);
    EXPECT_LT(a, 0.5 * b);
}

TEST(Sculpt, SecondViewEditsOnlyWhatItSees) {
    Scene s = two_sphere_scene();
    s.lights.push_back(Light::point(Vec3f(0.f, 4.f, 4.f), Color3f(20.f)));
    Camera front = front_camera();
    // From the right and above: the small sphere hides part of the big one.
    Camera side =
        Camera::look_at(Vec3f(3.2f, 2.4f, 2.8f), Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
    Stroke a = with_light(line_stroke(Tool::Highlight, {Vec2f(40, 70), Vec2f(60, 80)}, 10.f), 0);
    Stroke b =
        with_light(line_stroke(Tool::Highlight, {Vec2f(50, 50), Vec2f(80, 75)}, 22.f, 0.9f), 0);
    StrokeView v0 = make_view(front, {a}), v1 = make_view(side, {b});
    v1.name = "side";
    v1.where = "test.json: views[1]";
    Scene only_front = s, both = s;
    sculpt(only_front, make_file({v0}));
    std::vector<StrokeReport> rep = sculpt(both, make_file({v0, v1}));
    ASSERT_EQ(rep.size(), 2u);
    EXPECT_EQ(rep[1].view, 1);
    EXPECT_EQ(rep[1].view_name, "side");
    std::vector<InstanceGeometry> geom = build_world_geometry(s);
    EmbreeScene bvh(s, geom);
    size_t changed = 0, hidden_in_footprint = 0;
    for (size_t i = 0; i < s.instances.size(); ++i) {
        const Mesh &m1 = only_front.meshes[size_t(geom[i].mesh)];
        const Mesh &m2 = both.meshes[size_t(geom[i].mesh)];
        for (uint32_t v = 0; v < m1.vertex_count(); ++v) {
            Vec3f p = geom[i].positions[v];
            Vec2f film;
            Float depth;
            bool in = side.project(p, kRes, kRes, &film, &depth) &&
                      distance_to({Vec2f(50, 50), Vec2f(80, 75)}, int(film.x), int(film.y)) < 24.f;
            bool facing = glm::dot(geom[i].normals[v], side.eye - p) > 0;
            RayQuery q;
            q.o = side.eye;
            q.d = glm::normalize(p - side.eye);
            q.tmax = glm::length(p - side.eye) * (1 - 1e-4f);
            bool visible = !bvh.occluded1(q);
            if (m1.direction[v] != m2.direction[v]) {
                ++changed;
                EXPECT_TRUE(in && facing && visible) << i << " " << v;
            } else if (in && facing && !visible) {
                ++hidden_in_footprint;
            }
        }
    }
    std::printf(
        "[ multi-view ] second view changed %zu vertices; %zu hidden ones in its "
        "footprint left alone\n",
        changed, hidden_in_footprint);
    EXPECT_GT(changed, 200u);
    EXPECT_GT(hidden_in_footprint, 50u);
}

/// The built-in demo scene and stroke file, written to a temporary folder.
struct DemoFixture {
    fs::path dir;
    Scene scene;
    StrokeFile strokes;
    DemoFixture() {
        dir = fs::temp_directory_path() /
              ("microsculpt-sculpt-test-" + std::to_string(getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
        DemoScenePaths p = write_demo_scene(dir.string());
        scene = load_gltf(p.gltf);
        scene.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(p.environment));
        strokes = load_strokes(std::string(MICROSCULPT_SOURCE_DIR) + "/scenes/demo/strokes.json");
    }
    ~DemoFixture() { fs::remove_all(dir); }
};

TEST(Sculpt, SameFieldBitsWithOneAndThreeThreads) {
    // 1 thread against 3 real ones (Threads raises TBB's limit, so a 1-core runner
    // interleaves them instead of running 1 against 1).
    microsculpt::test::Threads three(3);
    ASSERT_TRUE(three.all_ran());
    DemoFixture demo;
    Scene a = demo.scene, b = demo.scene;
    std::vector<StrokeReport> ra = sculpt(a, demo.strokes, 1);
    std::vector<StrokeReport> rb = sculpt(b, demo.strokes, 3);
    ASSERT_EQ(ra.size(), rb.size());
    size_t edited = 0;
    for (size_t m = 0; m < a.meshes.size(); ++m) {
        const Mesh &ma = a.meshes[m], &mb = b.meshes[m];
        EXPECT_EQ(ma.field_edited, mb.field_edited);
        edited += ma.field_edited;
        EXPECT_EQ(std::memcmp(ma.direction.data(), mb.direction.data(),
                              ma.direction.size() * sizeof(Vec3f)),
                  0)
            << ma.name;
        EXPECT_EQ(
            std::memcmp(ma.strength.data(), mb.strength.data(), ma.strength.size() * sizeof(Float)),
            0)
            << ma.name;
    }
    for (size_t i = 0; i < ra.size(); ++i) {
        EXPECT_EQ(ra[i].vertices_touched, rb[i].vertices_touched);
        EXPECT_EQ(ra[i].light, rb[i].light);
        EXPECT_EQ(ra[i].choice.score, rb[i].choice.score);
        EXPECT_GT(ra[i].vertices_touched, 0u) << format_report(a, {}, ra[i]);
    }
    EXPECT_EQ(edited, 3u);  // sphere, disc, torus; not the floor
}

TEST(Sculpt, SavedGltfReloadsToTheSameField) {
    DemoFixture demo;
    Scene s = demo.scene;
    sculpt(s, demo.strokes);
    std::string out = (demo.dir / "sculpted.gltf").string();
    save_gltf(s, out);
    Scene back = load_gltf(out);
    ASSERT_EQ(back.meshes.size(), s.meshes.size());
    for (size_t m = 0; m < s.meshes.size(); ++m) {
        const Mesh &a = s.meshes[m], &b = back.meshes[m];
        ASSERT_EQ(a.vertex_count(), b.vertex_count());
        if (!a.field_edited) continue;
        EXPECT_EQ(b.field_source, FieldSource::MicrosculptAttribute) << a.name;
        double worst = 0;
        for (size_t v = 0; v < a.vertex_count(); ++v) {
            worst = std::max(worst, double(glm::length(a.direction[v] - b.direction[v])));
            EXPECT_EQ(a.strength[v], b.strength[v]);
        }
        std::printf("[ glTF round trip ] %s: %zu vertices, largest direction change %.2e\n",
                    a.name.c_str(), a.vertex_count(), worst);
        EXPECT_LT(worst, 1e-6) << a.name;
        // A second sculpt starts from the saved field (and erase goes back to it).
        EXPECT_EQ(b.loaded_direction, b.direction);
    }
}

TEST(Sculpt, BadInputFailsBeforeAnyEdit) {
    DemoFixture demo;
    auto fails = [&](const std::string &text, const std::string &needle) {
        Scene s = demo.scene;
        try {
            StrokeFile f = parse_strokes(text, "bad.json");
            sculpt(s, f);
        } catch (const Error &e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
            for (const Mesh &m : s.meshes) EXPECT_FALSE(m.field_edited);
            return;
        }
        ADD_FAILURE() << "no error for " << text;
    };
    const std::string head = R"({"microsculpt_strokes": 1, "views": [)";
    const std::string good = R"({"camera": "front", "width": 64, "height": 36, "strokes": [
        {"tool": "highlight", "light": 0, "points": [[20, 20]]}]})";
    fails(head + good + R"(, {"camera": "nope", "width": 64, "height": 36, "strokes": []}]})",
          "bad.json: views[1].camera: no camera named 'nope'");
    fails(head + good + R"(, {"camera": "front", "width": 64, "height": 36, "strokes": [
          {"tool": "highlight", "light": 3, "points": [[20, 20]]}]}]})",
          "bad.json: views[1].strokes[0].light: index 3 out of range (the scene has 1 light)");
    fails(head + R"({"camera": "front", "width": 64, "height": 36, "strokes": [
          {"tool": "smear", "points": [[1, 1]]}]}]})",
          "bad.json: views[0].strokes[0].tool: unknown tool 'smear'");
    fails(head + R"({"camera": "front", "width": 64, "height": 36, "strokes": [
          {"tool": "highlight", "points": [[1, NaN]]}]}]})",
          "bad.json: malformed JSON at line 2");
    // Points outside the image are clipped, not an error.
    Scene s = demo.scene;
    std::vector<StrokeReport> rep = sculpt(s, parse_strokes(head + R"({"camera": "front",
        "width": 64, "height": 36, "strokes": [{"tool": "highlight", "light": 0,
        "points": [[-500, -500], [-400, -300], [25, 19]]}]}]})",
                                                            "ok.json"));
    EXPECT_GT(rep[0].stamps, 100u);
    EXPECT_GT(rep[0].vertices_touched, 0u);
}

}  // namespace
}  // namespace microsculpt
