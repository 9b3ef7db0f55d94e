// tracer/src/render_options.cpp — AOV names and the --aov list parser, the stage names, the
// stats' tile sum and the stage share table (render_options.h).
#include "tracer/render_options.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "util/error.h"

namespace microsculpt {

const char *aov_name(Aov a) {
    switch (a) {
    case Aov::Albedo: return "albedo";
    case Aov::Normal: return "normal";
    case Aov::Direction: return "direction";
    case Aov::Uv: return "uv";
    case Aov::Depth: return "depth";
    case Aov::Specular: return "specular";
    case Aov::Id: return "id";
    case Aov::FieldLines: return "field_lines";
    }
    return "?";
}

std::vector<Aov> parse_aov_list(const std::string &list) {
    const Aov all[] = {Aov::Albedo, Aov::Normal,   Aov::Direction, Aov::Uv,
                       Aov::Depth,  Aov::Specular, Aov::Id,        Aov::FieldLines};
    std::vector<Aov> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (item.empty()) continue;
        if (item == "all") return std::vector<Aov>(std::begin(all), std::end(all));
        bool found = false;
        for (Aov a : all)
            if (item == aov_name(a)) {
                if (std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
                found = true;
            }
        if (!found)
            throw Error("--aov: unknown AOV '" + item +
                        "' (albedo, normal, direction, uv, depth, specular, id, field_lines, "
                        "all)");
    }
    return out;
}

const char *render_stage_name(RenderStage s) {
    switch (s) {
    case RenderStage::CameraRays: return "camera rays";
    case RenderStage::Intersect: return "intersect";
    case RenderStage::EscapedEnv: return "escaped-ray environment";
    case RenderStage::HitSetup: return "hit set-up batch";
    case RenderStage::Shading: return "shading loops";
    case RenderStage::BsdfSample: return "BSDF sample batch";
    case RenderStage::Continuation: return "continuation";
    case RenderStage::EnvSample: return "environment NEE sample batch";
    case RenderStage::BsdfEval: return "BSDF eval batch";
    case RenderStage::ShadowRays: return "shadow rays";
    case RenderStage::Accumulate: return "accumulation";
    }
    return "?";
}

void RenderStats::add_tile(const RenderStats &tile) {
    camera_rays += tile.camera_rays;
    bounce_rays += tile.bounce_rays;
    shadow_rays += tile.shadow_rays;
    samples += tile.samples;
    tile_seconds += tile.tile_seconds;
    for (int k = 0; k < kRenderStageCount; ++k)
        stage_seconds[size_t(k)] += tile.stage_seconds[size_t(k)];
}

std::string format_stage_table(const RenderStats &s, const char *indent) {
    std::string out;
    char line[160];
    const double total = s.tile_seconds;
    auto row = [&](const char *name, double secs) {
        std::snprintf(line, sizeof line, "%s%-30s %9.4f s %6.1f %%\n", indent, name, secs,
                      total > 0 ? 100.0 * secs / total : 0.0);
        out += line;
    };
    std::snprintf(line, sizeof line, "%s%-30s %11s %8s\n", indent, "stage", "thread time", "share");
    out += line;
    double staged = 0;
    for (int k = 0; k < kRenderStageCount; ++k) {
        row(render_stage_name(RenderStage(k)), s.stage_seconds[size_t(k)]);
        staged += s.stage_seconds[size_t(k)];
    }
    row("tile set-up (the rest)", std::max(0.0, total - staged));
    row("tiles in all (thread time)", total);
    return out;
}

}  // namespace microsculpt
