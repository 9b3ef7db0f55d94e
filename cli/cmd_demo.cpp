// cli/cmd_demo.cpp — `microsculpt demo`: generate the built-in scene and render it.
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "core/demo_scene.h"
#include "core/error.h"
#include "core/gltf_io.h"

namespace microsculpt::cli {

namespace {

struct DemoArgs {
    std::string out_dir = "demo_out";
    int spp = 64;
    std::string res = "640x360";
    int threads = 0;
    float exposure = -1.5f;  ///< the studio map is bright: PNG output is 1.5 stops down
};

int run_demo(const DemoArgs &a) {
    std::filesystem::create_directories(a.out_dir);
    std::string scene_dir = (std::filesystem::path(a.out_dir) / "scene").string();
    DemoScenePaths paths = write_demo_scene(scene_dir);
    std::printf("demo scene: %s, environment %s\n", paths.gltf.c_str(),
                paths.environment.c_str());

    Scene scene = load_gltf(paths.gltf);
    scene.environment =
        std::make_shared<EnvironmentMap>(EnvironmentMap::load(paths.environment));
    RenderOptions opts;
    parse_resolution(a.res, &opts.width, &opts.height);
    opts.spp = a.spp;
    opts.threads = a.threads;
    opts.aovs = parse_aov_list("all");
    opts.progress = make_progress_bar("demo");
    Camera camera = choose_camera(scene, CameraOptions{});
    RenderResult r = render(scene, camera, opts);
    std::string exr = (std::filesystem::path(a.out_dir) / "render.exr").string();
    std::string png = (std::filesystem::path(a.out_dir) / "render.png").string();
    write_render(exr, r, 0);
    RenderResult beauty_only{r.beauty, {}, r.stats};
    write_render(png, beauty_only, a.exposure);
    std::printf("wrote %s (beauty + AOVs) and %s\n%s\n", exr.c_str(), png.c_str(),
                format_stats(r.stats).c_str());
    return 0;
}

}  // namespace

void register_demo(CLI::App &app, std::function<int()> *run) {
    auto args = std::make_shared<DemoArgs>();
    CLI::App *sub = app.add_subcommand(
        "demo", "generate the built-in scene (sphere, disc, torus, studio light) and render it");
    sub->add_option("-o,--output", args->out_dir, "output folder (default demo_out)");
    sub->add_option("--spp", args->spp, "samples per pixel (default 64)");
    sub->add_option("--res", args->res, "resolution WxH (default 640x360)");
    sub->add_option("--threads", args->threads, "worker threads, 0 = all cores");
    sub->add_option("--exposure", args->exposure, "PNG exposure in stops (default -1.5)");
    sub->callback([run, args] { *run = [args] { return run_demo(*args); }; });
}

}  // namespace microsculpt::cli
