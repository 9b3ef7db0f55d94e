// cli/cmd_sculpt.cpp — `microsculpt sculpt`: replay a stroke file on a scene's direction
// field (core/brush.h with Embree visibility from tracer/brush_view.h), print one summary
// line per stroke, write the edited scene as glTF (core/gltf_export.h) and optionally render
// it from the first view; and `microsculpt bench-brush`, the brush engine's throughput
// (stamps/s of a 200-stamp stroke at radius 20 px in a 1024×1024 view on ~100k- and
// ~1M-vertex spheres, and on a 2048² texture field of a ~100k-triangle sphere, with its
// one-time texel-to-surface mapping) and the time of one "auto" light choice under the
// studio map.
// Bad input (stroke file, scene, options, output paths) throws microsculpt::Error before
// anything is written: exit 1, one line, no output file.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "cli/commands.h"
#include "core/brush.h"
#include "core/demo_scene.h"
#include "core/error.h"
#include "core/field_setup.h"
#include "core/gltf_export.h"
#include "core/image_io.h"
#include "core/procedural.h"
#include "tracer/brush_view.h"

namespace microsculpt::cli {

namespace {

struct SculptArgs {
    SceneOptions scene;
    std::string strokes;
    std::string output;
    std::string render_path;
    std::string field;  ///< --field: "" (DESIGN §3 default), vertex, texture[:SIZE]
    bool verbose = false;
    int threads = 0;
    int spp = 64;
    int max_depth = 8;
    float exposure = 0;
};

/// Refuses an output path whose extension is not in `exts` or whose folder is missing.
void check_output(const std::string &path, std::initializer_list<const char *> exts,
                  const char *what) {
    std::string ext = file_extension(path);
    bool ok = false;
    std::string list;
    for (const char *e : exts) {
        ok = ok || ext == e;
        list += (list.empty() ? "" : ", ") + std::string(e);
    }
    if (!ok)
        throw Error(path + ": unsupported " + what + " format '" + ext + "' (use " + list + ")");
    std::filesystem::path dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw Error(path + ": directory '" + dir.string() + "' does not exist");
}

int run_sculpt(const SculptArgs &a) {
    auto t0 = std::chrono::steady_clock::now();
    check_output(a.output, {".gltf", ".glb"}, "scene");
    if (!a.render_path.empty()) check_output(a.render_path, {".png", ".jpg", ".jpeg", ".exr"},
                                             "image");
    if (a.threads < 0) throw Error("--threads must be >= 0");
    if (a.spp < 1) throw Error("--spp must be >= 1");
    if (!std::isfinite(a.exposure)) throw Error("--exposure must be finite");

    // The stroke file first: it is cheap and its errors should not wait for a big load.
    FieldChoice field;
    if (!a.field.empty()) field = parse_field_choice(a.field);
    StrokeFile strokes = load_strokes(a.strokes);
    std::vector<std::string> inputs{a.scene.scene_path, a.scene.env_path, a.strokes};
    for (const StrokeView &v : strokes.views)
        for (const Stroke &s : v.strokes) inputs.push_back(s.mask_path);
    refuse_overwriting_inputs(a.output, inputs);
    refuse_overwriting_inputs(a.render_path, inputs);
    Scene scene = load_scene(a.scene);
    resolve_strokes(&strokes, scene);
    for (const StrokeView &v : strokes.views) v.camera.validate(v.where + ": camera");
    apply_field_choice(scene, field);

    BrushView queries(scene);
    BrushOptions opts;
    opts.threads = a.threads;
    BrushEngine engine(scene, queries, opts);
    if (a.verbose) {
        std::printf("%zu light candidate%s:\n", engine.candidates().size(),
                    engine.candidates().size() == 1 ? "" : "s");
        for (size_t k = 0; k < engine.candidates().size(); ++k)
            std::printf("  %zu: %s\n", k, describe_candidate(scene, engine.candidates()[k]).c_str());
    }
    std::vector<StrokeReport> reports = engine.apply(strokes);
    for (const StrokeReport &r : reports)
        std::printf("%s\n", format_report(scene, engine.candidates(), r, a.verbose).c_str());
    std::fflush(stdout);

    // The render is made before anything is written, so that a late failure leaves no
    // glTF behind.
    RenderResult r;
    if (!a.render_path.empty()) {
        const StrokeView &view = strokes.views.front();
        RenderOptions ro;
        ro.width = view.width;
        ro.height = view.height;
        ro.spp = a.spp;
        ro.max_depth = a.max_depth;
        ro.threads = a.threads;
        ro.progress = make_progress_bar("render");
        r = render(scene, view.camera, ro);
    }
    save_gltf(scene, a.output);
    std::printf("wrote %s\n", a.output.c_str());

    if (!a.render_path.empty()) {
        const StrokeView &view = strokes.views.front();
        write_render(a.render_path, r, a.exposure);
        std::printf("wrote %s (view '%s', %dx%d, %d spp)\n", a.render_path.c_str(),
                    view.name.c_str(), view.width, view.height, a.spp);
    }
    if (a.verbose)
        std::printf("total %.3f s\n",
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return 0;
}

// ---- bench-brush ----------------------------------------------------------------------

struct BenchBrushArgs {
    int threads = 0;
    std::string env_path;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Scene bench_sphere(int rings) {
    Scene s = make_anisotropic_sphere_scene(rings);
    s.lights.push_back(Light::point(Vec3f(2.f, 2.5f, 3.f), Color3f(20.f)));
    return s;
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

/// The benchmark stroke replayed 5 times on fresh views (grid and visibility from
/// scratch); the report of the median replay, *view_s the view set-up time of the last.
StrokeReport time_stroke(BrushEngine &engine, const StrokeLight &light, double *view_s) {
    CameraProjection proj(bench_view({}).camera, 1024, 1024);
    std::vector<StrokeReport> reports;
    for (int rep = 0; rep < 5; ++rep) {
        auto t0 = std::chrono::steady_clock::now();
        reports.push_back(engine.apply_view(bench_view({bench_stroke(light)}), proj)[0]);
        *view_s = seconds_since(t0) - reports.back().seconds;
    }
    std::sort(reports.begin(), reports.end(),
              [](const StrokeReport &x, const StrokeReport &y) { return x.seconds < y.seconds; });
    return reports[2];
}

int run_bench_brush(const BenchBrushArgs &a) {
    int threads = a.threads > 0 ? a.threads : int(std::thread::hardware_concurrency());
    std::printf("brush benchmark: 1024x1024 view, 200-stamp highlight stroke, radius 20 px, "
                "%d thread%s\n", threads, threads == 1 ? "" : "s");
    StrokeLight fixed;
    fixed.kind = StrokeLight::Kind::Index;
    fixed.index = 0;
    // (a) The same sphere at ~100k and ~1M vertices: 10× the vertices under each stamp.
    // (b) The ~100k sphere plus a ~900k-vertex sphere behind the camera: a 1M-vertex scene
    //     whose footprints hold what the 100k one's do, isolating the mesh-size term.
    struct Case {
        const char *label;
        int rings, extra_rings;
    };
    const Case cases[3] = {{"100k sphere", 224, 0},
                           {"1M sphere", 707, 0},
                           {"100k sphere + 900k elsewhere", 224, 671}};
    double per_stamp[3] = {0, 0, 0};
    for (int i = 0; i < 3; ++i) {
        Scene scene = bench_sphere(cases[i].rings);
        if (cases[i].extra_rings > 0) {
            scene.meshes.push_back(make_uv_sphere(1.f, cases[i].extra_rings,
                                                  2 * cases[i].extra_rings));
            scene.meshes.back().material = 0;
            scene.instances.push_back(
                Instance{1, glm::translate(Mat4f(1.f), Vec3f(0.f, 0.f, 8.f)), -1});
        }
        size_t vertices = 0;
        for (const Mesh &m : scene.meshes) vertices += m.vertex_count();
        auto t0 = std::chrono::steady_clock::now();
        BrushView queries(scene);
        double bvh_s = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        BrushOptions o;
        o.threads = a.threads;
        BrushEngine engine(scene, queries, o);
        double setup_s = seconds_since(t0);
        double view_s = 0;
        StrokeReport r = time_stroke(engine, fixed, &view_s);
        per_stamp[i] = r.seconds / double(r.stamps);
        std::printf("  %-29s %8zu vertices: %zu stamps in %.4f s = %.0f stamps/s (%.1f us/stamp, "
                    "%.0f vertices/stamp); setup: BVH %.3f s, welding %.3f s, view grid %.3f s\n",
                    cases[i].label, vertices, r.stamps, r.seconds, double(r.stamps) / r.seconds,
                    1e6 * per_stamp[i], double(r.footprint_vertices) / double(r.stamps), bvh_s,
                    setup_s, view_s);
    }
    std::printf("  stamp cost, 1M sphere / 100k sphere: %.2fx (footprints hold ~10x the "
                "vertices); 1M scene / 100k sphere at equal footprints: %.2fx\n",
                per_stamp[1] / per_stamp[0], per_stamp[2] / per_stamp[0]);

    // (c) A texture field: 2048² texels on a ~100k-triangle sphere, mapped to the surface
    //     once (the engine's construction), then the same stroke over texel samples.
    {
        Scene scene = bench_sphere(158);
        FieldChoice tex;
        tex.mode = FieldChoice::Mode::Texture;
        tex.size = 2048;
        auto t0 = std::chrono::steady_clock::now();
        apply_field_choice(scene, tex);
        double make_s = seconds_since(t0);
        BrushView queries(scene);
        BrushOptions o;
        o.threads = a.threads;
        t0 = std::chrono::steady_clock::now();
        BrushEngine engine(scene, queries, o);
        double map_s = seconds_since(t0);
        double view_s = 0;
        StrokeReport r = time_stroke(engine, fixed, &view_s);
        double per = r.seconds / double(r.stamps);
        std::printf("  %-29s %8zu triangles: %zu stamps in %.4f s = %.0f stamps/s (%.1f us/stamp, "
                    "%.0f texels/stamp; %.2fx the 100k-vertex stamp); setup: field from the "
                    "vertices %.3f s, texel-to-surface mapping %.3f s, view grid %.3f s\n",
                    "2048^2 texture field", scene.meshes[0].triangle_count(), r.stamps,
                    r.seconds, 1.0 / per, 1e6 * per,
                    double(r.footprint_vertices) / double(r.stamps), per / per_stamp[0],
                    make_s, map_s, view_s);
    }

    // One "auto" choice on the 1M-vertex sphere under the studio environment.
    Scene scene = bench_sphere(707);
    std::string env = a.env_path;
    std::filesystem::path tmp;
    if (env.empty()) {
        std::filesystem::path shared = "../shared/data/env/studio_small_03_1k.hdr";
        if (std::filesystem::exists(shared)) {
            env = shared.string();
        } else {
            tmp = std::filesystem::temp_directory_path() / "microsculpt-bench-brush-env.exr";
            Image img = make_studio_environment(512);
            write_exr(tmp.string(), {ExrLayer{"", &img}}, ExrPixelType::Half);
            env = tmp.string();
        }
    }
    scene.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(env));
    BrushView queries(scene);
    BrushOptions o;
    o.threads = a.threads;
    auto t0 = std::chrono::steady_clock::now();
    std::vector<LightCandidate> cands = light_candidates(scene, o.light_select);
    double cand_s = seconds_since(t0);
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
    std::printf("  auto light choice under %s: %zu candidates (sampling + clustering %.4f s), "
                "%zu region vertices; one-stamp stroke %.4f s with auto vs %.4f s with a fixed "
                "light -> choice %.4f s; chose candidate %d, runner-up %d\n",
                env.c_str(), cands.size(), cand_s, auto_report.vertices_touched, stroke_s[1],
                stroke_s[0], stroke_s[1] - stroke_s[0], auto_report.light,
                auto_report.choice.runner_up);
    if (!tmp.empty()) std::filesystem::remove(tmp);
    return 0;
}

}  // namespace

void register_sculpt(CLI::App &app, std::function<int()> *run) {
    auto args = std::make_shared<SculptArgs>();
    CLI::App *sub = app.add_subcommand(
        "sculpt", "replay a stroke file on the scene's direction field and write the glTF");
    add_scene_options(sub, &args->scene);
    sub->add_option("--strokes", args->strokes, "stroke file (microsculpt_strokes v1 JSON)")
        ->required();
    sub->add_option("-o,--output", args->output, "output scene (.gltf or .glb)")->required();
    sub->add_option("--render", args->render_path,
                    "also render the edited scene from the first view (.png, .jpg, .exr)");
    sub->add_option("--field", args->field,
                    "where the field lives: vertex, texture or texture:SIZE (default: a "
                    "texture for meshes with non-overlapping UVs, else the vertices)");
    sub->add_option("--spp", args->spp, "samples per pixel for --render (default 64)");
    sub->add_option("--max-depth", args->max_depth, "path depth for --render (default 8)");
    sub->add_option("--exposure", args->exposure, "exposure in stops for a PNG/JPEG --render");
    add_threads_option(sub, &args->threads);
    sub->add_flag("-v,--verbose", args->verbose,
                  "list the light candidates and every candidate's score per stroke");
    sub->callback([run, args] { *run = [args] { return run_sculpt(*args); }; });

    auto bench = std::make_shared<BenchBrushArgs>();
    CLI::App *bsub = app.add_subcommand(
        "bench-brush", "print the brush engine's stamps/s and the time of an auto light choice");
    add_threads_option(bsub, &bench->threads);
    bsub->add_option("--env", bench->env_path, "environment map for the auto choice");
    bsub->callback([run, bench] { *run = [bench] { return run_bench_brush(*bench); }; });
}

}  // namespace microsculpt::cli
