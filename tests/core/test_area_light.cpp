// tests/core/test_area_light.cpp — emissive triangles as lights (scene/area_light.h), the
// power distribution over all lights (render/light_sampler.h) and spherical-triangle
// sampling (util/sampling_spherical.h): chi² of light selection + point sampling as
// directions on the sphere against an independently written mixture pdf (ray–triangle
// tests and Girard's angle-excess solid angle, not the code under test), the solid angle
// against Girard's formula, sampled directions against a long-double Arvo oracle, the
// area-sampling pdf conversion through E[1/pdf] = Ω, the power of every kind of light,
// sidedness, and textured radiance against compute_interaction().
#include <gtest/gtest.h>

#include <cstring>

#include <memory>
#include <numeric>

#include "render/interaction.h"
#include "render/light_sampler.h"
#include "scene/area_light.h"
#include "stats/chi2.h"
#include "stats/simd_levels.h"
#include "util/rng.h"
#include "util/sampling_spherical.h"

namespace microsculpt {
namespace {

using Vec3d = glm::dvec3;

/// Solid angle by Girard's theorem: the spherical excess α + β + γ − π (double).
double girard_solid_angle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1, const Vec3f &p2) {
    Vec3d v[3] = {glm::normalize(Vec3d(p0) - Vec3d(ref)), glm::normalize(Vec3d(p1) - Vec3d(ref)),
                  glm::normalize(Vec3d(p2) - Vec3d(ref))};
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
        const Vec3d &a = v[k], &b = v[(k + 1) % 3], &c = v[(k + 2) % 3];
        Vec3d tb = glm::normalize(b - glm::dot(a, b) * a),
              tc = glm::normalize(c - glm::dot(a, c) * a);
        sum += std::acos(std::clamp(glm::dot(tb, tc), -1.0, 1.0));
    }
    return sum - M_PI;
}

/// Möller–Trumbore: distance along unit w from o to the triangle, or −1.
double ray_triangle(const Vec3d &o, const Vec3d &w, const Vec3f &a, const Vec3f &b,
                    const Vec3f &c) {
    Vec3d e1 = Vec3d(b) - Vec3d(a), e2 = Vec3d(c) - Vec3d(a);
    Vec3d pv = glm::cross(w, e2);
    double det = glm::dot(e1, pv);
    if (std::abs(det) < 1e-14) return -1;
    Vec3d tv = o - Vec3d(a);
    double u = glm::dot(tv, pv) / det;
    if (u < 0 || u > 1) return -1;
    Vec3d qv = glm::cross(tv, e1);
    double v = glm::dot(w, qv) / det;
    if (v < 0 || u + v > 1) return -1;
    double t = glm::dot(e2, qv) / det;
    return t > 0 ? t : -1;
}

Mesh triangle_mesh(const Vec3f &a, const Vec3f &b, const Vec3f &c) {
    Mesh m;
    m.positions = {a, b, c};
    Vec3f n = glm::normalize(glm::cross(b - a, c - a));
    m.normals = {n, n, n};
    m.uv0 = {Vec2f(0, 0), Vec2f(1, 0), Vec2f(0, 1)};
    m.direction.assign(3, glm::normalize(b - a));
    m.strength.assign(3, 1.f);
    m.indices = {0, 1, 2};
    return m;
}

/// Adds an emissive triangle (its own mesh, material and instance) to s.
void add_emitter(Scene &s, const Vec3f &a, const Vec3f &b, const Vec3f &c, const Color3f &radiance,
                 bool two_sided) {
    Material m;
    m.emissive_factor = radiance;
    m.double_sided = two_sided;
    s.materials.push_back(m);
    s.meshes.push_back(triangle_mesh(a, b, c));
    s.meshes.back().material = int(s.materials.size()) - 1;
    s.instances.push_back(Instance{int(s.meshes.size()) - 1, Mat4f(1.f), -1});
}

