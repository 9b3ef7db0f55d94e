// cli/cmd_sculpt.cpp — `microsculpt sculpt`: replay a stroke file on a scene's direction
// field and write the edited scene as glTF — the asset job of gltf/asset_job.h, with
// Embree visibility from tracer/prepared_scene.h — printing one summary line per stroke, and
// optionally render it from the first view (its benchmark is `microsculpt bench brush`,
// bench/bench_brush.cpp). Bad input (stroke file, scene, options, output paths) throws
// microsculpt::Error before anything is written: exit 1, one line, no output file.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "gltf/asset_job.h"
#include "tracer/prepared_scene.h"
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
    int spp = 64;  ///< --render's samples per pixel: `render`'s default
    int max_depth = RenderOptions{}.max_depth;
    float exposure = 0;
    ViewArgs view;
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
    if (a.spp < 1 || a.spp > kMaxSpp) throw Error("--spp must be in 1.." + std::to_string(kMaxSpp));
    if (!std::isfinite(a.exposure)) throw Error("--exposure must be finite");
    const ViewTransform display = resolve_view_args(a.view);

    AssetJob job;
    job.scene_path = a.scene.scene_path;
    job.strokes_path = a.strokes;
    job.output = a.output;
    job.inputs = {a.scene.env_path};
    job.other_outputs = {a.render_path};
    if (!a.field.empty()) job.replay.field = parse_field_choice(a.field);
    job.replay.brush.threads = a.threads;
    job.replay.verbose = a.verbose;

    AssetJobHooks hooks;
    hooks.load = [&] { return load_scene(a.scene); };
    hooks.make_queries = [&](const Scene &scene) {
        return std::make_unique<PreparedScene>(scene, a.threads);
    };
    // The reports, then the render, before anything is written: a late failure leaves no
    // glTF behind.
    RenderResult rendered;
    std::string rendered_view;  // "'<name>', WxH" of the first view, which --render shows
    hooks.before_save = [&](const Scene &scene, const StrokeFile &strokes,
                            const ReplayResult &replay) {
        if (a.verbose) {
            const auto &candidates = replay.candidate_descriptions;
            std::printf("%zu light candidate%s:\n", candidates.size(),
                        candidates.size() == 1 ? "" : "s");
            for (size_t k = 0; k < candidates.size(); ++k)
                std::printf("  %zu: %s\n", k, candidates[k].c_str());
        }
        for (const std::string &line : replay.summaries) std::printf("%s\n", line.c_str());
        std::fflush(stdout);
        if (a.render_path.empty()) return;
        const StrokeView &view = strokes.views.front();
        RenderOptions ro;
        ro.width = view.width;
        ro.height = view.height;
        ro.spp = a.spp;
        ro.max_depth = a.max_depth;
        ro.threads = a.threads;
        ro.progress = make_progress_bar("render");
        rendered = render(scene, view.camera, ro);
        rendered_view = "'" + view.name + "', " + std::to_string(view.width) + "x" +
                        std::to_string(view.height);
    };
    AssetJobResult result = run_asset_job(job, hooks);
    if (!result.error.empty()) throw Error(result.error);
    std::printf("wrote %s\n", a.output.c_str());

    if (!a.render_path.empty()) {
        write_render(a.render_path, rendered, a.exposure, display);
        std::printf("wrote %s (view %s, %d spp)\n", a.render_path.c_str(), rendered_view.c_str(),
                    a.spp);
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
    sub->add_option("--spp", args->spp, "samples per pixel for --render")->capture_default_str();
    sub->add_option("--max-depth", args->max_depth, "path depth for --render")
        ->capture_default_str();
    sub->add_option("--exposure", args->exposure, "exposure in stops for a PNG/JPEG --render");
    add_view_options(sub, &args->view);
    add_threads_option(sub, &args->threads);
    sub->add_flag("-v,--verbose", args->verbose,
                  "list the light candidates and every candidate's score per stroke");
    sub->callback([run, args] { *run = [args] { return run_sculpt(*args); }; });
}

}  // namespace microsculpt::cli
