// edit/replay.h — the one stroke replay (DESIGN §5): what `microsculpt sculpt` and `demo`,
// Python's apply_strokes, the `serve` session and the asset job (gltf/asset_job.h) run to
// apply a stroke file to a scene's direction field.
//
// replay_strokes(scene, strokes, options, queries) runs, in this order, so that every check
// that can fail comes before the first edit:
//   1. resolve the file against the scene (edit/stroke.h resolve_strokes: glTF camera
//      names, light indices, a light or an environment for "auto") — a copy of it, unless
//      resolve_strokes has seen it already;
//   2. validate every view's camera (Camera::validate: "<file>: views[i]: camera: ...");
//   3. place the fields (edit/field_setup.h apply_field_choice with options.field: throws,
//      nothing changed, when a texture field is asked of a mesh without UVs);
//   4. build the brush engine (edit/brush.h) over the injected ray queries — core knows no
//      Embree: the tracer implements SceneQueries, tests pass fakes — and replay the views
//      in order;
//   5. describe what happened (ReplayResult).
// Steps 4–5 edit the scene in place; a caller that must leave the scene unchanged on an
// error replays on a copy and keeps it on success (Python's apply_strokes).
// The engine form skips step 3 and the engine's construction: it replays through an engine
// kept between calls, on the scene that engine edits, whose fields are placed already
// (`serve` applies one stroke at a time: one stroke file per stroke). The engine keeps no
// state from one replay to the next that changes a result, so strokes replayed one by one
// through one engine give the field bits of one replay of all of them.
#pragma once

#include <string>
#include <vector>

#include "edit/brush.h"
#include "edit/field_setup.h"
#include "edit/stroke.h"
#include "scene/scene.h"
#include "scene/scene_queries.h"

namespace microsculpt {

struct ReplayOptions {
    FieldChoice field;     ///< where each mesh's field lives (DESIGN §3; `--field`, `field=`)
    BrushOptions brush;    ///< threads, light-candidate sampling, ...
    bool verbose = false;  ///< summaries list every candidate's score (format_report)
};

/// What a replay did.
struct ReplayResult {
    std::vector<StrokeReport> reports;   ///< one per stroke, views in order
    std::vector<std::string> summaries;  ///< format_report of each report: its one line
    /// The light each stroke used (describe_candidate: "light 0 'key' (point)", ...); ""
    /// when it used none (a tool without a light, or "auto" with nothing to choose from).
    std::vector<std::string> light_descriptions;
    /// The candidates "auto", "auto_each" and "brightest" chose from, described.
    std::vector<std::string> candidate_descriptions;
    double seconds = 0;  ///< the whole replay, steps 1–5
};

/// Replays `strokes` on `scene` (steps 1–5 above). Throws Error naming the file and the
/// JSON path of the bad value; errors of steps 1–3 leave the scene unchanged.
ReplayResult replay_strokes(Scene &scene, const StrokeFile &strokes, const ReplayOptions &options,
                            const SceneQueries &queries);

/// Replays `strokes` through `engine`, which edits `scene` (steps 1, 2, 4 and 5; the fields
/// stay where they are). `verbose` as ReplayOptions::verbose.
ReplayResult replay_strokes(Scene &scene, BrushEngine &engine, const StrokeFile &strokes,
                            bool verbose = false);

}  // namespace microsculpt
