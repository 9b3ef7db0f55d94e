// core/field/src/tangent.cpp — per-vertex tangent frames from UV gradients (tangent.h): the one
// frame construction shared by the loader, the renderer's normal/anisotropy maps and the
// baker. Each triangle contributes the directions of ∂p/∂u and ∂p/∂v weighted by its area
// (only the sign of the UV determinant is used, so tiny UV charts are not over-weighted),
// then the vertex tangent is made orthogonal to the normal by Gram–Schmidt.
#include "field/tangent.h"

#include "util/error.h"

namespace microsculpt {

namespace {

using Vec3d = glm::dvec3;

/// Normalised v, or zero when v is zero or not finite.
Vec3f normalize_or_zero(const Vec3d &v) {
    double len2 = glm::dot(v, v);
    if (!(len2 > 0) || !std::isfinite(len2)) return Vec3f(0.f);
    return Vec3f(v / std::sqrt(len2));
}

/// Area-weighted sums of the unit ∂p/∂u and ∂p/∂v directions around each vertex.
void accumulate_uv_gradients(const std::vector<Vec3f> &positions, const std::vector<Vec2f> &uvs,
                             const std::vector<uint32_t> &indices, std::vector<Vec3f> *dpdu,
                             std::vector<Vec3f> *dpdv) {
    MICROSCULPT_CHECK(uvs.size() == positions.size());
    MICROSCULPT_CHECK(indices.size() % 3 == 0);
    dpdu->assign(positions.size(), Vec3f(0.f));
    dpdv->assign(positions.size(), Vec3f(0.f));
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        uint32_t i[3] = {indices[t], indices[t + 1], indices[t + 2]};
        MICROSCULPT_CHECK(i[0] < positions.size() && i[1] < positions.size() &&
                          i[2] < positions.size());
        Vec3d e1 = Vec3d(positions[i[1]]) - Vec3d(positions[i[0]]);
        Vec3d e2 = Vec3d(positions[i[2]]) - Vec3d(positions[i[0]]);
        glm::dvec2 d1 = glm::dvec2(uvs[i[1]]) - glm::dvec2(uvs[i[0]]);
        glm::dvec2 d2 = glm::dvec2(uvs[i[2]]) - glm::dvec2(uvs[i[0]]);
        double det = d1.x * d2.y - d2.x * d1.y;
        // Degenerate (or nearly collinear) UV triangle: its gradient is meaningless.
        double scale = glm::length(d1) * glm::length(d2);
        if (!(std::abs(det) > 1e-6 * scale) || !std::isfinite(det)) continue;
        double s = det > 0 ? 1.0 : -1.0;
        // ∂p/∂u = (d2.y e1 − d1.y e2)/det, ∂p/∂v = (d1.x e2 − d2.x e1)/det; only the
        // direction is kept.
        Vec3f tu = normalize_or_zero(s * (d2.y * e1 - d1.y * e2));
        Vec3f tv = normalize_or_zero(s * (d1.x * e2 - d2.x * e1));
        Float area = Float(0.5 * glm::length(glm::cross(e1, e2)));
        if (!(area > 0) || !std::isfinite(area)) continue;
        for (uint32_t k : i) {
            (*dpdu)[k] += area * tu;
            (*dpdv)[k] += area * tv;
        }
    }
}

}  // namespace

Vec3f arbitrary_tangent(const Vec3f &n) {
    Vec3f b1, b2;
    coordinate_system(n, &b1, &b2);
    return b1;
}

std::vector<Vec4f> generate_tangents(const std::vector<Vec3f> &positions,
                                     const std::vector<Vec3f> &normals,
                                     const std::vector<Vec2f> &uvs,
                                     const std::vector<uint32_t> &indices) {
    MICROSCULPT_CHECK(normals.size() == positions.size());
    std::vector<Vec3f> dpdu, dpdv;
    accumulate_uv_gradients(positions, uvs, indices, &dpdu, &dpdv);
    std::vector<Vec4f> out(positions.size());
    for (size_t v = 0; v < positions.size(); ++v) {
        const Vec3f &n = normals[v];
        Vec3f t;
        // Gram–Schmidt against N; a vertex without a usable gradient gets a stable
        // arbitrary tangent with w = +1.
        Vec3f tu = dpdu[v] - glm::dot(dpdu[v], n) * n;
        Float len2 = glm::dot(tu, tu);
        if (len2 > 1e-20f && std::isfinite(len2)) {
            t = tu * (1.f / std::sqrt(len2));
            Float w = glm::dot(glm::cross(n, t), dpdv[v]) > 0 ? -1.f : 1.f;
            out[v] = Vec4f(t, w);
        } else {
            out[v] = Vec4f(arbitrary_tangent(n), 1.f);
        }
    }
    return out;
}

std::vector<Vec3f> uv_tangent_directions(const std::vector<Vec3f> &positions,
                                         const std::vector<Vec3f> &normals,
                                         const std::vector<Vec2f> &uvs,
                                         const std::vector<uint32_t> &indices) {
    std::vector<Vec4f> t = generate_tangents(positions, normals, uvs, indices);
    std::vector<Vec3f> out(t.size());
    for (size_t i = 0; i < t.size(); ++i) out[i] = Vec3f(t[i]);
    return out;
}

}  // namespace microsculpt
