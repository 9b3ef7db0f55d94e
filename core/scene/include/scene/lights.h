// scene/lights.h — punctual lights (KHR_lights_punctual and --light).
//
// Intensities are radiometric as they stand (DESIGN §4): point and spot `intensity` is
// radiant intensity in W/sr (glTF candela read as W/sr), directional `intensity` is
// irradiance in W/m² on a surface facing the light (glTF lux read as W/m²). Colours are
// linear RGB and already multiplied into `intensity`.
// `direction`: for a spot, the direction the light points (it emits around +direction);
// for a directional light, the unit direction TOWARD the light (what --light dir: gives;
// a glTF light's node shines down its −Z, so toward-light is its +Z).
// Spot falloff follows KHR_lights_punctual: t = clamp((cosθ − cos_outer) /
// max(1e-3, cos_inner − cos_outer), 0, 1), attenuation t².
// glTF `range` is ignored (as most path tracers do), with a warning at load.
#pragma once

#include <optional>
#include <string>

#include "util/math.h"

namespace microsculpt {

enum class LightType { Point, Spot, Directional };

struct Light {
    LightType type = LightType::Point;
    std::string name;
    Vec3f position{0.f};
    Vec3f direction{0, -1, 0};
    Color3f intensity{1.f};
    Float cos_inner = 1.f, cos_outer = 0.70710678f;

    static Light point(const Vec3f &p, const Color3f &intensity);
    static Light directional(const Vec3f &toward_light, const Color3f &irradiance);
    static Light spot(const Vec3f &p, const Vec3f &dir, Float inner_rad, Float outer_rad,
                      const Color3f &intensity);
};

/// Incident radiance record at a shading point: the light is at distance `dist` along wi
/// (infinite for directional) and delivers irradiance-like `Li` (intensity / dist² ·
/// falloff), to be multiplied by f · |cos θi| without any pdf (delta lights).
struct LightSample {
    Vec3f wi;
    Color3f Li;
    Float dist = kInfinity;
};

std::optional<LightSample> sample_light(const Light &light, const Vec3f &p);

/// Parses a --light SPEC (DESIGN §8): point:X,Y,Z[:R,G,B], dir:DX,DY,DZ[:R,G,B],
/// spot:X,Y,Z:DX,DY,DZ:INNER_DEG,OUTER_DEG[:R,G,B]. Throws Error naming the spec.
Light parse_light_spec(const std::string &spec);

}  // namespace microsculpt