/// A small lat-long map brighter toward +Y.
std::shared_ptr<EnvironmentMap> gradient_env() {
    Image img(16, 8, 3);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x)
            img.set_rgb(x, y, Color3f(0.1f + 0.3f * (8 - y) / 8.f, 0.2f, 0.1f + 0.01f * x));
    return std::make_shared<EnvironmentMap>(img);
}

/// Three triangles around the origin: one large above (facing it), one two-sided to the
/// side, one below facing away (never lit toward the origin); plus a point light and a
/// gradient environment.
Scene mixture_scene() {
    Scene s;
    add_emitter(s, Vec3f(-1, 1, -1), Vec3f(1, 1, -1), Vec3f(0, 1, 1.2f), Color3f(2.f), false);
    add_emitter(s, Vec3f(-1.5f, -1, -1), Vec3f(-1.5f, -0.5f, 1), Vec3f(-1.5f, 0.8f, 0.2f),
                Color3f(0.5f, 1.f, 0.2f), true);
    add_emitter(s, Vec3f(-1, -1, -1), Vec3f(1, -1, -1), Vec3f(0, -1, 1), Color3f(4.f), false);
    s.lights.push_back(Light::point(Vec3f(0, 3, 0), Color3f(1.f, 2.f, 3.f)));
    s.environment = gradient_env();
    return s;
}

double area_of(const AreaLight &l) {
    return 0.5 * glm::length(glm::cross(l.p1 - l.p0, l.p2 - l.p0));
}

TEST(AreaLight, SolidAngleMatchesGirard) {
    const Vec3f ref(0.1f, -0.2f, 0.3f);
    const Vec3f tris[][3] = {{Vec3f(-1, 1, -1), Vec3f(1, 1, -1), Vec3f(0, 1, 1.2f)},
                             {Vec3f(3, 0, 0), Vec3f(3.1f, 0.05f, 0), Vec3f(3, 0, 0.2f)},
                             {Vec3f(-0.5f, 0.31f, 0), Vec3f(0.5f, 0.3f, 2), Vec3f(0, 0.3f, -3)}};
    for (const auto &t : tris) {
        double g = girard_solid_angle(ref, t[0], t[1], t[2]);
        EXPECT_NEAR(spherical_triangle_solid_angle(ref, t[0], t[1], t[2]), g, 1e-5 * g + 1e-7);
    }
    // A tiny distant triangle: float Girard would cancel; the double formula must not.
    const Vec3f far[3] = {Vec3f(100, 0, 0), Vec3f(100, 0.01f, 0), Vec3f(100, 0, 0.01f)};
    const double expected = 0.5e-4 / 1e4;  // area / d² (the triangle faces the origin)
    EXPECT_NEAR(spherical_triangle_solid_angle(Vec3f(0.f), far[0], far[1], far[2]), expected,
                1e-3 * expected);
}

