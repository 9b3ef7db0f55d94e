// bench/bench_brush.cpp — `microsculpt bench brush`: the brush engine's throughput
// (stamps/s of a 200-stamp highlight stroke at radius 20 px in a 1024×1024 view) on a list
// of scene cases (~100k- and ~1M-vertex spheres, a 2048² texture field on a ~100k-triangle
// sphere with its one-time texel-to-surface mapping, and the same texels as four 1024²
// UDIM tiles), each also reported relative to the first, and the time of one "auto" light
// choice on the ~1M-vertex sphere under the studio map. Then the curve tool (DESIGN §5
// `curve`, edit/curve_solve.h): a ~300 px curve across the lit part of a ~100k-triangle
// sphere in a 512² view, on a vertex field and on a 2048² texture field, at widths 1.5, 3
// and 6 px (bands of radius 12, 24, 48 px): band samples, unknowns, CG iterations, solve
// and whole-stroke seconds, samples/s, and the time relative to a highlight stroke of the
// same points and radius measured in the same run.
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

/// The curve cases' sphere: make_uv_sphere(1, 160, 320), 102 400 triangles.
constexpr int kCurveRings = 160;
constexpr int kCurveView = 512;
constexpr int kCurveReplays = 5;

/// A gentle arc across the lit upper right of the sphere in the 512² view (the light is at
/// (2, 2.5, 3)), a point every 2 px of arc length, about 300 px long.
std::vector<StrokePoint> curve_points() {
    const Vec2f a(140.f, 330.f), b(390.f, 170.f);
    const Vec2f dir = glm::normalize(b - a), side(-dir.y, dir.x);
    auto at = [&](Float t) { return a + t * (b - a) + 4.f * t * (1.f - t) * 30.f * side; };
    // Dense first, then resampled every 2 px.
    std::vector<Vec2f> dense;
    for (int i = 0; i <= 4000; ++i) dense.push_back(at(Float(i) / 4000.f));
    std::vector<StrokePoint> pts{{dense.front(), 1.f}};
    Float since = 0;
    for (size_t i = 1; i < dense.size(); ++i) {
        since += glm::length(dense[i] - dense[i - 1]);
        if (since >= 2.f || i + 1 == dense.size()) {
            pts.push_back({dense[i], 1.f});
            since = 0;
        }
    }
    return pts;
}

Float polyline_length(const std::vector<StrokePoint> &pts) {
    Float l = 0;
    for (size_t i = 1; i < pts.size(); ++i) l += glm::length(pts[i].position - pts[i - 1].position);
    return l;
}

/// The field as it is (vertex directions, texture-field texels), to put back between replays
/// so every replay solves the same problem.
struct SavedField {
    std::vector<std::vector<Vec3f>> direction;
    std::vector<std::vector<std::vector<Vec3f>>> texels;
    explicit SavedField(const Scene &s) {
        for (const Mesh &m : s.meshes) {
            direction.push_back(m.direction);
            texels.emplace_back();
            for (const TextureFieldTile &t : m.texture_field.tiles)
                texels.back().push_back(t.texels);
        }
    }
    /// Copies back in place, so the vectors' buffers stay where they are.
    void restore(Scene &s) const {
        for (size_t mi = 0; mi < s.meshes.size(); ++mi) {
            Mesh &m = s.meshes[mi];
            std::copy(direction[mi].begin(), direction[mi].end(), m.direction.begin());
            for (size_t k = 0; k < m.texture_field.tiles.size(); ++k)
                std::copy(texels[mi][k].begin(), texels[mi][k].end(),
                          m.texture_field.tiles[k].texels.begin());
            m.field_edited = false;
        }
    }
};

