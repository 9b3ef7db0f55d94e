// cli/serve/progressive.cpp — passes of growing sample counts on a background thread.
#include "serve/progressive.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/interaction.h"
#include "render/light_sampler.h"
#include "scene/area_light.h"
#include "serve/frame_png.h"
#include "tracer/embree_scene.h"
#include "tracer/field_lines.h"
#include "tracer/integrator.h"

namespace microsculpt::serve {

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

struct ProgressiveRenderer::World {
    std::vector<InstanceGeometry> geometry;
    std::unique_ptr<EmbreeScene> bvh;
    std::unique_ptr<AreaLights> area;
    std::unique_ptr<LightSampler> lights;
    std::unique_ptr<tbb::task_arena> arena;
};

ProgressiveRenderer::ProgressiveRenderer(const Scene &scene, const Camera &camera,
                                         const ProgressiveOptions &o)
    : m_scene(scene), m_opts(o), m_world(std::make_unique<World>()) {
    for (int spp = 1; spp < o.max_spp; spp *= 4) m_schedule.push_back(spp);
    m_schedule.push_back(o.max_spp);
    World &w = *m_world;
    w.arena = std::make_unique<tbb::task_arena>(o.threads > 0 ? o.threads
                                                              : tbb::info::default_concurrency());
    w.geometry = build_world_geometry(scene);
    w.arena->execute([&] { w.bvh = std::make_unique<EmbreeScene>(scene, w.geometry); });
    w.area = std::make_unique<AreaLights>(scene, w.geometry);
    w.lights = std::make_unique<LightSampler>(scene, *w.area, scene_radius(w.geometry));
    m_job.camera = camera;
    m_job.started = std::chrono::steady_clock::now();
    m_thread = std::thread([this] { run(); });
}

ProgressiveRenderer::~ProgressiveRenderer() {
    {
        std::lock_guard<std::mutex> lock(m_state_mutex);
        m_stop = true;
    }
    ++m_serial;
    m_wake.notify_all();
    m_thread.join();
}

uint64_t ProgressiveRenderer::edit(const std::function<void()> &change, const Camera *camera,
                                   bool field_changed) {
    auto t0 = std::chrono::steady_clock::now();
    // While an edit is pending the renderer starts no pass, and a running one stops
    // before its next tile.
    ++m_pending;
    ++m_serial;
    uint64_t generation;
    try {
        std::lock_guard<std::mutex> scene_lock(m_scene_mutex);
        if (change) change();
        std::lock_guard<std::mutex> lock(m_state_mutex);
        if (camera) m_job.camera = *camera;
        m_job.field_dirty = m_job.field_dirty || field_changed;
        m_job.level = 0;
        m_job.started = t0;
        generation = ++m_job.generation;
        --m_pending;  // under the state mutex: the renderer's wait cannot miss it
    } catch (...) {
        {
            std::lock_guard<std::mutex> lock(m_state_mutex);
            m_job.field_dirty = m_job.field_dirty || field_changed;
            m_job.level = 0;
            --m_pending;
        }
        m_wake.notify_all();
        throw;
    }
    m_wake.notify_all();
    return generation;
}

uint64_t ProgressiveRenderer::set_overlay(bool on) {
    {
        std::lock_guard<std::mutex> lock(m_state_mutex);
        if (m_job.overlay == on) return m_job.generation;
        m_job.overlay = on;
    }
    return edit(nullptr, nullptr, false);
}

std::shared_ptr<const Frame> ProgressiveRenderer::frame() const {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    return m_frame;
}

uint64_t ProgressiveRenderer::generation() const {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    return m_job.generation;
}

void ProgressiveRenderer::run() {
    World &w = *m_world;
    const int width = m_opts.width, height = m_opts.height;
    std::string overlay;  // of the current job
    for (;;) {
        {
            std::unique_lock<std::mutex> lock(m_state_mutex);
            m_wake.wait(lock, [&] {
                return m_stop || (m_job.level < m_schedule.size() && m_pending.load() == 0);
            });
            if (m_stop) return;
        }
        // The job is read with the scene locked, so an edit cannot slip in between.
        std::unique_lock<std::mutex> scene_lock(m_scene_mutex);
        Job job;
        uint64_t serial;
        {
            std::lock_guard<std::mutex> lock(m_state_mutex);
            if (m_stop) return;
            if (m_job.level >= m_schedule.size() || m_pending.load() > 0) continue;
            job = m_job;
            serial = m_serial.load();
            m_job.field_dirty = false;
        }
        if (job.field_dirty) {
            // Only the field changed: refresh the world-space directions, keep the BVH.
            std::vector<InstanceGeometry> fresh = build_world_geometry(m_scene);
            for (size_t i = 0; i < fresh.size() && i < w.geometry.size(); ++i)
                w.geometry[i].direction.swap(fresh[i].direction);
        }
        auto t0 = std::chrono::steady_clock::now();
        if (job.level == 0)
            overlay = job.overlay
                          ? overlay_png(draw_field_lines(
                                field_line_segments(m_scene, w.geometry, *w.bvh, job.camera, width,
                                                    height, m_opts.field_line_spacing),
                                m_opts.field_line_spacing, CropWindow{0, 0, width, height}))
                          : std::string();

        RenderOptions ro;
        ro.width = width;
        ro.height = height;
        ro.spp = m_schedule[job.level];
        ro.max_depth = m_opts.max_depth;
        // Tiles of at most ~4096 path samples (16² at 16 spp, 8² at 64, 4² from 256 on):
        // a pass is cancelled between tiles, so a tile's duration bounds how long an edit
        // waits for the renderer; the pixels do not depend on the tile size.
        const int ts = std::clamp(int(std::lround(std::sqrt(4096.0 / ro.spp))), 4, 16);
        const int tiles_x = (width + ts - 1) / ts, tiles_y = (height + ts - 1) / ts;
        TracerContext ctx{m_scene, w.geometry, *w.bvh, job.camera, ro, *w.area, *w.lights};
        Image beauty(width, height, 3);
        std::atomic<bool> cancelled{false};
        const Float inv_spp = 1.f / Float(ro.spp);
        w.arena->execute([&] {
            tbb::parallel_for(0, tiles_x * tiles_y, [&](int t) {
                if (cancelled.load(std::memory_order_relaxed) || m_pending.load() > 0 ||
                    m_serial.load() != serial) {
                    cancelled = true;
                    return;
                }
                int x0 = (t % tiles_x) * ts, y0 = (t / tiles_x) * ts;
                int x1 = std::min(x0 + ts, width), y1 = std::min(y0 + ts, height);
                thread_local TileAccumulator acc;
                RenderStats stats;
                render_tile(ctx, x0, y0, x1, y1, &acc, &stats);
                for (int y = 0; y < acc.height; ++y)
                    for (int x = 0; x < acc.width; ++x)
                        beauty.set_rgb(x0 + x, y0 + y,
                                       acc.beauty[size_t(y * acc.width + x)] * inv_spp);
            });
        });
        scene_lock.unlock();
        if (cancelled || m_serial.load() != serial) continue;

        auto frame = std::make_shared<Frame>();
        frame->png = to_display_png(beauty, m_opts.exposure);
        frame->overlay_png = overlay;
        frame->spp = ro.spp;
        frame->generation = job.generation;
        frame->pass_ms = ms_since(t0);
        frame->ms_after_edit = ms_since(job.started);
        {
            std::lock_guard<std::mutex> lock(m_state_mutex);
            if (m_serial.load() != serial || m_job.generation != job.generation) continue;
            frame->serial = ++m_frames;
            m_frame = frame;
            m_job.level = job.level + 1;
        }
        if (m_opts.log) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "frame %llu: generation %llu, %d spp, pass %.1f ms, "
                          "%.1f ms after the change",
                          (unsigned long long)frame->serial, (unsigned long long)frame->generation,
                          frame->spp, frame->pass_ms, frame->ms_after_edit);
            m_opts.log(buf);
        }
    }
}

}  // namespace microsculpt::serve