TEST(AreaLight, CollectsEmissiveTrianglesWithPowerAndSides) {
    Scene s = mixture_scene();
    Material dark;  // a non-emissive mesh joins no list
    s.materials.push_back(dark);
    s.meshes.push_back(triangle_mesh(Vec3f(0, 0, 5), Vec3f(1, 0, 5), Vec3f(0, 1, 5)));
    s.meshes.back().material = int(s.materials.size()) - 1;
    s.instances.push_back(Instance{int(s.meshes.size()) - 1, Mat4f(1.f), -1});
    auto geom = build_world_geometry(s);
    AreaLights lights(s, geom);
    ASSERT_EQ(lights.size(), 3u);
    EXPECT_EQ(lights.light_index(3, 0), -1);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(lights.light_index(i, 0), i);
    // Power = π · area · luminance, twice for the two-sided one.
    EXPECT_NEAR(lights[0].power, M_PI * 2.2 * 2.0, 1e-4);
    EXPECT_NEAR(lights[1].power,
                2 * M_PI * area_of(lights[1]) * luminance(Color3f(0.5f, 1.f, 0.2f)), 1e-4);
    // Front faces: counter-clockwise winding. Light 0 faces −Y, light 2 faces −Y too.
    EXPECT_TRUE(lights.emits_toward(0, Vec3f(0, -1, 0)));
    EXPECT_FALSE(lights.emits_toward(0, Vec3f(0, 1, 0)));
    EXPECT_TRUE(lights.emits_toward(1, Vec3f(1, 0, 0)));
    EXPECT_TRUE(lights.emits_toward(1, Vec3f(-1, 0, 0)));
    EXPECT_FALSE(lights.sample(2, Vec3f(0.f), Vec2f(0.3f, 0.6f)).has_value());
    EXPECT_EQ(lights.pdf(2, Vec3f(0.f), Vec3f(0, -1, 0)), 0.f);
    // A mirroring instance flips the front face.
    Scene m = s;
    m.instances[0].to_world =
        Mat4f(Vec4f(-1, 0, 0, 0), Vec4f(0, 1, 0, 0), Vec4f(0, 0, 1, 0), Vec4f(0, 0, 0, 1));
    auto mgeom = build_world_geometry(m);
    AreaLights mirrored(m, mgeom);
    EXPECT_TRUE(mirrored.emits_toward(0, Vec3f(0, -1, 0)));
    EXPECT_NEAR(mirrored[0].n.y, -1.f, 1e-6f);
}

TEST(LightSampler, PicksByPower) {
    Scene s = mixture_scene();
    auto geom = build_world_geometry(s);
    AreaLights area(s, geom);
    const Float r = 3.f;
    LightSampler ls(s, area, r);
    ASSERT_EQ(ls.size(), 5u);
    double p_point = 4 * M_PI * luminance(Color3f(1.f, 2.f, 3.f));
    double p_env = M_PI * r * r * s.environment->power();
    double p_area[3] = {M_PI * area_of(area[0]) * 2.0,
                        2 * M_PI * area_of(area[1]) * luminance(Color3f(0.5f, 1.f, 0.2f)),
                        M_PI * area_of(area[2]) * 4.0};
    double total = p_point + p_env + p_area[0] + p_area[1] + p_area[2];
    EXPECT_NEAR(ls.pmf_punctual(0), p_point / total, 1e-5);
    EXPECT_NEAR(ls.pmf_environment(), p_env / total, 1e-5);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ls.pmf_area(i), p_area[i] / total, 1e-5);
    EXPECT_NEAR(punctual_light_power(Light::directional(Vec3f(0, 1, 0), Color3f(2.f)), 3.f),
                M_PI * 9 * 2, 1e-4);
    Light spot = Light::spot(Vec3f(0.f), Vec3f(0, -1, 0), 0.2f, 0.4f, Color3f(1.f));
    EXPECT_NEAR(punctual_light_power(spot, 1.f),
                2 * M_PI * (1 - 0.5 * (std::cos(0.2) + std::cos(0.4))), 1e-4);
    // Excluding the environment and the triangles leaves the point light alone.
    LightSampler only_punctual(s, area, r, false, false);
    ASSERT_EQ(only_punctual.size(), 1u);
    EXPECT_EQ(only_punctual.pmf_environment(), 0.f);
    EXPECT_EQ(only_punctual.pmf_area(0), 0.f);
    auto one = only_punctual.sample(0.7f);
    ASSERT_TRUE(one.has_value());
    EXPECT_EQ(one->kind, LightKind::Punctual);
    EXPECT_EQ(one->pmf, 1.f);
}

