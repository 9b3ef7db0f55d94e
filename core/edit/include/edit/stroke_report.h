// edit/stroke_report.h — what one replayed stroke did (edit/brush.h), and its one-line summary
// (the line `sculpt`, `demo`, Python and `serve` print).
//
// A stroke's samples are field samples (DESIGN §5): welded vertex groups of a vertex field or
// mapped texels of a texture field. `footprint_samples` sums, over the stroke's stamps, the
// samples each stamp selected (a sample counts once per stamp that selects it);
// `vertices_touched` and `texels_touched` count the distinct vertices (seam copies included)
// and texels the stroke edited. The light fields say which light the highlight tools used and,
// for "auto", "auto_each" and "brightest", the scores that chose it (edit/light_select.h).
// A curve stroke also reports its band, its residual and its run's joint solve.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "edit/light_select.h"
#include "edit/stroke.h"
#include "scene/scene.h"

namespace microsculpt {

/// What one stroke did.
struct StrokeReport {
    int view = 0, stroke = 0;
    std::string view_name;
    Tool tool = Tool::Highlight;
    size_t stamps = 0;             ///< curve: the points of its polyline (it lays no stamps)
    size_t vertices_touched = 0;   ///< distinct mesh vertices edited (seam copies counted)
    size_t texels_touched = 0;     ///< distinct texture-field texels edited
    size_t footprint_samples = 0;  ///< Σ over stamps of the samples (weld groups or texels)
                                   ///< each stamp selected
    bool uses_light = false;
    StrokeLight::Kind light_kind = StrokeLight::Kind::Auto;
    int light = -1;             ///< candidate index used (first stamp for auto_each); −1: none
    LightCandidate light_used;  ///< the light itself (also for index / direction lights)
    LightChoice choice;         ///< auto / auto_each / brightest: the scores of the first choice
    size_t light_switches = 0;  ///< auto_each: stamps whose choice differed from the first
    double seconds = 0;
    // curve (edit/curve_solve.h): its band and the joint solve of its run.
    size_t curve_samples = 0;      ///< band samples: visible field samples within the radius
    size_t curve_constrained = 0;  ///< of them, those with a target (along the curve)
    double residual_deg = 0;   ///< λ-weighted RMS angle between the solved field and its targets
    double solve_seconds = 0;  ///< the joint solve of the run (shared by its strokes)
    int solve_iterations = 0;
    int run_strokes = 0;      ///< curve strokes solved together (this one included)
    size_t run_unknowns = 0;  ///< field samples of the run's joint problem
};

/// Calls f(key, value) for what every report says (the tool's name, its counts and time),
/// then, for a curve stroke, its band and its run's joint solve: the one list of keys that
/// Python's report dicts and serve's report JSON share (each adds its own light fields).
template <typename F>
void visit_report_fields(const StrokeReport &r, F &&f) {
    f("tool", std::string(to_string(r.tool)));
    f("stamps", r.stamps);
    f("vertices_touched", r.vertices_touched);
    f("texels_touched", r.texels_touched);
    f("seconds", r.seconds);
    if (r.tool != Tool::Curve) return;
    f("curve_samples", r.curve_samples);
    f("curve_constrained", r.curve_constrained);
    f("residual_deg", r.residual_deg);
    f("solve_seconds", r.solve_seconds);
    f("solve_iterations", r.solve_iterations);
    f("run_strokes", r.run_strokes);
    f("run_unknowns", r.run_unknowns);
}

/// One line per stroke: stamps, vertices, the light with its score and runner-up; with
/// `verbose`, every candidate's score on further lines.
std::string format_report(const Scene &scene, const std::vector<LightCandidate> &candidates,
                          const StrokeReport &report, bool verbose = false);

}  // namespace microsculpt
