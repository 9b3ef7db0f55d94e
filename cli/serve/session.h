// cli/serve/session.h — one editing session of `microsculpt serve` (DESIGN §10).
//
// The session holds the loaded scene (its field placed as `sculpt` places it, DESIGN §3),
// the brush engine, the views and the list of applied strokes, and the progressive
// renderer of the current view. Every method is thread-safe (one session mutex; the
// scene itself is only changed inside ProgressiveRenderer::edit).
// Strokes arrive as §5 stroke objects and are applied exactly as `microsculpt sculpt`
// replays them: each is wrapped in a stroke file of the current view, parsed and resolved
// by edit/stroke.h and replayed by edit/replay.h through the session's one BrushEngine, so
// the saved DIR/strokes.json (written by edit/stroke.h write_strokes: consecutive strokes
// of one view grouped into one view entry, in order) replays to the very same field bits.
// "mask" strokes are refused (they would read files).
// Curve strokes are solved jointly (DESIGN §5): a run of consecutive `curve` strokes, in
// one view or across views, is one problem. A `curve` stroke posted after such a run is
// applied by restoring the field before the run and replaying the run plus the new stroke
// as ONE stroke file (their views in order, consecutive strokes of one view grouped) —
// what `sculpt` does with the saved file. Undoing the last curve of a run restores the
// field after the stroke before it (the shorter run, solved jointly when it was posted).
// Each stroke keeps the reports of the solve that produced the field after it (for a run,
// one per stroke of the run): the stroke list shows, for every applied stroke, its report
// in the solve that made the current field.
// Views: a camera is a §5 camera (a glTF camera's name or a look-at object); the camera
// the session renders and paints through is the one edit/stroke.h builds from that JSON,
// so the saved file describes exactly the view that was painted. A new camera moves the
// current view when that has no strokes yet, else it starts a new view; a camera equal to
// an earlier view's returns to that view. Views without strokes are not saved.
// Undo/redo: the field after every stroke is kept in the history (serve/history.h: each
// state stores only the chunks a stroke changed, sharing the rest with the state before;
// within a memory budget, the oldest states are dropped first and rebuilt by replaying
// from an earlier one), so undo restores the previous field bit for bit.
// Before/after: set_before(true) restores the field as loaded (history state 0) into the
// scene and the renderer renders it — the loaded field from the current view, refined as
// any frame is; set_before(false), or any stroke, undo, redo or save, restores the edited
// field first (its history state). The strokes, their serial and the field hash are the edited ones
// throughout.
// state(since): `strokes_serial` counts the changes of the applied stroke list (a stroke,
// undo, redo); the list is left out when the caller already has that serial.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "edit/brush.h"
#include "edit/field_setup.h"
#include "edit/stroke.h"
#include "gltf/gltf_export.h"
#include "scene/field_state.h"
#include "scene/scene.h"
#include "serve/history.h"
#include "serve/progressive.h"

namespace microsculpt {
class PreparedScene;
}

namespace microsculpt::serve {

struct SessionOptions {
    std::string out_dir;  ///< DIR: everything the session writes lies inside it
    ProgressiveOptions render;
    int threads = 0;
    /// The undo history's budget: chunk bytes kept (serve/history.h) before the oldest
    /// states are dropped (and rebuilt by replaying when needed).
    size_t snapshot_budget_bytes = size_t(1) << 30;
    /// save()'s export (baked texture size, supersampling, padding); its `protect` is set
    /// to the scene's own files.
    GltfExportOptions save;
};

class Session {
  public:
    /// `camera` is the initial view's §5 camera JSON. Throws Error (bad camera).
    Session(Scene scene, const nlohmann::json &camera, const SessionOptions &opts);
    ~Session();

