// cli/serve/session.h — one editing session of `microsculpt serve` (DESIGN §10).
//
// The session holds the loaded scene (its field placed as `sculpt` places it, DESIGN §3),
// the brush engine, the views and the list of applied strokes, and the progressive
// renderer of the current view. Every method is thread-safe (one session mutex; the
// scene itself is only changed inside ProgressiveRenderer::edit).
// Strokes arrive as §5 stroke objects and are applied exactly as `microsculpt sculpt`
// replays them: each is wrapped in a one-stroke stroke file of the current view, parsed
// and resolved by edit/stroke.h and replayed by edit/replay.h through the session's one
// BrushEngine, so the saved DIR/strokes.json (written by edit/stroke.h write_strokes:
// consecutive strokes of one view grouped into one view entry, in order) replays to the
// very same field bits. "mask" strokes are refused (they would read files).
// Views: a camera is a §5 camera (a glTF camera's name or a look-at object); the camera
// the session renders and paints through is the one edit/stroke.h builds from that JSON,
// so the saved file describes exactly the view that was painted. A new camera moves the
// current view when that has no strokes yet, else it starts a new view; a camera equal to
// an earlier view's returns to that view. Views without strokes are not saved.
// Undo/redo: the field after every stroke is kept as a snapshot (within a memory
// budget; the oldest are dropped first and rebuilt by replaying from an earlier one), so
// undo restores the previous field bit for bit.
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
#include "serve/progressive.h"

namespace microsculpt {
class PreparedScene;
}

namespace microsculpt::serve {

struct SessionOptions {
    std::string out_dir;  ///< DIR: everything the session writes lies inside it
    ProgressiveOptions render;
    int threads = 0;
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

    nlohmann::json state() const;
    std::shared_ptr<const PreviewFrame> frame() const;
    /// Applies one §5 stroke in the current view; returns its report. Throws Error.
    nlohmann::json add_stroke(const nlohmann::json &stroke);
    /// False when there is nothing to undo / redo.
    bool undo();
    bool redo();
    /// Switches to the view of §5 camera `camera` (validated; Error when bad).
    void set_view(const nlohmann::json &camera);
    void set_overlay(bool on);
    /// Writes strokes.json, edited.gltf (+ .bin, tangent maps) into DIR/`subdir`
    /// (relative, no "..", inside DIR; created when missing). Returns the paths.
    nlohmann::json save(const std::string &subdir);
    /// The §5 stroke file of the applied strokes, as save() writes it (edit/stroke.h
    /// format_strokes: the page's download and the saved file are the same bytes).
    std::string stroke_file_text() const;
    uint64_t generation() const;

  private:
    /// The stroke file of the applied strokes as a document (m_mutex held); text: the
    /// same through parse_strokes and format_strokes.
    nlohmann::json stroke_document() const;
    std::string stroke_text(const std::string &name) const;
    struct View {
        std::string name;
        nlohmann::json camera;  ///< as given (§5)
        Camera resolved;
    };
    struct Applied {
        int view = 0;
        nlohmann::json stroke;
        nlohmann::json report;
    };

    Camera resolve_camera(const nlohmann::json &camera) const;
    nlohmann::json view_json(const View &v, const nlohmann::json &strokes) const;
    /// The stroke file that holds `stroke` alone in view `view`, parsed and resolved
    /// (throws Error naming the JSON path of a bad value).
    StrokeFile one_stroke_file(int view, const nlohmann::json &stroke) const;
    nlohmann::json apply_locked(const Applied &a);  ///< needs the scene locked (edit())
    void take_snapshot(size_t k);
    void restore_to(size_t k);

    mutable std::mutex m_mutex;
    Scene m_scene;
    SessionOptions m_opts;
    std::unique_ptr<PreparedScene> m_prepared;  ///< the one BVH: brush queries and renders
    std::unique_ptr<BrushEngine> m_engine;
    std::vector<View> m_views;
    int m_view = 0;
    std::vector<Applied> m_strokes;  ///< applied ones first, then the redo stack
    size_t m_applied = 0;
    std::vector<std::unique_ptr<FieldState>> m_snapshots;  ///< [k]: after k strokes, or null
    std::string m_hash;
    bool m_overlay = false;
    Vec3f m_center{0.f};  ///< of the scene's bounds: the orbit pivot's depth
    Float m_radius = 1.f;
    std::unique_ptr<ProgressiveRenderer> m_renderer;
};

}  // namespace microsculpt::serve
