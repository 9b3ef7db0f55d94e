// cli/serve/progressive.h — the editor's progressive render on a background thread.
//
// The renderer renders a PreparedScene (tracer/prepared_scene.h) of the session's scene,
// which the session shares with the brush engine's visibility queries: one world geometry,
// one BVH, built once. A stroke changes only the field: after one the prepared scene's
// world-space directions are refreshed (PreparedScene::refresh_field), the BVH is kept. A
// JOB is (camera, field generation); it is rendered in PASSES of growing sample counts, 1,
// 4, 16, … ×4, ending exactly at max_spp, each pass a complete frame from sample 0 made by
// the tracer's render() (its one tile loop), so the frame of a pass of N samples is bit for
// bit the image `render --spp N` makes of the same scene, camera and seed (DESIGN §7:
// samples are a pure function of the pixel and the sample index, whatever the tile size).
// The overhead over rendering max_spp once is at most a third.
// Cancellation: edit() marks itself pending (no new pass starts, so the edit cannot be
// overtaken) and bumps the job serial; a running pass checks both before every tile
// (RenderOptions::cancel) and stops, so an edit waits for at most one tile per thread;
// tiles shrink as the sample count grows (at most ~4096 path samples each) to keep that
// wait short.
// Locking: the scene (and its prepared scene) is read by the render thread only while it
// holds the scene mutex; every change to the scene goes through edit(), which takes that
// mutex, so the session (HTTP threads) and the renderer never race on the field. The
// brush engine's queries, run inside edit(), read the prepared scene's BVH, which no
// refresh changes.
// activity() tells what the thread is doing: the sample count of the pass it renders and
// how many passes an edit has stopped (GET /api/state shows both).
// Frames are published as PNG bytes (frame_png.h) with their pass's sample count, the job
// generation, and how long after the edit that started the job they appeared. A frame keeps
// its linear beauty, so set_exposure() re-encodes the shown frame at the new exposure (the
// same rule as write_ldr: exact, no re-render, the job goes on) and publishes it as a new
// frame (a new serial, same generation and spp).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "scene/camera.h"
#include "scene/scene.h"
#include "tracer/prepared_scene.h"
#include "tracer/render.h"
#include "util/view_transform.h"

namespace microsculpt::serve {

/// Largest sample count of the refined preview frame (`serve --spp`).
constexpr int kMaxPreviewSpp = 65536;

struct ProgressiveOptions {
    int width = 512, height = 512;
    int max_spp = 64;  ///< the last pass's samples per pixel (1..kMaxPreviewSpp)
    int max_depth = RenderOptions{}.max_depth;
    int threads = 0;     ///< 0: all cores
    float exposure = 0;  ///< display exposure in stops (set_exposure changes it)
    ViewTransform view;  ///< display view (set_display_view changes it)
    int field_line_spacing = RenderOptions{}.field_line_spacing;
    /// Called (render thread) after each published frame; for --stats.
    std::function<void(const std::string &)> log;
};

/// One published frame of the editor's preview.
struct PreviewFrame {
    std::string png;                      ///< the beauty, display-encoded
    std::string overlay_png;              ///< field lines (RGBA); empty when the overlay is off
    std::shared_ptr<const Image> beauty;  ///< the pass's linear RGB (re-encoded by set_exposure)
    float exposure = 0;                   ///< the stops `png` was encoded with
    std::string view = "standard";        ///< the view `png` was encoded with (view_name)
    int spp = 0;
    uint64_t generation = 0;   ///< the job's generation (bumped by every edit)
    uint64_t serial = 0;       ///< counts published frames
    double ms_after_edit = 0;  ///< from the edit that started the job to this frame
    double pass_ms = 0;        ///< the pass alone
};

class ProgressiveRenderer {
  public:
    /// Starts rendering `camera` from `scene`, a prepared scene that borrows the session's
    /// scene (both must outlive the renderer); edit() refreshes its field.
    ProgressiveRenderer(PreparedScene &scene, const Camera &camera, const ProgressiveOptions &o);
    ~ProgressiveRenderer();
    ProgressiveRenderer(const ProgressiveRenderer &) = delete;
    ProgressiveRenderer &operator=(const ProgressiveRenderer &) = delete;

    /// Stops the running pass, runs `change` with the scene locked (it may edit the
    /// field), then restarts from one sample with `camera` (null: the current one) and,
    /// if `field_changed`, the refreshed field. Returns the new generation.
    uint64_t edit(const std::function<void()> &change, const Camera *camera, bool field_changed);
    /// Turns the field-lines overlay on or off (restarts the job when it changes).
    uint64_t set_overlay(bool on);
    /// Sets the display exposure (finite stops; the caller checks): the shown frame is
    /// re-encoded and published again, later frames are encoded with it.
    void set_exposure(float stops);
    float exposure() const;
    /// Sets the display view by name: standard, filmic, agx, or the --ocio view the
    /// renderer started with ("ocio:<view>"); re-encodes like set_exposure. Error when the
    /// name is none of display_views().
    void set_display_view(const std::string &name);
    std::string display_view() const;
    std::vector<std::string> display_views() const;

    std::shared_ptr<const PreviewFrame> frame() const;
    uint64_t generation() const;
    /// What the render thread is doing (see the top of this file).
    struct Activity {
        int rendering_spp = 0;          ///< the running pass's samples; 0 between passes
        uint64_t passes_cancelled = 0;  ///< passes an edit stopped before their last tile
    };
    Activity activity() const;
    /// The sample counts of the passes of a job, in order.
    const std::vector<int> &schedule() const { return m_schedule; }

  private:
    void run();
    /// Publishes `frame` (m_state_mutex held): its serial, re-encoded first when the
    /// exposure changed since it was encoded.
    void publish_locked(std::shared_ptr<PreviewFrame> frame);

    PreparedScene &m_prepared;
    ProgressiveOptions m_opts;
    const ViewTransform m_startup_view;  ///< the view of --view/--ocio (kept for ocio)
    std::vector<int> m_schedule;

    std::mutex m_scene_mutex;  ///< held while the scene is read (render) or changed (edit)
    mutable std::mutex m_state_mutex;
    std::condition_variable m_wake;
    std::atomic<uint64_t> m_serial{0};  ///< bumped by every edit: cancels a running pass
    std::atomic<int> m_pending{0};      ///< edits waiting for the scene: no pass starts
    struct Job {
        Camera camera;
        uint64_t generation = 0;
        size_t level = 0;  ///< next pass in m_schedule
        bool field_dirty = false;
        bool overlay = false;
        std::chrono::steady_clock::time_point started;
    } m_job;
    std::shared_ptr<const PreviewFrame> m_frame;
    uint64_t m_frames = 0;
    Activity m_activity;
    bool m_stop = false;
    std::thread m_thread;
};

}  // namespace microsculpt::serve
