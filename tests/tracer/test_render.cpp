// tests/tracer/test_render.cpp — the path tracer against known answers, and its
// determinism contracts (thread count, SIMD width, crop windows).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "embree_scene.h"  // private: the tracer's own tests see src/
#include "scene/procedural.h"
#include "stats/simd_levels.h"
#include "stats/test_support.h"
#include "tracer/render.h"
#include "tracer_support.h"
#include "util/error.h"

namespace microsculpt {
namespace {

Scene sphere_scene(const Material &m, std::shared_ptr<const EnvironmentMap> env, int rings = 64) {
    Scene s;
    s.meshes.push_back(make_uv_sphere(1.f, rings, 2 * rings));
    s.meshes[0].material = 0;
    s.materials.push_back(m);
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.environment = std::move(env);
    return s;
}

Camera front_camera() {
    return Camera::look_at(Vec3f(0, 0, 4), Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
}

double mean(const Image &img, int c = -1) {
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int k = 0; k < 3; ++k)
                if (c < 0 || c == k) s += img.at(x, y, k);
    return s / (double(img.width()) * img.height() * (c < 0 ? 3 : 1));
}

/// A lat-long map with a bright soft spot (toward +X+Y) over a dim blue sky.
std::shared_ptr<EnvironmentMap> hotspot_env() {
    Image img(64, 32, 3);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x) {
            float dx = float(x) - 16.f, dy = float(y) - 10.f;
            float spot = 40.f * std::exp(-(dx * dx + dy * dy) / 6.f);
            img.set_rgb(x, y, Color3f(0.2f, 0.3f, 0.5f) + Color3f(spot, 0.9f * spot, 0.8f * spot));
        }
    return std::make_shared<EnvironmentMap>(img);
}

Material anisotropic_metal() {
    Material m;
    m.base_color_factor = Vec4f(0.9f, 0.8f, 0.6f, 1.f);
    m.metallic_factor = 1.f;
    m.roughness_factor = 0.4f;
    m.has_anisotropy = true;
    m.anisotropy_strength = 0.8f;
    return m;
}

bool same_bits(const Image &a, const Image &b) {
    return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
           std::memcmp(a.data().data(), b.data().data(), a.data().size() * sizeof(Float)) == 0;
}

TEST(Render, EmbreeHitsKnownTriangle) {
    Scene s;
    Mesh m;
    m.positions = {Vec3f(-1, -1, 0), Vec3f(1, -1, 0), Vec3f(0, 1, 0)};
    m.normals = {Vec3f(0, 0, 1), Vec3f(0, 0, 1), Vec3f(0, 0, 1)};
    m.direction = {Vec3f(1, 0, 0), Vec3f(1, 0, 0), Vec3f(1, 0, 0)};
    m.strength = {1, 1, 1};
    m.indices = {0, 1, 2};
    s.meshes.push_back(m);
    s.instances.push_back(Instance{0, glm::translate(Mat4f(1.f), Vec3f(0, 0, -2)), -1});
    auto geom = build_world_geometry(s);
    EmbreeScene bvh(s, geom);
    RayQuery q;
    q.o = Vec3f(0.25f, -0.5f, 1.f);
    q.d = Vec3f(0, 0, -1);
    bvh.intersect1(q);
    ASSERT_TRUE(q.hit());
    EXPECT_NEAR(q.tmax, 3.f, 1e-5f);
    EXPECT_EQ(q.instance, 0);
    EXPECT_EQ(q.primitive, 0);
    // p = (1 − b1 − b2) p0 + b1 p1 + b2 p2 must give the hit point back.
    Vec3f p = (1 - q.b1 - q.b2) * geom[0].positions[0] + q.b1 * geom[0].positions[1] +
              q.b2 * geom[0].positions[2];
    EXPECT_NEAR(p.x, 0.25f, 1e-5f);
    EXPECT_NEAR(p.y, -0.5f, 1e-5f);
    RayQuery miss = q;
    miss.o = Vec3f(5, 5, 1);
    miss.tmax = kInfinity;
    miss.instance = -1;
    bvh.intersect1(miss);
    EXPECT_FALSE(miss.hit());
    RayQuery shadow;
    shadow.o = Vec3f(0, 0, 1);
    shadow.d = Vec3f(0, 0, -1);
    shadow.tmax = 2.5f;
    EXPECT_FALSE(bvh.occluded1(shadow));  // the triangle is at distance 3
    shadow.tmax = 3.5f;
    EXPECT_TRUE(bvh.occluded1(shadow));
    uint8_t blocked[2];
    RayQuery two[2] = {shadow, shadow};
    two[0].tmax = 2.5f;
    bvh.occluded(two, 2, blocked);
    EXPECT_EQ(blocked[0], 0);
    EXPECT_EQ(blocked[1], 1);
}

// A sphere of albedo ρ under a constant environment of radiance 1, direct lighting only:
// every sphere pixel estimates ∫ f cos dω = ρ (pure Lambert: specular weight 0), and the
// background is exactly 1.
TEST(Render, LambertFurnaceGivesAlbedo) {
    Material m;
    m.base_color_factor = Vec4f(0.5f, 0.25f, 0.75f, 1.f);
    m.metallic_factor = 0.f;
    m.roughness_factor = 1.f;
    m.specular_factor = 0.f;
    Scene s =
        sphere_scene(m, std::make_shared<EnvironmentMap>(EnvironmentMap::constant(Color3f(1.f))));
    RenderOptions o;
    o.width = o.height = 48;
    o.spp = 64;
    o.max_depth = 1;
    const Camera cam = front_camera();
    RenderResult r = render(s, cam, o);
    // A pixel is inside (outside) the sphere's silhouette when the rays through its four
    // corners all hit (miss) the unit sphere; the rest mix both and are skipped.
    auto hits_sphere = [&](Float fx, Float fy) {
        Ray ray = cam.generate_ray(Vec2f(fx, fy), o.width, o.height);
        Float b = glm::dot(ray.o, ray.d);
        return glm::dot(ray.o, ray.o) - b * b < 0.995f;  // margin for the tessellation
    };
    auto misses_sphere = [&](Float fx, Float fy) {
        Ray ray = cam.generate_ray(Vec2f(fx, fy), o.width, o.height);
        Float b = glm::dot(ray.o, ray.o) - sqr(glm::dot(ray.o, ray.d));
        return b > 1.001f;
    };
    double sum[3] = {0, 0, 0};
    int n = 0, n_background = 0;
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            Color3f c = r.beauty.rgb(x, y);
            bool inside = true, outside = true;
            for (int k = 0; k < 4; ++k) {
                Float fx = Float(x + (k & 1)), fy = Float(y + (k >> 1));
                inside = inside && hits_sphere(fx, fy);
                outside = outside && misses_sphere(fx, fy);
            }
            if (outside) {
                EXPECT_EQ(c, Color3f(1.f)) << x << "," << y;
                ++n_background;
            }
            if (!inside) continue;
            for (int k = 0; k < 3; ++k) sum[k] += c[k];
            ++n;
        }
    ASSERT_GT(n_background, 300);
    ASSERT_GT(n, 300);
    EXPECT_NEAR(sum[0] / n, 0.5, 0.005);
    EXPECT_NEAR(sum[1] / n, 0.25, 0.0025);
    EXPECT_NEAR(sum[2] / n, 0.75, 0.0075);
}

