// tracer/src/prepared_scene_impl.h — what a PreparedScene holds (private to tracer/): the
// world geometry, the BVH over it, the emissive triangles and the two light samplers a
// render can ask for, all built once by the PreparedScene constructor.
#pragma once

#include <memory>
#include <vector>

#include "embree_scene.h"
#include "render/light_sampler.h"
#include "scene/area_light.h"
#include "scene/world_geometry.h"
#include "tracer/prepared_scene.h"

namespace microsculpt {

struct PreparedScene::Impl {
    std::shared_ptr<const Scene> scene;      ///< shared, or borrowed (a no-op deleter)
    std::vector<InstanceGeometry> geometry;  ///< world space; refresh_field() renews direction
    std::unique_ptr<EmbreeScene> bvh;
    AreaLights area_lights;  ///< points into *scene and geometry
    Float radius = 0;        ///< scene_radius(geometry): scales the distant lights' power
    /// Next-event estimation over every light (EnvStrategy Mis and LightOnly), and over
    /// the punctual lights alone (BsdfOnly).
    LightSampler all_lights, punctual_lights;
    double build_seconds = 0;

    const LightSampler &light_sampler(bool environment_and_area) const {
        return environment_and_area ? all_lights : punctual_lights;
    }
};

}  // namespace microsculpt
