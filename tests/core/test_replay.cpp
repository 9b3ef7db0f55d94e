// tests/core/test_replay.cpp — the one stroke replay (edit/replay.h) on a plane seen from
// above, with fake ray queries (nothing is occluded): a highlight stroke turns the field
// under it to the ideal groove u* = normalize(n × h) computed here from the geometry; the
// report lines and light descriptions; every check runs before the first edit (and in the
// documented order); strokes replayed one at a time through one engine give the bits of
// one replay of them all; the field choice; verbose summaries.
#include <gtest/gtest.h>

#include <string>

#include "edit/replay.h"
#include "edit_fixtures.h"
#include "scene/field_state.h"
#include "scene/procedural.h"
#include "util/error.h"

namespace microsculpt {
namespace {

using test::brushed_metal;
using test::NoOccluders;

const Vec3f kLight(0.6f, 2.f, 0.5f);
const Vec3f kEye(0.f, 3.f, 0.f);

/// A 2 × 2 plane at y = 0 facing +Y (33 × 33 vertices, UVs), brushed metal, one point
/// light 'key' above it.
Scene plane_scene() {
    Scene s;
    s.meshes.push_back(make_plane(2.f, 32));
    s.meshes[0].name = "plane/0";
    s.materials.push_back(brushed_metal());
    s.meshes[0].material = 0;
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    Light key = Light::point(kLight, Color3f(10.f));
    key.name = "key";
    s.lights.push_back(key);
    return s;
}

/// A one-view file looking straight down at the plane (64 × 64, the plane's centre at the
/// image centre) around the given stroke objects.
std::string file_text(const std::string &strokes, const std::string &camera = "") {
    const std::string cam =
        camera.empty()
            ? R"({"eye": [0, 3, 0], "target": [0, 0, 0], "up": [0, 0, -1], "yfov_deg": 60})"
            : camera;
    return R"({"microsculpt_strokes": 1, "views": [{"name": "top", "camera": )" + cam +
           R"(, "width": 64, "height": 64, "strokes": [)" + strokes + "]}]}";
}

ReplayOptions vertex_field() {
    ReplayOptions o;
    o.field.mode = FieldChoice::Mode::Vertex;
    return o;
}

std::string error_of(Scene &scene, const std::string &text, const ReplayOptions &o) {
    NoOccluders none;
    try {
        replay_strokes(scene, parse_strokes(text, "strokes.json"), o, none);
    } catch (const Error &e) {
        return e.what();
    }
    return "(no error)";
}

uint32_t vertex_nearest(const Mesh &m, const Vec3f &p) {
    uint32_t best = 0;
    for (uint32_t v = 1; v < m.vertex_count(); ++v)
        if (glm::length(m.positions[v] - p) < glm::length(m.positions[best] - p)) best = v;
    return best;
}

const char *const kHighlight =
    R"({"tool": "highlight", "light": 0, "radius": 6, "hardness": 1, "points": [[32, 32]]})";

TEST(Replay, HighlightTurnsTheFieldToTheIdealGroove) {
    Scene scene = plane_scene();
    // The vertex under the stamp's centre, inside hardness·radius: weight 1, so its groove
    // becomes the ideal one for the light seen from the eye: u* = normalize(n × h).
    const Mesh &m = scene.meshes[0];
    const uint32_t v = vertex_nearest(m, Vec3f(0.f));
    const Vec3f p = m.positions[v], n(0, 1, 0);
    const Vec3f h = glm::normalize(glm::normalize(kLight - p) + glm::normalize(kEye - p));
    const Vec3f ideal = glm::normalize(glm::cross(n, h));
    ASSERT_LT(std::fabs(glm::dot(glm::normalize(m.direction[v]), ideal)), 0.9);  // not yet
    NoOccluders none;
    ReplayResult r = replay_strokes(scene, parse_strokes(file_text(kHighlight), "strokes.json"),
                                    vertex_field(), none);
    EXPECT_NEAR(std::fabs(glm::dot(glm::normalize(m.direction[v]), ideal)), 1.0, 1e-4);
    EXPECT_TRUE(m.field_edited);

    ASSERT_EQ(r.reports.size(), 1u);
    EXPECT_EQ(r.reports[0].stamps, 1u);
    EXPECT_GT(r.reports[0].vertices_touched, 10u);
    ASSERT_EQ(r.summaries.size(), 1u);
    EXPECT_EQ(r.summaries[0].rfind("view 0 'top' stroke 0 highlight: 1 stamp, ", 0), 0u)
        << r.summaries[0];
    EXPECT_NE(r.summaries[0].find("light 0 'key' (point)"), std::string::npos);
    EXPECT_EQ(r.light_descriptions, std::vector<std::string>{"light 0 'key' (point)"});
    EXPECT_EQ(r.candidate_descriptions, std::vector<std::string>{"light 0 'key' (point)"});
    EXPECT_GE(r.seconds, 0.0);
}

TEST(Replay, LightDescriptionsOnlyForStrokesThatUsedALight) {
    Scene scene = plane_scene();
    NoOccluders none;
    const std::string strokes =
        R"({"tool": "comb", "radius": 5, "points": [[20, 32], [44, 32]]},)"
        R"({"tool": "highlight", "light": "auto", "radius": 4, "points": [[-500, -500]]},)"
        R"({"tool": "highlight", "light": {"direction": [0, 1, 0]}, "points": [[32, 32]]})";
    ReplayResult r =
        replay_strokes(scene, parse_strokes(file_text(strokes), "s.json"), vertex_field(), none);
    ASSERT_EQ(r.light_descriptions.size(), 3u);
    EXPECT_EQ(r.light_descriptions[0], "");  // comb takes no light
    EXPECT_EQ(r.light_descriptions[1], "");  // "auto" outside the image: nothing to choose
    EXPECT_NE(r.summaries[1].find("light auto: nothing chosen"), std::string::npos)
        << r.summaries[1];
    EXPECT_EQ(r.light_descriptions[2], "direction (0.000, 1.000, 0.000)");
}

TEST(Replay, VerboseSummariesListEveryCandidatesScore) {
    Scene scene = plane_scene();
    NoOccluders none;
    ReplayOptions o = vertex_field();
    o.verbose = true;
    ReplayResult r = replay_strokes(
        scene,
        parse_strokes(
            file_text(
                R"({"tool": "highlight", "light": "auto", "radius": 6, "points": [[32, 32]]})"),
            "s.json"),
        o, none);
    ASSERT_EQ(r.summaries.size(), 1u);
    EXPECT_NE(r.summaries[0].find("light auto -> light 0 'key' (point) score "), std::string::npos);
    EXPECT_NE(r.summaries[0].find("\n    candidate 0: light 0 'key' (point) score "),
              std::string::npos)
        << r.summaries[0];
}

TEST(Replay, EveryCheckComesBeforeTheFirstEdit) {
    const ReplayOptions vertex = vertex_field();
    struct Case {
        std::string text, needle;
    } cases[] = {
        {file_text(kHighlight, R"("side")"),
         "strokes.json: views[0].camera: no camera named 'side'"},
        {file_text(
             R"({"tool": "highlight", "radius": 6, "points": [[32, 32]]}, {"tool": "highlight", "light": 3, "points": [[1, 1]]})"),
         "strokes.json: views[0].strokes[1].light: index 3 out of range (the scene has 1 light)"},
        {file_text(kHighlight, R"({"eye": [2e15, 3, 0], "target": [0, 0, 0], "up": [0, 0, -1]})"),
         "strokes.json: views[0].camera: eye and target must lie within"},
    };
    for (const Case &c : cases) {
        Scene scene = plane_scene();
        const std::string before = field_hash(scene);
        EXPECT_NE(error_of(scene, c.text, vertex).find(c.needle), std::string::npos)
            << error_of(scene, c.text, vertex);
        EXPECT_EQ(field_hash(scene), before) << c.needle;
        EXPECT_FALSE(scene.meshes[0].field_edited);
    }
    // A texture field on a mesh without UVs is refused before any edit, and a bad camera
    // (step 1) is reported before it (step 3).
    Scene scene = plane_scene();
    scene.meshes[0].uv0.clear();
    ReplayOptions texture;
    texture.field.mode = FieldChoice::Mode::Texture;
    const std::string before = field_hash(scene);
    EXPECT_NE(error_of(scene, file_text(kHighlight), texture).find("TEXCOORD_0"), std::string::npos)
        << error_of(scene, file_text(kHighlight), texture);
    EXPECT_NE(
        error_of(scene, file_text(kHighlight, R"("side")"), texture).find("no camera named 'side'"),
        std::string::npos);
    EXPECT_EQ(field_hash(scene), before);
    EXPECT_TRUE(scene.meshes[0].texture_field.empty());
}

TEST(Replay, TextureFieldChoice) {
    Scene scene = plane_scene();
    NoOccluders none;
    ReplayOptions o;
    o.field.mode = FieldChoice::Mode::Texture;
    o.field.size = 32;
    const std::vector<Vec3f> directions = scene.meshes[0].direction;
    ReplayResult r = replay_strokes(scene, parse_strokes(file_text(kHighlight), "s.json"), o, none);
    EXPECT_EQ(scene.meshes[0].texture_field.width, 32);
    ASSERT_EQ(r.reports.size(), 1u);
    EXPECT_EQ(r.reports[0].vertices_touched, 0u);
    EXPECT_GT(r.reports[0].texels_touched, 10u);
    EXPECT_EQ(scene.meshes[0].direction, directions);  // the texels were edited, not these
}

/// Strokes of every kind, one at a time through one engine (as `serve` applies them), give
/// the field bits of one replay of the whole file — on a vertex and on a texture field.
TEST(Replay, OneStrokeAtATimeThroughOneEngineEqualsOneReplay) {
    const std::vector<std::string> strokes = {
        kHighlight,
        R"({"tool": "comb", "radius": 8, "hardness": 0.6, "points": [[10, 40], [30, 20], [50, 44]]})",
        R"({"tool": "smooth", "radius": 10, "points": [[30, 30]]})",
        R"({"tool": "highlight", "light": "auto_each", "radius": 5, "points": [[10, 10], [50, 50]]})",
        R"({"tool": "suppress", "light": "brightest", "radius": 6, "points": [[40, 20]]})",
        R"({"tool": "strength", "value": 0.3, "radius": 6, "points": [[20, 50]]})",
        R"({"tool": "erase", "radius": 4, "points": [[32, 32]]})",
        R"({"tool": "align_all", "light": 0, "strength": 0.5})",
    };
    for (FieldChoice::Mode mode : {FieldChoice::Mode::Vertex, FieldChoice::Mode::Texture}) {
        ReplayOptions o;
        o.field.mode = mode;
        o.field.size = mode == FieldChoice::Mode::Texture ? 48 : 0;
        NoOccluders none;
        std::string all;
        for (const std::string &s : strokes) all += (all.empty() ? "" : ",") + s;
        Scene whole = plane_scene();
        ReplayResult r = replay_strokes(whole, parse_strokes(file_text(all), "s.json"), o, none);

        Scene one_by_one = plane_scene();
        apply_field_choice(one_by_one, o.field);
        BrushEngine engine(one_by_one, none, o.brush);
        std::vector<std::string> summaries;
        for (const std::string &s : strokes) {
            ReplayResult one =
                replay_strokes(one_by_one, engine, parse_strokes(file_text(s), "s.json"));
            ASSERT_EQ(one.summaries.size(), 1u);
            summaries.push_back(one.summaries[0]);
        }
        EXPECT_NE(field_hash(whole), field_hash(plane_scene()));
        EXPECT_EQ(field_hash(one_by_one), field_hash(whole));
        EXPECT_EQ(one_by_one.meshes[0].direction, whole.meshes[0].direction);
        // The same lines but for the stroke number and the time.
        ASSERT_EQ(r.summaries.size(), strokes.size());
        for (size_t i = 0; i < strokes.size(); ++i) {
            auto body = [](const std::string &line) {
                size_t colon = line.find(':'), time = line.rfind(" (");
                return line.substr(colon, time - colon);
            };
            EXPECT_EQ(body(summaries[i]), body(r.summaries[i])) << i;
        }
    }
}

}  // namespace
}  // namespace microsculpt
