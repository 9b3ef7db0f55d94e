// tests/core/test_stroke_report.cpp — the one-line stroke summary (edit/stroke_report.h):
// vertex and texel counts, fixed and chosen lights with their scores, auto_each switches,
// the verbose candidate lines. Expected lines written out in full.
#include <gtest/gtest.h>

#include "edit/stroke_report.h"

namespace microsculpt {
namespace {

Scene one_light_scene() {
    Scene s;
    Light l = Light::point(Vec3f(0, 2, 0), Color3f(1.f));
    l.name = "key";
    s.lights.push_back(l);
    return s;
}

TEST(StrokeReport, VerticesTexelsAndFixedLights) {
    const Scene s = one_light_scene();
    StrokeReport r;
    r.view = 1;
    r.stroke = 2;
    r.view_name = "front";
    r.tool = Tool::Comb;
    r.stamps = 1;
    r.vertices_touched = 12;
    r.footprint_samples = 40;
    EXPECT_EQ(format_report(s, {}, r),
              "view 1 'front' stroke 2 comb: 1 stamp, 12 vertices touched (0.000 s)");
    r.vertices_touched = 0;
    r.texels_touched = 7;
    r.stamps = 3;
    EXPECT_EQ(format_report(s, {}, r),
              "view 1 'front' stroke 2 comb: 3 stamps, 7 texels touched (0.000 s)");
    // A highlight with a fixed light names it.
    r.tool = Tool::Highlight;
    r.uses_light = true;
    r.light_kind = StrokeLight::Kind::Index;
    r.light = 0;
    r.light_used.kind = LightCandidate::Kind::Punctual;
    r.light_used.index = 0;
    EXPECT_EQ(format_report(s, {}, r),
              "view 1 'front' stroke 2 highlight: 3 stamps, 7 texels touched, light 0 'key' "
              "(point) (0.000 s)");
}

TEST(StrokeReport, ChosenLightsWithScores) {
    const Scene s = one_light_scene();
    LightCandidate key;
    key.kind = LightCandidate::Kind::Punctual;
    key.index = 0;
    LightCandidate dir;
    dir.kind = LightCandidate::Kind::Direction;
    dir.direction = Vec3f(0, 1, 0);
    const std::vector<LightCandidate> cands = {key, dir};
    StrokeReport r;
    r.tool = Tool::Highlight;
    r.stamps = 2;
    r.vertices_touched = 5;
    r.uses_light = true;
    r.light_kind = StrokeLight::Kind::AutoEach;
    // Nothing chosen (no vertex under the stroke).
    EXPECT_EQ(format_report(s, cands, r),
              "view 0 '' stroke 0 highlight: 2 stamps, 5 vertices touched, light auto_each: "
              "nothing chosen (no vertex touched) (0.000 s)");
    r.light = 0;
    r.light_used = key;
    r.choice.best = 0;
    r.choice.score = 2.5;
    r.choice.runner_up = 1;
    r.choice.runner_up_score = 0.125;
    r.choice.scores = {2.5, 0.125};
    r.light_switches = 1;
    const std::string head =
        "view 0 '' stroke 0 highlight: 2 stamps, 5 vertices touched, light auto_each -> light 0 "
        "'key' (point) score 2.5, runner-up direction (0.000, 1.000, 0.000) score 0.125, "
        "another light at 1 stamp (0.000 s)";
    EXPECT_EQ(format_report(s, cands, r), head);
    EXPECT_EQ(format_report(s, cands, r, true),
              head +
                  "\n    scores: what each candidate contributes to the region with the field as "
                  "it is now\n    candidate 0: light 0 'key' (point) score 2.5"
                  "\n    candidate 1: direction (0.000, 1.000, 0.000) score 0.125");
}

}  // namespace
}  // namespace microsculpt
