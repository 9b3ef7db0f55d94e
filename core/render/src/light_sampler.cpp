// core/render/src/light_sampler.cpp — the power distribution over all lights (see light_sampler.h).
#include "render/light_sampler.h"

#include "render/interaction.h"

namespace microsculpt {

Float punctual_light_power(const Light &light, Float scene_radius) {
    const Float lum = std::max(luminance(light.intensity), 0.f);
    switch (light.type) {
    case LightType::Point: return 4.f * kPi * lum;
    case LightType::Spot:
        return 2.f * kPi * (1.f - 0.5f * (light.cos_inner + light.cos_outer)) * lum;
    case LightType::Directional: return kPi * scene_radius * scene_radius * lum;
    }
    return 0;
}

Float scene_radius(const std::vector<InstanceGeometry> &geometry) {
    Bounds3f b;
    for (const InstanceGeometry &g : geometry)
        for (const Vec3f &p : g.positions) b.expand(p);
    if (b.empty()) return 1.f;
    Float r = 0.5f * glm::length(b.diagonal());
    return r > 0 && std::isfinite(r) ? r : 1.f;
}

/// Narrowest light interval whose remapped u.x is used (below: u_spare, see the header).
constexpr Float kMinRemapWidth = 1.f / 256.f;

LightSampler::LightSampler(const Scene &scene, const AreaLights &area, Float scene_radius,
                           bool include_environment, bool include_area) {
    for (const Light &l : scene.lights) m_power.push_back(punctual_light_power(l, scene_radius));
    m_punctual = int(m_power.size());
    if (scene.environment && include_environment) {
        m_env_entry = int(m_power.size());
        m_power.push_back(kPi * scene_radius * scene_radius * scene.environment->power());
    }
    if (include_area && !area.empty()) {
        m_area_first = int(m_power.size());
        for (const AreaLight &l : area.lights()) m_power.push_back(l.power);
    }
    for (Float &p : m_power)
        if (!(p >= 0) || !std::isfinite(p)) p = 0;
    m_count = m_power.size();
    if (m_count) m_distribution = Distribution1D(m_power);
    if (m_env_entry >= 0) m_env_pmf = pmf_of(m_env_entry);
    for (size_t i = 0; i < m_count; ++i) {
        const Float p = pmf_of(int(i));
        if (p > 0 && p < kMinRemapWidth) m_uses_spare = true;
    }
}

std::optional<SampledLight> LightSampler::sample(Float u) const {
    Vec2f unused;
    return sample(Vec2f(u, 0.f), 0.f, &unused);
}

std::optional<SampledLight> LightSampler::sample(Vec2f u, Float u_spare, Vec2f *u_light) const {
    if (m_count == 0) return std::nullopt;
    Float pmf = 1.f, remapped = std::clamp(u.x, Float(0), kOneMinusEpsilon);
    // One light (an environment alone, say): what the search would return, without it.
    const int entry = m_count == 1 ? 0 : m_distribution.sample_discrete(u.x, &pmf, &remapped);
    return chosen(entry, pmf, remapped, u, u_spare, u_light);
}

void LightSampler::sample(const Vec2f *u, const Float *u_spare, size_t n,
                          std::optional<SampledLight> *out, Vec2f *u_light) const {
    if (m_count < 2) {
        for (size_t k = 0; k < n; ++k)
            out[k] = sample(u[k], u_spare ? u_spare[k] : 0.f, &u_light[k]);
        return;
    }
    constexpr size_t kBlock = 256;
    Float ux[kBlock], pmf[kBlock], remapped[kBlock];
    int entry[kBlock];
    for (size_t k0 = 0; k0 < n; k0 += kBlock) {
        const size_t m = std::min(n - k0, kBlock);
        for (size_t j = 0; j < m; ++j) ux[j] = u[k0 + j].x;
        m_distribution.sample_discrete(ux, m, entry, pmf, remapped);
        for (size_t j = 0; j < m; ++j) {
            const size_t k = k0 + j;
            out[k] = chosen(entry[j], pmf[j], remapped[j], u[k], u_spare ? u_spare[k] : 0.f,
                            &u_light[k]);
        }
    }
}

std::optional<SampledLight> LightSampler::chosen(int entry, Float pmf, Float remapped, Vec2f u,
                                                 Float u_spare, Vec2f *u_light) const {
    if (!(pmf > 0)) return std::nullopt;
    *u_light = Vec2f(pmf >= kMinRemapWidth ? remapped : u_spare, u.y);
    SampledLight s;
    s.pmf = pmf;
    if (entry < m_punctual) {
        s.kind = LightKind::Punctual;
        s.index = entry;
    } else if (entry == m_env_entry) {
        s.kind = LightKind::Environment;
        s.index = 0;
    } else {
        s.kind = LightKind::Area;
        s.index = entry - m_area_first;
    }
    return s;
}

}  // namespace microsculpt
