// core/scene/src/mesh.cpp — mesh utilities: local-space bounds, area-weighted vertex normals and
// the names of the field sources. Meshes themselves are plain data filled by the loaders
// (gltf/gltf_import.h) and edited by the brush engine.
#include "scene/mesh.h"

#include "util/error.h"

namespace microsculpt {

const char *to_string(FieldSource s) {
    switch (s) {
    case FieldSource::MicrosculptAttribute: return "microsculpt_attribute";
    case FieldSource::KhrAnisotropy: return "khr_anisotropy";
    case FieldSource::UvTangent: return "uv_tangent";
    case FieldSource::Arbitrary: return "arbitrary";
    }
    return "unknown";
}

/// Bounds of the vertex positions in the mesh's local space (empty for no vertices).
Bounds3f Mesh::bounds() const {
    Bounds3f b;
    for (const Vec3f &p : positions) b.expand(p);
    return b;
}

/// Sum of the (twice-area-weighted) face normals around each vertex, normalised. A vertex
/// with no adjacent area (unreferenced, or faces that cancel) gets +Z.
std::vector<Vec3f> compute_vertex_normals(const std::vector<Vec3f> &positions,
                                          const std::vector<uint32_t> &indices) {
    MICROSCULPT_CHECK(indices.size() % 3 == 0);
    std::vector<Vec3f> acc(positions.size(), Vec3f(0.f));
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        uint32_t i0 = indices[t], i1 = indices[t + 1], i2 = indices[t + 2];
        MICROSCULPT_CHECK(i0 < positions.size() && i1 < positions.size() && i2 < positions.size());
        // The cross product's length is twice the triangle area: area weighting for free.
        Vec3f n = glm::cross(positions[i1] - positions[i0], positions[i2] - positions[i0]);
        acc[i0] += n;
        acc[i1] += n;
        acc[i2] += n;
    }
    for (Vec3f &n : acc) {
        Float len2 = glm::dot(n, n);
        if (len2 > 0 && std::isfinite(len2))
            n *= 1.f / std::sqrt(len2);
        else
            n = Vec3f(0, 0, 1);
    }
    return acc;
}

}  // namespace microsculpt
