// core/edit/src/replay.cpp — the one stroke replay (edit/replay.h): resolve and check the
// file, place the fields, run the brush engine, describe each stroke.
#include "edit/replay.h"

#include <chrono>

namespace microsculpt {

namespace {

/// Steps 1 and 2: everything about the file that needs the scene, before any edit. Returns
/// the resolved file: `strokes` itself when resolve_strokes has seen it, else `*copy`.
const StrokeFile &resolve_and_check(const StrokeFile &strokes, const Scene &scene,
                                    StrokeFile *copy) {
    const StrokeFile *resolved = &strokes;
    if (!strokes.resolved) {
        *copy = strokes;
        resolve_strokes(copy, scene);
        resolved = copy;
    }
    for (const StrokeView &v : resolved->views) v.camera.validate(v.where + ": camera");
    return *resolved;
}

/// Steps 4 (the replay proper) and 5.
ReplayResult run(const Scene &scene, BrushEngine &engine, const StrokeFile &strokes, bool verbose) {
    ReplayResult out;
    out.reports = engine.apply(strokes);
    const std::vector<LightCandidate> &candidates = engine.candidates();
    for (const StrokeReport &r : out.reports) {
        out.summaries.push_back(format_report(scene, candidates, r, verbose));
        const bool used_light =
            r.uses_light && (r.light >= 0 || r.light_kind == StrokeLight::Kind::Direction);
        out.light_descriptions.push_back(used_light ? describe_candidate(scene, r.light_used)
                                                    : std::string());
    }
    for (const LightCandidate &c : candidates)
        out.candidate_descriptions.push_back(describe_candidate(scene, c));
    return out;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

ReplayResult replay_strokes(Scene &scene, const StrokeFile &strokes, const ReplayOptions &options,
                            const SceneQueries &queries) {
    const auto t0 = std::chrono::steady_clock::now();
    StrokeFile copy;
    const StrokeFile &resolved = resolve_and_check(strokes, scene, &copy);
    apply_field_choice(scene, options.field);
    BrushEngine engine(scene, queries, options.brush);
    ReplayResult out = run(scene, engine, resolved, options.verbose);
    out.seconds = seconds_since(t0);
    return out;
}

ReplayResult replay_strokes(Scene &scene, BrushEngine &engine, const StrokeFile &strokes,
                            bool verbose) {
    const auto t0 = std::chrono::steady_clock::now();
    StrokeFile copy;
    const StrokeFile &resolved = resolve_and_check(strokes, scene, &copy);
    ReplayResult out = run(scene, engine, resolved, verbose);
    out.seconds = seconds_since(t0);
    return out;
}

}  // namespace microsculpt