// Environment-only, BSDF-only and MIS estimators agree within their error bars.
TEST(Render, EnvironmentStrategiesAgree) {
    Scene s = sphere_scene(anisotropic_metal(), hotspot_env(), 32);
    // [0] MIS, [1] environment sampling only, [2] BSDF sampling only.
    const std::array<test::SeedMean, 3> e = test::beauty_means_by_strategy(s, front_camera());
    for (int k = 1; k < 3; ++k) {
        double tol = 4.0 * std::sqrt(e[0].se * e[0].se + e[k].se * e[k].se) + 1e-4 * e[0].mean;
        EXPECT_NEAR(e[k].mean, e[0].mean, tol) << "strategy " << k << " se " << e[k].se;
    }
    // MIS must not be noisier than either single strategy by much.
    EXPECT_LT(e[0].se, 1.5 * std::min(e[1].se, e[2].se) + 1e-6);
}

TEST(Render, IdenticalForAnyThreadCount) {
    microsculpt::test::TwoThreads second;  // 1 vs 2 threads, not 1 vs 1 on a 1-core runner
    ASSERT_TRUE(second.second_thread_ran());
    Scene s = sphere_scene(anisotropic_metal(), hotspot_env(), 24);
    s.lights.push_back(Light::point(Vec3f(2, 3, 3), Color3f(20.f)));
    RenderOptions o;
    o.width = 40;
    o.height = 30;
    o.spp = 8;
    o.aovs = parse_aov_list("all");
    o.threads = 1;
    RenderResult a = render(s, front_camera(), o);
    o.threads = 2;
    o.tile_size = 7;  // a different tiling too
    RenderResult b = render(s, front_camera(), o);
    EXPECT_TRUE(same_bits(a.beauty, b.beauty));
    for (const auto &kv : a.aovs)
        EXPECT_TRUE(same_bits(kv.second, b.aovs.at(kv.first))) << kv.first;
}

