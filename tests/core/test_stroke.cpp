// tests/core/test_stroke.cpp — the microsculpt_strokes v1 reader: the DESIGN §5 example,
// defaults, every kind of bad input with the file + JSON path it must name, scene-level
// resolution (camera names, light indices), stamp layout and the brush falloff; the writer:
// its layout, parse(format(x)) == x for every tool and key, the atomic write.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "edit/stroke.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {
namespace {

namespace fs = std::filesystem;

/// A fresh temporary folder, removed at the end of the test.
struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() /
               ("microsculpt-stroke-test-" + std::to_string(getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
};

void write_grey_png(const fs::path &p, int w, int h, Float value) {
    Image img(w, h, 1, value);
    LdrOptions o;
    o.srgb = false;
    write_ldr(p.string(), img, o);
}

/// A one-view file around the given stroke objects.
std::string one_view(
    const std::string &strokes,
    const std::string &camera = R"({"eye": [0, 0.4, 3], "target": [0, 0, 0], "yfov_deg": 35})") {
    return R"({"microsculpt_strokes": 1, "views": [{"name": "front", "camera": )" + camera +
           R"(, "width": 64, "height": 48, "strokes": [)" + strokes + "]}]}";
}

std::string error_of(const std::string &text, const std::string &base_dir = "") {
    try {
        parse_strokes(text, "strokes.json", base_dir);
    } catch (const Error &e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Stroke, ParsesTheDesignExample) {
    TempDir dir;
    write_grey_png(dir.path / "paint.png", 512, 512, 0.5f);
    const std::string text = R"({
      "microsculpt_strokes": 1,
      "views": [{
        "name": "front",
        "camera": {"eye": [0, 0.4, 3], "target": [0, 0, 0], "up": [0, 1, 0], "yfov_deg": 35},
        "width": 512, "height": 512,
        "strokes": [
          {"tool": "highlight", "light": "auto", "radius": 18, "hardness": 0.5,
           "strength": 1.0, "spacing": 0.25, "points": [[120, 200], [140, 210, 0.8]]},
          {"tool": "align_all", "light": 0},
          {"tool": "comb", "radius": 10, "points": [[300, 100], [320, 180]]},
          {"tool": "highlight", "light": {"direction": [0.3, 1, 0.2]}, "mask": "paint.png"}
        ]
      }]
    })";
    StrokeFile f = parse_strokes(text, "strokes.json", dir.path.string());
    ASSERT_EQ(f.views.size(), 1u);
    const StrokeView &v = f.views[0];
    EXPECT_EQ(v.name, "front");
    EXPECT_EQ(v.width, 512);
    EXPECT_EQ(v.camera.eye, Vec3f(0, 0.4f, 3));
    EXPECT_NEAR(v.camera.yfov, radians(35.f), 1e-6);
    ASSERT_EQ(v.strokes.size(), 4u);
    const Stroke &s0 = v.strokes[0];
    EXPECT_EQ(s0.tool, Tool::Highlight);
    EXPECT_EQ(s0.light.kind, StrokeLight::Kind::Auto);
    EXPECT_EQ(s0.radius, 18.f);
    ASSERT_EQ(s0.points.size(), 2u);
    EXPECT_EQ(s0.points[1].position, Vec2f(140, 210));
    EXPECT_FLOAT_EQ(s0.points[1].pressure, 0.8f);
    EXPECT_EQ(s0.points[0].pressure, 1.f);
    EXPECT_EQ(v.strokes[1].tool, Tool::AlignAll);
    EXPECT_EQ(v.strokes[1].light.kind, StrokeLight::Kind::Index);
    EXPECT_EQ(v.strokes[1].light.index, 0);
    EXPECT_EQ(v.strokes[2].tool, Tool::Comb);
    EXPECT_EQ(v.strokes[2].hardness, 0.5f);  // default
    const Stroke &s3 = v.strokes[3];
    EXPECT_EQ(s3.light.kind, StrokeLight::Kind::Direction);
    EXPECT_NEAR(glm::length(s3.light.direction), 1.0, 1e-6);
    EXPECT_NEAR(s3.light.direction.y / s3.light.direction.x, 1.f / 0.3f, 1e-4);
    ASSERT_EQ(s3.mask.width(), 512);
    EXPECT_EQ(s3.mask.channels(), 1);
    EXPECT_NEAR(s3.mask.at(10, 10, 0), 128.f / 255.f, 1e-6);
    EXPECT_TRUE(s3.points.empty());
    EXPECT_EQ(s3.where, "strokes.json: views[0].strokes[3]");
}

TEST(Stroke, CurveDefaults) {
    StrokeFile f = parse_strokes(one_view(R"({"tool": "curve", "points": [[1, 1], [9, 4, 0.5]]},
        {"tool": "curve", "width": 1.5, "radius": 5, "light": "brightest",
         "points": [[1, 1], [9, 4]]})"),
                                 "strokes.json");
    const Stroke &a = f.views[0].strokes[0], &b = f.views[0].strokes[1];
    EXPECT_EQ(a.tool, Tool::Curve);
    EXPECT_EQ(a.width, 3.f);
    EXPECT_EQ(a.radius, 24.f);  // 8 × width
    EXPECT_EQ(a.light.kind, StrokeLight::Kind::Auto);
    EXPECT_EQ(a.points[1].pressure, 0.5f);
    EXPECT_EQ(b.width, 1.5f);
    EXPECT_EQ(b.radius, 5.f);
    EXPECT_EQ(b.light.kind, StrokeLight::Kind::Brightest);
    EXPECT_TRUE(tool_uses_light(Tool::Curve));
    // The one table of keys: every tool is listed, and curve takes exactly these.
    EXPECT_EQ(all_tools().size(), 8u);
    EXPECT_EQ(tool_keys(Tool::Curve),
              (std::vector<std::string>{"light", "width", "radius", "points"}));
    // Written back as read.
    StrokeFile g = parse_strokes(format_strokes(f), "strokes.json");
    EXPECT_EQ(g.views[0].strokes[1].width, 1.5f);
    EXPECT_EQ(g.views[0].strokes[0].radius, 24.f);
}

TEST(Stroke, DefaultsAutoEachAndBrightest) {
    StrokeFile f =
        parse_strokes(one_view(R"({"tool": "suppress", "light": "auto_each", "points": [[1, 2]]},
                    {"tool": "strength", "value": 0.25, "points": [[1, 2]]},
                    {"tool": "smooth", "points": [[-50, 2], [500, 9000]]},
                    {"tool": "align_all", "light": "brightest"},
                    {"tool": "highlight", "light": "brightest", "points": [[1, 2]]})"),
                      "s.json");
    const Stroke &s = f.views[0].strokes[0];
    EXPECT_EQ(s.light.kind, StrokeLight::Kind::AutoEach);
    EXPECT_EQ(f.views[0].strokes[3].light.kind, StrokeLight::Kind::Brightest);
    EXPECT_EQ(f.views[0].strokes[4].light.kind, StrokeLight::Kind::Brightest);
    EXPECT_STREQ(to_string(StrokeLight::Kind::Brightest), "brightest");
    EXPECT_TRUE(is_chosen(StrokeLight::Kind::Brightest));
    EXPECT_TRUE(is_chosen(StrokeLight::Kind::Auto));
    EXPECT_FALSE(is_chosen(StrokeLight::Kind::Index));
    EXPECT_EQ(s.radius, 20.f);
    EXPECT_EQ(s.hardness, 0.5f);
    EXPECT_EQ(s.strength, 1.f);
    EXPECT_EQ(s.spacing, 0.25f);
    EXPECT_EQ(f.views[0].strokes[1].value, 0.25f);
    // Points outside the image are allowed (clipped at replay).
    EXPECT_EQ(f.views[0].strokes[2].points[1].position, Vec2f(500, 9000));
    // A glTF camera by name is kept for resolve_strokes.
    StrokeFile g =
        parse_strokes(one_view(R"({"tool": "erase", "points": [[1, 2]]})", "\"cam\""), "s.json");
    EXPECT_EQ(g.views[0].camera_name, "cam");
}

TEST(Stroke, ErrorsNameTheFileAndJsonPath) {
    struct Case {
        std::string strokes, expected;
    };
    const std::string ok = R"({"tool": "highlight", "points": [[1, 1]]})";
    const Case cases[] = {
        {ok + "," + ok + "," + ok + R"(, {"tool": "highlight", "radius": 0, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[3].radius: must be > 0"},
        {R"({"tool": "highlight", "radus": 3, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].radus: unknown key"},
        {R"({"tool": "blur", "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].tool: unknown tool 'blur'"},
        {R"({"points": [[1, 1]]})", "strokes.json: views[0].strokes[0]: missing \"tool\""},
        {R"({"tool": "highlight", "points": [[1, 1e999]]})",
         "strokes.json: malformed JSON: number overflow parsing '1e999'"},
        {R"({"tool": "highlight", "points": [[1, "a"]]})",
         "strokes.json: views[0].strokes[0].points[0][1]: must be a number, got a string"},
        {R"({"tool": "highlight", "points": [[1, 2, 3, 4]]})",
         "strokes.json: views[0].strokes[0].points[0]: must be [x, y] or [x, y, pressure]"},
        {R"({"tool": "highlight", "points": [[1, 2, 1.5]]})",
         "strokes.json: views[0].strokes[0].points[0][2]: must be <= 1"},
        {R"({"tool": "highlight", "points": []})",
         "strokes.json: views[0].strokes[0].points: must not be empty"},
        {R"({"tool": "highlight"})", "strokes.json: views[0].strokes[0]: missing \"points\""},
        {R"({"tool": "highlight", "hardness": -0.1, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].hardness: must be >= 0"},
        {R"({"tool": "highlight", "strength": 2, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].strength: must be <= 1"},
        {R"({"tool": "highlight", "spacing": 0, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].spacing: must be >= 0.01"},
        {R"({"tool": "highlight", "light": -1, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].light: must be in 0.."},
        {R"({"tool": "highlight", "light": 1.5, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].light: must be an integer"},
        {R"({"tool": "highlight", "light": "brightests", "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].light: must be a light index, {\"direction\": [x, "
         "y, z]}, \"auto\", \"auto_each\" or \"brightest\", got \"brightests\""},
        {R"({"tool": "comb", "light": "brightest", "points": [[1, 1], [2, 2]]})",
         "strokes.json: views[0].strokes[0].light: does not apply to tool 'comb'"},
        {R"({"tool": "highlight", "light": {"direction": [0, 0, 0]}, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].light.direction: must not be zero"},
        {R"({"tool": "highlight", "light": {"dir": [0, 1, 0]}, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].light.dir: unknown key"},
        {R"({"tool": "comb", "light": 0, "points": [[1, 1], [2, 2]]})",
         "strokes.json: views[0].strokes[0].light: does not apply to tool 'comb'"},
        {R"({"tool": "comb", "points": [[1, 1], [1, 1]]})",
         "strokes.json: views[0].strokes[0].points: comb needs at least two distinct points"},
        {R"({"tool": "align_all", "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].points: does not apply to tool 'align_all'"},
        {R"({"tool": "strength", "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0]: missing \"value\""},
        {R"({"tool": "erase", "value": 1, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].value: does not apply to tool 'erase'"},
        {R"({"tool": "erase", "mask": "m.png", "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0]: give either \"points\" or \"mask\", not both"},
        {R"({"tool": "erase", "mask": "does_not_exist.png"})",
         "strokes.json: views[0].strokes[0].mask: "},
        {R"({"tool": "highlight", "spacing": 0.01, "radius": 0.001, "points": [[0, 0], [1e6, 0]]})",
         "strokes.json: views[0].strokes[0].points: the stroke would lay more than"},
        {R"(42)", "strokes.json: views[0].strokes[0]: must be an object, got a number"},
        // The curve tool (DESIGN §5): two distinct points, width > 0, radius > width, and
        // only its own keys.
        {R"({"tool": "curve", "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].points: a curve needs at least two distinct points"},
        {R"({"tool": "curve", "points": [[1, 1], [1, 1]]})",
         "strokes.json: views[0].strokes[0].points: a curve needs at least two distinct points"},
        {R"({"tool": "curve", "width": 0, "points": [[1, 1], [9, 1]]})",
         "strokes.json: views[0].strokes[0].width: must be > 0"},
        {R"({"tool": "curve", "width": -2, "points": [[1, 1], [9, 1]]})",
         "strokes.json: views[0].strokes[0].width: must be > 0"},
        {R"({"tool": "curve", "width": 3, "radius": 2, "points": [[1, 1], [9, 1]]})",
         "strokes.json: views[0].strokes[0].radius: must be > width (3)"},
        {R"({"tool": "curve", "width": 3, "radius": 3, "points": [[1, 1], [9, 1]]})",
         "strokes.json: views[0].strokes[0].radius: must be > width (3)"},
        {R"({"tool": "curve", "hardness": 0.5, "points": [[1, 1], [9, 1]]})",
         "strokes.json: views[0].strokes[0].hardness: does not apply to tool 'curve'"},
        {R"({"tool": "curve", "mask": "m.png"})",
         "strokes.json: views[0].strokes[0].mask: does not apply to tool 'curve'"},
        {R"({"tool": "curve"})", "strokes.json: views[0].strokes[0]: missing \"points\""},
        {R"({"tool": "highlight", "width": 3, "points": [[1, 1]]})",
         "strokes.json: views[0].strokes[0].width: does not apply to tool 'highlight'"},
        {R"({"tool": "curve", "width": 1e9, "points": [[1, 1], [9, 1]]})",
         "strokes.json: views[0].strokes[0].width: must be <= 10000"},
    };
    for (const Case &c : cases) {
        std::string msg = error_of(one_view(c.strokes));
        EXPECT_EQ(msg.rfind(c.expected, 0), 0u) << "got: " << msg << "\nexpected: " << c.expected;
    }
}

