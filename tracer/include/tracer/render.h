// tracer/render.h — rendering a scene to images: the public entry point of the tracer.
//
// render() traces `spp` paths per pixel with the path tracer of integrator.h, tile by tile
// on TBB. Every sample value is a pure function of (pixel, sample index, dimension, seed)
// (util/sampler.h) and each pixel's samples are summed in index order, so the result is
// bit-identical for any thread count and tile order, and a crop window renders exactly the
// pixels of the full frame (DESIGN §7).
// Image coordinates: pixel (0,0) is the top-left; the crop is [x0, x1) × [y0, y1) of the
// full width × height frame and the returned images are the crop's size.
// AOVs (first camera hit, averaged over the pixel's samples unless noted):
//   albedo     base colour albedo of the BSDF (GltfBxDF::albedo)
//   normal     world shading normal (−1..1)
//   direction  world groove direction u (−1..1, a line field: sign arbitrary)
//   uv         TEXCOORD_0 (2 channels)
//   depth      distance from the eye along the camera ray (0 on a miss; 1 channel)
//   specular   radiance through paths whose first bounce is the specular lobe
//              (beauty = specular + diffuse-first + emitted + background)
//   id         mesh index and primitive index of sample 0 (2 channels, −1 on a miss)
//   field_lines the groove field as short segments every field_line_spacing pixels, RGBA
//              premultiplied, to composite over the beauty (tracer/field_lines.h)
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/scene.h"
#include "util/image.h"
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
    int tile_size = 16;
    int field_line_spacing = 16;  ///< pixels between the field_lines AOV's segments (>= 2)
    /// Called from worker threads with (tiles done, tiles total) — must be thread-safe.
    std::function<void(int, int)> progress;
};

struct RenderStats {
    uint64_t camera_rays = 0, bounce_rays = 0, shadow_rays = 0;
    uint64_t samples = 0;
    double seconds = 0;        ///< wall time of the whole call
    double build_seconds = 0;  ///< of which: world geometry and the Embree BVH
    double trace_seconds() const { return seconds - build_seconds; }
    uint64_t rays() const { return camera_rays + bounce_rays + shadow_rays; }
};

struct RenderResult {
    Image beauty;                       ///< RGB, linear
    std::map<std::string, Image> aovs;  ///< by aov_name()
    RenderStats stats;
};

/// A scene made ready for rendering: its world-space geometry, Embree BVH and emissive
/// triangles, built once and shared by every render() of it (a pipeline rendering many
/// frames, crops or Dask tiles of one scene pays for the build once). It keeps the scene
/// it was made from (shared, never modified); a scene edited afterwards needs a new
/// PreparedScene. Any number of render() calls may use one PreparedScene at a time.
class PreparedScene {
  public:
    /// Builds on `threads` cores (0: all). Throws Error when Embree refuses the geometry.
    explicit PreparedScene(std::shared_ptr<const Scene> scene, int threads = 0);
    ~PreparedScene();
    PreparedScene(PreparedScene &&) noexcept;
    PreparedScene &operator=(PreparedScene &&) noexcept;

    const Scene &scene() const;
    /// Wall time the build took.
    double build_seconds() const;

    struct Impl;
    const Impl &impl() const { return *m_impl; }

  private:
    std::unique_ptr<Impl> m_impl;
};

/// Renders `scene` from `camera`: PreparedScene(scene) and render() of it, the build
/// counted in stats.build_seconds. Throws Error for invalid options.
RenderResult render(const Scene &scene, const Camera &camera, const RenderOptions &opts);
/// Renders a prepared scene; the same images, bit for bit, as render() of its scene
/// (stats.build_seconds is 0: nothing is built).
RenderResult render(const PreparedScene &scene, const Camera &camera, const RenderOptions &opts);

}  // namespace microsculpt
