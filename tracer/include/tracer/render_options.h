// tracer/render_options.h — what a render is asked (RenderOptions: size, samples, depth,
// seed, sampler, strategy, AOVs, crop window, tiles, progress and cancel hooks), the limits
// those options are checked against, and the ray counts a render reports (RenderStats).
// A leaf of the tracer: render() (tracer/render.h) and the path tracer read these types,
// and the CLI and the Python bindings take their defaults and limits from here.
// Image coordinates: pixel (0,0) is the top-left; a crop window is [x0, x1) × [y0, y1) of
// the full width × height frame.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "util/sampler.h"

namespace microsculpt {

enum class Aov { Albedo, Normal, Direction, Uv, Depth, Specular, Id, FieldLines };
const char *aov_name(Aov a);
/// Parses "albedo,normal,..." (or "all"); throws Error on an unknown name.
std::vector<Aov> parse_aov_list(const std::string &list);

/// Which estimators find the environment and the emissive triangles: both with MIS
/// (default), only light sampling (next-event estimation), or only BSDF sampling.
/// Punctual lights are always sampled directly (they are deltas), and an emissive
/// triangle seen from the camera always counts. The three agree in expectation.
enum class EnvStrategy { Mis, LightOnly, BsdfOnly };

/// Limits of RenderOptions (with util/limits.h kMaxImageSide for width and height),
/// checked by render() and read by the CLI and the Python bindings.
constexpr int kMaxSpp = 1 << 20;
constexpr int kMaxDepth = 1024;
constexpr int kMaxTileSize = 4096;
constexpr int kMinFieldLineSpacing = 2, kMaxFieldLineSpacing = 4096;

struct CropWindow {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  ///< x1 < 0: the full frame
};

struct RenderOptions {
    int width = 512, height = 512;
    int spp = 16;
    int max_depth = 8;  ///< path vertices after the camera; 1 = direct lighting only
    uint32_t seed = 0;
    int threads = 0;  ///< 0: all cores
    SamplerKind sampler = SamplerKind::Sobol;
    EnvStrategy env_strategy = EnvStrategy::Mis;
    std::vector<Aov> aovs;
    CropWindow crop;
    int tile_size = 16;           ///< side of the square tiles the threads take (1..kMaxTileSize)
    int field_line_spacing = 16;  ///< pixels between the field_lines AOV's segments
    /// Called from worker threads with (tiles done, tiles total) — must be thread-safe.
    std::function<void(int, int)> progress;
    /// Asked (from worker threads, thread-safe) before every tile: once it returns true no
    /// further tile starts, the running ones finish and render() returns a result marked
    /// `cancelled`. Empty: never cancelled.
    std::function<bool()> cancel;
};

struct RenderStats {
    uint64_t camera_rays = 0, bounce_rays = 0, shadow_rays = 0;
    uint64_t samples = 0;
    double seconds = 0;        ///< wall time of the whole call
    double build_seconds = 0;  ///< of which: world geometry and the Embree BVH
    double trace_seconds() const { return seconds - build_seconds; }
    uint64_t rays() const { return camera_rays + bounce_rays + shadow_rays; }
};

}  // namespace microsculpt