TEST(Render, IdenticalForEitherSimdWidth) {
    // The batch BSDF and environment kernels in 4 lanes (SSE2, what MICROSCULPT_SIMD=sse2
    // forces) and in 8 (AVX2) give the same image bits; without AVX2 there is nothing to
    // compare.
    if (!test::cpu_has_avx2()) GTEST_SKIP() << "this CPU has no AVX2";
    Scene s = sphere_scene(anisotropic_metal(), hotspot_env(), 24);
    s.lights.push_back(Light::point(Vec3f(2, 3, 3), Color3f(20.f)));
    RenderOptions o;
    o.width = 40;
    o.height = 30;
    o.spp = 8;
    o.aovs = parse_aov_list("all");
    RenderResult a, b;
    {
        test::SimdLevel lanes(simd::Level::Sse2);
        ASSERT_TRUE(lanes.active());
        a = render(s, front_camera(), o);
    }
    {
        test::SimdLevel lanes(simd::Level::Avx2);
        ASSERT_TRUE(lanes.active());
        b = render(s, front_camera(), o);
    }
    EXPECT_TRUE(same_bits(a.beauty, b.beauty));
    for (const auto &kv : a.aovs)
        EXPECT_TRUE(same_bits(kv.second, b.aovs.at(kv.first))) << kv.first;
}

TEST(Render, CropEqualsWindowOfFullFrame) {
    Scene s = sphere_scene(anisotropic_metal(), hotspot_env(), 24);
    RenderOptions o;
    o.width = 48;
    o.height = 36;
    o.spp = 8;
    RenderResult full = render(s, front_camera(), o);
    o.crop = CropWindow{13, 5, 40, 31};
    RenderResult crop = render(s, front_camera(), o);
    ASSERT_EQ(crop.beauty.width(), 27);
    ASSERT_EQ(crop.beauty.height(), 26);
    for (int y = 0; y < 26; ++y)
        for (int x = 0; x < 27; ++x)
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(crop.beauty.at(x, y, c), full.beauty.at(x + 13, y + 5, c))
                    << x << "," << y;
}

TEST(Render, BlackEnvironmentRendersBlack) {
    Image black(16, 8, 3, 0.f);
    Scene s = sphere_scene(anisotropic_metal(), std::make_shared<EnvironmentMap>(black), 16);
    RenderOptions o;
    o.width = o.height = 16;
    o.spp = 4;
    RenderResult r = render(s, front_camera(), o);
    for (Float v : r.beauty.data()) EXPECT_EQ(v, 0.f);
}

TEST(Render, SpecularAovIsPartOfBeauty) {
    Scene s = sphere_scene(anisotropic_metal(), hotspot_env(), 24);
    Material &m = s.materials[0];
    m.metallic_factor = 0.f;  // a dielectric: beauty = specular + diffuse-first
    RenderOptions o;
    o.width = o.height = 32;
    o.spp = 16;
    o.aovs = {Aov::Specular};
    RenderResult r = render(s, front_camera(), o);
    const Image &spec = r.aovs.at("specular");
    double sb = mean(r.beauty), ss = mean(spec);
    EXPECT_GT(ss, 0.0);
    EXPECT_LT(ss, sb);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x)
            for (int c = 0; c < 3; ++c) EXPECT_LE(spec.at(x, y, c), r.beauty.at(x, y, c) + 1e-4f);
}