/// `n` points on a short back-and-forth path (few stamps, so only the point caps apply).
std::string many_points(size_t n) {
    std::string pts;
    pts.reserve(n * 8);
    for (size_t i = 0; i < n; ++i) pts += (i ? ",[" : "[") + std::to_string(i % 4) + ",5]";
    return R"({"tool": "highlight", "points": [)" + pts + "]}";
}

TEST(Stroke, PointBudgets) {
    // 100 000 points per stroke are read; one more is refused with the count in the message.
    EXPECT_EQ(error_of(one_view(many_points(100000))), "(no error)");
    EXPECT_EQ(error_of(one_view(many_points(100001))),
              "strokes.json: views[0].strokes[0].points: 100001 points is more than the 100000 "
              "a stroke may have (split it into several strokes)");
    // 2 000 000 in the whole file: 21 strokes of 100 000 cross it in the 21st.
    std::string strokes;
    for (int i = 0; i < 21; ++i) strokes += (i ? "," : "") + many_points(100000);
    EXPECT_EQ(error_of(one_view(strokes)),
              "strokes.json: views[0]: the file has more than 2000000 stroke points in all");
}

TEST(Stroke, FileSizeBudget) {
    TempDir dir;
    const std::string path = (dir.path / "huge.json").string();
    {
        std::ofstream out(path, std::ios::binary);
        out << one_view(R"({"tool": "highlight", "points": [[1, 1]]})");
        out << std::string((64u << 20) + 1, ' ');  // trailing white space is valid JSON
    }
    try {
        load_strokes(path);
        ADD_FAILURE() << "a 64 MiB + 1 byte stroke file was read";
    } catch (const Error &e) {
        EXPECT_EQ(std::string(e.what()), path + ": stroke file of " +
                                             std::to_string(std::filesystem::file_size(path)) +
                                             " bytes is larger than the 64 MiB limit");
    }
}

