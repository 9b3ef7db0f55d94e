// tracer/src/render.cpp — option checks, the tile grid and the one tile loop (TBB over the
// tiles of a crop window, cancellable between tiles) with image assembly.
#include "tracer/render.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <mutex>
#include <sstream>

#include "integrator.h"
#include "prepared_scene_impl.h"
#include "util/error.h"
#include "util/limits.h"

namespace microsculpt {

namespace {

void check_options(const RenderOptions &o) {
    if (o.width <= 0 || o.height <= 0 || o.width > kMaxImageSide || o.height > kMaxImageSide)
        throw Error("resolution " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                    " is out of range (1.." + std::to_string(kMaxImageSide) + " per side)");
    if (o.spp <= 0 || o.spp > kMaxSpp)
        throw Error("spp " + std::to_string(o.spp) + " is out of range (1.." +
                    std::to_string(kMaxSpp) + ")");
    if (o.max_depth < 1 || o.max_depth > kMaxDepth)
        throw Error("max depth " + std::to_string(o.max_depth) + " is out of range (1.." +
                    std::to_string(kMaxDepth) + ")");
    if (o.threads < 0) throw Error("threads must be >= 0");
    if (o.tile_size < 1 || o.tile_size > kMaxTileSize)
        throw Error("tile size " + std::to_string(o.tile_size) + " is out of range (1.." +
                    std::to_string(kMaxTileSize) + ")");
    if (o.field_line_spacing < kMinFieldLineSpacing || o.field_line_spacing > kMaxFieldLineSpacing)
        throw Error("field spacing " + std::to_string(o.field_line_spacing) + " is out of range (" +
                    std::to_string(kMinFieldLineSpacing) + ".." +
                    std::to_string(kMaxFieldLineSpacing) + " pixels)");
}

int thread_count(int threads) { return threads > 0 ? threads : tbb::info::default_concurrency(); }

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

CropWindow TileGrid::operator[](int t) const {
    const int x0 = window.x0 + (t % columns) * tile, y0 = window.y0 + (t / columns) * tile;
    return CropWindow{x0, y0, std::min(x0 + tile, window.x1), std::min(y0 + tile, window.y1)};
}

TileGrid tile_grid(const RenderOptions &opts, int tile) {
    check_options(opts);
    if (tile < 1) throw Error("tile size " + std::to_string(tile) + " must be >= 1");
    TileGrid grid;
    grid.window = opts.crop;
    CropWindow &w = grid.window;
    if (w.x1 < 0) w = CropWindow{0, 0, opts.width, opts.height};
    if (w.x0 < 0 || w.y0 < 0 || w.x1 > opts.width || w.y1 > opts.height || w.x0 >= w.x1 ||
        w.y0 >= w.y1)
        throw Error("crop window " + std::to_string(w.x0) + "," + std::to_string(w.y0) + "," +
                    std::to_string(w.x1) + "," + std::to_string(w.y1) + " is not inside the " +
                    std::to_string(opts.width) + "x" + std::to_string(opts.height) +
                    " frame (x0,y0,x1,y1 with x0 < x1, y0 < y1)");
    grid.tile = tile;
    // In 64 bits: a window of kMaxImageSide² pixels cut into 1-pixel tiles has 2^30 tiles.
    grid.columns = int((int64_t(w.x1 - w.x0) + tile - 1) / tile);
    grid.rows = int((int64_t(w.y1 - w.y0) + tile - 1) / tile);
    return grid;
}

RenderResult render(const Scene &scene, const Camera &camera, const RenderOptions &opts) {
    tile_grid(opts, opts.tile_size);  // before the build: bad options fail fast
    const auto start = std::chrono::steady_clock::now();
    const PreparedScene prepared(scene, opts.threads);  // borrowed: it does not outlive the call
    RenderResult r = render(prepared, camera, opts);
    r.stats.build_seconds = prepared.build_seconds();
    r.stats.seconds = seconds_since(start);
    return r;
}

RenderResult render(const PreparedScene &prepared, const Camera &camera,
                    const RenderOptions &opts) {
    const TileGrid grid = tile_grid(opts, opts.tile_size);
    const CropWindow &crop = grid.window;
    const auto start = std::chrono::steady_clock::now();

    const int threads = thread_count(opts.threads);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    tbb::task_arena arena(threads);

    const PreparedScene::Impl &p = prepared.impl();
    const Scene &scene = *p.scene;
    TracerContext ctx{scene,
                      p.geometry,
                      *p.bvh,
                      camera,
                      opts,
                      p.area_lights,
                      p.light_sampler(opts.env_strategy != EnvStrategy::BsdfOnly)};

    const int cw = crop.x1 - crop.x0, ch = crop.y1 - crop.y0;
    const int tile_count = grid.count();
    const bool want = !opts.aovs.empty();
    auto has = [&](Aov a) {
        return std::find(opts.aovs.begin(), opts.aovs.end(), a) != opts.aovs.end();
    };

    RenderResult result;
    result.beauty = Image(cw, ch, 3);
    Image specular(cw, ch, 3), albedo, normal, direction, uv, depth, id;
    if (want) {
        albedo = Image(cw, ch, 3);
        normal = Image(cw, ch, 3);
        direction = Image(cw, ch, 3);
        uv = Image(cw, ch, 2);
        depth = Image(cw, ch, 1);
        id = Image(cw, ch, 2);
    }

    std::mutex stats_mutex;
    std::atomic<int> done{0};
    std::atomic<bool> cancelled{false};
    const Float inv_spp = 1.f / Float(opts.spp);
    arena.execute([&] {
        tbb::parallel_for(0, tile_count, [&](int t) {
            // Cancellation is checked between tiles: a running tile always finishes.
            if (cancelled.load(std::memory_order_relaxed) || (opts.cancel && opts.cancel())) {
                cancelled = true;
                return;
            }
            const CropWindow tw = grid[t];
            thread_local TileAccumulator acc;  // reused: render_tile resets every field
            RenderStats tile_stats;
            render_tile(ctx, tw.x0, tw.y0, tw.x1, tw.y1, &acc, &tile_stats);
            // Tiles own disjoint pixels: writing without a lock is safe.
            for (int y = 0; y < acc.height; ++y)
                for (int x = 0; x < acc.width; ++x) {
                    int k = y * acc.width + x;
                    int ix = tw.x0 - crop.x0 + x, iy = tw.y0 - crop.y0 + y;
                    result.beauty.set_rgb(ix, iy, acc.beauty[k] * inv_spp);
                    specular.set_rgb(ix, iy, acc.specular[k] * inv_spp);
                    if (!want) continue;
                    albedo.set_rgb(ix, iy, acc.albedo[k] * inv_spp);
                    normal.set_rgb(ix, iy, acc.normal[k] * inv_spp);
                    direction.set_rgb(ix, iy, acc.direction[k] * inv_spp);
                    uv.at(ix, iy, 0) = acc.uv[k].x * inv_spp;
                    uv.at(ix, iy, 1) = acc.uv[k].y * inv_spp;
                    depth.at(ix, iy, 0) = acc.depth[k] * inv_spp;
                    id.at(ix, iy, 0) = Float(acc.id[k].x);
                    id.at(ix, iy, 1) = Float(acc.id[k].y);
                }
            {
                std::lock_guard<std::mutex> lock(stats_mutex);
                result.stats.add_tile(tile_stats);
            }
            int d = ++done;
            if (opts.progress) opts.progress(d, tile_count);
        });
    });
    result.cancelled = cancelled.load();

    if (has(Aov::Albedo)) result.aovs["albedo"] = std::move(albedo);
    if (has(Aov::Normal)) result.aovs["normal"] = std::move(normal);
    if (has(Aov::Direction)) result.aovs["direction"] = std::move(direction);
    if (has(Aov::Uv)) result.aovs["uv"] = std::move(uv);
    if (has(Aov::Depth)) result.aovs["depth"] = std::move(depth);
    if (has(Aov::Specular)) result.aovs["specular"] = std::move(specular);
    if (has(Aov::Id)) result.aovs["id"] = std::move(id);
    if (has(Aov::FieldLines) && !result.cancelled)
        result.aovs["field_lines"] = render_field_lines(prepared, camera, opts);
    result.stats.seconds = seconds_since(start);
    result.stats.build_seconds = 0;
    return result;
}

}  // namespace microsculpt