// Light selection + point sampling, as directions from the origin, against the mixture
// pdf Σ pmf_l pdf_l(w) written here from scratch. Point-light choices are failed samples
// (a delta has no density), which the harness accounts for in the pdf's integral.
TEST(LightSampler, Chi2OfSelectionAndTriangleSampling) {
    Scene s = mixture_scene();
    auto geom = build_world_geometry(s);
    AreaLights area(s, geom);
    LightSampler ls(s, area, 3.f);
    const Vec3f ref(0.f);
    PCG32 rng(11);
    stats::Chi2Options opts;
    opts.res_theta = 20;
    opts.integration_res = 32;
    opts.sample_count = 300000;
    // Both ways of choosing: a separate 1D number, and the renderer's way (the light's 2D
    // sample's x chooses and is remapped; a spare number stands in for narrow lights).
    bool remap = false;
    auto sample = [&](int) -> std::optional<Vec3f> {
        Float u = rng.next_float();
        Vec2f u2 = rng.next_2d();
        std::optional<SampledLight> sl;
        if (remap) {
            Vec2f u_point;
            sl = ls.sample(u2, u, &u_point);
            u2 = u_point;
        } else {
            sl = ls.sample(u);
        }
        if (!sl) return std::nullopt;
        if (sl->kind == LightKind::Environment) {
            auto es = s.environment->sample(u2);
            if (!es) return std::nullopt;
            return es->wi;
        }
        if (sl->kind == LightKind::Area) {
            auto as = area.sample(size_t(sl->index), ref, u2);
            if (!as) return std::nullopt;
            return as->wi;
        }
        return std::nullopt;
    };
    // Oracle: which triangles the ray meets (and from their emitting side), each with
    // density 1/Ω (solid-angle sampling: every triangle here subtends > 3e-4 sr).
    const int n_area = int(area.size());
    std::vector<double> omega(n_area);
    for (int i = 0; i < n_area; ++i) {
        omega[i] = girard_solid_angle(ref, area[i].p0, area[i].p1, area[i].p2);
        ASSERT_GT(omega[i], kMinSphericalSolidAngle);
    }
    auto pdf = [&](const Vec3f &w) {
        double p = ls.pmf_environment() * s.environment->pdf(w);
        for (int i = 0; i < n_area; ++i) {
            const AreaLight &l = area[i];
            if (ray_triangle(Vec3d(ref), Vec3d(w), l.p0, l.p1, l.p2) < 0) continue;
            bool front = glm::dot(Vec3d(ref) - Vec3d(l.p0), Vec3d(l.n)) > 0;
            if (!front && !l.two_sided) continue;
            p += ls.pmf_area(i) / omega[i];
        }
        return p;
    };
    opts.test_count = 2;
    stats::Chi2Result r = stats::chi2_sphere(sample, pdf, opts);
    EXPECT_TRUE(r.passed) << r.message;
    remap = true;
    r = stats::chi2_sphere(sample, pdf, opts);
    EXPECT_TRUE(r.passed) << "remapped choice: " << r.message;
}

// The remapped choice keeps the light's share of the 2D sample: a 2D set stratified in x
// gives each light a contiguous, rescaled strip, and narrow lights take the spare number.
TEST(LightSampler, RemappedChoiceKeepsStratification) {
    Scene s = mixture_scene();
    // A dim triangle: its interval is far below 2⁻⁸ of the total.
    add_emitter(s, Vec3f(0, 2, 0), Vec3f(1, 2, 0), Vec3f(0, 2, 1), Color3f(1e-2f), true);
    auto geom = build_world_geometry(s);
    AreaLights area(s, geom);
    LightSampler ls(s, area, 3.f);
    const int n = 20000;
    std::vector<std::vector<Float>> xs(ls.size());
    for (int i = 0; i < n; ++i) {
        Vec2f u_point;
        auto sl = ls.sample(Vec2f((Float(i) + 0.5f) / n, 0.25f), 0.125f, &u_point);
        ASSERT_TRUE(sl.has_value());
        EXPECT_EQ(u_point.y, 0.25f);
        int entry = sl->kind == LightKind::Punctual      ? 0
                    : sl->kind == LightKind::Environment ? 1
                                                         : 2 + sl->index;
        xs[size_t(entry)].push_back(u_point.x);
    }
    int narrow = 0;
    for (size_t e = 0; e < xs.size(); ++e) {
        const std::vector<Float> &v = xs[e];
        const double pmf =
            ls.powers()[e] / std::accumulate(ls.powers().begin(), ls.powers().end(), 0.0);
        EXPECT_NEAR(double(v.size()) / n, pmf, 2.0 / n) << "entry " << e;
        if (pmf < 1.0 / 256) {
            ++narrow;
            EXPECT_FALSE(v.empty());
            for (Float x : v) EXPECT_EQ(x, 0.125f);
            continue;
        }
        // Evenly spread: consecutive remapped values step by 1 / (n · pmf).
        for (size_t k = 1; k < v.size(); ++k)
            EXPECT_NEAR(v[k] - v[k - 1], 1.0 / (n * pmf), 1e-4) << "entry " << e;
    }
    EXPECT_EQ(narrow, 1);
}

