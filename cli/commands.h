// cli/commands.h — the `microsculpt` subcommands and the options they share.
//
// Every command registers its options on a CLI11 subcommand and returns the process exit
// code: 0 on success; microsculpt::Error (bad input) is caught in main and becomes exit 1
// with one line "microsculpt: <message>"; CLI11 parse errors become exit 2.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "scene/scene.h"
#include "tracer/render.h"
#include "util/limits.h"
#include "util/overwrite_guard.h"  // refuse_overwriting_inputs
#include "util/view_transform.h"

namespace microsculpt::cli {

/// Scene-level options shared by render, sculpt and bake.
struct SceneOptions {
    std::string scene_path;
    std::string env_path;
    float env_rotate_deg = 0;
    float env_intensity = 1;
    bool env_mis_compensation = false;
    std::vector<std::string> lights;
};
void add_scene_options(CLI::App *app, SceneOptions *o);
/// Loads the glTF, attaches the environment and the --light lights. Throws Error.
Scene load_scene(const SceneOptions &o);

/// Camera options (--camera NAME | --lookat EYE:TARGET [--up] [--fov]).
struct CameraOptions {
    std::string camera_name;
    std::string lookat;
    std::string up = "0,1,0";
    float fov_deg = 40;
};
void add_camera_options(CLI::App *app, CameraOptions *o);
/// The chosen camera: --camera, else --lookat, else the scene's first camera, else a
/// view framing the scene's bounds.
Camera choose_camera(const Scene &scene, const CameraOptions &o);

/// The display exposure (stops) of the demo's PNGs and `serve`'s default one: the demo's
/// studio map is bright, so its white floor reads at 1.5 stops down (render's and sculpt's
/// --exposure default to 0, the linear values as they are).
constexpr float kDemoExposure = -1.5f;

/// Adds "--threads N" (0..kMaxThreads of util/limits.h; anything else is a usage error,
/// exit 2).
CLI::Option *add_threads_option(CLI::App *app, int *threads);
/// --view standard|filmic|agx, --ocio CONFIG, --ocio-view VIEW (util/view_transform.h).
struct ViewArgs {
    std::string view = "standard";
    std::string ocio;
    std::string ocio_view;
};
void add_view_options(CLI::App *app, ViewArgs *args);
/// The view of the options, its OpenColorIO config and view loaded (a bad one is an Error
/// naming the config or view before any work).
ViewTransform resolve_view_args(const ViewArgs &args);
/// Throws Error when a width × height image of `channels` floats (times `layers`)
/// exceeds the memory budget (util/budget.h); `what` names the option.
void check_image_budget(int width, int height, int channels, const std::string &what);

/// Parses "WxH" (each 1..kMaxImageSide).
void parse_resolution(const std::string &s, int *w, int *h);
/// Parses "x0,y0,x1,y1".
CropWindow parse_crop(const std::string &s);
/// Writes beauty (+ AOV layers for .exr) atomically by extension.
void write_render(const std::string &path, const RenderResult &r, float exposure,
                  const ViewTransform &view = {});
/// A terminal progress bar on stderr (only when stderr is a terminal).
std::function<void(int, int)> make_progress_bar(const std::string &label);
/// "rays N (camera, bounce, shadow), X Mrays/s, Y Msamples/s, T s".
std::string format_stats(const RenderStats &s);

void register_render(CLI::App &app, std::function<int()> *run);
void register_info(CLI::App &app, std::function<int()> *run);
void register_demo(CLI::App &app, std::function<int()> *run);
void register_bench(CLI::App &app, std::function<int()> *run);
void register_bake(CLI::App &app, std::function<int()> *run);
void register_sculpt(CLI::App &app, std::function<int()> *run);
void register_serve(CLI::App &app, std::function<int()> *run);

}  // namespace microsculpt::cli
