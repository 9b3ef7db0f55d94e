// core/scene/src/lights.cpp — punctual light evaluation and the --light spec parser.
#include "scene/lights.h"

#include <sstream>
#include <vector>

#include "util/error.h"

namespace microsculpt {

Light Light::point(const Vec3f &p, const Color3f &intensity) {
    Light l;
    l.type = LightType::Point;
    l.position = p;
    l.intensity = intensity;
    return l;
}

Light Light::directional(const Vec3f &toward_light, const Color3f &irradiance) {
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(toward_light);
    l.intensity = irradiance;
    return l;
}

Light Light::spot(const Vec3f &p, const Vec3f &dir, Float inner_rad, Float outer_rad,
                  const Color3f &intensity) {
    Light l;
    l.type = LightType::Spot;
    l.position = p;
    l.direction = glm::normalize(dir);
    l.cos_inner = std::cos(inner_rad);
    l.cos_outer = std::cos(outer_rad);
    l.intensity = intensity;
    return l;
}

std::optional<LightSample> sample_light(const Light &light, const Vec3f &p) {
    if (light.type == LightType::Directional)
        return LightSample{light.direction, light.intensity, kInfinity};
    Vec3f to_light = light.position - p;
    Float d2 = glm::dot(to_light, to_light);
    if (!(d2 > 0)) return std::nullopt;
    Float dist = std::sqrt(d2);
    Vec3f wi = to_light / dist;
    Color3f Li = light.intensity / d2;
    if (light.type == LightType::Spot) {
        // KHR_lights_punctual's smooth cone falloff, squared.
        Float cos_theta = glm::dot(-wi, light.direction);
        Float scale = 1.f / std::max(1e-3f, light.cos_inner - light.cos_outer);
        Float t = std::clamp((cos_theta - light.cos_outer) * scale, 0.f, 1.f);
        Li *= t * t;
    }
    if (is_black(Li)) return std::nullopt;
    return LightSample{wi, Li, dist};
}

namespace {

std::vector<Float> parse_numbers(const std::string &field, const std::string &spec) {
    std::vector<Float> out;
    std::stringstream ss(field);
    std::string item;
    while (std::getline(ss, item, ',')) {
        try {
            size_t used = 0;
            Float v = std::stof(item, &used);
            if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
            out.push_back(v);
        } catch (const std::exception &) {
            throw Error("--light " + spec + ": '" + item + "' is not a finite number");
        }
    }
    return out;
}

Vec3f parse_vec3(const std::string &field, const std::string &spec, const char *what) {
    std::vector<Float> v = parse_numbers(field, spec);
    if (v.size() != 3)
        throw Error("--light " + spec + ": " + what + " needs 3 comma-separated numbers");
    return Vec3f(v[0], v[1], v[2]);
}

}  // namespace

Light parse_light_spec(const std::string &spec) {
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    std::string item;
    while (std::getline(ss, item, ':')) parts.push_back(item);
    if (parts.empty()) throw Error("--light: empty light spec");
    const std::string &kind = parts[0];
    auto colour = [&](size_t i) {
        if (parts.size() <= i) return Color3f(1.f);
        Vec3f c = parse_vec3(parts[i], spec, "the colour");
        if (c.x < 0 || c.y < 0 || c.z < 0)
            throw Error("--light " + spec + ": the colour must not be negative");
        return c;
    };
    Light l;
    if (kind == "point" && (parts.size() == 2 || parts.size() == 3)) {
        l = Light::point(parse_vec3(parts[1], spec, "the position"), colour(2));
    } else if (kind == "dir" && (parts.size() == 2 || parts.size() == 3)) {
        Vec3f d = parse_vec3(parts[1], spec, "the direction");
        if (glm::dot(d, d) == 0) throw Error("--light " + spec + ": zero direction");
        l = Light::directional(d, colour(2));
    } else if (kind == "spot" && (parts.size() == 4 || parts.size() == 5)) {
        Vec3f p = parse_vec3(parts[1], spec, "the position");
        Vec3f d = parse_vec3(parts[2], spec, "the direction");
        if (glm::dot(d, d) == 0) throw Error("--light " + spec + ": zero direction");
        std::vector<Float> cone = parse_numbers(parts[3], spec);
        if (cone.size() != 2 || !(cone[0] >= 0 && cone[0] <= cone[1] && cone[1] <= 90.f))
            throw Error("--light " + spec +
                        ": cone needs INNER_DEG,OUTER_DEG with 0 <= inner <= outer <= 90");
        l = Light::spot(p, d, radians(cone[0]), radians(cone[1]), colour(4));
    } else {
        throw Error("--light " + spec +
                    ": expected point:X,Y,Z[:R,G,B], dir:DX,DY,DZ[:R,G,B] or "
                    "spot:X,Y,Z:DX,DY,DZ:INNER_DEG,OUTER_DEG[:R,G,B]");
    }
    l.name = spec;
    return l;
}

}  // namespace microsculpt
