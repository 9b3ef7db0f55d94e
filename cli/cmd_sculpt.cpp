// cli/cmd_sculpt.cpp — `microsculpt sculpt`: replay a stroke file on a scene's direction
// field (edit/brush.h with Embree visibility from tracer/brush_view.h), print one summary
// line per stroke, write the edited scene as glTF (gltf/gltf_export.h) and optionally render
// it from the first view (its benchmark is `microsculpt bench brush`, bench/bench_brush.cpp).
// Bad input (stroke file, scene, options, output paths) throws microsculpt::Error before
// anything is written: exit 1, one line, no output file.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "commands.h"
#include "edit/brush.h"
#include "edit/field_setup.h"
#include "gltf/gltf_export.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "tracer/brush_view.h"
#include "util/error.h"
#include "util/image_io.h"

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
    if (!a.render_path.empty())
        check_output(a.render_path, {".png", ".jpg", ".jpeg", ".exr"}, "image");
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
            std::printf("  %zu: %s\n", k,
                        describe_candidate(scene, engine.candidates()[k]).c_str());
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
}

}  // namespace microsculpt::cli
