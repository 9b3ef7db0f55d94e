// cli/common.cpp — options shared by several subcommands: scene, camera, outputs, progress.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "commands.h"
#include "gltf/gltf_import.h"
#include "util/budget.h"
#include "util/error.h"
#include "util/image_io.h"
#include "util/limits.h"
#include "util/simd.h"

namespace microsculpt::cli {

void add_scene_options(CLI::App *app, SceneOptions *o) {
    app->add_option("scene", o->scene_path, "glTF 2.0 scene (.gltf or .glb)")->required();
    app->add_option("--env", o->env_path, "environment map, lat-long (.hdr, .exr)");
    app->add_option("--env-rotate", o->env_rotate_deg, "environment rotation about +Y, degrees")
        ->capture_default_str();
    app->add_option("--env-intensity", o->env_intensity, "environment radiance scale")
        ->capture_default_str();
    app->add_flag("--env-mis-compensation", o->env_mis_compensation,
                  "MIS-compensated environment sampling (Karlík et al. 2019)");
    app->add_option("--light", o->lights,
                    "extra light: point:X,Y,Z[:R,G,B] | dir:DX,DY,DZ[:R,G,B] | "
                    "spot:X,Y,Z:DX,DY,DZ:INNER_DEG,OUTER_DEG[:R,G,B] (repeatable)");
}

Scene load_scene(const SceneOptions &o) {
    // Parse the cheap options first so a typo fails before a long load.
    std::vector<Light> extra;
    for (const std::string &spec : o.lights) extra.push_back(parse_light_spec(spec));
    if (!std::isfinite(o.env_rotate_deg)) throw Error("--env-rotate must be finite");
    if (!std::isfinite(o.env_intensity) || o.env_intensity < 0)
        throw Error("--env-intensity must be finite and >= 0");
    Scene scene = load_gltf(o.scene_path);
    if (!o.env_path.empty()) {
        scene.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(
            o.env_path, radians(o.env_rotate_deg), o.env_intensity, o.env_mis_compensation));
        scene.files.push_back(o.env_path);
    }
    for (Light &l : extra) scene.lights.push_back(std::move(l));
    return scene;
}

void add_camera_options(CLI::App *app, CameraOptions *o) {
    app->add_option("--camera", o->camera_name, "a glTF camera by name");
    app->add_option("--lookat", o->lookat, "EX,EY,EZ:TX,TY,TZ — eye and target");
    app->add_option("--up", o->up, "up vector for --lookat")->capture_default_str();
    app->add_option("--fov", o->fov_deg, "vertical field of view for --lookat, degrees")
        ->capture_default_str();
}

namespace {

Vec3f parse_vec3(const std::string &s, const std::string &what) {
    std::stringstream ss(s);
    std::string item;
    std::vector<float> v;
    while (std::getline(ss, item, ',')) {
        try {
            size_t used = 0;
            float f = std::stof(item, &used);
            if (used != item.size() || !std::isfinite(f)) throw std::invalid_argument(item);
            v.push_back(f);
        } catch (const std::exception &) {
            throw Error(what + ": '" + s + "' is not three finite numbers");
        }
    }
    if (v.size() != 3) throw Error(what + ": '" + s + "' is not three numbers X,Y,Z");
    return Vec3f(v[0], v[1], v[2]);
}

}  // namespace

Camera choose_camera(const Scene &scene, const CameraOptions &o) {
    if (!o.camera_name.empty()) {
        int i = scene.find_camera(o.camera_name);
        if (i < 0) {
            std::string names;
            for (const Camera &c : scene.cameras) names += (names.empty() ? "" : ", ") + c.name;
            throw Error(
                scene.path + ": no camera named '" + o.camera_name + "'" +
                (names.empty() ? " (the scene has no cameras)" : " (cameras: " + names + ")"));
        }
        return scene.cameras[i];
    }
    if (!o.lookat.empty()) {
        size_t colon = o.lookat.find(':');
        if (colon == std::string::npos)
            throw Error("--lookat: expected EX,EY,EZ:TX,TY,TZ, got '" + o.lookat + "'");
        Vec3f eye = parse_vec3(o.lookat.substr(0, colon), "--lookat eye");
        Vec3f target = parse_vec3(o.lookat.substr(colon + 1), "--lookat target");
        Vec3f up = parse_vec3(o.up, "--up");
        if (glm::length(target - eye) == 0) throw Error("--lookat: eye and target coincide");
        if (!(o.fov_deg > 0 && o.fov_deg < 180)) throw Error("--fov must be in (0, 180)");
        Camera cam = Camera::look_at(eye, target, up, radians(o.fov_deg));
        cam.validate("--lookat " + o.lookat);
        return cam;
    }
    if (!scene.cameras.empty()) return scene.cameras.front();
    Bounds3f b = scene.bounds();
    if (b.empty()) return Camera();
    return frame_bounds(b.min, b.max);
}

