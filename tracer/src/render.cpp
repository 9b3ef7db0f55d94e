// tracer/src/render.cpp — option checks, the prepared scene (geometry, BVH, emissive
// triangles), the TBB tile scheduler and image assembly.
#include "tracer/render.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <mutex>
#include <sstream>

#include "tracer/field_lines.h"
#include "tracer/integrator.h"
#include "util/error.h"
#include "util/limits.h"

namespace microsculpt {

const char *aov_name(Aov a) {
    switch (a) {
    case Aov::Albedo: return "albedo";
    case Aov::Normal: return "normal";
    case Aov::Direction: return "direction";
    case Aov::Uv: return "uv";
    case Aov::Depth: return "depth";
    case Aov::Specular: return "specular";
    case Aov::Id: return "id";
    case Aov::FieldLines: return "field_lines";
    }
    return "?";
}

std::vector<Aov> parse_aov_list(const std::string &list) {
    const Aov all[] = {Aov::Albedo, Aov::Normal,   Aov::Direction, Aov::Uv,
                       Aov::Depth,  Aov::Specular, Aov::Id,        Aov::FieldLines};
    std::vector<Aov> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (item.empty()) continue;
        if (item == "all") return std::vector<Aov>(std::begin(all), std::end(all));
        bool found = false;
        for (Aov a : all)
            if (item == aov_name(a)) {
                if (std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
                found = true;
            }
        if (!found)
            throw Error("--aov: unknown AOV '" + item +
                        "' (albedo, normal, direction, uv, depth, specular, id, field_lines, "
                        "all)");
    }
    return out;
}

namespace {

void check_options(const RenderOptions &o, CropWindow *crop) {
    if (o.width <= 0 || o.height <= 0 || o.width > kMaxImageSide || o.height > kMaxImageSide)
        throw Error("resolution " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                    " is out of range (1.." + std::to_string(kMaxImageSide) + " per side)");
    if (o.spp <= 0 || o.spp > (1 << 20))
        throw Error("spp " + std::to_string(o.spp) + " is out of range (1..1048576)");
    if (o.max_depth < 1 || o.max_depth > 1024)
        throw Error("max depth " + std::to_string(o.max_depth) + " is out of range (1..1024)");
    if (o.threads < 0) throw Error("threads must be >= 0");
    if (o.tile_size < 1) throw Error("tile size must be >= 1");
    if (o.field_line_spacing < 2 || o.field_line_spacing > 4096)
        throw Error("field spacing " + std::to_string(o.field_line_spacing) +
                    " is out of range (2..4096 pixels)");
    *crop = o.crop;
    if (crop->x1 < 0) *crop = CropWindow{0, 0, o.width, o.height};
    if (crop->x0 < 0 || crop->y0 < 0 || crop->x1 > o.width || crop->y1 > o.height ||
        crop->x0 >= crop->x1 || crop->y0 >= crop->y1)
        throw Error("crop window " + std::to_string(crop->x0) + "," + std::to_string(crop->y0) +
                    "," + std::to_string(crop->x1) + "," + std::to_string(crop->y1) +
                    " is not inside the " + std::to_string(o.width) + "x" +
                    std::to_string(o.height) + " frame (x0,y0,x1,y1 with x0 < x1, y0 < y1)");
}

int thread_count(int threads) { return threads > 0 ? threads : tbb::info::default_concurrency(); }

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

struct PreparedScene::Impl {
    std::shared_ptr<const Scene> scene;
    std::vector<InstanceGeometry> geometry;
    std::unique_ptr<EmbreeScene> bvh;
    std::unique_ptr<AreaLights> area_lights;  ///< points into *scene and geometry
    Float radius = 0;
    double build_seconds = 0;
};

PreparedScene::PreparedScene(std::shared_ptr<const Scene> scene, int threads)
    : m_impl(std::make_unique<Impl>()) {
    MICROSCULPT_CHECK(scene != nullptr);
    const auto start = std::chrono::steady_clock::now();
    const int n = thread_count(threads);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(n));
    tbb::task_arena arena(n);
    Impl &p = *m_impl;
    p.scene = std::move(scene);
    p.geometry = build_world_geometry(*p.scene);
    arena.execute([&] { p.bvh = std::make_unique<EmbreeScene>(*p.scene, p.geometry); });
    p.area_lights = std::make_unique<AreaLights>(*p.scene, p.geometry);
    p.radius = scene_radius(p.geometry);
    p.build_seconds = seconds_since(start);
}

PreparedScene::~PreparedScene() = default;
PreparedScene::PreparedScene(PreparedScene &&) noexcept = default;
PreparedScene &PreparedScene::operator=(PreparedScene &&) noexcept = default;

const Scene &PreparedScene::scene() const { return *m_impl->scene; }

double PreparedScene::build_seconds() const { return m_impl->build_seconds; }

RenderResult render(const Scene &scene, const Camera &camera, const RenderOptions &opts) {
    CropWindow crop;
    check_options(opts, &crop);  // before the build: bad options fail fast
    const auto start = std::chrono::steady_clock::now();
    // Borrowed, not copied: the PreparedScene does not outlive this call.
    const PreparedScene prepared(std::shared_ptr<const Scene>(&scene, [](const Scene *) {}),
                                 opts.threads);
    RenderResult r = render(prepared, camera, opts);
    r.stats.build_seconds = prepared.build_seconds();
    r.stats.seconds = seconds_since(start);
    return r;
}

RenderResult render(const PreparedScene &prepared, const Camera &camera,
                    const RenderOptions &opts) {
    CropWindow crop;
    check_options(opts, &crop);
    const auto start = std::chrono::steady_clock::now();

    const int threads = thread_count(opts.threads);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    tbb::task_arena arena(threads);

    const PreparedScene::Impl &p = prepared.impl();
    const Scene &scene = *p.scene;
    const std::vector<InstanceGeometry> &geometry = p.geometry;
    const EmbreeScene *bvh = p.bvh.get();
    const AreaLights &area_lights = *p.area_lights;
    // Which lights NEE draws depends on the options: built per render (a pass over the
    // lights).
    const LightSampler light_sampler(scene, area_lights, p.radius,
                                     opts.env_strategy != EnvStrategy::BsdfOnly,
                                     opts.env_strategy != EnvStrategy::BsdfOnly);
    TracerContext ctx{scene, geometry, *bvh, camera, opts, area_lights, light_sampler};

    const int cw = crop.x1 - crop.x0, ch = crop.y1 - crop.y0, ts = opts.tile_size;
    const int tiles_x = (cw + ts - 1) / ts, tiles_y = (ch + ts - 1) / ts;
    const int tile_count = tiles_x * tiles_y;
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
    const Float inv_spp = 1.f / Float(opts.spp);
    arena.execute([&] {
        tbb::parallel_for(0, tile_count, [&](int t) {
            int tx = t % tiles_x, ty = t / tiles_x;
            int x0 = crop.x0 + tx * ts, y0 = crop.y0 + ty * ts;
            int x1 = std::min(x0 + ts, crop.x1), y1 = std::min(y0 + ts, crop.y1);
            thread_local TileAccumulator acc;  // reused: render_tile resets every field
            RenderStats tile_stats;
            render_tile(ctx, x0, y0, x1, y1, &acc, &tile_stats);
            // Tiles own disjoint pixels: writing without a lock is safe.
            for (int y = 0; y < acc.height; ++y)
                for (int x = 0; x < acc.width; ++x) {
                    int k = y * acc.width + x;
                    int ix = x0 - crop.x0 + x, iy = y0 - crop.y0 + y;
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
                result.stats.camera_rays += tile_stats.camera_rays;
                result.stats.bounce_rays += tile_stats.bounce_rays;
                result.stats.shadow_rays += tile_stats.shadow_rays;
                result.stats.samples += tile_stats.samples;
            }
            int d = ++done;
            if (opts.progress) opts.progress(d, tile_count);
        });
    });

    if (has(Aov::Albedo)) result.aovs["albedo"] = std::move(albedo);
    if (has(Aov::Normal)) result.aovs["normal"] = std::move(normal);
    if (has(Aov::Direction)) result.aovs["direction"] = std::move(direction);
    if (has(Aov::Uv)) result.aovs["uv"] = std::move(uv);
    if (has(Aov::Depth)) result.aovs["depth"] = std::move(depth);
    if (has(Aov::Specular)) result.aovs["specular"] = std::move(specular);
    if (has(Aov::Id)) result.aovs["id"] = std::move(id);
    if (has(Aov::FieldLines))
        result.aovs["field_lines"] =
            draw_field_lines(field_line_segments(scene, geometry, *bvh, camera, opts.width,
                                                 opts.height, opts.field_line_spacing, crop),
                             opts.field_line_spacing, crop);
    result.stats.seconds = seconds_since(start);
    result.stats.build_seconds = 0;
    return result;
}

}  // namespace microsculpt
