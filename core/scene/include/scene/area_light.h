// scene/area_light.h — emissive triangles as lights (DESIGN §7).
//
// Every triangle whose material has a non-zero emissiveFactor × emissive_strength is an
// area light, in world space (built from the render's InstanceGeometry). Its radiance at a
// point is emissiveFactor × emissive texture × emissive_strength, evaluated at the point's
// uv exactly as compute_interaction() does for a hit (material.h).
// Sidedness (glTF 2.0): a single-sided material is back-face culled by glTF viewers, so a
// triangle emits only from its front face — the side from which its vertices run
// counter-clockwise (clockwise when the instance's transform mirrors, determinant < 0).
// A doubleSided material emits from both faces.
// Sampling a point seen from `ref`: uniform in the solid angle the triangle subtends
// (util/sampling_spherical.h) when that solid angle is between kMinSphericalSolidAngle and
// kMaxSphericalSolidAngle, else uniform in area with the pdf converted to solid angle,
// d² / (|cosθ_light| · area). pdf() makes the same choice for the same (ref, triangle), so
// MIS sees the density the sampler really used.
// Power (for light selection): π · area · luminance(mean radiance) per emitting side, the
// mean radiance of a textured triangle estimated from 16 stratified texture lookups (an
// estimate only steers selection; estimates are unbiased whatever it is).
#pragma once

#include <optional>
#include <vector>

#include "scene/scene.h"
#include "scene/world_geometry.h"
#include "util/sampling_spherical.h"

namespace microsculpt {

constexpr Float kMinSphericalSolidAngle = 3e-4f;
constexpr Float kMaxSphericalSolidAngle = 6.22f;

struct AreaLight {
    Vec3f p0{0.f}, p1{0.f}, p2{0.f};  ///< world space
    Vec3f n{0, 1, 0};                 ///< unit front-face normal
    Float area = 0;
    int instance = -1, mesh = -1, primitive = -1;
    bool two_sided = false;
    bool textured = false;  ///< radiance varies over the triangle
    Color3f radiance{0.f};  ///< emissiveFactor × strength (× texture when textured)
    Float power = 0;        ///< π · area · luminance of the mean radiance, per side
};

/// One request of AreaLights' batch sample: a point of light `light` seen from ref.
struct AreaSampleQuery {
    uint32_t light = 0;
    Vec3f ref{0.f};
    Vec2f u{0.f};
};

struct AreaLightSample {
    Vec3f wi;        ///< unit, from ref toward the point
    Vec3f p;         ///< the point on the light
    Float dist = 0;  ///< |p − ref|
    Color3f Le;      ///< radiance leaving p toward ref
    Float pdf = 0;   ///< solid-angle density at ref, given this light
};

class AreaLights {
  public:
    AreaLights() = default;
    /// Collects the emissive triangles; `geometry` is build_world_geometry(scene).
    /// Keeps a pointer to `scene` for textured emission.
    AreaLights(const Scene &scene, const std::vector<InstanceGeometry> &geometry);

    size_t size() const { return m_lights.size(); }
    bool empty() const { return m_lights.empty(); }
    const AreaLight &operator[](size_t i) const { return m_lights[i]; }
    const std::vector<AreaLight> &lights() const { return m_lights; }

    /// Index of the light of (instance, primitive), or −1 when that triangle does not emit.
    int light_index(int instance, int primitive) const {
        if (instance < 0 || size_t(instance) >= m_index.size()) return -1;
        const std::vector<int> &v = m_index[size_t(instance)];
        return v.empty() ? -1 : v[size_t(primitive)];
    }
    /// Whether light i emits toward direction w (unit, leaving the light).
    bool emits_toward(size_t i, const Vec3f &w) const {
        const AreaLight &l = m_lights[i];
        Float c = glm::dot(l.n, w);
        return l.two_sided ? c != 0 : c > 0;
    }
    /// Radiance of light i at barycentrics (b1, b2): p = (1 − b1 − b2) p0 + b1 p1 + b2 p2.
    Color3f radiance(size_t i, Float b1, Float b2) const;

    /// Samples a point of light i as seen from ref. nullopt when ref is not lit by it.
    std::optional<AreaLightSample> sample(size_t i, const Vec3f &ref, Vec2f u) const;
    /// The n requests at once, out[k] = sample(q[k].light, q[k].ref, q[k].u) bit for bit:
    /// the spherical-triangle arithmetic runs in SIMD lanes (sample_spherical_triangles).
    void sample(const AreaSampleQuery *q, size_t n, std::optional<AreaLightSample> *out) const;
    /// Solid-angle density of sample(i, ref, ·) at the light's point p (0 when ref is on
    /// the non-emitting side).
    Float pdf(size_t i, const Vec3f &ref, const Vec3f &p) const;

  private:
    /// sample(i, ref, u) given the spherical triangle's solid angle and direction.
    std::optional<AreaLightSample> finish_sample(size_t i, const Vec3f &ref, Vec2f u,
                                                 const SphericalTriangleSample &st) const;

    const Scene *m_scene = nullptr;
    std::vector<AreaLight> m_lights;
    std::vector<std::vector<int>> m_index;  ///< per instance: light of each triangle
};

}  // namespace microsculpt
