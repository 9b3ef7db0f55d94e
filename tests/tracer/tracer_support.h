// tests/tracer/tracer_support.h — set-up shared by the tracer suites. Only
// microsculpt_tracer_tests includes it (it needs Embree), so it lives beside them and not
// in tests/stats/test_support.h, which core's tests include too. It builds the brushed
// metal of the sculpting tests, the oblique camera of the plane suites, stroke files with
// one view, and replays them with Embree visibility; it holds the plane suites' own
// oracle of an align stroke (film position and ideal groove of a point, the groove of a
// texel, in double precision and none of the brush's code); it renders the specular-only AOV,
// measures the distance from a pixel to a stroke, and gives the mean and error over seeds
// of each estimator for the tests where MIS, light and BSDF sampling must agree.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "edit/brush.h"
#include "tracer/prepared_scene.h"
#include "tracer/render.h"

namespace microsculpt::test {

/// An anisotropic metal (metallic 1, opaque `base` colour) with the given roughness and
/// anisotropy strength: the brushed surface the sculpting tests edit.
inline Material brushed_metal(Float roughness = 0.3f, Float strength = 0.9f,
                              Color3f base = Color3f(0.9f)) {
    Material m;
    m.base_color_factor = Vec4f(base, 1.f);
    m.metallic_factor = 1.f;
    m.roughness_factor = roughness;
    m.has_anisotropy = true;
    m.anisotropy_strength = strength;
    return m;
}

/// The camera of the plane suites (test_texture_field, test_udim_field): from
/// (0, 2.2, 2.2) at the origin, 40° vertical field of view, so the 2-unit plane y = 0
/// (scene/procedural.h make_plane) is seen obliquely from +Z.
inline Camera plane_camera() {
    return Camera::look_at(Vec3f(0, 2.2f, 2.2f), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
}

/// The plane suites' oracle of align strokes on the plane y = 0 (normal +Y) seen by
/// plane_camera() at width × height under a point light, in double precision and written
/// without the brush's code: a point's film position (pinhole: eye (0, 2.2, 2.2) looking
/// at the origin, up +Y, 40° vertical field of view, pixel (0, 0) top-left), its ideal
/// groove u* = n × h (h the half vector of light and eye), and the groove a texture-field
/// texel holds (its doubled angle (x, y) is the stretch s = cos θ·T + sin θ·B with
/// θ = atan2(y, x)/2 in the plane's tangent frame T = ∂p/∂u = +X, B = n × T = −Z, glTF's
/// frame with v down the image; the groove is s × n).
struct PlaneAlignOracle {
    using V3 = glm::dvec3;
    V3 light;
    int width, height;
    V3 eye{0, 2.2, 2.2}, n{0, 1, 0};

    glm::dvec2 film(const V3 &p) const {
        const V3 forward = glm::normalize(-eye), right = glm::normalize(glm::cross(forward, n)),
                 up = glm::cross(right, forward);
        const double tan_half = std::tan(20.0 * 3.14159265358979323846 / 180.0);
        const V3 d = p - eye;
        const double z = glm::dot(d, forward);
        return glm::dvec2((glm::dot(d, right) / (z * tan_half * width / height) + 1) * 0.5 * width,
                          (1 - glm::dot(d, up) / (z * tan_half)) * 0.5 * height);
    }
    /// Whether p's film position lies more than `margin` pixels inside the film rectangle
    /// [x0, x1) × [y0, y1), or more than `margin` outside it.
    bool inside(const V3 &p, double x0, double x1, double y0, double y1, double margin) const {
        const glm::dvec2 f = film(p);
        return f.x > x0 + margin && f.x < x1 - margin && f.y > y0 + margin && f.y < y1 - margin;
    }
    bool outside(const V3 &p, double x0, double x1, double y0, double y1, double margin) const {
        const glm::dvec2 f = film(p);
        return f.x < x0 - margin || f.x > x1 + margin || f.y < y0 - margin || f.y > y1 + margin;
    }
    V3 ideal(const V3 &p) const {
        return glm::cross(n, glm::normalize(glm::normalize(light - p) + glm::normalize(eye - p)));
    }
    V3 texel_groove(const Vec3f &texel) const {
        const double theta = 0.5 * std::atan2(double(texel.y), double(texel.x));
        return glm::cross(std::cos(theta) * V3(1, 0, 0) + std::sin(theta) * V3(0, 0, -1), n);
    }
    /// The angle between two lines, degrees.
    static double line_angle(const V3 &a, const V3 &b) {
        return std::atan2(glm::length(glm::cross(a, b)), std::abs(glm::dot(a, b))) * 180.0 /
               3.14159265358979323846;
    }
};

/// A stroke of `tool` through the film points `pts` (pressure 1 at each) with the given
/// radius (pixels) and hardness; a tool that uses a light (tool_uses_light) gets the
/// scene's light number `light`.
inline Stroke stroke_along(Tool tool, std::vector<Vec2f> pts, Float radius, Float hardness = 0.5f,
                           int light = 0) {
    Stroke s;
    s.tool = tool;
    s.radius = radius;
    s.hardness = hardness;
    if (tool_uses_light(tool)) {
        s.light.kind = StrokeLight::Kind::Index;
        s.light.index = light;
    }
    for (Vec2f p : pts) s.points.push_back({p, 1.f});
    return s;
}

/// A stroke file "test.json" with one view "test" (camera `cam`, w × h pixels) holding
/// `strokes`, whose `where` labels ("test.json: views[0].strokes[i]") are filled in as
/// the parser would.
inline StrokeFile one_view(const Camera &cam, int w, int h, std::vector<Stroke> strokes) {
    StrokeView v;
    v.name = "test";
    v.camera = cam;
    v.width = w;
    v.height = h;
    v.where = "test.json: views[0]";
    v.strokes = std::move(strokes);
    for (size_t i = 0; i < v.strokes.size(); ++i)
        v.strokes[i].where = v.where + ".strokes[" + std::to_string(i) + "]";
    StrokeFile f;
    f.path = "test.json";
    f.views.push_back(std::move(v));
    return f;
}

/// Replays `file` on `scene` with Embree visibility (tracer/prepared_scene.h) on `threads`
/// threads (0: the default) and returns the engine's report of each stroke.
inline std::vector<StrokeReport> sculpt(Scene &scene, const StrokeFile &file, int threads = 0) {
    PreparedScene queries(scene);
    BrushOptions o;
    o.threads = threads;
    BrushEngine engine(scene, queries, o);
    return engine.apply(file);
}

/// The specular-only AOV of `scene` from `cam`: w × h pixels, `spp` samples per pixel,
/// max depth 1 (direct lighting, so punctual lights add no noise beyond pixel
/// antialiasing).
inline Image specular_aov(const Scene &scene, const Camera &cam, int w, int h, int spp) {
    RenderOptions o;
    o.width = w;
    o.height = h;
    o.spp = spp;
    o.max_depth = 1;
    o.aovs = {Aov::Specular};
    return render(scene, cam, o).aovs.at("specular");
}

/// Distance from pixel centre (x + 0.5, y + 0.5) to the polyline `pts` (film pixels).
inline Float distance_to(const std::vector<Vec2f> &pts, int x, int y) {
    Vec2f c(x + 0.5f, y + 0.5f);
    Float best = glm::length(c - pts[0]);
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
        Vec2f a = pts[i], b = pts[i + 1];
        Float t = std::clamp(glm::dot(c - a, b - a) / glm::dot(b - a, b - a), 0.f, 1.f);
        best = std::min(best, glm::length(c - (a + t * (b - a))));
    }
    return best;
}

/// Index of the largest score (the first of equal ones; 0 for none).
inline size_t argmax(const std::vector<double> &v) {
    size_t best = 0;
    for (size_t i = 1; i < v.size(); ++i)
        if (v[i] > v[best]) best = i;
    return best;
}

/// One estimator's answer over seeds: the mean over seeds 0–5 of the mean RGB value of
/// the beauty image, and the standard error of that mean.
struct SeedMean {
    double mean = 0, se = 0;
};

/// The set-up of the tests that check that the light-sampling, BSDF-sampling and MIS
/// estimators agree: `scene` from `cam` at 24 × 24 pixels, 32 spp, max depth 3, rendered
/// with seeds 0 to 5 by each strategy. [0] MIS, [1] light (or environment) sampling only,
/// [2] BSDF sampling only.
inline std::array<SeedMean, 3> beauty_means_by_strategy(const Scene &scene, const Camera &cam) {
    constexpr EnvStrategy kStrategies[3] = {EnvStrategy::Mis, EnvStrategy::LightOnly,
                                            EnvStrategy::BsdfOnly};
    constexpr int kSeeds = 6;
    std::array<SeedMean, 3> result;
    for (int k = 0; k < 3; ++k) {
        double means[kSeeds];
        for (int seed = 0; seed < kSeeds; ++seed) {
            RenderOptions o;
            o.width = o.height = 24;
            o.spp = 32;
            o.max_depth = 3;
            o.seed = uint32_t(seed);
            o.env_strategy = kStrategies[k];
            const Image img = render(scene, cam, o).beauty;
            double s = 0;
            for (Float v : img.data()) s += v;
            means[seed] = s / double(img.data().size());
        }
        double m = 0, v = 0;
        for (double x : means) m += x;
        m /= kSeeds;
        for (double x : means) v += (x - m) * (x - m);
        result[size_t(k)] = {m, std::sqrt(v / (kSeeds - 1) / kSeeds)};
    }
    return result;
}

}  // namespace microsculpt::test