// The batch choice gives the one-at-a-time values, bit for bit, at each lane width: here
// with the spare value in use (a dim triangle), and with one light (no search).
TEST(LightSampler, BatchMatchesOneAtATime) {
    Scene s = mixture_scene();
    add_emitter(s, Vec3f(0, 2, 0), Vec3f(1, 2, 0), Vec3f(0, 2, 1), Color3f(1e-2f), true);
    auto geom = build_world_geometry(s);
    AreaLights area(s, geom);
    const LightSampler many(s, area, 3.f), one(s, area, 3.f, false, false);
    ASSERT_TRUE(many.uses_spare());
    ASSERT_EQ(one.size(), 1u);
    PCG32 rng(9);
    const size_t n = 1027;
    std::vector<Vec2f> u(n);
    std::vector<Float> spare(n);
    for (size_t k = 0; k < n; ++k) {
        u[k] = rng.next_2d();
        spare[k] = rng.next_float();
    }
    u[0].x = 0.f;
    u[1].x = kOneMinusEpsilon;
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        for (const LightSampler *ls : {&many, &one}) {
            std::vector<std::optional<SampledLight>> out(n);
            std::vector<Vec2f> u_light(n);
            ls->sample(u.data(), spare.data(), n, out.data(), u_light.data());
            for (size_t k = 0; k < n; ++k) {
                Vec2f e_light;
                const std::optional<SampledLight> e = ls->sample(u[k], spare[k], &e_light);
                ASSERT_EQ(out[k].has_value(), e.has_value()) << simd::level_name(level) << " " << k;
                if (!e) continue;
                EXPECT_TRUE(out[k]->kind == e->kind && out[k]->index == e->index &&
                            std::memcmp(&out[k]->pmf, &e->pmf, sizeof e->pmf) == 0 &&
                            std::memcmp(&u_light[k], &e_light, sizeof e_light) == 0)
                    << simd::level_name(level) << ", sample " << k;
            }
        }
    }
}

// Spherical-triangle sampling alone, on awkward triangles (obtuse, close, skinny).
TEST(SphericalTriangle, Chi2UniformOverSolidAngle) {
    const Vec3f ref(0.f);
    const Vec3f tris[][3] = {{Vec3f(-2, 0.3f, -1), Vec3f(2, 0.2f, -1), Vec3f(0, 0.25f, 0.5f)},
                             {Vec3f(0.2f, -1, 1), Vec3f(0.1f, 1, 1), Vec3f(1.5f, 0, 0.4f)},
                             {Vec3f(1, 0, 0.05f), Vec3f(-1, 0.8f, 2), Vec3f(-1, -0.8f, 2)}};
    stats::Chi2Options opts;
    opts.res_theta = 20;
    opts.integration_res = 32;
    opts.sample_count = 200000;
    opts.test_count = 3;
    int k = 0;
    for (const auto &t : tris) {
        PCG32 rng(100 + k++);
        const double omega = girard_solid_angle(ref, t[0], t[1], t[2]);
        auto r = stats::chi2_sphere(
            [&](int) { return sample_spherical_triangle(ref, t[0], t[1], t[2], rng.next_2d()); },
            [&](const Vec3f &w) {
                return ray_triangle(Vec3d(ref), Vec3d(w), t[0], t[1], t[2]) > 0 ? 1.0 / omega : 0.0;
            },
            opts);
        EXPECT_TRUE(r.passed) << "triangle " << k << ": " << r.message;
    }
}

