// bindings/py_render.cpp — microsculpt.render() (tracer/render.h): path-traces a scene to a
// float32 (H, W, 3) array, or a dict of arrays when AOVs are asked for. The scene is copied
// while the GIL is held and rendered without it, so other Python threads run meanwhile and
// may even edit the scene. The optional progress callback is called with (tiles done,
// tiles total) from the worker threads, each call holding the GIL; an exception it raises
// (or a signal such as Ctrl-C, when render() runs in the main thread) cancels the render
// (RenderOptions::cancel: no further tile starts) and is re-raised by render().
// PreparedScene(scene) builds the scene's BVH once from a copy of it (tracer/prepared_scene.h,
// shared ownership: later edits of the Scene do not reach it); render() of a PreparedScene
// reuses that build (the same images, bit for bit).
// _render_tiles() is the tracer's tile_grid() for microsculpt.dask: the validated crop
// windows of a frame, its errors (render()'s messages) as ValueError.
// Defaults and limits are RenderOptions' and tracer/render.h's (kMaxSpp, ...).
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

#include "py_common.h"
#include "tracer/prepared_scene.h"
#include "tracer/render.h"
#include "util/error.h"
#include "util/limits.h"

namespace microsculpt::python {

namespace {

/// Carries progress calls from the workers into Python. Signals (Ctrl-C) are only
/// delivered to the thread that called render(), which also works on tiles, so that thread
/// polls PyErr_CheckSignals: after each callback, or at most every 0.2 s without one. The
/// first Python exception is kept and cancels the render (`failed` is its cancel
/// predicate).
struct ProgressRelay {
    py::object callback;  ///< None: only poll for signals
    std::thread::id caller = std::this_thread::get_id();
    std::mutex mutex;
    std::exception_ptr error;
    std::atomic<bool> failed{false};
    std::chrono::steady_clock::time_point next_poll = std::chrono::steady_clock::now();

