// edit/light_select.h — the dominant light of a brush region, by sampling (DESIGN §5).
//
// Candidates, in index order: the scene's punctual lights (glTF lights first, then the
// --light ones), then the environment's bright regions. For the environment, M directions
// (default 256) are drawn with EnvironmentMap::sample from a fixed-seed PCG32 and
// clustered greedily by angle (default 10°: a sample joins the nearest cluster seed within
// the angle, else seeds a new cluster). A cluster becomes a distant light whose direction
// is the radiance-weighted mean Σ lum(L_s)/pdf_s · wi_s (normalised) and whose irradiance
// is the cluster's estimated power Σ L_s/pdf_s / M (an estimate of ∫ L dω over the
// cluster's directions). Clusters are ordered by decreasing power (ties keep their order
// of creation).
// A candidate's score over the region's vertices v is
//   Σ_v w_v · lum(Li_v ⊙ f_spec(wo_v, wi_v; g_v)) · max(0, n_v·wi_v) · V(x_v, wi_v)
// with Li_v and wi_v the candidate's incident irradiance and direction at x_v (point and
// spot lights: intensity / d² with the spot falloff) and f_spec the specular lobe of the
// vertex's real GltfBxDF (material factors and textures at the vertex uv, per-vertex
// anisotropy strength) evaluated in the frame whose groove is g_v. LightScore says which
// groove:
//   Current  g_v = u_v, the field as it is now: how much that light contributes to what
//            the region reflects now (DESIGN §5, the paper's dynamic selection; "auto",
//            "auto_each"), so a stroke started on a visible highlight spreads that one;
//   Aligned  g_v = u*_v = normalize(n_v × h_v): how bright that light's highlight would be
//            if the field were aligned to it ("brightest").
// The specular lobe alone is used because it is the highlight; the diffuse term does not
// depend on the field (for metals the two are equal). V is a shadow ray from the vertex
// toward the light (to the light's position for point and spot lights). The highest score
// wins; ties go to the lower index. Sums run in a fixed order, so the choice does not
// depend on threads.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "render/bsdf.h"
#include "scene/lights.h"
#include "scene/scene.h"
#include "scene/scene_queries.h"

namespace microsculpt {

struct LightSelectOptions {
    int env_samples = 256;  ///< M
    Float cluster_angle_deg = 10.f;
    uint64_t seed = 0x6d73636c;  ///< PCG32 stream of the environment samples
};

struct LightCandidate {
    enum class Kind { Punctual, Environment, Direction };
    Kind kind = Kind::Punctual;
    int index = -1;            ///< Punctual: scene light index; Environment: cluster index
    Vec3f direction{0, 1, 0};  ///< Environment / Direction: unit, toward the light
    Color3f irradiance{0.f};   ///< Environment: the cluster's power; Direction: 1
    int samples = 0;           ///< Environment: samples in the cluster
    int total_samples = 0;     ///< Environment: M
};

/// The candidates of a scene (punctual lights, then environment clusters).
std::vector<LightCandidate> light_candidates(const Scene &scene,
                                             const LightSelectOptions &opts = {});
/// A distant light toward `toward` (unit irradiance), for {"direction": [...]} strokes.
LightCandidate direction_candidate(const Vec3f &toward);

/// Direction from p toward the candidate (unit). For point and spot lights it is toward
/// the position; false when p is at the light's position.
bool candidate_direction(const Scene &scene, const LightCandidate &c, const Vec3f &p, Vec3f *wi);
/// Direction, irradiance and distance of the candidate at p (nullopt: no light arrives,
/// e.g. outside a spot's cone).
std::optional<LightSample> candidate_incident(const Scene &scene, const LightCandidate &c,
                                              const Vec3f &p);

/// The material of a mesh at a surface point with uvs (uv0, uv1) and field strength
/// multiplier `strength` (factors × textures at the uvs; anisotropy strength × the
/// multiplier), as the renderer builds it.
GltfBxDF surface_bxdf(const Scene &scene, const Mesh &mesh, const Vec2f &uv0, const Vec2f &uv1,
                      Float strength);
/// surface_bxdf at vertex v (its uvs and per-vertex strength multiplier).
GltfBxDF vertex_bxdf(const Scene &scene, const Mesh &mesh, uint32_t v);

/// One field sample (vertex or texel) of the region being scored (world space).
struct RegionVertex {
    Vec3f p{0.f};
    Vec3f n{0, 0, 1};   ///< unit shading normal, facing the eye
    Vec3f wo{0, 0, 1};  ///< unit, toward the eye
    Vec3f u{1, 0, 0};   ///< current groove (Current scores with it; Aligned keeps it
                        ///< where u* is undefined)
    Float weight = 1;
    int mesh = -1;
    uint32_t vertex = 0;       ///< the vertex, or the texel sample, of `mesh`
    Vec2f uv0{0.f}, uv1{0.f};  ///< the sample's uvs (its material is read there)
    Float strength = 1;        ///< the field's strength multiplier at the sample
};

struct LightChoice {
    int best = -1;  ///< candidate index; −1 when there was nothing to choose from
    double score = 0;
    int runner_up = -1;  ///< −1 with a single candidate
    double runner_up_score = 0;
    std::vector<double> scores;  ///< every candidate's score, in candidate order
};

/// Which groove the score evaluates the specular lobe with (see the top of this file).
enum class LightScore {
    Current,  ///< the region's groove now (RegionVertex::u): "auto", "auto_each"
    Aligned,  ///< the ideal groove u* = n × h of each candidate: "brightest"
};
const char *to_string(LightScore mode);

/// Scores every candidate over the region and picks the best (ties: lower index).
/// `ray_epsilon` offsets the shadow-ray origins along the normal (scene scale).
LightChoice choose_light(const Scene &scene, const std::vector<LightCandidate> &candidates,
                         const std::vector<RegionVertex> &region, const SceneQueries &queries,
                         Float ray_epsilon, LightScore mode);

/// "light 0 'key' (point)", "environment 2 (toward 0.31, 0.72, 0.62; 37/256 samples)", ...
std::string describe_candidate(const Scene &scene, const LightCandidate &c);

}  // namespace microsculpt
