// cli/serve/progressive.cpp — passes of growing sample counts on a background thread.
#include "serve/progressive.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "serve/frame_png.h"
#include "tracer/render.h"
#include "util/error.h"

namespace microsculpt::serve {

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

ProgressiveRenderer::ProgressiveRenderer(PreparedScene &scene, const Camera &camera,
                                         const ProgressiveOptions &o)
    : m_prepared(scene), m_opts(o), m_startup_view(o.view) {
    for (int spp = 1; spp < o.max_spp; spp *= 4) m_schedule.push_back(spp);
    m_schedule.push_back(o.max_spp);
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

std::shared_ptr<const PreviewFrame> ProgressiveRenderer::frame() const {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    return m_frame;
}

ProgressiveRenderer::Activity ProgressiveRenderer::activity() const {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    return m_activity;
}

void ProgressiveRenderer::set_exposure(float stops) {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    if (m_opts.exposure == stops) return;
    m_opts.exposure = stops;
    if (m_frame) publish_locked(std::make_shared<PreviewFrame>(*m_frame));
}

float ProgressiveRenderer::exposure() const {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    return m_opts.exposure;
}

std::vector<std::string> ProgressiveRenderer::display_views() const {
    std::vector<std::string> names{"standard", "filmic", "agx"};
    if (m_startup_view.kind == ViewKind::Ocio) names.push_back(view_name(m_startup_view));
    return names;
}

void ProgressiveRenderer::set_display_view(const std::string &name) {
    const std::vector<std::string> names = display_views();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string list;
        for (const std::string &n : names) list += (list.empty() ? "" : ", ") + n;
        throw Error("view: \"display_view\" must be one of " + list + " (got '" + name + "')");
    }
    const ViewTransform view =
        name == view_name(m_startup_view) ? m_startup_view : resolve_view(name, "", "");
    std::lock_guard<std::mutex> lock(m_state_mutex);
    if (view_name(m_opts.view) == name) return;
    m_opts.view = view;
    if (m_frame) publish_locked(std::make_shared<PreviewFrame>(*m_frame));
}

std::string ProgressiveRenderer::display_view() const {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    return view_name(m_opts.view);
}

void ProgressiveRenderer::publish_locked(std::shared_ptr<PreviewFrame> frame) {
    // A frame encoded before set_exposure changed the exposure is encoded again (a few ms
    // for a 512² frame, and only when the exposure moved during its pass).
    if (frame->exposure != m_opts.exposure || frame->view != view_name(m_opts.view) ||
        frame->png.empty()) {
        frame->exposure = m_opts.exposure;
        frame->view = view_name(m_opts.view);
        frame->png = to_display_png(*frame->beauty, frame->exposure, m_opts.view);
    }
    frame->serial = ++m_frames;
    m_frame = std::move(frame);
}

uint64_t ProgressiveRenderer::generation() const {
    std::lock_guard<std::mutex> lock(m_state_mutex);
    return m_job.generation;
}

void ProgressiveRenderer::run() {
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
            m_activity.rendering_spp = m_schedule[job.level];
        }
        // Only the field changed: refresh the world-space directions, keep the BVH.
        if (job.field_dirty) m_prepared.refresh_field();
        auto t0 = std::chrono::steady_clock::now();

        RenderOptions ro;
        ro.width = m_opts.width;
        ro.height = m_opts.height;
        ro.spp = m_schedule[job.level];
        ro.max_depth = m_opts.max_depth;
        ro.threads = m_opts.threads;
        ro.field_line_spacing = m_opts.field_line_spacing;
        if (job.level == 0)
            overlay = job.overlay ? overlay_png(render_field_lines(m_prepared, job.camera, ro))
                                  : std::string();
        // Tiles of at most ~4096 path samples (16² at 16 spp, 8² at 64, 4² from 256 on):
        // a pass is cancelled between tiles, so a tile's duration bounds how long an edit
        // waits for the renderer; the pixels do not depend on the tile size.
        ro.tile_size = std::clamp(int(std::lround(std::sqrt(4096.0 / ro.spp))), 4, 16);
        ro.cancel = [&] { return m_pending.load() > 0 || m_serial.load() != serial; };
        RenderResult pass = render(m_prepared, job.camera, ro);
        scene_lock.unlock();
        {
            std::lock_guard<std::mutex> lock(m_state_mutex);
            m_activity.rendering_spp = 0;
            m_activity.passes_cancelled += pass.cancelled;
        }
        if (pass.cancelled || m_serial.load() != serial) continue;

        auto frame = std::make_shared<PreviewFrame>();
        frame->beauty = std::make_shared<const Image>(std::move(pass.beauty));
        ViewTransform view;
        {
            std::lock_guard<std::mutex> lock(m_state_mutex);
            frame->exposure = m_opts.exposure;
            view = m_opts.view;
        }
        frame->view = view_name(view);
        frame->png = to_display_png(*frame->beauty, frame->exposure, view);
        frame->overlay_png = overlay;
        frame->spp = ro.spp;
        frame->generation = job.generation;
        frame->pass_ms = ms_since(t0);
        frame->ms_after_edit = ms_since(job.started);
        {
            std::lock_guard<std::mutex> lock(m_state_mutex);
            if (m_serial.load() != serial || m_job.generation != job.generation) continue;
            publish_locked(frame);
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
