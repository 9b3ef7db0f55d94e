// tracer/src/render_options.cpp — AOV names and the --aov list parser (render_options.h).
#include "tracer/render_options.h"

#include <algorithm>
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

}  // namespace microsculpt
