// render/light_sampler.h — which light next-event estimation samples: one distribution by
// power over every light of the scene (DESIGN §7).
//
// Entries, in this order: the punctual lights (scene.lights), the environment (when there
// is one and `include_environment`), the emissive triangles (AreaLights, when
// `include_area`). Each is picked with probability power / Σ power (a piecewise-constant
// CDF with a guide table, O(1) on average), power being luminance flux:
//   point        4π · lum(I)
//   spot         2π · (1 − (cos_inner + cos_outer) / 2) · lum(I)   (pbrt-v4's estimate)
//   directional  π r² · lum(E)          r: radius of the scene's bounding sphere
//   environment  π r² · ∫ lum(L) dω      (EnvironmentMap::power)
//   triangle     AreaLight::power
// A light of power 0 is never picked (its pmf is 0); when every power is 0 the choice is
// uniform. The pmfs it reports are exactly the probabilities sample() uses, for MIS.
#pragma once

#include <optional>
#include <vector>

#include "scene/area_light.h"
#include "scene/scene.h"
#include "util/sampling.h"

namespace microsculpt {

enum class LightKind { Punctual, Environment, Area };

struct SampledLight {
    LightKind kind = LightKind::Punctual;
    int index = 0;  ///< scene light index, 0 for the environment, or AreaLights index
    Float pmf = 0;
};

class LightSampler {
  public:
    LightSampler() = default;
    /// `area` must outlive the sampler. `scene_radius` scales the distant lights' power.
    LightSampler(const Scene &scene, const AreaLights &area, Float scene_radius,
                 bool include_environment = true, bool include_area = true);

    bool empty() const { return m_count == 0; }
    size_t size() const { return m_count; }
    /// Picks a light with the 1D sample u.
    std::optional<SampledLight> sample(Float u) const;
    /// Picks a light with u.x and returns in *u_light the 2D sample for the light's own
    /// sampling: u.x remapped into [0,1) within the chosen light's interval, so that the
    /// stratification of u carries over to the light (two triangles of a quad share one
    /// stratified pattern), and u.y. When the chosen interval is narrower than 2⁻⁸ the
    /// remapped value would keep too few bits of a float, and the independent `u_spare`
    /// replaces it (it does not depend on the choice, so the point is still uniform).
    std::optional<SampledLight> sample(Vec2f u, Float u_spare, Vec2f *u_light) const;
    /// out[k] = sample(u[k], u_spare[k], &u_light[k]) for k < n, the same values, the
    /// choices' searches in one batch (Distribution1D's, in lanes). u_spare may be null
    /// where uses_spare() is false (it is then never read).
    void sample(const Vec2f *u, const Float *u_spare, size_t n, std::optional<SampledLight> *out,
                Vec2f *u_light) const;
    /// Whether sample(u, u_spare, ...) can read u_spare at all (some light's interval is
    /// narrower than 2⁻⁸); when not, callers need not draw it.
    bool uses_spare() const { return m_uses_spare; }

    Float pmf_punctual(int i) const { return pmf_of(i); }
    Float pmf_environment() const { return m_env_pmf; }
    Float pmf_area(int i) const { return m_area_first < 0 ? 0.f : pmf_of(m_area_first + i); }
    /// Power (luminance flux) of each entry, in entry order.
    const std::vector<Float> &powers() const { return m_power; }

  private:
    bool m_uses_spare = false;
    Float pmf_of(int entry) const { return m_count ? m_distribution.pmf(entry) : 0.f; }
    /// sample(u, u_spare, u_light) after the search found `entry` with `pmf` and `remapped`.
    std::optional<SampledLight> chosen(int entry, Float pmf, Float remapped, Vec2f u, Float u_spare,
                                       Vec2f *u_light) const;

    Distribution1D m_distribution;
    std::vector<Float> m_power;
    size_t m_count = 0;
    int m_punctual = 0, m_env_entry = -1, m_area_first = -1;
    Float m_env_pmf = 0;  ///< cached: read for every escaped ray
};

/// Luminance flux of a punctual light (see above).
Float punctual_light_power(const Light &light, Float scene_radius);

struct InstanceGeometry;
/// r above: radius of the bounding sphere of the world geometry (1 for an empty scene).
Float scene_radius(const std::vector<InstanceGeometry> &geometry);

}  // namespace microsculpt