    void operator()(int done, int total) {
        if (failed) return;
        const bool on_caller = std::this_thread::get_id() == caller;
        if (callback.is_none()) {
            // Only the caller reads next_poll: no lock needed.
            if (!on_caller || std::chrono::steady_clock::now() < next_poll) return;
            next_poll = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
        }
        py::gil_scoped_acquire gil;
        try {
            if (!callback.is_none()) callback(done, total);
            if (on_caller && PyErr_CheckSignals() != 0) throw py::error_already_set();
        } catch (py::error_already_set &) {
            std::lock_guard<std::mutex> lock(mutex);
            if (!error) error = std::current_exception();
            failed = true;
        }
    }
};

/// parse_aov_list with a bad name as ValueError (a bad argument, not bad input data).
std::vector<Aov> parse_aovs(const std::string &list) {
    try {
        return parse_aov_list(list);
    } catch (const Error &e) {
        throw py::value_error(std::string("render: ") + e.what());
    }
}

Aov parse_one_aov(const std::string &name) {
    std::vector<Aov> v = parse_aovs(name);
    if (v.size() != 1) throw py::value_error("render: '" + name + "' is not one AOV name");
    return v[0];
}

std::vector<Aov> aovs_from(py::handle obj) {
    std::vector<Aov> out;
    if (obj.is_none()) return out;
    if (py::isinstance<py::str>(obj)) {
        std::string s = obj.cast<std::string>();
        return s.empty() ? out : parse_aovs(s);
    }
    for (py::handle h : py::iter(obj)) {
        if (!py::isinstance<py::str>(h))
            throw py::type_error("render: aovs must be AOV names (str), got " +
                                 py::repr(h).cast<std::string>());
        std::string name = h.cast<std::string>();
        if (name == "all") {
            for (Aov a : parse_aov_list("all")) out.push_back(a);
            continue;
        }
        Aov a = parse_one_aov(name);
        if (std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
    }
    return out;
}

SamplerKind sampler_from(const std::string &s) {
    if (s == "sobol") return SamplerKind::Sobol;
    if (s == "independent") return SamplerKind::Independent;
    throw py::value_error("render: sampler must be 'sobol' or 'independent', got '" + s + "'");
}

EnvStrategy strategy_from(const std::string &s) {
    if (s == "mis") return EnvStrategy::Mis;
    if (s == "light") return EnvStrategy::LightOnly;
    if (s == "bsdf") return EnvStrategy::BsdfOnly;
    throw py::value_error("render: env_strategy must be 'mis', 'light' or 'bsdf', got '" + s + "'");
}

/// The CLI's default view: the scene's first camera, else one framing its bounds.
Camera default_camera(const Scene &scene) {
    if (!scene.cameras.empty()) return scene.cameras.front();
    Bounds3f b = scene.bounds();
    if (b.empty()) return Camera();
    return frame_bounds(b.min, b.max);
}

void check_int(int v, int lo, int hi, const char *what) {
    if (v < lo || v > hi)
        throw py::value_error(std::string("render: ") + what + " must be in " + std::to_string(lo) +
                              ".." + std::to_string(hi) + ", got " + std::to_string(v));
}

/// (x0, y0, x1, y1) from a Python sequence of four ints.
CropWindow crop_from(py::handle crop) {
    auto c = crop.cast<std::vector<int>>();
    if (c.size() != 4) throw py::value_error("render: crop must be (x0, y0, x1, y1)");
    return CropWindow{c[0], c[1], c[2], c[3]};
}

}  // namespace

void declare_render(py::module_ &m) {
    static const RenderOptions kDefaults;
    py::class_<PreparedScene, std::shared_ptr<PreparedScene>>(
        m, "PreparedScene",
        "A scene made ready for render(): a copy of the scene with its BVH and emissive "
        "triangles built once, so that many renders of it (frames, crops, Dask tiles) do not "
        "build them again. Later edits of the Scene do not reach it: prepare it again. "
        "Not picklable: send the Scene and prepare it where it renders.")
        .def(py::init([](const std::shared_ptr<Scene> &scene, int threads) {
                 check_int(threads, 0, kMaxThreads, "threads");
                 auto copy = std::make_shared<const Scene>(*scene);
                 return without_gil([&] { return std::make_shared<PreparedScene>(copy, threads); });
             }),
             py::arg("scene"), py::arg("threads") = 0)
        .def_property_readonly("build_seconds", &PreparedScene::build_seconds,
                               "Wall time the build took (s).")
        .def_static("build_count", &PreparedScene::build_count,
                    "A statistic: how many prepared scenes (each one BVH build) this process "
                    "has built so far, render(Scene) calls and Dask tiles included.");

    m.def(
        "render",
        [](py::object scene_arg, py::object camera, int width, int height, int spp, int max_depth,
           uint32_t seed, py::object aovs, int threads, py::object progress,
           const std::string &sampler, const std::string &env_strategy, py::object crop,
           int tile_size, int field_spacing) -> py::object {
            RenderOptions opts;
            check_int(width, 1, kMaxImageSide, "width");
            check_int(height, 1, kMaxImageSide, "height");
            check_int(spp, 1, kMaxSpp, "spp");
            check_int(max_depth, 1, kMaxDepth, "max_depth");
            check_int(threads, 0, kMaxThreads, "threads");
            check_int(tile_size, 1, kMaxTileSize, "tile_size");
            check_int(field_spacing, kMinFieldLineSpacing, kMaxFieldLineSpacing, "field_spacing");
            opts.width = width;
            opts.height = height;
            opts.spp = spp;
            opts.max_depth = max_depth;
            opts.seed = seed;
            opts.threads = threads;
            opts.tile_size = tile_size;
            opts.field_line_spacing = field_spacing;
            opts.aovs = aovs_from(aovs);
            opts.sampler = sampler_from(sampler);
            opts.env_strategy = strategy_from(env_strategy);
            if (!crop.is_none()) opts.crop = crop_from(crop);
            if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
                throw py::type_error("render: progress must be callable(done, total) or None");
            std::shared_ptr<PreparedScene> prepared;
            std::shared_ptr<Scene> scene_ptr;
            if (py::isinstance<PreparedScene>(scene_arg))
                prepared = scene_arg.cast<std::shared_ptr<PreparedScene>>();
            else if (py::isinstance<Scene>(scene_arg))
                scene_ptr = scene_arg.cast<std::shared_ptr<Scene>>();
            else
                throw py::type_error("render: scene must be a Scene or a PreparedScene, got " +
                                     py::repr(scene_arg).cast<std::string>());
            const Scene *scene = prepared ? &prepared->scene() : scene_ptr.get();
            Camera cam;
            if (camera.is_none()) {
                cam = default_camera(*scene);
            } else if (py::isinstance<py::str>(camera)) {
                std::string name = camera.cast<std::string>();
                int i = scene->find_camera(name);
                if (i < 0)
                    throw py::value_error("render: the scene has no camera named '" + name + "'");
                cam = scene->cameras[size_t(i)];
            } else {
                cam = camera.cast<const SceneItem<Camera> &>().get();
            }
            auto relay = std::make_shared<ProgressRelay>();
            relay->callback = progress;
            opts.progress = [relay](int done, int total) { (*relay)(done, total); };
            opts.cancel = [relay] { return relay->failed.load(); };

            RenderResult r;
            if (prepared) {
                r = without_gil([&] { return render(*prepared, cam, opts); });
            } else {
                // A private copy: other threads may edit the scene while this one renders.
                Scene copy = *scene;
                r = without_gil([&] { return render(copy, cam, opts); });
            }
            opts.progress = nullptr;
            opts.cancel = nullptr;
            if (relay->error) std::rethrow_exception(relay->error);
            if (opts.aovs.empty()) return image_to_array(r.beauty);
            py::dict out;
            out["beauty"] = image_to_array(r.beauty);
            for (Aov a : opts.aovs) out[aov_name(a)] = image_to_array(r.aovs.at(aov_name(a)));
            return std::move(out);
        },
        py::arg("scene"), py::arg("camera") = py::none(), py::arg("width") = kDefaults.width,
        py::arg("height") = kDefaults.height, py::arg("spp") = kDefaults.spp,
        py::arg("max_depth") = kDefaults.max_depth, py::arg("seed") = kDefaults.seed,
        py::arg("aovs") = py::list(), py::arg("threads") = kDefaults.threads,
        py::arg("progress") = py::none(), py::arg("sampler") = "sobol",
        py::arg("env_strategy") = "mis", py::arg("crop") = py::none(),
        py::arg("tile_size") = kDefaults.tile_size,
        py::arg("field_spacing") = kDefaults.field_line_spacing,
        "Path-traces the scene (a Scene, or a PreparedScene to reuse its build). camera: a Camera, "
        "the name of one of the scene's cameras, or "
        "None for the scene's first camera (else a view framing the scene). Returns the beauty as "
        "float32 (H, W, 3), or with aovs "
        "(names from albedo, normal, direction, uv, depth, specular, id, field_lines, or "
        "'all') a dict {'beauty': ..., name: (H, W, C)}. field_lines is the groove field drawn as "
        "segments every field_spacing pixels, RGBA premultiplied: beauty with the overlay = "
        "fl[..., :3] + (1 - fl[..., 3:]) * beauty. The result is bit-identical to `microsculpt "
        "render` with the same settings, for any thread count.");

    m.def(
        "_render_tiles",
        [](int tile, int width, int height, py::object crop) {
            RenderOptions opts;
            opts.width = width;
            opts.height = height;
            if (!crop.is_none()) opts.crop = crop_from(crop);
            TileGrid grid;
            try {
                grid = tile_grid(opts, tile);
            } catch (const Error &e) {
                throw py::value_error(e.what());
            }
            py::list out;
            for (int t = 0; t < grid.count(); ++t) {
                const CropWindow w = grid[t];
                out.append(py::make_tuple(w.x0, w.y0, w.x1, w.y1));
            }
            return out;
        },
        py::arg("tile"), py::arg("width") = kDefaults.width, py::arg("height") = kDefaults.height,
        py::arg("crop") = py::none(),
        "For microsculpt.dask: the crop windows (x0, y0, x1, y1) that cover render()'s window "
        "(crop, or the whole width x height frame) with tile x tile squares in row-major "
        "order, the last column and row cut at the window's edges (the tracer's tile_grid). "
        "Raises ValueError with render()'s message for a bad size, crop or tile.");

    m.def(
        "aov_names",
        [] {
            std::vector<std::string> out;
            for (Aov a : parse_aov_list("all")) out.push_back(aov_name(a));
            return out;
        },
        "The AOV names render() accepts.");
}

}  // namespace microsculpt::python
