// core/edit/src/stroke_report.cpp — the one-line summary of a replayed stroke
// (stroke_report.h).
#include "edit/stroke_report.h"

#include <cstdio>

namespace microsculpt {

std::string format_report(const Scene &scene, const std::vector<LightCandidate> &candidates,
                          const StrokeReport &r, bool verbose) {
    char buf[512];
    // A curve is solved, not stamped: its `stamps` count the points of its polyline.
    const char *unit = r.tool == Tool::Curve ? "point" : "stamp";
    std::snprintf(buf, sizeof buf, "view %d '%s' stroke %d %s: %zu %s%s", r.view,
                  r.view_name.c_str(), r.stroke, to_string(r.tool), r.stamps, unit,
                  r.stamps == 1 ? "" : "s");
    std::string out = buf;
    // The samples it edited: vertices, texels (texture fields), or both.
    if (r.vertices_touched > 0 || r.texels_touched == 0)
        out += ", " + std::to_string(r.vertices_touched) + " vertices touched";
    if (r.texels_touched > 0) out += ", " + std::to_string(r.texels_touched) + " texels touched";
    if (r.uses_light) {
        const bool is_auto = is_chosen(r.light_kind);
        const char *mode = to_string(r.light_kind);
        if (!is_auto) {
            out += ", " + describe_candidate(scene, r.light_used);
        } else if (r.light < 0) {
            out += std::string(", light ") + mode + ": nothing chosen (no vertex touched)";
        } else {
            std::snprintf(buf, sizeof buf, ", light %s -> %s score %.4g", mode,
                          describe_candidate(scene, r.light_used).c_str(), r.choice.score);
            out += buf;
            if (r.choice.runner_up >= 0) {
                std::snprintf(
                    buf, sizeof buf, ", runner-up %s score %.4g",
                    describe_candidate(scene, candidates[size_t(r.choice.runner_up)]).c_str(),
                    r.choice.runner_up_score);
                out += buf;
            } else {
                out += ", no runner-up";
            }
            if (r.light_kind == StrokeLight::Kind::AutoEach) {
                std::snprintf(buf, sizeof buf, ", another light at %zu stamp%s", r.light_switches,
                              r.light_switches == 1 ? "" : "s");
                out += buf;
            }
        }
    }
    if (r.tool == Tool::Curve) {
        std::snprintf(buf, sizeof buf,
                      ", band %zu samples (%zu with a target), residual %.2f deg, solved with "
                      "%d curve stroke%s over %zu samples in %d iterations, %.3f s",
                      r.curve_samples, r.curve_constrained, r.residual_deg, r.run_strokes,
                      r.run_strokes == 1 ? "" : "s", r.run_unknowns, r.solve_iterations,
                      r.solve_seconds);
        out += buf;
    }
    std::snprintf(buf, sizeof buf, " (%.3f s)", r.seconds);
    out += buf;
    if (verbose && r.uses_light && !r.choice.scores.empty()) {
        out += r.light_kind == StrokeLight::Kind::Brightest
                   ? "\n    scores: the highlight of each candidate with the region aligned "
                     "to it"
                   : "\n    scores: what each candidate contributes to the region with the "
                     "field as it is now";
        for (size_t k = 0; k < r.choice.scores.size() && k < candidates.size(); ++k) {
            std::snprintf(buf, sizeof buf, "\n    candidate %zu: %s score %.6g", k,
                          describe_candidate(scene, candidates[k]).c_str(), r.choice.scores[k]);
            out += buf;
        }
    }
    return out;
}

}  // namespace microsculpt
