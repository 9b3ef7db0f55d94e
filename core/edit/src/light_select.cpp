// core/edit/src/light_select.cpp — dominant-light selection: the candidate list (punctual lights
// plus fixed-seed environment samples clustered by angle into distant lights), the
// per-vertex material of a region, and the score Σ w·lum(L·f_spec)·cos·V of each candidate
// with the field as it is now (Current) or hypothetically aligned to it (Aligned), shadow
// rays batched through SceneQueries.
#include "edit/light_select.h"

#include <cstdio>

#include <tbb/parallel_for.h>

#include "field/line_field.h"
#include "util/rng.h"

namespace microsculpt {

std::vector<LightCandidate> light_candidates(const Scene &scene, const LightSelectOptions &opts) {
    std::vector<LightCandidate> out;
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        LightCandidate c;
        c.kind = LightCandidate::Kind::Punctual;
        c.index = int(i);
        out.push_back(c);
    }
    if (!scene.environment || opts.env_samples <= 0) return out;

    // Draw M samples with a fixed seed and cluster them greedily by angle.
    struct Cluster {
        Vec3f seed;
        glm::dvec3 mean{0.0};
        glm::dvec3 power{0.0};
        int samples = 0;
        int order = 0;
    };
    std::vector<Cluster> clusters;
    const Float cos_max = std::cos(radians(opts.cluster_angle_deg));
    const int m = opts.env_samples;
    PCG32 rng(opts.seed);
    for (int s = 0; s < m; ++s) {
        Vec2f u = rng.next_2d();
        std::optional<EnvironmentSample> es = scene.environment->sample(u);
        if (!es || !(es->pdf > 0) || is_black(es->L)) continue;
        int best = -1;
        Float best_cos = cos_max;
        for (size_t k = 0; k < clusters.size(); ++k) {
            Float c = glm::dot(clusters[k].seed, es->wi);
            if (c >= best_cos && (best < 0 || c > best_cos)) {
                best = int(k);
                best_cos = c;
            }
        }
        if (best < 0) {
            Cluster c;
            c.seed = es->wi;
            c.order = int(clusters.size());
            clusters.push_back(c);
            best = int(clusters.size()) - 1;
        }
        Cluster &c = clusters[size_t(best)];
        double w = double(luminance(es->L)) / double(es->pdf);
        c.mean += w * glm::dvec3(es->wi);
        c.power += glm::dvec3(es->L) / double(es->pdf);
        c.samples += 1;
    }
    for (Cluster &c : clusters) c.power /= double(m);
    std::stable_sort(clusters.begin(), clusters.end(), [](const Cluster &a, const Cluster &b) {
        return luminance(Color3f(a.power)) > luminance(Color3f(b.power));
    });
    int index = 0;
    for (const Cluster &c : clusters) {
        double len = glm::length(c.mean);
        if (!(len > 0) || !(luminance(Color3f(c.power)) > 0)) continue;
        LightCandidate lc;
        lc.kind = LightCandidate::Kind::Environment;
        lc.index = index++;
        lc.direction = Vec3f(c.mean / len);
        lc.irradiance = Color3f(c.power);
        lc.samples = c.samples;
        lc.total_samples = m;
        out.push_back(lc);
    }
    return out;
}

LightCandidate direction_candidate(const Vec3f &toward) {
    LightCandidate c;
    c.kind = LightCandidate::Kind::Direction;
    c.direction = glm::normalize(toward);
    c.irradiance = Color3f(1.f);
    return c;
}

bool candidate_direction(const Scene &scene, const LightCandidate &c, const Vec3f &p, Vec3f *wi) {
    if (c.kind != LightCandidate::Kind::Punctual) {
        *wi = c.direction;
        return true;
    }
    const Light &l = scene.lights[size_t(c.index)];
    if (l.type == LightType::Directional) {
        *wi = l.direction;
        return true;
    }
    Vec3f d = l.position - p;
    Float len2 = glm::dot(d, d);
    if (!(len2 > 0)) return false;
    *wi = d * (1.f / std::sqrt(len2));
    return true;
}

std::optional<LightSample> candidate_incident(const Scene &scene, const LightCandidate &c,
                                              const Vec3f &p) {
    if (c.kind == LightCandidate::Kind::Punctual)
        return sample_light(scene.lights[size_t(c.index)], p);
    return LightSample{c.direction, c.irradiance, kInfinity};
}

GltfBxDF surface_bxdf(const Scene &scene, const Mesh &mesh, const Vec2f &uv0, const Vec2f &uv1,
                      Float strength_multiplier) {
    const Material &mat = scene.material_of(mesh);
    auto lookup = [&](const TextureRef &ref) {
        const Texture &tex = scene.textures[size_t(ref.index)];
        return tex.sample(ref.transform(ref.texcoord == 1 ? uv1 : uv0));
    };
    Vec4f bc = mat.base_color_factor;
    if (mat.base_color_texture.valid()) bc *= lookup(mat.base_color_texture);
    Float metallic = mat.metallic_factor, roughness = mat.roughness_factor;
    if (mat.metallic_roughness_texture.valid()) {
        Vec4f mr = lookup(mat.metallic_roughness_texture);
        roughness *= mr.y;
        metallic *= mr.z;
    }
    Float strength = mat.anisotropy_strength * strength_multiplier;
    return GltfBxDF(Color3f(bc), std::clamp(metallic, 0.f, 1.f), std::clamp(roughness, 0.f, 1.f),
                    std::clamp(strength, 0.f, 1.f), mat.specular_factor);
}