TEST(Stroke, FileLevelErrors) {
    EXPECT_EQ(error_of("{\"microsculpt_strokes\": 1, \"views\": [\n  {\"x\": NaN}]}")
                  .rfind("strokes.json: malformed JSON at line 2, column", 0),
              0u);
    EXPECT_EQ(error_of("{\"microsculpt_strokes\": 1, ").rfind("strokes.json: malformed JSON", 0),
              0u);
    EXPECT_EQ(error_of(R"({"views": []})"),
              "strokes.json: missing \"microsculpt_strokes\": 1 (not a stroke file?)");
    EXPECT_EQ(error_of(R"({"microsculpt_strokes": 2, "views": []})"),
              "strokes.json: microsculpt_strokes: unsupported version 2 (this build reads "
              "version 1)");
    EXPECT_EQ(error_of(R"({"microsculpt_strokes": 1, "views": []})"),
              "strokes.json: views: must not be empty");
    EXPECT_EQ(error_of(R"({"microsculpt_strokes": 1, "views": [], "extra": 1})")
                  .rfind("strokes.json: extra: unknown key", 0),
              0u);
    const std::string view_start = R"({"microsculpt_strokes": 1, "views": [{"camera": )";
    EXPECT_EQ(error_of(view_start + R"({"eye": [0, 0, 1], "target": [0, 0, 1]}, "width": 4,
                       "height": 4, "strokes": []}]})"),
              "strokes.json: views[0].camera.target: equals the eye");
    EXPECT_EQ(error_of(view_start + R"({"eye": [0, 0, 1], "target": [0, 0, 0], "yfov_deg": 180},
                       "width": 4, "height": 4, "strokes": []}]})"),
              "strokes.json: views[0].camera.yfov_deg: must be <= 179.9");
    EXPECT_EQ(error_of(view_start + R"({"eye": [0, 1, 0], "target": [0, 0, 0]}, "width": 4,
                       "height": 4, "strokes": []}]})"),
              "strokes.json: views[0].camera.up: must not be zero or parallel to target − eye");
    EXPECT_EQ(error_of(view_start + R"("cam", "width": 0, "height": 4, "strokes": []}]})"),
              "strokes.json: views[0].width: must be in 1..32768, got 0");
    EXPECT_EQ(error_of(view_start + R"("cam", "height": 4, "strokes": []}]})"),
              "strokes.json: views[0]: missing \"width\"");
    EXPECT_EQ(error_of(view_start + R"(7, "width": 4, "height": 4, "strokes": []}]})")
                  .rfind("strokes.json: views[0].camera: must be a look-at object", 0),
              0u);
    try {
        load_strokes("/nonexistent/strokes.json");
        FAIL();
    } catch (const Error &e) {
        EXPECT_EQ(std::string(e.what()), "/nonexistent/strokes.json: cannot open stroke file");
    }
}