/// Arvo's sample of the spherical triangle (a, b, c) in long double, written from the paper
/// with the interior angle α as the angle between the planes a×b and a×c and Girard's
/// area: an oracle that shares no step with SphericalTriangle's own formulas.
Vec3d arvo_reference(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1, const Vec3f &p2, Vec2f u) {
    using L = long double;
    struct V {
        L x, y, z;
    };
    auto sub = [](V p, V q) { return V{p.x - q.x, p.y - q.y, p.z - q.z}; };
    auto add = [](V p, V q) { return V{p.x + q.x, p.y + q.y, p.z + q.z}; };
    auto mul = [](L k, V p) { return V{k * p.x, k * p.y, k * p.z}; };
    auto dot = [](V p, V q) { return p.x * q.x + p.y * q.y + p.z * q.z; };
    auto cross = [](V p, V q) {
        return V{p.y * q.z - p.z * q.y, p.z * q.x - p.x * q.z, p.x * q.y - p.y * q.x};
    };
    auto unit = [&](V p) { return mul(1 / std::sqrt(dot(p, p)), p); };
    auto angle = [&](V p, V q) {
        return std::atan2(std::sqrt(dot(cross(p, q), cross(p, q))), dot(p, q));
    };
    const V o{ref.x, ref.y, ref.z};
    const V A = unit(sub(V{p0.x, p0.y, p0.z}, o)), B = unit(sub(V{p1.x, p1.y, p1.z}, o)),
            C = unit(sub(V{p2.x, p2.y, p2.z}, o));
    const L alpha = angle(cross(A, B), cross(A, C));
    const L beta = angle(cross(B, C), cross(B, A));
    const L gamma = angle(cross(C, A), cross(C, B));
    const L area = alpha + beta + gamma - L(M_PI);
    const L area_sub = L(u.x) * area;
    const L s = std::sin(area_sub - alpha), t = std::cos(area_sub - alpha);
    const L uu = t - std::cos(alpha), vv = s + std::sin(alpha) * dot(A, B);
    L q = ((vv * t - uu * s) * std::cos(alpha) - vv) / ((vv * s + uu * t) * std::sin(alpha));
    q = std::clamp(q, L(-1), L(1));
    const V C2 = add(mul(q, A), mul(std::sqrt(1 - q * q), unit(sub(C, mul(dot(C, A), A)))));
    L z = 1 - L(u.y) * (1 - dot(C2, B));
    z = std::clamp(z, L(-1), L(1));
    const V P = add(mul(z, B), mul(std::sqrt(1 - z * z), unit(sub(C2, mul(dot(C2, B), B)))));
    return Vec3d(double(P.x), double(P.y), double(P.z));
}

