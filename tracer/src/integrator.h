// tracer/src/integrator.h — the path tracer, one tile at a time (wavefront within a tile;
// private to tracer/: render() in tracer/render.h drives it over the tiles of a frame).
//
// The tile's pixels × spp paths advance in wavefronts of one path per tile pixel, taken in
// pixel-major order: a wavefront holds all the samples of a few pixels, whose camera rays
// nearly coincide and so reach Embree's coherent stream as packets of one pixel. For each
// wavefront: generate all camera rays, intersect them as one array, set up every hit
// (compute_interaction, one loop over the hits), shade them (next-event estimation toward
// one light, BSDF sampling for the continuation), trace all shadow rays as one array,
// repeat with the surviving paths.
// Each of these batches is timed as a stage (RenderStats::stage_seconds, RenderStage):
// a clock read at each batch boundary, never per ray. Ray generation, intersection
// and shading are separate loops over arrays, so intersection can use packet/stream calls
// without changing the shading code (DESIGN §7). The environment is looked up in batches
// (scene/envmap.h, SIMD lanes): for the escaped rays before the shading loop, and for the
// environment's light samples after it (their shadow rays join the batch then); the
// results are the bits of one lookup at a time.
// Estimator: at each vertex, next-event estimation toward ONE light picked by power from
// all of them (render/light_sampler.h: punctual, environment, emissive triangles) plus BSDF
// sampling for the continuation; the environment and emissive triangles found by either
// strategy are combined with the power heuristic (the light pdf includes the selection
// pmf), punctual lights are deltas (NEE only, weight 1/pmf). Emissive triangles emit from
// their front face only unless doubleSided (scene/area_light.h); seen from the camera they
// count with weight 1. Russian roulette from the fourth vertex on (q = max(0.05, 1 −
// max throughput)). max_depth counts surface vertices: 1 = direct lighting only.
// RenderOptions::env_strategy applies to the environment and the emissive triangles.
// Sampler dimensions per sample: 0–1 pixel position, then 7 per vertex d starting at
// 2 + 7d: light 2D (x chooses the light and, remapped, is the light's own first
// coordinate: LightSampler::sample), lobe 1D, direction 2D (from the multi-jittered
// pattern: Sampler::get_2d_multijittered), roulette 1D, spare 1D (the light's first
// coordinate when the chosen light's interval is too narrow to remap).
#pragma once

#include <vector>

#include "embree_scene.h"
#include "render/interaction.h"
#include "render/light_sampler.h"
#include "scene/area_light.h"
#include "scene/camera.h"
#include "tracer/render_options.h"
#include "util/image.h"

namespace microsculpt {

struct TracerContext {
    const Scene &scene;
    const std::vector<InstanceGeometry> &geometry;
    const EmbreeScene &bvh;
    const Camera &camera;
    const RenderOptions &opts;
    const AreaLights &area_lights;
    const LightSampler &light_sampler;
};

/// Per-pixel sums of one tile (row-major over the tile).
struct TileAccumulator {
    int x0 = 0, y0 = 0, width = 0, height = 0;
    std::vector<Color3f> beauty, specular, albedo, normal, direction;
    std::vector<Vec2f> uv;
    std::vector<Float> depth;
    std::vector<Vec2i> id;  ///< (mesh, primitive) of sample 0
};

/// Renders the pixels [x0, x1) × [y0, y1) of the full frame into *acc; adds ray counts,
/// the tile's time and its stage times (RenderStats::stage_seconds) to *stats.
void render_tile(const TracerContext &ctx, int x0, int y0, int x1, int y1, TileAccumulator *acc,
                 RenderStats *stats);

}  // namespace microsculpt
