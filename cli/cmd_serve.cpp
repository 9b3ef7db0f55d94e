// cli/cmd_serve.cpp — `microsculpt serve`: the interactive editor (DESIGN §10, issue 11).
//
// Loads the scene exactly as `sculpt` does (scene options, --field, the BrushEngine over
// Embree visibility), then serves the page and the JSON API of cli/serve/server.h on
// 127.0.0.1 (another address only with --host). The first line on stdout is the URL with
// the session's token. Bad input (scene, environment, lights, camera, options, an output
// folder that cannot be made) is reported before the server starts: exit 1, one line.
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "edit/field_setup.h"
#include "serve/server.h"
#include "serve/session.h"
#include "util/error.h"

namespace microsculpt::cli {

namespace {

struct ServeArgs {
    SceneOptions scene;
    CameraOptions camera;
    std::string res = std::to_string(serve::ProgressiveOptions{}.width) + "x" +
                      std::to_string(serve::ProgressiveOptions{}.height);
    std::string field;
    std::string out_dir;
    std::string host = "127.0.0.1";
    int port = 0;
    int spp = serve::ProgressiveOptions{}.max_spp;
    int max_depth = serve::ProgressiveOptions{}.max_depth;
    int field_spacing = serve::ProgressiveOptions{}.field_line_spacing;
    int threads = 0;
    float exposure = kDemoExposure;  ///< the page's EV control starts here
    ViewArgs view;                   ///< the page's view selector starts here
    bool stats = false;
};

nlohmann::json vec_json(const Vec3f &v) { return nlohmann::json::array({v.x, v.y, v.z}); }

/// The §5 camera of the initial view: a glTF camera by name, else the look-at chosen by
/// the usual camera options.
nlohmann::json initial_camera(const Scene &scene, const CameraOptions &o) {
    Camera c = choose_camera(scene, o);
    if (o.lookat.empty() && !c.name.empty() && scene.find_camera(c.name) >= 0) return c.name;
    return {{"eye", vec_json(c.eye)},
            {"target", vec_json(c.target)},
            {"up", vec_json(c.up)},
            {"yfov_deg", degrees(c.yfov)}};
}

int run_serve(const ServeArgs &a) {
    namespace fs = std::filesystem;
    serve::block_stop_signals();  // before the first thread: SIGTERM stops the server cleanly
    serve::SessionOptions so;
    parse_resolution(a.res, &so.render.width, &so.render.height);
    check_image_budget(so.render.width, so.render.height, 8, "--res " + a.res);
    if (a.spp < 1 || a.spp > serve::kMaxPreviewSpp)
        throw Error("--spp must be in 1.." + std::to_string(serve::kMaxPreviewSpp));
    if (a.max_depth < 1 || a.max_depth > kMaxDepth)
        throw Error("--max-depth must be in 1.." + std::to_string(kMaxDepth));
    if (!std::isfinite(a.exposure)) throw Error("--exposure must be finite");
    so.render.view = resolve_view_args(a.view);
    if (a.field_spacing < kMinFieldLineSpacing || a.field_spacing > kMaxFieldLineSpacing)
        throw Error("--field-spacing must be in " + std::to_string(kMinFieldLineSpacing) + ".." +
                    std::to_string(kMaxFieldLineSpacing) + " pixels");
    if (a.port < 0 || a.port > 65535) throw Error("--port must be in 0..65535");
    if (a.host.empty()) throw Error("--host must not be empty");
    FieldChoice field;
    if (!a.field.empty()) field = parse_field_choice(a.field);
    std::error_code ec;
    if (fs::exists(a.out_dir, ec) && !fs::is_directory(a.out_dir, ec))
        throw Error(a.out_dir + ": exists and is not a directory");
    Scene scene = load_scene(a.scene);
    nlohmann::json camera = initial_camera(scene, a.camera);
    apply_field_choice(scene, field);
    // A folder made here is removed again (when still empty) if the server cannot start
    // (e.g. --host cannot be listened on): a refused start leaves no output behind.
    const bool made_out_dir = !fs::exists(a.out_dir, ec);
    fs::create_directories(a.out_dir, ec);
    if (!fs::is_directory(a.out_dir)) throw Error(a.out_dir + ": cannot create the folder");

    so.out_dir = fs::absolute(a.out_dir).lexically_normal().string();
    so.threads = a.threads;
    so.render.max_spp = a.spp;
    so.render.max_depth = a.max_depth;
    so.render.threads = a.threads;
    so.render.exposure = a.exposure;
    so.render.field_line_spacing = a.field_spacing;
    if (a.stats)
        so.render.log = [](const std::string &line) {
            std::fprintf(stderr, "serve: %s\n", line.c_str());
        };
    try {
        serve::Session session(std::move(scene), camera, so);
        serve::ServerOptions srv;
        srv.host = a.host;
        srv.port = a.port;
        srv.log_requests = a.stats;
        return serve::serve_forever(session, srv);
    } catch (...) {
        if (made_out_dir) fs::remove(a.out_dir, ec);  // only if empty
        throw;
    }
}

}  // namespace

void register_serve(CLI::App &app, std::function<int()> *run) {
    auto args = std::make_shared<ServeArgs>();
    CLI::App *sub = app.add_subcommand(
        "serve", "interactive editor in the browser: paint highlights, save a stroke file");
    add_scene_options(sub, &args->scene);
    add_camera_options(sub, &args->camera);
    sub->add_option("-o,--output", args->out_dir,
                    "output folder: strokes.json, edited.gltf and its tangent maps")
        ->required();
    sub->add_option("--res", args->res, "preview (and stroke view) resolution WxH")
        ->capture_default_str();
    sub->add_option("--spp", args->spp, "samples per pixel of the refined frame")
        ->capture_default_str();
    sub->add_option("--max-depth", args->max_depth, "maximum path vertices")->capture_default_str();
    sub->add_option("--exposure", args->exposure,
                    "display exposure in stops (the page's EV control starts here; the "
                    "default is the demo PNGs')")
        ->capture_default_str();
    add_view_options(sub, &args->view);
    sub->add_option("--field-spacing", args->field_spacing,
                    "pixels between the field-lines overlay's segments")
        ->capture_default_str();
    sub->add_option("--field", args->field,
                    "where the field lives: vertex, texture or texture:SIZE (as sculpt)");
    sub->add_option("--port", args->port, "TCP port (0: a free port)")->capture_default_str();
    sub->add_option("--host", args->host,
                    "listen address (anything but 127.0.0.1 exposes the editor)")
        ->capture_default_str();
    add_threads_option(sub, &args->threads);
    sub->add_flag("--stats", args->stats,
                  "print each frame's sample count and latency, and each request but the "
                  "page's state polls, on stderr");
    sub->callback([run, args] { *run = [args] { return run_serve(*args); }; });
}

}  // namespace microsculpt::cli