/// The median (of `repeats` replays, the field restored before each) report of a one-stroke
/// view, by its whole-stroke seconds.
StrokeReport median_replay(BrushEngine &engine, Scene &scene, const SavedField &saved,
                           const Stroke &stroke, int repeats) {
    CameraProjection proj(bench_view({}).camera, kCurveView, kCurveView);
    StrokeView view = bench_view({stroke});
    view.width = view.height = kCurveView;
    std::vector<StrokeReport> reps;
    for (int k = 0; k < repeats; ++k) {
        saved.restore(scene);
        std::vector<StrokeReport> r = engine.apply_view(view, proj);
        if (r.size() != 1)
            throw Error("bench brush: a one-stroke view reported " + std::to_string(r.size()) +
                        " strokes");
        // Every replay must solve the same problem: a field left edited by the previous one
        // would start the next nearer its targets (fewer iterations, another band).
        if (!reps.empty() && (r[0].solve_iterations != reps[0].solve_iterations ||
                              r[0].curve_samples != reps[0].curve_samples ||
                              r[0].vertices_touched != reps[0].vertices_touched ||
                              r[0].texels_touched != reps[0].texels_touched))
            throw Error("bench brush: replay " + std::to_string(k) + " of one " +
                        to_string(stroke.tool) + " stroke differs from the first (" +
                        std::to_string(r[0].solve_iterations) + " vs " +
                        std::to_string(reps[0].solve_iterations) +
                        " iterations): the field was not put back");
        if (r[0].vertices_touched + r[0].texels_touched == 0)
            throw Error(std::string("bench brush: the ") + to_string(stroke.tool) +
                        " stroke changed nothing");
        reps.push_back(r[0]);
    }
    saved.restore(scene);
    std::sort(reps.begin(), reps.end(),
              [](const StrokeReport &x, const StrokeReport &y) { return x.seconds < y.seconds; });
    return reps[reps.size() / 2];
}

void run_curve_bench(const BrushBenchOptions &a, const StrokeLight &light) {
    const int threads = effective_threads(a.threads);
    const std::vector<StrokePoint> pts = curve_points();
    std::printf(
        "curve solve: %dx%d view, a %.0f px curve (%zu points, 2 px apart) on a %d-triangle "
        "sphere, light 0, %d thread%s, median of %d replays; vs a highlight stroke of the same "
        "points and radius (hardness 0.5, spacing 0.25)\n",
        kCurveView, kCurveView, double(polyline_length(pts)), pts.size(),
        2 * kCurveRings * 2 * kCurveRings, threads, threads == 1 ? "" : "s", kCurveReplays);
    for (int texture = 0; texture < 2; ++texture) {
        Scene scene = bench_sphere(kCurveRings);
        auto t0 = Clock::now();
        if (texture) {
            FieldChoice tex;
            tex.mode = FieldChoice::Mode::Texture;
            tex.size = 2048;
            apply_field_choice(scene, tex);
        }
        const double prepare_s = seconds_since(t0);
        PreparedScene queries(scene);
        t0 = Clock::now();
        BrushOptions o;
        o.threads = a.threads;
        BrushEngine engine(scene, queries, o);
        const double setup_s = seconds_since(t0);
        const SavedField saved(scene);
        std::printf("  %s field%s: engine setup %.3f s", texture ? "2048^2 texture" : "vertex",
                    texture ? "" : " (51k vertices)", setup_s);
        if (texture) std::printf(", field from the vertices %.3f s", prepare_s);
        std::printf("\n");
        for (Float width : {1.5f, 3.f, 6.f}) {
            Stroke curve;
            curve.tool = Tool::Curve;
            curve.light = light;
            curve.width = width;
            curve.radius = kCurveDefaultRadiusPerWidth * width;
            curve.points = pts;
            curve.where = "bench: views[0].strokes[0]";
            Stroke high = curve;
            high.tool = Tool::Highlight;
            high.width = kCurveDefaultWidth;
            const StrokeReport c = median_replay(engine, scene, saved, curve, kCurveReplays);
            const StrokeReport h = median_replay(engine, scene, saved, high, kCurveReplays);
            std::printf(
                "    width %.1f px, radius %2.0f px: %7zu band samples (%zu with a target), "
                "%7zu unknowns, %4d CG iterations, solve %.4f s, stroke %.4f s = %.0f band "
                "samples/s; residual %.2f deg; highlight %zu stamps %.4f s -> curve/highlight "
                "%.2fx\n",
                double(width), double(curve.radius), c.curve_samples, c.curve_constrained,
                c.run_unknowns, c.solve_iterations, c.solve_seconds, c.seconds,
                double(c.curve_samples) / c.seconds, c.residual_deg, h.stamps, h.seconds,
                c.seconds / h.seconds);
        }
    }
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

    run_curve_bench(a, fixed);
    return 0;
}

}  // namespace microsculpt::bench
