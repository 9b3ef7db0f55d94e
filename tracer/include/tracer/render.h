// tracer/render.h — rendering a scene to images: the public entry point of the tracer.
//
// render() traces `spp` paths per pixel with the path tracer (tracer/src/integrator.h), tile
// by tile on TBB. It is the one tile loop of the project: whole frames, crop windows
// (`microsculpt render --crop`, Dask tiles), serve's progressive passes (a render of the
// frame with a given spp and tile size and a cancel predicate) all run through it. Every
// sample value is a pure function of (pixel, sample index, dimension, seed)
// (util/sampler.h) and each pixel's samples are summed in index order, so the result is
// bit-identical for any thread count, tile size and tile order, and a crop window renders
// exactly the pixels of the full frame (DESIGN §7).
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
//              premultiplied, to composite over the beauty (render_field_lines below)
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
#include "tracer/prepared_scene.h"
#include "tracer/render_options.h"
#include "util/image.h"
#include "util/sampler.h"

namespace microsculpt {

/// The tiles of a render: its crop window (the whole frame when crop.x1 < 0) cut into
/// `tile` × `tile` squares in row-major order from the window's top-left corner, the last
/// column and row cut at the window's right and bottom edges.
struct TileGrid {
    CropWindow window;
    int tile = 1;
    int columns = 0, rows = 0;
    int count() const { return columns * rows; }
    /// Tile t, 0 <= t < count().
    CropWindow operator[](int t) const;
};

/// Checks `opts` exactly as render() does and returns the grid of its window for squares
/// of side `tile` (render() traces tile_grid(opts, opts.tile_size)). Throws Error (the
/// messages render() gives) for invalid options or tile < 1.
TileGrid tile_grid(const RenderOptions &opts, int tile);

struct RenderResult {
    Image beauty;                       ///< RGB, linear
    std::map<std::string, Image> aovs;  ///< by aov_name()
    RenderStats stats;
    bool cancelled = false;  ///< RenderOptions::cancel stopped it: the images are partial
};

/// Renders `scene` from `camera`: a PreparedScene of it (borrowed for the call) and
/// render() of that, the build counted in stats.build_seconds. Throws Error for invalid
/// options (before building anything).
RenderResult render(const Scene &scene, const Camera &camera, const RenderOptions &opts);
/// Renders a prepared scene; the same images, bit for bit, as render() of its scene
/// (stats.build_seconds is 0: nothing is built). Any number of threads may render one
/// PreparedScene at a time.
RenderResult render(const PreparedScene &scene, const Camera &camera, const RenderOptions &opts);

/// The field_lines AOV alone, as render() makes it for `opts` (its width, height, crop and
/// field_line_spacing; the other options are checked, not used): the groove field drawn
/// as short segments, one per grid cell of field_line_spacing pixels whose centre ray hits
/// an anisotropic surface (tracer/src/field_lines.h), RGBA premultiplied and
/// display-referred, to composite OVER the image (out = rgb + (1 − a)·image). The grid
/// belongs to the full frame, so a crop renders exactly the overlay pixels of the full
/// frame. Throws Error for invalid options.
Image render_field_lines(const PreparedScene &scene, const Camera &camera,
                         const RenderOptions &opts);

/// What a PNG of the reviewed render shows: the image scaled by 2^exposure and clamped to
/// [0, 1] (display range), with the overlay composited over it (RGB, linear).
Image composite_field_lines(const Image &image, const Image &overlay, Float exposure);

}  // namespace microsculpt
