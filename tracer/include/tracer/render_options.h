// tracer/render_options.h — what a render is asked (RenderOptions: size, samples, depth,
// seed, sampler, strategy, AOVs, crop window, tiles, progress and cancel hooks), the limits
// those options are checked against, and what a render reports (RenderStats: ray counts,
// times, and the path tracer's time per stage with its share table).
// A leaf of the tracer: render() (tracer/render.h) and the path tracer read these types,
// and the CLI and the Python bindings take their defaults and limits from here.
// Image coordinates: pixel (0,0) is the top-left; a crop window is [x0, x1) × [y0, y1) of
// the full width × height frame.
#pragma once

#include <array>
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

/// The stages of the path tracer's wavefront (tracer/src/integrator.cpp), in the order one
/// depth runs them: camera rays (film positions, sample streams, rays; once per sample),
/// intersection, the environment seen by escaped rays, the hit set-up batch
/// (compute_interaction for every hit), the shading loops (the escaped rays' radiance,
/// emission, the vertex's sampler values, light choice), the BSDF sample batch, the
/// continuations (throughput, roulette, next rays), the environment's light-sample batch,
/// the BSDF evaluation batch of the light samples (with their shadow-ray records), the
/// shadow rays, and the accumulation of the finished paths into the tile (once per sample).
enum class RenderStage {
    CameraRays,
    Intersect,
    EscapedEnv,
    HitSetup,
    Shading,
    BsdfSample,
    Continuation,
    EnvSample,
    BsdfEval,
    ShadowRays,
    Accumulate,
};
constexpr int kRenderStageCount = int(RenderStage::Accumulate) + 1;
const char *render_stage_name(RenderStage s);

struct RenderStats {
    uint64_t camera_rays = 0, bounce_rays = 0, shadow_rays = 0;
    uint64_t samples = 0;
    double seconds = 0;        ///< wall time of the whole call
    double build_seconds = 0;  ///< of which: world geometry and the Embree BVH
    /// Thread time in the path tracer's tiles, summed over tiles (so over threads: up to
    /// threads × the tracing time), and the part of it each stage took (indexed by
    /// RenderStage; a stage that never ran is exactly 0). The stages sum to at most
    /// tile_seconds: the rest is the tile's set-up.
    double tile_seconds = 0;
    std::array<double, kRenderStageCount> stage_seconds{};
    double trace_seconds() const { return seconds - build_seconds; }
    uint64_t rays() const { return camera_rays + bounce_rays + shadow_rays; }
    double stage(RenderStage s) const { return stage_seconds[size_t(s)]; }
    /// Adds a tile's counts and times (not `seconds`, `build_seconds`: those are the call's).
    void add_tile(const RenderStats &tile);
};

/// The stage times of `s` as a table, one line per stage: its name, thread seconds and
/// share of tile_seconds, then the tile set-up's remainder and the total (`render --stats`,
/// `bench render`). Each line starts with `indent`.
std::string format_stage_table(const RenderStats &s, const char *indent = "  ");

}  // namespace microsculpt