TEST(Stroke, MaskMustMatchTheViewSize) {
    TempDir dir;
    write_grey_png(dir.path / "small.png", 32, 48, 1.f);
    write_grey_png(dir.path / "good.png", 64, 48, 1.f);
    std::string msg =
        error_of(one_view(R"({"tool": "erase", "mask": "small.png"})"), dir.path.string());
    EXPECT_NE(msg.find("strokes.json: views[0].strokes[0].mask: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("small.png is 32x48 but the view is 64x48"), std::string::npos) << msg;
    StrokeFile f = parse_strokes(one_view(R"({"tool": "erase", "mask": "good.png"})"), "s.json",
                                 dir.path.string());
    EXPECT_EQ(f.views[0].strokes[0].mask.at(63, 47, 0), 1.f);
    // Mask strokes have no radius.
    msg = error_of(one_view(R"({"tool": "erase", "radius": 4, "mask": "good.png"})"),
                   dir.path.string());
    EXPECT_EQ(msg, "strokes.json: views[0].strokes[0].radius: does not apply to a mask stroke");
    // load_strokes resolves masks next to the file.
    std::ofstream(dir.path / "s.json") << one_view(R"({"tool": "erase", "mask": "good.png"})");
    EXPECT_EQ(load_strokes((dir.path / "s.json").string()).views[0].strokes[0].mask.width(), 64);
}

TEST(Stroke, ResolveAgainstTheScene) {
    Scene scene;
    scene.path = "scene.gltf";
    Camera cam = Camera::look_at(Vec3f(1, 2, 3), Vec3f(0.f), Vec3f(0, 1, 0), radians(30.f));
    cam.name = "front";
    scene.cameras.push_back(cam);
    scene.lights.push_back(Light::point(Vec3f(0, 3, 0), Color3f(1.f)));

    StrokeFile f = parse_strokes(
        one_view(R"({"tool": "highlight", "light": 0, "points": [[1, 1]]})", "\"front\""),
        "strokes.json");
    resolve_strokes(&f, scene);
    EXPECT_TRUE(f.resolved);
    EXPECT_EQ(f.views[0].camera.eye, Vec3f(1, 2, 3));

    auto resolve_error = [&](const std::string &text, Scene &s) -> std::string {
        StrokeFile g = parse_strokes(text, "strokes.json");
        try {
            resolve_strokes(&g, s);
        } catch (const Error &e) {
            return e.what();
        }
        return "(no error)";
    };
    EXPECT_EQ(
        resolve_error(one_view(R"({"tool": "erase", "points": [[1, 1]]})", "\"side\""), scene),
        "strokes.json: views[0].camera: no camera named 'side' in scene.gltf (cameras: "
        "'front')");
    EXPECT_EQ(resolve_error(one_view(R"({"tool": "erase", "points": [[1, 1]]},
                                        {"tool": "highlight", "light": 1, "points": [[1, 1]]})"),
                            scene),
              "strokes.json: views[0].strokes[1].light: index 1 out of range (the scene has 1 "
              "light)");
    Scene dark;
    EXPECT_EQ(resolve_error(one_view(R"({"tool": "align_all"})"), dark)
                  .rfind("strokes.json: views[0].strokes[0].light: \"auto\" needs a punctual "
                         "light or an environment map",
                         0),
              0u);
    EXPECT_EQ(resolve_error(one_view(R"({"tool": "align_all", "light": "brightest"})"), dark)
                  .rfind("strokes.json: views[0].strokes[0].light: \"brightest\" needs a "
                         "punctual light or an environment map",
                         0),
              0u);
    // Tools without a light do not need one.
    EXPECT_EQ(resolve_error(one_view(R"({"tool": "smooth", "points": [[1, 1]]})"), dark),
              "(no error)");
}

/// Every field parse_strokes fills, compared exactly.
void expect_same_file(const StrokeFile &a, const StrokeFile &b) {
    EXPECT_EQ(a.path, b.path);
    ASSERT_EQ(a.views.size(), b.views.size());
    for (size_t i = 0; i < a.views.size(); ++i) {
        const StrokeView &u = a.views[i], &v = b.views[i];
        SCOPED_TRACE(u.where);
        EXPECT_EQ(u.name, v.name);
        EXPECT_EQ(u.camera_name, v.camera_name);
        EXPECT_EQ(u.camera_source, v.camera_source);
        EXPECT_EQ(u.camera.eye, v.camera.eye);
        EXPECT_EQ(u.camera.target, v.camera.target);
        EXPECT_EQ(u.camera.up, v.camera.up);
        EXPECT_EQ(u.camera.yfov, v.camera.yfov);
        EXPECT_EQ(u.width, v.width);
        EXPECT_EQ(u.height, v.height);
        EXPECT_EQ(u.where, v.where);
        ASSERT_EQ(u.strokes.size(), v.strokes.size());
        for (size_t j = 0; j < u.strokes.size(); ++j) {
            const Stroke &s = u.strokes[j], &t = v.strokes[j];
            SCOPED_TRACE(s.where);
            EXPECT_EQ(s.tool, t.tool);
            EXPECT_EQ(s.light.kind, t.light.kind);
            EXPECT_EQ(s.light.index, t.light.index);
            EXPECT_EQ(s.light.direction, t.light.direction);
            EXPECT_EQ(s.radius, t.radius);
            EXPECT_EQ(s.hardness, t.hardness);
            EXPECT_EQ(s.strength, t.strength);
            EXPECT_EQ(s.spacing, t.spacing);
            EXPECT_EQ(s.value, t.value);
            ASSERT_EQ(s.points.size(), t.points.size());
            for (size_t k = 0; k < s.points.size(); ++k) {
                EXPECT_EQ(s.points[k].position, t.points[k].position);
                EXPECT_EQ(s.points[k].pressure, t.points[k].pressure);
            }
            EXPECT_EQ(s.mask_path, t.mask_path);
            EXPECT_EQ(s.mask.data(), t.mask.data());
            EXPECT_EQ(s.where, t.where);
            EXPECT_EQ(s.source, t.source);
        }
    }
}

TEST(Stroke, WriterLayoutIsOneLinePerStroke) {
    // What `serve` saves: keys sorted, numbers as written, one stroke per line.
    const std::string text = R"({"microsculpt_strokes": 1, "views": [
        {"name": "front", "camera": "cam", "width": 64, "height": 48, "strokes": [
          {"tool": "smooth", "radius": 3, "points": [[1, 2.5]]},
          {"tool": "align_all", "light": 0}]},
        {"camera": {"eye": [0, 0.4, 3], "target": [0, 0, 0], "yfov_deg": 35},
         "width": 8, "height": 6, "strokes": [
          {"tool": "highlight", "light": {"direction": [0.3, 1, 0.2]}, "points": [[4, 3]]}]}]})";
    EXPECT_EQ(format_strokes(parse_strokes(text, "s.json")),
              "{\n"
              "  \"microsculpt_strokes\": 1,\n"
              "  \"views\": [\n"
              "    {\"name\": \"front\", \"camera\": \"cam\", \"width\": 64, \"height\": 48,\n"
              "     \"strokes\": [\n"
              "       {\"points\":[[1,2.5]],\"radius\":3,\"tool\":\"smooth\"},\n"
              "       {\"light\":0,\"tool\":\"align_all\"}\n"
              "     ]},\n"
              "    {\"name\": \"view1\", \"camera\": "
              "{\"eye\":[0,0.4,3],\"target\":[0,0,0],\"yfov_deg\":35}, \"width\": 8, "
              "\"height\": 6,\n"
              "     \"strokes\": [\n"
              "       {\"light\":{\"direction\":[0.3,1,0.2]},\"points\":[[4,3]],\"tool\":"
              "\"highlight\"}\n"
              "     ]}\n"
              "  ]\n"
              "}\n");
}