// The sampled direction itself (not only its distribution) against the long-double oracle
// on random triangles of moderate size around the origin, and the prepared form against
// the one-shot function bit for bit.
TEST(SphericalTriangle, SampleMatchesLongDoubleArvo) {
    PCG32 rng(31);
    int compared = 0;
    double worst = 0;
    for (int k = 0; k < 2000; ++k) {
        // Even k: vertices spread over the sphere at distances 0.5–3 (large triangles);
        // odd k: vertices within ±0.15 of a point at distance 2 (small ones, ~1e-3–1e-2 sr,
        // the size of a softbox seen from across a room).
        auto random_direction = [&] {
            const Vec2f a = rng.next_2d();
            const Float z = 1 - 2 * a.x, r = std::sqrt(std::max(0.f, 1 - z * z));
            const Float phi = 2 * Float(M_PI) * a.y;
            return Vec3f(r * std::cos(phi), r * std::sin(phi), z);
        };
        const Vec3f centre = 2.f * random_direction();
        Vec3f p[3];
        for (Vec3f &v : p)
            v = k % 2 == 0 ? (0.5f + 2.5f * rng.next_float()) * random_direction()
                           : centre + 0.15f * (2.f * Vec3f(rng.next_float(), rng.next_float(),
                                                           rng.next_float()) -
                                               1.f);
        const Vec3f ref(0.f);
        const double omega = girard_solid_angle(ref, p[0], p[1], p[2]);
        if (!(omega > 1e-3) || omega > 6) continue;  // well-conditioned triangles only
        const std::optional<SphericalTriangle> st = SphericalTriangle::from(ref, p[0], p[1], p[2]);
        ASSERT_TRUE(st);
        EXPECT_NEAR(st->solid_angle(), omega, 1e-5 * omega);
        const Vec2f u = rng.next_2d();
        const std::optional<Vec3f> w = st->sample(u);
        const std::optional<Vec3f> w1 = sample_spherical_triangle(ref, p[0], p[1], p[2], u);
        ASSERT_TRUE(w && w1);
        EXPECT_EQ(w->x, w1->x);
        EXPECT_EQ(w->y, w1->y);
        EXPECT_EQ(w->z, w1->z);
        const Vec3d expected = arvo_reference(ref, p[0], p[1], p[2], u);
        const double err = glm::length(Vec3d(*w) - expected);
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-5) << "triangle " << k << ", u = (" << u.x << ", " << u.y << ")";
        ++compared;
    }
    EXPECT_GT(compared, 1000);
    std::printf("[spherical] %d samples, worst distance to the long-double reference %.3g\n",
                compared, worst);
}

// Area sampling of a small distant triangle (below the solid-angle threshold): the pdf is
// converted to solid angle, so E[1/pdf] over its samples is the solid angle Ω.
TEST(AreaLight, AreaSamplingPdfIsPerSolidAngle) {
    Scene s;
    add_emitter(s, Vec3f(4, 0.3f, -0.02f), Vec3f(4.01f, 0.32f, 0.02f), Vec3f(3.99f, 0.28f, 0.02f),
                Color3f(1.f), true);
    auto geom = build_world_geometry(s);
    AreaLights area(s, geom);
    ASSERT_EQ(area.size(), 1u);
    const Vec3f ref(0.f, 0.1f, 0.f);
    const double omega = girard_solid_angle(ref, area[0].p0, area[0].p1, area[0].p2);
    ASSERT_LT(omega, kMinSphericalSolidAngle);
    PCG32 rng(5);
    double sum = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        auto as = area.sample(0, ref, rng.next_2d());
        ASSERT_TRUE(as.has_value());
        EXPECT_NEAR(as->pdf, area.pdf(0, ref, as->p), 1e-4f * as->pdf);
        // The point lies on the triangle, along wi at distance dist.
        EXPECT_GT(ray_triangle(Vec3d(ref), Vec3d(as->wi), area[0].p0, area[0].p1, area[0].p2), 0);
        sum += 1.0 / as->pdf;
    }
    EXPECT_NEAR(sum / n, omega, 2e-3 * omega);
}

