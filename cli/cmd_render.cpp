// cli/cmd_render.cpp — `microsculpt render`: path-trace a glTF scene to EXR/PNG.
// `--aov field_lines` adds the field overlay (tracer/render.h render_field_lines): an RGBA
// layer of an EXR, or, as the only AOV of a PNG/JPEG, the beauty with the segments drawn
// over it. The command's own defaults (image size, spp) are RenderArgs'; the others are
// RenderOptions'; --help prints them from there.
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt::cli {

namespace {

struct RenderArgs {
    SceneOptions scene;
    CameraOptions camera;
    std::string res = "640x480";
    int spp = 64;
    int max_depth = RenderOptions{}.max_depth;
    uint32_t seed = RenderOptions{}.seed;
    int threads = 0;
    std::string aovs;
    std::string crop;
    std::string sampler = "sobol";
    std::string env_strategy = "mis";
    int field_spacing = RenderOptions{}.field_line_spacing;
    float exposure = 0;
    ViewArgs view;
    bool stats = false;
    std::string output;
};

/// Fails before any work when the output cannot be written.
void check_output_path(const std::string &path) {
    std::string ext = file_extension(path);
    if (ext != ".exr" && ext != ".png" && ext != ".jpg" && ext != ".jpeg")
        throw Error(path + ": unsupported output format '" + ext + "' (use .exr, .png, .jpg)");
    std::filesystem::path dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw Error(path + ": directory '" + dir.string() + "' does not exist");
}

int run_render(const RenderArgs &a) {
    check_output_path(a.output);
    RenderOptions opts;
    parse_resolution(a.res, &opts.width, &opts.height);
    opts.spp = a.spp;
    opts.max_depth = a.max_depth;
    opts.seed = a.seed;
    opts.threads = a.threads;
    opts.aovs = parse_aov_list(a.aovs);
    if (!a.crop.empty()) opts.crop = parse_crop(a.crop);
    if (a.sampler == "sobol")
        opts.sampler = SamplerKind::Sobol;
    else if (a.sampler == "independent")
        opts.sampler = SamplerKind::Independent;
    else
        throw Error("--sampler: expected sobol or independent, got '" + a.sampler + "'");
    if (a.env_strategy == "mis")
        opts.env_strategy = EnvStrategy::Mis;
    else if (a.env_strategy == "light")
        opts.env_strategy = EnvStrategy::LightOnly;
    else if (a.env_strategy == "bsdf")
        opts.env_strategy = EnvStrategy::BsdfOnly;
    else
        throw Error("--env-strategy: expected mis, light or bsdf, got '" + a.env_strategy + "'");
    if (!std::isfinite(a.exposure)) throw Error("--exposure must be finite");
    const ViewTransform view = resolve_view_args(a.view);
    opts.field_line_spacing = a.field_spacing;
    const bool overlay_only = opts.aovs == std::vector<Aov>{Aov::FieldLines};
    if (overlay_only && file_extension(a.output) != ".exr" && view.kind != ViewKind::Standard)
        throw Error(a.output + ": the field_lines composite is drawn in the standard view only");
    if (!opts.aovs.empty() && !overlay_only && file_extension(a.output) != ".exr")
        throw Error(a.output +
                    ": AOVs are written as EXR layers; use an .exr output (only "
                    "field_lines alone can be drawn into a PNG/JPEG)");
    // Beauty and its accumulator, 4 floats per AOV layer: checked before loading.
    check_image_budget(opts.width, opts.height, 8 + 4 * int(opts.aovs.size()), "--res " + a.res);
    refuse_overwriting_inputs(a.output, {a.scene.scene_path, a.scene.env_path});

    Scene scene = load_scene(a.scene);
    refuse_overwriting_inputs(a.output, scene.files);  // its buffers and images too
    Camera camera = choose_camera(scene, a.camera);
    opts.progress = make_progress_bar("render");
    RenderResult r = render(scene, camera, opts);
    if (overlay_only && file_extension(a.output) != ".exr")
        write_image(a.output,
                    composite_field_lines(r.beauty, r.aovs.at("field_lines"), a.exposure));
    else
        write_render(a.output, r, a.exposure, view);
    if (a.stats)
        std::printf("%s\n%s", format_stats(r.stats).c_str(), format_stage_table(r.stats).c_str());
    return 0;
}

}  // namespace

void register_render(CLI::App &app, std::function<int()> *run) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App *sub = app.add_subcommand("render", "path-trace a glTF scene to EXR or PNG");
    add_scene_options(sub, &args->scene);
    add_camera_options(sub, &args->camera);
    sub->add_option("--res", args->res, "resolution WxH")->capture_default_str();
    sub->add_option("--spp", args->spp, "samples per pixel")->capture_default_str();
    sub->add_option("--max-depth", args->max_depth, "maximum path vertices")->capture_default_str();
    sub->add_option("--seed", args->seed, "sampler seed")->capture_default_str();
    add_threads_option(sub, &args->threads);
    sub->add_option("--aov", args->aovs,
                    "AOV layers: albedo,normal,direction,uv,depth,specular,id,field_lines or "
                    "all (field_lines alone with a PNG/JPEG: the beauty with the field drawn "
                    "over it)");
    sub->add_option("--field-spacing", args->field_spacing,
                    "pixels between the field_lines segments")
        ->capture_default_str();
    sub->add_option("--crop", args->crop, "render only pixels x0,y0,x1,y1 (x1, y1 exclusive)");
    sub->add_option("--sampler", args->sampler,
                    "sobol (default: Owen-scrambled Sobol', the BSDF directions multi-jittered) "
                    "or independent");
    sub->add_option("--env-strategy", args->env_strategy,
                    "estimator for the environment and emissive triangles: mis "
                    "(default), light or bsdf");
    sub->add_option("--exposure", args->exposure, "exposure in stops for PNG/JPEG output");
    add_view_options(sub, &args->view);
    sub->add_flag("--stats", args->stats,
                  "print rays, Mrays/s, samples/s, time and the tracer's time per stage");
    sub->add_option("-o,--output", args->output, "output image (.exr, .png, .jpg)")->required();
    sub->callback([run, args] { *run = [args] { return run_render(*args); }; });
}

}  // namespace microsculpt::cli