    /// The session's state (server.h GET /api/state). `since` ≥ 0: the strokes_serial the
    /// caller holds — the stroke list, the tools and the lights (which never change) are
    /// left out when it is current.
    nlohmann::json state(int64_t since = -1) const;
    std::shared_ptr<const PreviewFrame> frame() const;
    /// Applies one §5 stroke in the current view; returns its report. Throws Error.
    nlohmann::json add_stroke(const nlohmann::json &stroke);
    /// False when there is nothing to undo / redo.
    bool undo();
    bool redo();
    /// Switches to the view of §5 camera `camera` (validated; Error when bad).
    void set_view(const nlohmann::json &camera);
    void set_overlay(bool on);
    /// The display exposure in stops (finite; the caller checks the range).
    void set_exposure(float stops);
    /// The display view by name (ProgressiveRenderer::set_display_view; Error when unknown).
    void set_display_view(const std::string &name);
    /// Shows the field as loaded (true) or as edited (false); see the top of this file.
    void set_before(bool on);
    /// Writes strokes.json, edited.gltf (+ .bin, tangent maps) into DIR/`subdir`
    /// (relative, no "..", inside DIR; created when missing). Returns the paths.
    nlohmann::json save(const std::string &subdir);
    /// The §5 stroke file of the applied strokes, as save() writes it (edit/stroke.h
    /// format_strokes: the page's download and the saved file are the same bytes).
    std::string stroke_file_text() const;
    uint64_t generation() const;

  private:
    /// The stroke file of the applied strokes (m_mutex held): stroke_document(0, m_applied)
    /// through parse_strokes and format_strokes.
    std::string stroke_text(const std::string &name) const;
    struct View {
        std::string name;
        nlohmann::json camera;  ///< as given (§5)
        Camera resolved;
    };
    struct Applied {
        int view = 0;
        nlohmann::json stroke;
        /// The reports of the solve that made the field after this stroke: of the strokes
        /// solve_start(i)..i, in order (one for a stroke that is not in a curve run).
        std::vector<nlohmann::json> reports;
    };

    Camera resolve_camera(const nlohmann::json &camera) const;
    nlohmann::json view_json(const View &v, const nlohmann::json &strokes) const;
    /// The stroke file that holds `stroke` alone in view `view`, parsed and resolved
    /// (throws Error naming the JSON path of a bad value).
    StrokeFile one_stroke_file(int view, const nlohmann::json &stroke) const;
    /// The stroke document of m_strokes[first, last): consecutive strokes of one view in
    /// one view entry, views in order.
    nlohmann::json stroke_document(size_t first, size_t last) const;
    /// True when stroke i is solved together with stroke i − 1 (both are curves).
    bool joins_previous(size_t i) const;
    /// The first stroke of the solve that applies stroke i: the start of the run of curve
    /// strokes that ends at i, or i itself when it is not a curve.
    size_t solve_start(size_t i) const;
    /// Applies stroke i to the field after solve_start(i) strokes (the scene holds it):
    /// strokes solve_start(i)..i replayed as one file; sets m_strokes[i].reports. Needs
    /// the scene locked (edit()).
    void solve_locked(size_t i);
    /// Puts the field after k strokes into the scene (from its history state, else rebuilt
    /// from an earlier one by solving again).
    void restore_to(size_t k);
    /// Leaves the before view (set_before): the edited field back in the scene (edit()).
    void leave_before_locked();

    mutable std::mutex m_mutex;
    Scene m_scene;
    SessionOptions m_opts;
    std::unique_ptr<PreparedScene> m_prepared;  ///< the one BVH: brush queries and renders
    std::unique_ptr<BrushEngine> m_engine;
    std::vector<View> m_views;
    int m_view = 0;
    std::vector<Applied> m_strokes;  ///< applied ones first, then the redo stack
    size_t m_applied = 0;
    std::unique_ptr<FieldHistory> m_history;  ///< state k: the field after k strokes
    std::string m_hash;
    uint64_t m_strokes_serial = 0;  ///< bumped whenever the applied stroke list changes
    bool m_overlay = false;
    bool m_before = false;  ///< the scene holds the field as loaded (set_before)
    Vec3f m_center{0.f};    ///< of the scene's bounds: the orbit pivot's depth
    Float m_radius = 1.f;
    std::unique_ptr<ProgressiveRenderer> m_renderer;
};

}  // namespace microsculpt::serve