// An emissive sphere seen directly: each pixel inside the silhouette is the emitted
// radiance emissive_factor × emissive_strength (KHR_materials_emissive_strength), with no
// light in the scene; a black base colour keeps reflected light out.
TEST(Render, EmissionIsSeenDirectly) {
    Material m;
    m.base_color_factor = Vec4f(0.f, 0.f, 0.f, 1.f);
    m.metallic_factor = 0.f;
    m.specular_factor = 0.f;
    m.emissive_factor = Color3f(0.5f, 0.25f, 1.f);
    m.emissive_strength = 4.f;
    Scene s = sphere_scene(m, nullptr, 32);
    RenderOptions o;
    o.width = o.height = 32;
    o.spp = 4;
    RenderResult r = render(s, front_camera(), o);
    Color3f centre = r.beauty.rgb(16, 16);
    EXPECT_FLOAT_EQ(centre.x, 2.f);
    EXPECT_FLOAT_EQ(centre.y, 1.f);
    EXPECT_FLOAT_EQ(centre.z, 4.f);
    EXPECT_EQ(r.beauty.rgb(0, 0), Color3f(0.f));  // no environment: black background
}

// Punctual lights against the analytic answer on a Lambert plane (pure diffuse, albedo ρ)
// seen from above: radiance = ρ/π · E with E = I cosθ / d² (point, spot inside its inner
// cone) or E = irradiance · cosθ (directional); a spot's outside is black.
TEST(Render, PunctualLightsMatchAnalyticIrradiance) {
    Material m;
    m.base_color_factor = Vec4f(0.6f, 0.6f, 0.6f, 1.f);
    m.metallic_factor = 0.f;
    m.specular_factor = 0.f;
    Scene s;
    s.meshes.push_back(make_plane(20.f, 4));  // XZ plane facing +Y
    s.meshes[0].material = 0;
    s.materials.push_back(m);
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    Camera cam = Camera::look_at(Vec3f(0, 5, 0), Vec3f(0.f), Vec3f(0, 0, -1), radians(30.f));
    RenderOptions o;
    o.width = o.height = 33;  // the centre pixel looks straight down at the origin
    o.spp = 1;
    o.max_depth = 1;
    const Float rho_pi = 0.6f * kInvPi;
    auto centre = [&](const Light &l) {
        s.lights = {l};
        return render(s, cam, o).beauty.rgb(16, 16);
    };
    // Point light 2 above the origin, 8 W/sr: E = 8 / 4 = 2 at the centre.
    EXPECT_NEAR(centre(Light::point(Vec3f(0, 2, 0), Color3f(8.f))).x, rho_pi * 2.f, 1e-3f);
    // Directional light at 60° from the normal: E = 3 · cos 60° = 1.5.
    Vec3f dir(std::sin(radians(60.f)), std::cos(radians(60.f)), 0.f);
    EXPECT_NEAR(centre(Light::directional(dir, Color3f(3.f))).x, rho_pi * 1.5f, 1e-3f);
    // A spot pointing down: the centre is inside the inner cone; pointing sideways, dark.
    Light spot =
        Light::spot(Vec3f(0, 2, 0), Vec3f(0, -1, 0), radians(10.f), radians(20.f), Color3f(8.f));
    EXPECT_NEAR(centre(spot).x, rho_pi * 2.f, 1e-3f);
    spot.direction = glm::normalize(Vec3f(1, -0.2f, 0));
    EXPECT_EQ(centre(spot).x, 0.f);
}

TEST(Render, RejectsBadOptions) {
    Scene s = sphere_scene(anisotropic_metal(), nullptr, 8);
    RenderOptions o;
    o.width = 0;
    EXPECT_THROW(render(s, front_camera(), o), Error);
    o.width = 16;
    o.height = 16;
    o.crop = CropWindow{10, 10, 5, 20};
    EXPECT_THROW(render(s, front_camera(), o), Error);
    o.crop = CropWindow{};
    o.spp = 0;
    EXPECT_THROW(render(s, front_camera(), o), Error);
}

}  // namespace
}  // namespace microsculpt