GltfBxDF vertex_bxdf(const Scene &scene, const Mesh &mesh, uint32_t v) {
    return surface_bxdf(scene, mesh, mesh.uv0.empty() ? Vec2f(0.f) : mesh.uv0[v],
                        mesh.uv1.empty() ? Vec2f(0.f) : mesh.uv1[v],
                        mesh.strength.empty() ? 1.f : mesh.strength[v]);
}

const char *to_string(LightScore mode) {
    return mode == LightScore::Current ? "current" : "aligned";
}

LightChoice choose_light(const Scene &scene, const std::vector<LightCandidate> &candidates,
                         const std::vector<RegionVertex> &region, const SceneQueries &queries,
                         Float ray_epsilon, LightScore mode) {
    LightChoice choice;
    const size_t k_count = candidates.size(), n = region.size();
    choice.scores.assign(k_count, 0.0);
    if (k_count == 0) return choice;

    // The region's materials, once.
    std::vector<GltfBxDF> bxdfs;
    bxdfs.reserve(n);
    for (const RegionVertex &rv : region)
        bxdfs.push_back(
            surface_bxdf(scene, scene.meshes[size_t(rv.mesh)], rv.uv0, rv.uv1, rv.strength));

    // Unshadowed contributions and their shadow rays, one slot per (candidate, vertex).
    const size_t total = k_count * n;
    std::vector<double> contrib(total, 0.0);
    std::vector<ShadowRay> rays(total);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, total, 256), [&](const tbb::blocked_range<size_t> &range) {
            for (size_t i = range.begin(); i != range.end(); ++i) {
                const LightCandidate &c = candidates[i / n];
                const RegionVertex &rv = region[i % n];
                std::optional<LightSample> ls = candidate_incident(scene, c, rv.p);
                if (!ls) continue;
                Float cos_i = glm::dot(rv.n, ls->wi), cos_o = glm::dot(rv.n, rv.wo);
                if (!(cos_i > 0) || !(cos_o > 0) || !(rv.weight > 0)) continue;
                Vec3f groove = rv.u;
                if (mode == LightScore::Aligned) {
                    Vec3f h = ls->wi + rv.wo;
                    if (!(glm::dot(h, h) > 0)) continue;
                    groove = ideal_direction(rv.n, glm::normalize(h), rv.u);
                }
                Frame frame = Frame::from_xz(groove, rv.n);
                Color3f f =
                    bxdfs[i % n].eval_specular(frame.to_local(rv.wo), frame.to_local(ls->wi));
                double value = double(rv.weight) * double(luminance(ls->Li * f)) * double(cos_i);
                if (!(value > 0) || !std::isfinite(value)) continue;
                contrib[i] = value;
                ShadowRay &r = rays[i];
                r.o = rv.p + ray_epsilon * rv.n;
                r.d = ls->wi;
                r.tmin = 0;
                r.tmax = std::isfinite(ls->dist)
                             ? std::max(0.f, ls->dist * (1.f - 1e-4f) - ray_epsilon)
                             : kInfinity;
            }
        });

    // Visibility of the contributing slots, in one batch (compacted in index order).
    std::vector<size_t> slots;
    for (size_t i = 0; i < total; ++i)
        if (contrib[i] > 0) slots.push_back(i);
    std::vector<ShadowRay> batch(slots.size());
    for (size_t j = 0; j < slots.size(); ++j) batch[j] = rays[slots[j]];
    std::vector<uint8_t> blocked(slots.size(), 0);
    if (!batch.empty()) queries.occluded(batch.data(), batch.size(), blocked.data());
    for (size_t j = 0; j < slots.size(); ++j)
        if (blocked[j]) contrib[slots[j]] = 0;

    // Sums in vertex order; highest score wins, ties to the lower index.
    for (size_t k = 0; k < k_count; ++k) {
        double s = 0;
        for (size_t v = 0; v < n; ++v) s += contrib[k * n + v];
        choice.scores[k] = s;
    }
    for (size_t k = 0; k < k_count; ++k)
        if (choice.best < 0 || choice.scores[k] > choice.score) {
            choice.best = int(k);
            choice.score = choice.scores[k];
        }
    for (size_t k = 0; k < k_count; ++k)
        if (int(k) != choice.best &&
            (choice.runner_up < 0 || choice.scores[k] > choice.runner_up_score)) {
            choice.runner_up = int(k);
            choice.runner_up_score = choice.scores[k];
        }
    return choice;
}

std::string describe_candidate(const Scene &scene, const LightCandidate &c) {
    char buf[256];
    switch (c.kind) {
    case LightCandidate::Kind::Punctual: {
        const Light &l = scene.lights[size_t(c.index)];
        const char *type = l.type == LightType::Point  ? "point"
                           : l.type == LightType::Spot ? "spot"
                                                       : "directional";
        std::snprintf(buf, sizeof buf, "light %d%s%s%s (%s)", c.index, l.name.empty() ? "" : " '",
                      l.name.c_str(), l.name.empty() ? "" : "'", type);
        return buf;
    }
    case LightCandidate::Kind::Environment:
        std::snprintf(buf, sizeof buf, "environment %d (toward %.3f, %.3f, %.3f; %d of %d samples)",
                      c.index, double(c.direction.x), double(c.direction.y), double(c.direction.z),
                      c.samples, c.total_samples);
        return buf;
    case LightCandidate::Kind::Direction:
        std::snprintf(buf, sizeof buf, "direction (%.3f, %.3f, %.3f)", double(c.direction.x),
                      double(c.direction.y), double(c.direction.z));
        return buf;
    }
    return "unknown";
}

}  // namespace microsculpt