TEST(Stroke, WrittenFilesParseBackToTheSameStrokes) {
    TempDir dir;
    write_grey_png(dir.path / "paint.png", 64, 48, 0.25f);
    // Every tool, every key, every light kind, both camera kinds, a view without a name.
    const std::string text = R"({"microsculpt_strokes": 1, "views": [
      {"name": "front \"1\"", "camera": {"eye": [0.1, 0.4, 3.3], "target": [0, 0.05, 0],
        "up": [0, 1, 0.1], "yfov_deg": 35.5}, "width": 64, "height": 48, "strokes": [
        {"tool": "highlight", "light": "auto", "radius": 18.25, "hardness": 0.3,
         "strength": 0.9, "spacing": 0.2, "points": [[12.5, 20], [14, 21.75, 0.8]]},
        {"tool": "highlight", "light": "auto_each", "points": [[1, 1], [9, 9]]},
        {"tool": "highlight", "light": {"direction": [0.3, 1, 0.2]}, "mask": "paint.png"},
        {"tool": "align_all", "light": 2, "strength": 0.5},
        {"tool": "suppress", "light": "brightest", "radius": 7, "points": [[30, 10]]},
        {"tool": "comb", "radius": 10, "hardness": 0.6, "points": [[30, 10], [32, 18, 0.1]]},
        {"tool": "smooth", "radius": 1e-3, "points": [[-5, 70]]},
        {"tool": "erase", "strength": 0, "mask": "paint.png"},
        {"tool": "strength", "value": 0.4, "points": [[3, 4]]}]},
      {"camera": "cam", "width": 64, "height": 48, "strokes": []},
      {"name": "side", "camera": "cam", "width": 64, "height": 48, "strokes": [
        {"tool": "strength", "value": 123456.5, "mask": "paint.png"}]}]})";
    const StrokeFile first = parse_strokes(text, "strokes.json", dir.path.string());
    const std::string written = format_strokes(first);
    const StrokeFile again = parse_strokes(written, "strokes.json", dir.path.string());
    expect_same_file(first, again);
    EXPECT_EQ(format_strokes(again), written);
    // What the author wrote survives: integers, the direction as given, no added defaults.
    EXPECT_NE(written.find(R"({"light":{"direction":[0.3,1,0.2]},"mask":"paint.png",)"),
              std::string::npos)
        << written;
    EXPECT_NE(written.find(R"({"points":[[3,4]],"tool":"strength","value":0.4})"),
              std::string::npos)
        << written;

    // write_strokes: the same bytes, atomically (no temporary left), the folder must exist.
    const fs::path out = dir.path / "out.json";
    write_strokes(out.string(), first);
    std::ifstream in(out, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes, written);
    size_t files = 0;
    for (const auto &e : fs::directory_iterator(dir.path)) files += e.is_regular_file();
    EXPECT_EQ(files, 2u);  // paint.png and out.json
    const fs::path nowhere = dir.path / "missing" / "out.json";
    try {
        write_strokes(nowhere.string(), first);
        ADD_FAILURE() << "no error";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find(nowhere.string()), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(nowhere));
}

