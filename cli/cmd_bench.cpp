// cli/cmd_bench.cpp — `microsculpt bench [render|brush|bake|lanes|all]`: parses the options
// and runs the benchmarks of bench/ (bench/bench.h says what each prints). Without an
// argument it runs all four.
#include <cstdio>

#include "bench/bench.h"
#include "commands.h"
#include "util/error.h"

namespace microsculpt::cli {

namespace {

struct BenchArgs {
    std::string what = "all";
    int threads = 0;
    bench::RenderBenchOptions render;
    bench::BrushBenchOptions brush;
    bench::BakeBenchOptions bake;
    bench::LanesBenchOptions lanes;
    bool no_scaling = false;
};

int run_bench(BenchArgs a) {
    if (a.what != "render" && a.what != "brush" && a.what != "bake" && a.what != "lanes" &&
        a.what != "all")
        throw Error("bench: expected render, brush, bake, lanes or all, got '" + a.what + "'");
    a.render.threads = a.brush.threads = a.bake.threads = a.threads;
    a.render.scaling = !a.no_scaling;
    a.brush.env_path = a.lanes.env_path = a.render.env_path;
    const bool all = a.what == "all";
    int rc = 0;
    if (all || a.what == "render") rc |= bench::run_render_bench(a.render);
    if (all || a.what == "brush") rc |= bench::run_brush_bench(a.brush);
    if (all || a.what == "bake") rc |= bench::run_bake_bench(a.bake);
    if (all || a.what == "lanes") rc |= bench::run_lanes_bench(a.lanes);
    return rc;
}

}  // namespace

void register_bench(CLI::App &app, std::function<int()> *run) {
    auto a = std::make_shared<BenchArgs>();
    CLI::App *sub = app.add_subcommand(
        "bench", "print throughput, efficiency and scaling figures (render, brush, bake, lanes)");
    sub->add_option("what", a->what, "render, brush, bake, lanes or all")->capture_default_str();
    add_threads_option(sub, &a->threads);
    sub->add_option("--env", a->render.env_path,
                    "environment map for the big sphere and the auto light choice");
    // render
    sub->add_option("--res", a->render.res, "render: image side for throughput")
        ->capture_default_str();
    sub->add_option("--spp", a->render.spp, "render: samples per pixel")->capture_default_str();
    sub->add_option("--ref-spp", a->render.ref_spp, "render: reference spp for efficiency")
        ->capture_default_str();
    sub->add_option("--eff-res", a->render.eff_res, "render: image side for efficiency")
        ->capture_default_str();
    sub->add_option("--sphere-rings", a->render.sphere_rings,
                    "render: rings of the big sphere (4·rings² triangles; 500 ≈ 1M)")
        ->capture_default_str();
    sub->add_flag("--no-scaling", a->no_scaling, "render: skip the scaling figures");
    sub->add_option("--scene", a->render.scene, "render: demo, sphere or both (scaling needs both)")
        ->capture_default_str()
        ->check(CLI::IsMember({"demo", "sphere", "both"}));
    // bake
    sub->add_option("--bake-size", a->bake.size, "bake: texture side")->capture_default_str();
    sub->add_option("--supersample", a->bake.supersample, "bake: k")->capture_default_str();
    sub->add_option("--bake-rings", a->bake.rings, "bake: sphere rings (segments = 2 x rings)")
        ->capture_default_str();
    sub->add_option("--repeats", a->bake.repeats, "bake: runs per scene, the best is printed")
        ->capture_default_str();
    // lanes
    sub->add_option("--queries", a->lanes.queries, "lanes: queries per batch call")
        ->capture_default_str();
    sub->add_option("--rounds", a->lanes.rounds, "lanes: alternated rounds (median printed)")
        ->capture_default_str();
    sub->callback([run, a] { *run = [a] { return run_bench(*a); }; });
}

}  // namespace microsculpt::cli
