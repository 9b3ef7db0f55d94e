// core/field/src/surface_point.cpp — the builder's inputs (surface_point.h): a SurfaceMesh
// from vertex arrays. The builder itself is inline in the header (it runs per hit, per texel
// sample and per baked sample).
#include "field/surface_point.h"

#include "util/error.h"

namespace microsculpt {

SurfaceMesh surface_mesh(const std::vector<Vec3f> &positions, const std::vector<Vec3f> &normals,
                         const std::vector<Vec4f> &tangents, const std::vector<Vec2f> &uv0,
                         const std::vector<Vec2f> &uv1, const std::vector<uint32_t> &indices) {
    MICROSCULPT_CHECK(normals.size() == positions.size() && indices.size() % 3 == 0);
    const size_t n = positions.size();
    SurfaceMesh m;
    m.positions = positions.data();
    m.normals = normals.data();
    m.tangents = tangents.size() == n && n > 0 ? tangents.data() : nullptr;
    m.uv0 = uv0.size() == n && n > 0 ? uv0.data() : nullptr;
    m.uv1 = uv1.size() == n && n > 0 ? uv1.data() : nullptr;
    m.indices = indices.data();
    m.vertex_count = n;
    m.triangle_count = indices.size() / 3;
    return m;
}

}  // namespace microsculpt
