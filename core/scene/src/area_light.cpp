// core/scene/src/area_light.cpp — the emissive-triangle light list, textured radiance at a point,
// and point sampling by solid angle or by area (see area_light.h).
#include "scene/area_light.h"

#include "util/sampling.h"

namespace microsculpt {

namespace {

/// emissiveFactor × strength × emissive texture at barycentrics (b1, b2) of `prim`, the
/// same product compute_interaction() forms for a hit.
Color3f emission_at(const Scene &scene, const Mesh &mesh, const Material &mat, int prim, Float b1,
                    Float b2) {
    Color3f le = mat.emissive_factor * mat.emissive_strength;
    if (!mat.emissive_texture.valid() || is_black(le)) return le;
    const uint32_t i0 = mesh.indices[3 * size_t(prim)], i1 = mesh.indices[3 * size_t(prim) + 1],
                   i2 = mesh.indices[3 * size_t(prim) + 2];
    const Float b0 = 1.f - b1 - b2;
    auto interpolate = [&](const std::vector<Vec2f> &uv) {
        return uv.empty() ? Vec2f(0.f) : b0 * uv[i0] + b1 * uv[i1] + b2 * uv[i2];
    };
    const TextureRef &ref = mat.emissive_texture;
    const Vec2f uv = interpolate(ref.texcoord == 1 ? mesh.uv1 : mesh.uv0);
    return le * Color3f(scene.textures[size_t(ref.index)].sample(ref.transform(uv)));
}

/// Barycentrics (b1, b2) of a point p in the plane of triangle p0 p1 p2.
Vec2f barycentrics_of(const AreaLight &l, const Vec3f &p) {
    const Vec3f e1 = l.p1 - l.p0, e2 = l.p2 - l.p0, d = p - l.p0;
    const Float d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
    const Float d1 = glm::dot(d, e1), d2 = glm::dot(d, e2);
    const Float den = d11 * d22 - d12 * d12;
    if (!(den > 0)) return Vec2f(1.f / 3.f);
    Float b1 = std::clamp((d22 * d1 - d12 * d2) / den, 0.f, 1.f);
    Float b2 = std::clamp((d11 * d2 - d12 * d1) / den, 0.f, 1.f - b1);
    return Vec2f(b1, b2);
}

/// Signed distance-like side test: > 0 when ref is in front of the light.
Float side_of(const AreaLight &l, const Vec3f &ref) { return glm::dot(ref - l.p0, l.n); }

bool uses_solid_angle(Float omega) {
    return omega >= kMinSphericalSolidAngle && omega <= kMaxSphericalSolidAngle;
}

}  // namespace

AreaLights::AreaLights(const Scene &scene, const std::vector<InstanceGeometry> &geometry)
    : m_scene(&scene), m_index(geometry.size()) {
    for (size_t gi = 0; gi < geometry.size(); ++gi) {
        const InstanceGeometry &g = geometry[gi];
        const Mesh &mesh = scene.meshes[size_t(g.mesh)];
        const Material &mat = scene.material_of(mesh);
        if (is_black(mat.emissive_factor * mat.emissive_strength)) continue;
        const Mat3f lin(scene.instances[size_t(g.instance)].to_world);
        const Float mirror = glm::determinant(lin) < 0 ? -1.f : 1.f;
        const size_t tris = mesh.triangle_count();
        std::vector<int> &index = m_index[gi];
        index.assign(tris, -1);
        for (size_t t = 0; t < tris; ++t) {
            AreaLight l;
            l.p0 = g.positions[mesh.indices[3 * t]];
            l.p1 = g.positions[mesh.indices[3 * t + 1]];
            l.p2 = g.positions[mesh.indices[3 * t + 2]];
            const Vec3f c = glm::cross(l.p1 - l.p0, l.p2 - l.p0) * mirror;
            const Float len = glm::length(c);
            if (!(len > 0) || !std::isfinite(len)) continue;  // degenerate: never hit
            l.n = c / len;
            l.area = 0.5f * len;
            l.instance = g.instance;
            l.mesh = g.mesh;
            l.primitive = int(t);
            l.two_sided = mat.double_sided;
            l.textured = mat.emissive_texture.valid();
            Color3f mean(0.f);
            if (l.textured) {
                // 4 × 4 stratified points of the triangle (the low-distortion square map).
                for (int a = 0; a < 4; ++a)
                    for (int b = 0; b < 4; ++b) {
                        Vec2f bary = sample_uniform_triangle(
                            Vec2f((Float(a) + 0.5f) / 4.f, (Float(b) + 0.5f) / 4.f));
                        mean +=
                            emission_at(scene, mesh, mat, int(t), bary.y, 1.f - bary.x - bary.y);
                    }
                mean /= 16.f;
            } else {
                mean = emission_at(scene, mesh, mat, int(t), 0.f, 0.f);
            }
            l.radiance = mean;
            l.power = kPi * l.area * std::max(luminance(mean), 0.f) * (l.two_sided ? 2.f : 1.f);
            if (!std::isfinite(l.power)) l.power = 0;
            index[t] = int(m_lights.size());
            m_lights.push_back(l);
        }
    }
}

Color3f AreaLights::radiance(size_t i, Float b1, Float b2) const {
    const AreaLight &l = m_lights[i];
    if (!l.textured) return l.radiance;
    const Mesh &mesh = m_scene->meshes[size_t(l.mesh)];
    return emission_at(*m_scene, mesh, m_scene->material_of(mesh), l.primitive, b1, b2);
}

std::optional<AreaLightSample> AreaLights::sample(size_t i, const Vec3f &ref, Vec2f u) const {
    const AreaSampleQuery q{uint32_t(i), ref, u};
    std::optional<AreaLightSample> s;
    sample(&q, 1, &s);
    return s;
}

void AreaLights::sample(const AreaSampleQuery *q, size_t n,
                        std::optional<AreaLightSample> *out) const {
    // The spherical triangles of a block of requests in lanes (the directions toward the
    // vertices and the solid angle, prepared once for both the choice of strategy and the
    // sample), then each request's strategy and point.
    constexpr size_t kBlock = 64;
    SphericalTriangleQuery st_q[kBlock];
    SphericalTriangleSample st[kBlock];
    for (size_t first = 0; first < n; first += kBlock) {
        const size_t m = std::min(kBlock, n - first);
        for (size_t k = 0; k < m; ++k) {
            const AreaLight &l = m_lights[q[first + k].light];
            st_q[k] = SphericalTriangleQuery{q[first + k].ref, l.p0, l.p1, l.p2, q[first + k].u};
        }
        sample_spherical_triangles(st_q, m, st);
        for (size_t k = 0; k < m; ++k)
            out[first + k] =
                finish_sample(q[first + k].light, q[first + k].ref, q[first + k].u, st[k]);
    }
}

std::optional<AreaLightSample> AreaLights::finish_sample(size_t i, const Vec3f &ref, Vec2f u,
                                                         const SphericalTriangleSample &st) const {
    const AreaLight &l = m_lights[i];
    const Float side = side_of(l, ref);
    if (side == 0 || (!l.two_sided && side < 0)) return std::nullopt;
    const Float omega = st.solid_angle;
    AreaLightSample s;
    if (uses_solid_angle(omega)) {
        if (!st.has_direction) return std::nullopt;
        const Vec3f w = st.direction;
        const Float cos_l = glm::dot(w, l.n);
        if (cos_l == 0) return std::nullopt;
        const Float t = glm::dot(l.p0 - ref, l.n) / cos_l;
        if (!(t > 0) || !std::isfinite(t)) return std::nullopt;
        s.wi = w;
        s.dist = t;
        s.p = ref + t * s.wi;
        s.pdf = 1.f / omega;
    } else {
        const Vec2f b = sample_uniform_triangle(u);
        s.p = b.x * l.p0 + b.y * l.p1 + (1.f - b.x - b.y) * l.p2;
        const Vec3f d = s.p - ref;
        const Float dist2 = glm::dot(d, d);
        if (!(dist2 > 0)) return std::nullopt;
        s.dist = std::sqrt(dist2);
        s.wi = d / s.dist;
        const Float cos_l = std::abs(glm::dot(s.wi, l.n));
        if (cos_l == 0) return std::nullopt;
        s.pdf = dist2 / (cos_l * l.area);
    }
    if (!(s.pdf > 0) || !std::isfinite(s.pdf)) return std::nullopt;
    const Vec2f bary = l.textured ? barycentrics_of(l, s.p) : Vec2f(0.f);
    s.Le = radiance(i, bary.x, bary.y);
    return s;
}

Float AreaLights::pdf(size_t i, const Vec3f &ref, const Vec3f &p) const {
    const AreaLight &l = m_lights[i];
    const Float side = side_of(l, ref);
    if (side == 0 || (!l.two_sided && side < 0)) return 0;
    const Float omega = spherical_triangle_solid_angle(ref, l.p0, l.p1, l.p2);
    if (uses_solid_angle(omega)) return 1.f / omega;
    const Vec3f d = p - ref;
    const Float dist2 = glm::dot(d, d);
    if (!(dist2 > 0)) return 0;
    const Float cos_l = std::abs(glm::dot(d, l.n)) / std::sqrt(dist2);
    if (cos_l == 0) return 0;
    const Float pdf = dist2 / (cos_l * l.area);
    return std::isfinite(pdf) ? pdf : 0.f;
}

}  // namespace microsculpt
