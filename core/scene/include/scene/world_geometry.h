// scene/world_geometry.h — the world-space vertex data of a scene's instances.
//
// InstanceGeometry is the world-space copy of one instance's vertex data (positions,
// normals, tangents, field), built once per prepared scene by build_world_geometry(); the
// tracer hands it to Embree and the shading code reads it, so neither transforms per hit.
// Normals transform by the inverse transpose; tangents and groove directions by the
// linear part; the tangent handedness w flips when the transform mirrors.
#pragma once

#include <vector>

#include "scene/scene.h"
#include "util/math.h"

namespace microsculpt {

struct InstanceGeometry {
    int instance = -1, mesh = -1;
    std::vector<Vec3f> positions, normals, direction;
    std::vector<Vec4f> tangents;
};

std::vector<InstanceGeometry> build_world_geometry(const Scene &scene);

}  // namespace microsculpt
