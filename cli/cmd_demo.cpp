// cli/cmd_demo.cpp — `microsculpt demo`: generate the built-in scene, render it, sculpt it
// with the built-in stroke file (a drawn highlight on the sphere, a combed disc, a smeared
// "auto" highlight on the torus, a highlight curve across the top of the sphere; the text of
// scenes/demo/strokes.json, embedded so the binary needs no source tree), render it again
// and write before | after side by side, plus the sculpted scene as glTF.
// Outputs in the folder: scene/ (demo.gltf, demo.bin, studio.exr), strokes.json (the
// embedded stroke file), before.png, render.exr (after, beauty + AOVs), render.png (after),
// before_after.png (side by side), review.png (after, with the groove field drawn over it:
// the field_lines AOV), sculpted.gltf (+ .bin and anisotropy textures),
// disc_tangent_map.png (the sculpted disc's field, KHR encoding, 512²).
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "edit/replay.h"
#include "edit/tangent_map.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "tracer/prepared_scene.h"
#include "tracer/render.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt::cli {

namespace {

/// scenes/demo/strokes.json (tests/cli/test_sculpt.py checks that the two agree).
const char *const kDemoStrokes = R"json({
  "microsculpt_strokes": 1,
  "views": [
    {
      "name": "front",
      "camera": "front",
      "width": 640,
      "height": 360,
      "strokes": [
        {"tool": "highlight", "light": 0, "radius": 8, "hardness": 0.5, "strength": 1.0,
         "points": [[198, 158], [208, 171], [222, 179], [238, 176], [248, 165]]},
        {"tool": "comb", "radius": 10, "hardness": 0.6,
         "points": [[283, 150], [302, 141], [322, 152], [341, 143], [358, 152]]},
        {"tool": "comb", "radius": 10, "hardness": 0.6,
         "points": [[281, 180], [300, 171], [320, 182], [339, 173], [359, 182]]},
        {"tool": "highlight", "light": "auto", "radius": 7, "hardness": 0.4, "strength": 0.8,
         "points": [[384, 206], [398, 212], [416, 214], [434, 211], [448, 205], [456, 199]]},
        {"tool": "curve", "light": 0, "width": 1.5,
         "points": [[200, 151], [211, 146], [222, 144], [233, 146], [244, 151]]}
      ]
    }
  ]
}
)json";

struct DemoArgs {
    std::string out_dir = "demo_out";
    int spp = 64;
    std::string res = "640x360";
    int threads = 0;
    float exposure = kDemoExposure;
    ViewArgs view;
    std::string scene_dir;  ///< where the generated scene goes ("" = <out>/scene)
};

/// before | after, side by side (same size, RGB).
Image side_by_side(const Image &a, const Image &b) {
    Image out(a.width() + b.width(), std::max(a.height(), b.height()), 3);
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) out.set_rgb(x, y, a.rgb(x, y));
    for (int y = 0; y < b.height(); ++y)
        for (int x = 0; x < b.width(); ++x) out.set_rgb(a.width() + x, y, b.rgb(x, y));
    return out;
}

int run_demo(const DemoArgs &a) {
    namespace fs = std::filesystem;
    // The options first: a bad value fails before the folder or the scene is written.
    RenderOptions opts;
    parse_resolution(a.res, &opts.width, &opts.height);
    if (a.spp < 1 || a.spp > kMaxSpp) throw Error("--spp must be in 1.." + std::to_string(kMaxSpp));
    if (!std::isfinite(a.exposure)) throw Error("--exposure must be finite");
    const ViewTransform view = resolve_view_args(a.view);
    fs::create_directories(a.out_dir);
    auto out = [&](const char *name) { return (fs::path(a.out_dir) / name).string(); };
    std::string scene_dir = a.scene_dir.empty() ? out("scene") : a.scene_dir;
    DemoScenePaths paths = write_demo_scene(scene_dir);
    std::printf("demo scene: %s, environment %s\n", paths.gltf.c_str(), paths.environment.c_str());

    Scene scene = load_gltf(paths.gltf);
    scene.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(paths.environment));
    opts.spp = a.spp;
    opts.threads = a.threads;
    Camera camera = choose_camera(scene, CameraOptions{});

    // Before.
    opts.progress = make_progress_bar("before");
    RenderResult before = render(scene, camera, opts);
    LdrOptions png;
    png.exposure = a.exposure;
    png.view = view;
    write_image(out("before.png"), before.beauty, png);

    // Sculpt with the built-in strokes, the fields placed as `sculpt` places them by default
    // (DESIGN §3): the demo meshes have non-overlapping UVs, so they are edited as 1024²
    // texture fields.
    const std::string strokes_path = out("strokes.json");
    write_stroke_text(strokes_path, kDemoStrokes);
    ReplayOptions replay;
    replay.brush.threads = a.threads;
    PreparedScene queries(scene, a.threads);
    ReplayResult sculpted = replay_strokes(
        scene, parse_strokes(kDemoStrokes, strokes_path, a.out_dir), replay, queries);
    for (const std::string &line : sculpted.summaries) std::printf("%s\n", line.c_str());
    save_gltf(scene, out("sculpted.gltf"));

    // The combed disc's field as a KHR_materials_anisotropy tangent map.
    BakeOptions bake;
    bake.size = 512;
    bake.threads = a.threads;
    bake.relative_to_material_rotation = true;
    BakeResult baked = bake_tangent_map(scene, find_mesh(scene, "disc"), bake);
    write_tangent_map(out("disc_tangent_map.png"), baked, /*udim=*/false);

    // After, with all AOVs, and the side-by-side comparison.
    opts.aovs = parse_aov_list("all");
    opts.progress = make_progress_bar("after");
    RenderResult r = render(scene, camera, opts);
    write_render(out("render.exr"), r, 0);
    write_image(out("render.png"), r.beauty, png);
    write_image(out("before_after.png"), side_by_side(before.beauty, r.beauty), png);
    write_image(out("review.png"),
                composite_field_lines(r.beauty, r.aovs.at("field_lines"), a.exposure));
    std::printf(
        "wrote %s (strokes), %s, %s (before | after), %s (beauty + AOVs), %s (the "
        "field drawn over the render), %s, %s (disc tangent map)\n%s\n",
        strokes_path.c_str(), out("sculpted.gltf").c_str(), out("before_after.png").c_str(),
        out("render.exr").c_str(), out("review.png").c_str(), out("before.png").c_str(),
        out("disc_tangent_map.png").c_str(), format_stats(r.stats).c_str());
    return 0;
}

}  // namespace

void register_demo(CLI::App &app, std::function<int()> *run) {
    auto args = std::make_shared<DemoArgs>();
    CLI::App *sub = app.add_subcommand(
        "demo",
        "generate the built-in scene (sphere, disc, torus, studio light), sculpt it "
        "and render before | after");
    sub->add_option("-o,--output", args->out_dir, "output folder")->capture_default_str();
    sub->add_option("--spp", args->spp, "samples per pixel")->capture_default_str();
    sub->add_option("--res", args->res, "resolution WxH")->capture_default_str();
    add_threads_option(sub, &args->threads);
    sub->add_option("--exposure", args->exposure, "PNG exposure in stops")->capture_default_str();
    add_view_options(sub, &args->view);
    sub->add_option("--scene-dir", args->scene_dir,
                    "where to write the generated scene (default <output>/scene)");
    sub->callback([run, args] { *run = [args] { return run_demo(*args); }; });
}

}  // namespace microsculpt::cli