TEST(Stroke, OnlyParsedStrokesCanBeWritten) {
    StrokeFile f = parse_strokes(one_view(R"({"tool": "smooth", "points": [[1, 1]]})"), "s.json");
    Stroke made;
    made.tool = Tool::Erase;
    made.points = {{Vec2f(1, 2), 1.f}};
    f.views[0].strokes.push_back(made);
    try {
        format_strokes(f);
        ADD_FAILURE() << "no error";
    } catch (const Error &e) {
        EXPECT_EQ(std::string(e.what()),
                  "s.json: views[0].strokes[1]: the stroke has no JSON source to write");
    }
}

TEST(Stroke, StampsAlongThePolyline) {
    Stroke s;
    s.radius = 20;
    s.spacing = 0.25f;  // Δ = 5 px
    s.points = {
        {Vec2f(10, 10), 1.f}, {Vec2f(60, 10), 0.f}, {Vec2f(60, 10), 0.f}, {Vec2f(60, 40), 1.f}};
    std::vector<Stamp> st = lay_stamps(s);
    // Length 50 + 30 = 80 → stamps at 0, 5, …, 80.
    ASSERT_EQ(st.size(), 17u);
    for (size_t k = 0; k < st.size(); ++k) {
        Float arc = 5.f * Float(k);
        Vec2f expect = arc <= 50 ? Vec2f(10 + arc, 10) : Vec2f(60, 10 + (arc - 50));
        EXPECT_NEAR(st[k].center.x, expect.x, 1e-4) << k;
        EXPECT_NEAR(st[k].center.y, expect.y, 1e-4) << k;
        Float pressure = arc <= 50 ? 1.f - arc / 50.f : (arc - 50.f) / 30.f;
        EXPECT_NEAR(st[k].pressure, pressure, 1e-5) << k;
        Vec2f dir = arc <= 50 ? Vec2f(1, 0) : Vec2f(0, 1);
        EXPECT_NEAR(st[k].direction.x, dir.x, 1e-6) << k;
        EXPECT_NEAR(st[k].direction.y, dir.y, 1e-6) << k;
    }
    // A single point (or only repeated points) is one stamp.
    s.points = {{Vec2f(3, 4), 0.5f}, {Vec2f(3, 4), 0.5f}};
    st = lay_stamps(s);
    ASSERT_EQ(st.size(), 1u);
    EXPECT_EQ(st[0].center, Vec2f(3, 4));
    EXPECT_EQ(st[0].pressure, 0.5f);
}

TEST(Stroke, Falloff) {
    EXPECT_EQ(brush_falloff(0.f, 0.5f), 1.f);
    EXPECT_EQ(brush_falloff(0.5f, 0.5f), 1.f);
    EXPECT_EQ(brush_falloff(1.f, 0.5f), 0.f);
    EXPECT_EQ(brush_falloff(1.5f, 0.5f), 0.f);
    EXPECT_NEAR(brush_falloff(0.75f, 0.5f), 0.5f, 1e-6);
    EXPECT_EQ(brush_falloff(0.999f, 1.f), 1.f);  // hard disc
    EXPECT_EQ(brush_falloff(1.f, 1.f), 0.f);
    EXPECT_NEAR(brush_falloff(0.999f, 0.f), 0.f, 1e-5);
    Float prev = 1.f;
    for (int i = 0; i <= 100; ++i) {
        Float v = brush_falloff(Float(i) / 100.f, 0.3f);
        EXPECT_LE(v, prev);
        EXPECT_LT(std::abs(v - prev), 0.03f);  // continuous
        prev = v;
    }
}

}  // namespace
}  // namespace microsculpt