// The batch form of AreaLights::sample (blocks of 64 in SIMD lanes) gives each request what
// the one-request form gives, bit for bit, at every lane width: requests of all three lights
// of the mixture scene from points around them (lit, unlit from behind, on a vertex), in a
// batch that leaves a partial block and a partial lane group.
TEST(AreaLight, BatchSampleMatchesOneAtATime) {
    const Scene s = mixture_scene();
    auto geom = build_world_geometry(s);
    AreaLights area(s, geom);
    ASSERT_EQ(area.size(), 3u);
    PCG32 rng(23);
    std::vector<AreaSampleQuery> q;
    for (int k = 0; k < 203; ++k) {
        AreaSampleQuery r;
        r.light = rng.next_u32() % 3;
        r.ref = k % 50 == 7
                    ? area[r.light].p2
                    : 3.f * Vec3f(rng.next_float(), rng.next_float(), rng.next_float()) - 1.5f;
        r.u = rng.next_2d();
        q.push_back(r);
    }
    int lit = 0;
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        std::vector<std::optional<AreaLightSample>> out(q.size());
        area.sample(q.data(), q.size(), out.data());
        for (size_t k = 0; k < q.size(); ++k) {
            const std::optional<AreaLightSample> one = area.sample(q[k].light, q[k].ref, q[k].u);
            ASSERT_EQ(out[k].has_value(), one.has_value()) << "request " << k;
            if (!one) continue;
            ++lit;
            EXPECT_EQ(std::memcmp(&out[k]->wi, &one->wi, sizeof one->wi), 0) << k;
            EXPECT_EQ(std::memcmp(&out[k]->p, &one->p, sizeof one->p), 0) << k;
            EXPECT_EQ(std::memcmp(&out[k]->pdf, &one->pdf, sizeof one->pdf), 0) << k;
            EXPECT_EQ(std::memcmp(&out[k]->dist, &one->dist, sizeof one->dist), 0) << k;
            EXPECT_EQ(std::memcmp(&out[k]->Le, &one->Le, sizeof one->Le), 0) << k;
        }
    }
    EXPECT_GT(lit, 100);
}

// The light's radiance at a point equals what a hit there reports (emissive texture ×
// factor × strength at the point's uv), and samples carry it.
TEST(AreaLight, TexturedRadianceMatchesInteraction) {
    Scene s;
    add_emitter(s, Vec3f(-1, 1, -1), Vec3f(1, 1, -1), Vec3f(0, 1, 1.2f), Color3f(0.5f, 1.f, 1.f),
                false);
    s.materials[0].emissive_strength = 3.f;
    auto img = std::make_shared<Image>(4, 4, 3);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            img->set_rgb(x, y, Color3f(0.1f + 0.2f * x, 0.05f + 0.3f * y, 1.f));
    Texture tex;
    tex.image = img;
    s.textures.push_back(tex);
    s.materials[0].emissive_texture.index = 0;
    auto geom = build_world_geometry(s);
    AreaLights area(s, geom);
    ASSERT_EQ(area.size(), 1u);
    EXPECT_TRUE(area[0].textured);
    PCG32 rng(3);
    for (int i = 0; i < 50; ++i) {
        Vec2f u = rng.next_2d();
        Float b1 = u.x * 0.5f, b2 = u.y * 0.5f;
        SurfaceInteraction si;
        compute_interaction(s, geom[0], 0, b1, b2, Vec3f(0, 1, 0), &si);
        Color3f le = area.radiance(0, b1, b2);
        EXPECT_NEAR(le.x, si.emission.x, 1e-5f);
        EXPECT_NEAR(le.y, si.emission.y, 1e-5f);
        EXPECT_NEAR(le.z, si.emission.z, 1e-5f);
        auto as = area.sample(0, Vec3f(0.f), rng.next_2d());
        ASSERT_TRUE(as.has_value());
        // Back to barycentrics of the sampled point, then through the interaction.
        SurfaceInteraction at;
        Vec3f e1 = area[0].p1 - area[0].p0, e2 = area[0].p2 - area[0].p0;
        // p0 = (−1,1,−1), e1 = (2,0,0), e2 = (1,0,2.2): solve in x, z.
        Float c2 = (as->p.z - area[0].p0.z) / e2.z;
        Float c1 = (as->p.x - area[0].p0.x - c2 * e2.x) / e1.x;
        compute_interaction(s, geom[0], 0, c1, c2, as->wi, &at);
        EXPECT_NEAR(as->Le.y, at.emission.y, 1e-3f);
    }
    EXPECT_GT(area[0].power, 0.f);
}

}  // namespace
}  // namespace microsculpt
