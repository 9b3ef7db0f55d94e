// bench/bench_brush.cpp — `microsculpt bench brush`: the brush engine's throughput
// (stamps/s of a 200-stamp highlight stroke at radius 20 px in a 1024×1024 view) on a list
// of scene cases (~100k- and ~1M-vertex spheres, a 2048² texture field on a ~100k-triangle
// sphere with its one-time texel-to-surface mapping, and the same texels as four 1024²
// UDIM tiles), each also reported relative to the first, and the time of one "auto" light
// choice on the ~1M-vertex sphere under the studio map.
// To add a case, append to brush_cases(): a label, a function building the scene (the
// view looks down −Z at the origin from z = 3.2; light 0 is the stroke's light) and,
// optionally, a separately timed preparation (as the texture field's).
#include <algorithm>
#include <cstdio>
#include <functional>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "bench/bench.h"
#include "bench_common.h"
#include "edit/brush.h"
#include "edit/field_setup.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "tracer/prepared_scene.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt::bench {

namespace {

Scene bench_sphere(int rings) {
    Scene s = make_anisotropic_sphere_scene(rings);
    s.lights.push_back(Light::point(Vec3f(2.f, 2.5f, 3.f), Color3f(20.f)));
    return s;
}

struct BrushCase {
    std::string label;
    std::function<Scene()> make;
    /// Optional, timed separately: what turns the scene into the case (e.g. a field kind).
    std::function<void(Scene &)> prepare;
    const char *prepare_label = "";
    const char *samples = "vertices";  ///< what a stamp's footprint holds
};

/// (a) The same sphere at ~100k and ~1M vertices: 10× the vertices under each stamp.
/// (b) The ~100k sphere plus a ~900k-vertex sphere behind the camera: a 1M-vertex scene
///     whose footprints hold what the 100k one's do, isolating the mesh-size term.
/// (c) A texture field: 2048² texels on a ~100k-triangle sphere, mapped to the surface
///     once (the engine's construction), then the same stroke over texel samples.
BrushCase make_case(std::string label, std::function<Scene()> make) {
    BrushCase c;
    c.label = std::move(label);
    c.make = std::move(make);
    return c;
}

std::vector<BrushCase> brush_cases() {
    std::vector<BrushCase> cases;
    cases.push_back(make_case("100k sphere", [] { return bench_sphere(224); }));
    cases.push_back(make_case("1M sphere", [] { return bench_sphere(707); }));
    cases.push_back(make_case("100k sphere + 900k elsewhere", [] {
        Scene s = bench_sphere(224);
        s.meshes.push_back(make_uv_sphere(1.f, 671, 2 * 671));
        s.meshes.back().material = 0;
        s.instances.push_back(Instance{1, glm::translate(Mat4f(1.f), Vec3f(0.f, 0.f, 8.f)), -1});
        return s;
    }));
    BrushCase texture = make_case("2048^2 texture field", [] { return bench_sphere(158); });
    texture.prepare = [](Scene &s) {
        FieldChoice tex;
        tex.mode = FieldChoice::Mode::Texture;
        tex.size = 2048;
        apply_field_choice(s, tex);
    };
    texture.prepare_label = "field from the vertices";
    texture.samples = "texels";
    cases.push_back(texture);
    // The same texel count over four UDIM tiles (the sphere's u stretched over tiles
    // 1001-1004, 1024² texels each): the per-tile mapping and lookups of a film asset.
    BrushCase udim = make_case("4 UDIM tiles of 1024^2", [] {
        Scene s = bench_sphere(158);
        // (The analytic tangents follow u and stay valid: stretching u keeps its direction.)
        for (Vec2f &uv : s.meshes[0].uv0) uv.x *= 4.f;
        return s;
    });
    udim.prepare = [](Scene &s) {
        FieldChoice tex;
        tex.mode = FieldChoice::Mode::Texture;
        tex.size = 1024;
        apply_field_choice(s, tex);
        const TextureField &f = s.meshes[0].texture_field;
        if (!f.udim || f.tile_list() != "1001,1002,1003,1004")
            throw Error("bench brush: the UDIM case made tiles '" + f.tile_list() +
                        "', not 1001-1004");
    };
    udim.prepare_label = "tiles from the vertices";
    udim.samples = "texels";
    cases.push_back(udim);
    return cases;
}

/// A view of the sphere filling most of a 1024² image.
StrokeView bench_view(std::vector<Stroke> strokes) {
    StrokeView v;
    v.name = "bench";
    v.camera = Camera::look_at(Vec3f(0, 0, 3.2f), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
    v.width = v.height = 1024;
    v.strokes = std::move(strokes);
    v.where = "bench: views[0]";
    return v;
}

/// 200 stamps at radius 20 px: a closed circle of radius 160 px around the image centre,
/// with the spacing set so the polyline holds exactly 200 stamps.
Stroke bench_stroke(StrokeLight light) {
    Stroke s;
    s.tool = Tool::Highlight;
    s.light = light;
    s.radius = 20.f;
    s.hardness = 0.5f;
    const int segments = 96;
    double length = 0;
    for (int i = 0; i <= segments; ++i) {
        double a = 2.0 * 3.14159265358979323846 * i / segments;
        Vec2f p(512.f + 160.f * Float(std::cos(a)), 512.f + 160.f * Float(std::sin(a)));
        if (!s.points.empty()) length += glm::length(p - s.points.back().position);
        s.points.push_back({p, 1.f});
    }
    s.spacing = Float(length / 199.0 / 20.0);
    s.where = "bench: views[0].strokes[0]";
    return s;
}

}  // namespace

int run_brush_bench(const BrushBenchOptions &a) {
    const int threads = effective_threads(a.threads);
    std::printf(
        "brush benchmark: 1024x1024 view, 200-stamp highlight stroke, radius 20 px, "
        "%d thread%s\n",
        threads, threads == 1 ? "" : "s");
    StrokeLight fixed;
    fixed.kind = StrokeLight::Kind::Index;
    fixed.index = 0;
    const std::vector<BrushCase> cases = brush_cases();
    std::vector<double> per_stamp;
    for (const BrushCase &c : cases) {
        Scene scene = c.make();
        size_t vertices = 0;
        for (const Mesh &m : scene.meshes) vertices += m.vertex_count();
        auto t0 = Clock::now();
        if (c.prepare) c.prepare(scene);
        const double prepare_s = seconds_since(t0);
        t0 = Clock::now();
        PreparedScene queries(scene);
        const double bvh_s = seconds_since(t0);
        t0 = Clock::now();
        BrushOptions o;
        o.threads = a.threads;
        BrushEngine engine(scene, queries, o);
        const double setup_s = seconds_since(t0);
        CameraProjection proj(bench_view({}).camera, 1024, 1024);
        // The median of 5 replays (each a fresh view: grid and visibility from scratch).
        std::vector<StrokeReport> r;
        std::vector<double> times;
        double view_s = 0;
        for (int rep = 0; rep < 5; ++rep) {
            t0 = Clock::now();
            r = engine.apply_view(bench_view({bench_stroke(fixed)}), proj);
            view_s = seconds_since(t0) - r[0].seconds;
            times.push_back(r[0].seconds);
        }
        std::sort(times.begin(), times.end());
        r[0].seconds = times[2];
        per_stamp.push_back(r[0].seconds / double(r[0].stamps));
        std::string prepared;
        if (c.prepare) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "%s %.3f s, ", c.prepare_label, prepare_s);
            prepared = buf;
        }
        std::printf(
            "  %-29s %8zu vertices: %zu stamps in %.4f s = %.0f stamps/s (%.1f us/stamp, "
            "%.0f %s/stamp, %.2fx the first case); setup: %sBVH %.3f s, engine (welding, "
            "texel-to-surface mapping) %.3f s, view grid %.3f s\n",
            c.label.c_str(), vertices, r[0].stamps, r[0].seconds,
            double(r[0].stamps) / r[0].seconds, 1e6 * per_stamp.back(),
            double(r[0].footprint_samples) / double(r[0].stamps), c.samples,
            per_stamp.back() / per_stamp.front(), prepared.c_str(), bvh_s, setup_s, view_s);
    }

    // One "auto" choice on the 1M-vertex sphere under the studio environment.
    Scene scene = bench_sphere(707);
    std::string env = a.env_path.empty() ? shared_studio_map() : a.env_path;
    ScratchDir scratch("brush");
    if (env.empty()) {
        env = (scratch.path() / "studio.exr").string();
        Image img = make_studio_environment(512);
        write_exr(env, {ExrLayer{"", &img}}, ExrPixelType::Half);
    }
    scene.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(env));
    PreparedScene queries(scene);
    BrushOptions o;
    o.threads = a.threads;
    auto t0 = Clock::now();
    std::vector<LightCandidate> cands = light_candidates(scene, o.light_select);
    const double cand_s = seconds_since(t0);
    CameraProjection proj(bench_view({}).camera, 1024, 1024);
    double stroke_s[2] = {0, 0};
    StrokeReport auto_report;
    for (int k = 0; k < 2; ++k) {
        StrokeLight l = fixed;
        if (k == 1) l.kind = StrokeLight::Kind::Auto;
        Stroke one = bench_stroke(l);
        one.points = {one.points.front()};
        Scene copy = scene;
        BrushEngine engine(copy, queries, o);
        std::vector<StrokeReport> r = engine.apply_view(bench_view({one}), proj);
        stroke_s[k] = r[0].seconds;
        if (k == 1) auto_report = r[0];
    }
    std::printf(
        "  auto light choice under %s: %zu candidates (sampling + clustering %.4f s), "
        "%zu region vertices; one-stamp stroke %.4f s with auto vs %.4f s with a fixed "
        "light -> choice %.4f s; chose candidate %d, runner-up %d\n",
        env.c_str(), cands.size(), cand_s, auto_report.vertices_touched, stroke_s[1], stroke_s[0],
        stroke_s[1] - stroke_s[0], auto_report.light, auto_report.choice.runner_up);
    return 0;
}

}  // namespace microsculpt::bench
