// tests/tracer/test_area_lights.cpp — emissive triangles as lights in the path tracer:
// irradiance on a Lambert plane under an emissive square against the analytic form
// factor (solid-angle sampled and area sampled squares), glTF sidedness, agreement of
// light-only / BSDF-only / MIS estimates, the variance win of light sampling on a glossy
// sphere under a small softbox, and bit-identical images for any thread count.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "tracer/render.h"
#include "tracer_support.h"

namespace microsculpt {
namespace {

Material lambert(Float albedo) {
    Material m;
    m.base_color_factor = Vec4f(albedo, albedo, albedo, 1.f);
    m.metallic_factor = 0.f;
    m.specular_factor = 0.f;
    return m;
}

Material emitter(Float radiance, bool two_sided = false) {
    Material m = lambert(0.f);
    m.emissive_factor = Color3f(1.f);
    m.emissive_strength = radiance;
    m.double_sided = two_sided;
    return m;
}

int add(Scene &s, Mesh mesh, const Material &m, const Mat4f &to_world) {
    s.materials.push_back(m);
    mesh.material = int(s.materials.size()) - 1;
    s.meshes.push_back(std::move(mesh));
    s.instances.push_back(Instance{int(s.meshes.size()) - 1, to_world, -1});
    return int(s.instances.size()) - 1;
}

/// A square of side `side` centred at (0, h, 0), facing −Y (or +Y when `up`).
Mat4f square_at(Float h, bool up = false) {
    Mat4f t = glm::translate(Mat4f(1.f), Vec3f(0, h, 0));
    return up ? t : t * glm::rotate(Mat4f(1.f), kPi, Vec3f(1, 0, 0));
}

/// Form factor from a point to a parallel square of half side a centred at height h
/// above it: four corner rectangles of the textbook differential-element formula.
double centred_square_form_factor(double a, double h) {
    double x = a / h, y = a / h;
    double sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
    return 2.0 / M_PI * (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy));
}

double mean_rgb(const Image &img) {
    double s = 0;
    for (Float v : img.data()) s += v;
    return s / double(img.data().size());
}

/// Lambert plane (albedo 0.6) under an emissive square of side 2a at height h, radiance
/// L, seen straight down near the origin from a camera between them.
double plane_under_square(Float a, Float h, Float L, bool up = false, bool two_sided = false,
                          EnvStrategy strategy = EnvStrategy::Mis) {
    Scene s;
    add(s, make_plane(20.f, 4), lambert(0.6f), Mat4f(1.f));
    add(s, make_plane(2 * a, 1), emitter(L, two_sided), square_at(h, up));
    Camera cam = Camera::look_at(Vec3f(0, 0.5f * h, 0), Vec3f(0.f), Vec3f(0, 0, -1), radians(2.f));
    RenderOptions o;
    o.width = o.height = 9;
    o.spp = 256;
    o.max_depth = 1;
    o.env_strategy = strategy;
    return mean_rgb(render(s, cam, o).beauty);
}

// Radiance of the plane = ρ/π · E with E = π L F: within 0.5% of the form factor.
TEST(AreaLights, LambertPlaneMatchesFormFactor) {
    const Float L = 3.f;
    // A near square (sampled by solid angle) ...
    double expected = 0.6 * L * centred_square_form_factor(1.0, 1.5);
    double near = plane_under_square(1.f, 1.5f, L);
    EXPECT_NEAR(near, expected, 5e-3 * expected);
    // ... and a small far one (solid angle below the threshold: sampled by area).
    const Float L2 = 2e4f;
    double expected2 = 0.6 * L2 * centred_square_form_factor(0.01, 2.0);
    double far = plane_under_square(0.01f, 2.f, L2);
    EXPECT_NEAR(far, expected2, 5e-3 * expected2);
    // Found by BSDF sampling only, the near square gives the same answer (looser: noisier).
    double bsdf = plane_under_square(1.f, 1.5f, L, false, false, EnvStrategy::BsdfOnly);
    EXPECT_NEAR(bsdf, expected, 2e-2 * expected);
    std::printf("relative error vs form factor: near %.2e, far %.2e, BSDF-only %.2e\n",
                near / expected - 1, far / expected2 - 1, bsdf / expected - 1);
}

// glTF sidedness: a single-sided square facing away lights nothing (neither strategy);
// doubleSided emits from both faces.
TEST(AreaLights, OneSidedUnlessDoubleSided) {
    const Float L = 3.f;
    EXPECT_EQ(plane_under_square(1.f, 1.5f, L, true), 0.0);
    EXPECT_EQ(plane_under_square(1.f, 1.5f, L, true, false, EnvStrategy::BsdfOnly), 0.0);
    double expected = 0.6 * L * centred_square_form_factor(1.0, 1.5);
    EXPECT_NEAR(plane_under_square(1.f, 1.5f, L, true, true), expected, 5e-3 * expected);
}

Material glossy_metal(Float roughness) {
    Material m;
    m.base_color_factor = Vec4f(0.9f, 0.8f, 0.6f, 1.f);
    m.metallic_factor = 1.f;
    m.roughness_factor = roughness;
    m.has_anisotropy = true;
    m.anisotropy_strength = 0.6f;
    return m;
}

/// A glossy sphere on a grey floor under a small softbox (and an optional dim sky).
Scene softbox_scene(Float softbox_side, Float radiance, bool sky) {
    Scene s;
    add(s, make_uv_sphere(1.f, 24, 48), glossy_metal(0.3f), Mat4f(1.f));
    add(s, make_plane(12.f, 2), lambert(0.5f), glm::translate(Mat4f(1.f), Vec3f(0, -1, 0)));
    Mat4f box = glm::translate(Mat4f(1.f), Vec3f(0.8f, 2.2f, 1.2f)) *
                glm::rotate(Mat4f(1.f), kPi, Vec3f(1, 0, 0));
    add(s, make_plane(softbox_side, 1), emitter(radiance), box);
    if (sky)
        s.environment =
            std::make_shared<EnvironmentMap>(EnvironmentMap::constant(Color3f(0.05f, 0.07f, 0.1f)));
    return s;
}

Camera front_camera() {
    return Camera::look_at(Vec3f(0, 0.3f, 4), Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
}

// Light-only, BSDF-only and MIS agree within 4σ (the mean over 6 seeds each), with
// indirect light (floor ↔ sphere) and an environment sharing the light distribution.
TEST(AreaLights, StrategiesAgree) {
    Scene s = softbox_scene(0.8f, 20.f, true);
    // [0] MIS, [1] light sampling only, [2] BSDF sampling only.
    const std::array<test::SeedMean, 3> e = test::beauty_means_by_strategy(s, front_camera());
    for (int k = 1; k < 3; ++k) {
        double tol = 4.0 * std::sqrt(e[0].se * e[0].se + e[k].se * e[k].se) + 1e-4 * e[0].mean;
        EXPECT_NEAR(e[k].mean, e[0].mean, tol) << "strategy " << k << " se " << e[k].se;
    }
    EXPECT_GT(e[0].mean, 0.01);
}

double rel_mse(const Image &img, const Image &ref) {
    double sum = 0;
    for (size_t i = 0; i < img.data().size(); ++i) {
        double r = ref.data()[i], v = img.data()[i];
        sum += (v - r) * (v - r) / (r * r + 1e-2);
    }
    return sum / double(img.data().size());
}

// The look-dev case of issue 9: a glossy sphere under a small softbox at 64 spp has at
// least 10× lower relative MSE with light sampling + MIS than with BSDF sampling alone.
TEST(AreaLights, SoftboxConvergesTenTimesFasterThanBsdfSampling) {
    Scene s = softbox_scene(0.3f, 60.f, false);
    RenderOptions o;
    o.width = o.height = 32;
    o.max_depth = 2;
    o.spp = 1024;
    o.seed = 99;
    Image ref = render(s, front_camera(), o).beauty;
    o.spp = 64;
    o.seed = 0;
    double mis = rel_mse(render(s, front_camera(), o).beauty, ref);
    o.env_strategy = EnvStrategy::BsdfOnly;
    double bsdf = rel_mse(render(s, front_camera(), o).beauty, ref);
    std::printf("relMSE at 64 spp: MIS %.3e, BSDF only %.3e, ratio %.1f\n", mis, bsdf, bsdf / mis);
    EXPECT_GT(bsdf, 10.0 * mis);
}

TEST(AreaLights, IdenticalForAnyThreadCount) {
    Scene s = softbox_scene(0.5f, 20.f, true);
    s.lights.push_back(Light::point(Vec3f(-2, 3, 2), Color3f(5.f)));
    RenderOptions o;
    o.width = 40;
    o.height = 30;
    o.spp = 8;
    o.threads = 1;
    Image a = render(s, front_camera(), o).beauty;
    o.threads = 2;
    o.tile_size = 7;
    Image b = render(s, front_camera(), o).beauty;
    ASSERT_EQ(a.data().size(), b.data().size());
    EXPECT_EQ(std::memcmp(a.data().data(), b.data().data(), a.data().size() * sizeof(Float)), 0);
}

}  // namespace
}  // namespace microsculpt