CLI::Option *add_threads_option(CLI::App *app, int *threads) {
    return app
        ->add_option("--threads", *threads,
                     "worker threads, 0 = all cores (at most " + std::to_string(kMaxThreads) + ")")
        ->check(CLI::Range(0, kMaxThreads));
}

void add_view_options(CLI::App *app, ViewArgs *args) {
    app->add_option("--view", args->view,
                    "display view for PNG/JPEG: standard (sRGB, clipped), filmic or agx")
        ->capture_default_str();
    app->add_option("--ocio", args->ocio,
                    "OpenColorIO config for PNG/JPEG (default $OCIO when --ocio-view is given)");
    app->add_option("--ocio-view", args->ocio_view,
                    "a view of the OpenColorIO config's default display (default: its default "
                    "view)");
}

ViewTransform resolve_view_args(const ViewArgs &args) {
    ViewTransform view = resolve_view(args.view, args.ocio, args.ocio_view);
    check_view(view);
    return view;
}

void check_image_budget(int width, int height, int channels, const std::string &what) {
    check_memory_budget(
        uint64_t(width) * uint64_t(height), uint64_t(channels) * sizeof(float),
        what + ": a " + std::to_string(width) + "x" + std::to_string(height) + " image");
}

void parse_resolution(const std::string &s, int *w, int *h) {
    size_t x = s.find('x');
    try {
        if (x == std::string::npos) throw std::invalid_argument(s);
        size_t u1 = 0, u2 = 0;
        std::string a = s.substr(0, x), b = s.substr(x + 1);
        *w = std::stoi(a, &u1);
        *h = std::stoi(b, &u2);
        if (u1 != a.size() || u2 != b.size()) throw std::invalid_argument(s);
    } catch (const std::exception &) {
        throw Error("--res: expected WxH (e.g. 640x480), got '" + s + "'");
    }
    if (*w < 1 || *h < 1 || *w > kMaxImageSide || *h > kMaxImageSide)
        throw Error("--res " + s + ": each side must be in 1.." + std::to_string(kMaxImageSide));
}

CropWindow parse_crop(const std::string &s) {
    std::stringstream ss(s);
    std::string item;
    std::vector<int> v;
    while (std::getline(ss, item, ',')) {
        try {
            size_t used = 0;
            v.push_back(std::stoi(item, &used));
            if (used != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception &) {
            throw Error("--crop: expected x0,y0,x1,y1 (integers), got '" + s + "'");
        }
    }
    if (v.size() != 4) throw Error("--crop: expected x0,y0,x1,y1, got '" + s + "'");
    return CropWindow{v[0], v[1], v[2], v[3]};
}

void write_render(const std::string &path, const RenderResult &r, float exposure,
                  const ViewTransform &view) {
    std::string ext = file_extension(path);
    if (ext == ".exr") {
        std::vector<ExrLayer> layers{{"", &r.beauty}};
        for (const auto &kv : r.aovs) layers.push_back({kv.first, &kv.second});
        write_exr(path, layers, ExrPixelType::Float);
    } else {
        if (!r.aovs.empty())
            throw Error(path + ": AOVs are written as EXR layers; use an .exr output");
        LdrOptions lo;
        lo.exposure = exposure;
        lo.view = view;
        write_image(path, r.beauty, lo);
    }
}

std::function<void(int, int)> make_progress_bar(const std::string &label) {
    if (!isatty(STDERR_FILENO)) return {};
    auto start =
        std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    auto mutex = std::make_shared<std::mutex>();
    return [start, mutex, label](int done, int total) {
        std::lock_guard<std::mutex> lock(*mutex);
        double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
        double rate = secs > 0 ? done / secs : 0;
        double eta = rate > 0 ? (total - done) / rate : 0;
        int width = 30, filled = total > 0 ? int(width * double(done) / total) : width;
        std::string bar(size_t(filled), '=');
        bar.resize(size_t(width), ' ');
        std::fprintf(stderr, "\r%s [%s] %3d%%  %.1f tiles/s  ETA %.0fs ", label.c_str(),
                     bar.c_str(), total > 0 ? 100 * done / total : 100, rate, eta);
        if (done == total) std::fprintf(stderr, "\n");
        std::fflush(stderr);
    };
}

std::string format_stats(const RenderStats &s) {
    char buf[320];
    double t = s.trace_seconds();
    std::snprintf(buf, sizeof buf,
                  "rays %llu (camera %llu, bounce %llu, shadow %llu), %.2f Mrays/s, "
                  "%.3f Msamples/s, %.3f s (%.3f s scene build + %.3f s tracing), %s lanes",
                  (unsigned long long)s.rays(), (unsigned long long)s.camera_rays,
                  (unsigned long long)s.bounce_rays, (unsigned long long)s.shadow_rays,
                  t > 0 ? s.rays() / t * 1e-6 : 0.0, t > 0 ? s.samples / t * 1e-6 : 0.0, s.seconds,
                  s.build_seconds, t, simd::level_name(simd::level()));
    return buf;
}

}  // namespace microsculpt::cli
