// tests/tracer/test_render_stages.cpp — the path tracer's stage timers
// (RenderStats::stage_seconds): every stage that ran has a positive time, a stage that could
// not run has exactly none, and the stages fit within the tiles' time, which fits within
// threads × the render's wall time.
#include <gtest/gtest.h>

#include <memory>
#include <numeric>
#include <sstream>
#include <string>

#include "scene/procedural.h"
#include "tracer/render.h"
#include "tracer_support.h"

namespace microsculpt {
namespace {

constexpr int kThreads = 2;

/// The unit sphere in brushed metal, seen whole from +Z with background around it; with
/// `env` a lat-long sky of a bright patch over blue, and `lights` as given.
Scene metal_sphere(bool env, std::vector<Light> lights) {
    Scene s;
    s.meshes.push_back(make_uv_sphere(1.f, 24, 48));
    s.meshes[0].material = 0;
    s.materials.push_back(test::brushed_metal(0.4f, 0.8f));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.lights = std::move(lights);
    if (env) {
        Image img(32, 16, 3);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 32; ++x)
                img.set_rgb(x, y,
                            (x / 4 == 2 && y / 4 == 1) ? Color3f(30.f) : Color3f(0.2f, 0.3f, 0.6f));
        s.environment = std::make_shared<EnvironmentMap>(img);
    }
    return s;
}

RenderStats render_stats(const Scene &s) {
    RenderOptions o;
    o.width = o.height = 40;  // 9 tiles of at most 16²
    o.spp = 8;
    o.threads = kThreads;
    const Camera cam = Camera::look_at(Vec3f(0, 0, 4), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
    return render(s, cam, o).stats;
}

double stage_sum(const RenderStats &st) {
    return std::accumulate(st.stage_seconds.begin(), st.stage_seconds.end(), 0.0);
}

/// The stages sum to at most the tiles' time and to most of it (a tile's set-up before its
/// first camera ray is all that is not staged); the tiles' time is thread time on at most
/// kThreads threads at once, so within kThreads × the wall time of the render.
void expect_consistent_totals(const RenderStats &st) {
    const double staged = stage_sum(st);
    EXPECT_GT(st.tile_seconds, 0.0);
    EXPECT_LE(staged, st.tile_seconds * (1 + 1e-9));
    EXPECT_GE(staged, 0.5 * st.tile_seconds);
    EXPECT_LE(st.tile_seconds, kThreads * st.trace_seconds() * (1 + 1e-9));
}

TEST(RenderStages, EveryStageRunsUnderAnEnvironmentAndALight) {
    const RenderStats st =
        render_stats(metal_sphere(true, {Light::point(Vec3f(2, 2, 3), Color3f(20.f))}));
    for (int k = 0; k < kRenderStageCount; ++k)
        EXPECT_GT(st.stage_seconds[size_t(k)], 0.0) << render_stage_name(RenderStage(k));
    expect_consistent_totals(st);
}

TEST(RenderStages, StagesThatCannotRunStayZero) {
    // No environment and a directional light: no escaped-ray lookups and no environment
    // light samples, but light samples to evaluate and shadow rays.
    RenderStats st = render_stats(
        metal_sphere(false, {Light::directional(Vec3f(0.3f, 0.5f, 1.f), Color3f(2.f))}));
    EXPECT_EQ(st.stage(RenderStage::EscapedEnv), 0.0);
    EXPECT_EQ(st.stage(RenderStage::EnvSample), 0.0);
    for (RenderStage k : {RenderStage::CameraRays, RenderStage::Intersect, RenderStage::HitSetup,
                          RenderStage::Shading, RenderStage::BsdfSample, RenderStage::Continuation,
                          RenderStage::BsdfEval, RenderStage::ShadowRays, RenderStage::Accumulate})
        EXPECT_GT(st.stage(k), 0.0) << render_stage_name(k);
    expect_consistent_totals(st);

    // No light at all: nothing to evaluate and no shadow rays either.
    st = render_stats(metal_sphere(false, {}));
    for (RenderStage k : {RenderStage::EscapedEnv, RenderStage::EnvSample, RenderStage::BsdfEval,
                          RenderStage::ShadowRays})
        EXPECT_EQ(st.stage(k), 0.0) << render_stage_name(k);
    EXPECT_GT(st.stage(RenderStage::Shading), 0.0);
    expect_consistent_totals(st);
}

TEST(RenderStages, ShareTableListsEveryStageAndTheTotal) {
    RenderStats st;
    st.tile_seconds = 4.0;
    st.stage_seconds[size_t(RenderStage::Intersect)] = 1.0;
    st.stage_seconds[size_t(RenderStage::Shading)] = 2.0;
    std::istringstream table(format_stage_table(st, ""));
    std::vector<std::string> lines;
    for (std::string line; std::getline(table, line);) lines.push_back(line);
    ASSERT_EQ(lines.size(), size_t(kRenderStageCount + 3));  // header, stages, rest, total
    EXPECT_NE(lines[1 + int(RenderStage::Intersect)].find("25.0 %"), std::string::npos);
    EXPECT_NE(lines[1 + int(RenderStage::Shading)].find("50.0 %"), std::string::npos);
    EXPECT_NE(lines[kRenderStageCount + 1].find("25.0 %"), std::string::npos);  // the rest
    EXPECT_NE(lines[kRenderStageCount + 2].find("100.0 %"), std::string::npos);
}

}  // namespace
}  // namespace microsculpt
