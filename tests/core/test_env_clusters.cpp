// tests/core/test_env_clusters.cpp — the environment clusters of light_candidates()
// (edit/light_select.h) against hand-made lat-long maps with known bright spots. The
// oracle is written from DESIGN §2's mapping and the texels' exact solid angles; it does
// not call the environment map's own direction or sampling code.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "edit/light_select.h"
#include "scene/envmap.h"
#include "scene/scene.h"

using namespace microsculpt;

namespace {

constexpr int kW = 256, kH = 128;

/// A square block of `side` texels with top-left texel (x0, y0) set to `value`.
struct Spot {
    int x0, y0, side;
    float value;
    /// Direction of the block's centre: DESIGN §2 inverted (u = φ/2π with
    /// φ = atan2(d.x, −d.z), v = θ/π with cosθ = d.y).
    Vec3f direction() const {
        double u = (x0 + 0.5 * side) / kW, v = (y0 + 0.5 * side) / kH;
        double phi = 2 * M_PI * u, theta = M_PI * v;
        return Vec3f(float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
                     float(-std::sin(theta) * std::cos(phi)));
    }
    /// ∫ L dω over the block: value × the exact solid angle of its texel rows.
    double power() const {
        double sum = 0;
        for (int y = y0; y < y0 + side; ++y)
            sum +=
                side * (2 * M_PI / kW) * (std::cos(M_PI * y / kH) - std::cos(M_PI * (y + 1) / kH));
        return sum * value;
    }
};

Scene scene_with_spots(const std::vector<Spot> &spots) {
    Image img(kW, kH, 3, 0.f);
    for (const Spot &s : spots)
        for (int y = s.y0; y < s.y0 + s.side; ++y)
            for (int x = s.x0; x < s.x0 + s.side; ++x) img.set_rgb(x, y, Color3f(s.value));
    Scene scene;
    scene.environment = std::make_shared<EnvironmentMap>(img);
    return scene;
}

double angle_deg(const Vec3f &a, const Vec3f &b) {
    return std::acos(
               std::clamp(double(glm::dot(glm::normalize(a), glm::normalize(b))), -1.0, 1.0)) *
           180 / M_PI;
}

std::vector<LightCandidate> environment_candidates(const Scene &scene, int samples) {
    LightSelectOptions o;
    o.env_samples = samples;
    std::vector<LightCandidate> all = light_candidates(scene, o);
    std::vector<LightCandidate> env;
    for (const LightCandidate &c : all)
        if (c.kind == LightCandidate::Kind::Environment) env.push_back(c);
    EXPECT_EQ(all.size(), env.size());  // no punctual lights in these scenes
    return env;
}

}  // namespace

TEST(EnvClusters, TwoSpotsGiveTwoClustersAtTheirDirectionsWithTheirPower) {
    const Spot bright{64, 40, 2, 2000.f}, dim{180, 80, 2, 500.f};
    Scene scene = scene_with_spots({bright, dim});
    const int m = 4096;
    std::vector<LightCandidate> c = environment_candidates(scene, m);
    ASSERT_EQ(c.size(), 2u);
    // Sorted by power, brightest first; indices 0, 1.
    EXPECT_EQ(c[0].index, 0);
    EXPECT_EQ(c[1].index, 1);
    EXPECT_LT(angle_deg(c[0].direction, bright.direction()), 1.0);
    EXPECT_LT(angle_deg(c[1].direction, dim.direction()), 1.0);
    // The clusters' power is ∫ L dω of each spot (the bilinear filter moves a little energy
    // into neighbouring rows of another sinθ: a few per cent at most).
    EXPECT_NEAR(c[0].irradiance.x / bright.power(), 1.0, 0.05);
    EXPECT_NEAR(c[1].irradiance.x / dim.power(), 1.0, 0.05);
    EXPECT_EQ(c[0].irradiance.x, c[0].irradiance.y);  // grey stays grey
    // The samples split in proportion to the power. (Not all M land in a cluster: the
    // sampling table gives the cells beside a spot probability where the bilinear lookup
    // is 0 there, and black samples are dropped — 12% here.)
    const int n = c[0].samples + c[1].samples;
    EXPECT_GT(n, m * 8 / 10);
    EXPECT_LE(n, m);
    EXPECT_EQ(c[0].total_samples, m);
    double share = double(c[0].samples) / n;
    double expected = bright.power() / (bright.power() + dim.power());
    EXPECT_NEAR(share, expected, 4 * std::sqrt(expected * (1 - expected) / n));
}

TEST(EnvClusters, SpotsCloserThanTheClusterAngleMerge) {
    // 3 texels apart in u at the equator: 4.2°, inside the 10° cluster angle.
    const Spot a{100, 63, 1, 1000.f}, b{103, 63, 1, 1000.f};
    std::vector<LightCandidate> merged = environment_candidates(scene_with_spots({a, b}), 2048);
    ASSERT_EQ(merged.size(), 1u);
    Vec3f mid = glm::normalize(a.direction() + b.direction());
    EXPECT_LT(angle_deg(merged[0].direction, mid), 1.0);
    EXPECT_NEAR(merged[0].irradiance.x / (a.power() + b.power()), 1.0, 0.05);
    // 20 texels apart (28°): two clusters of equal power.
    const Spot far{120, 63, 1, 1000.f};
    std::vector<LightCandidate> split = environment_candidates(scene_with_spots({a, far}), 2048);
    ASSERT_EQ(split.size(), 2u);
    EXPECT_NEAR(split[0].irradiance.x / split[1].irradiance.x, 1.0, 0.15);
    double da = std::min(angle_deg(split[0].direction, a.direction()),
                         angle_deg(split[1].direction, a.direction()));
    double df = std::min(angle_deg(split[0].direction, far.direction()),
                         angle_deg(split[1].direction, far.direction()));
    EXPECT_LT(da, 1.0);
    EXPECT_LT(df, 1.0);
}

TEST(EnvClusters, BlackEnvironmentHasNoCandidatesAndTheSeedIsFixed) {
    EXPECT_TRUE(environment_candidates(scene_with_spots({}), 256).empty());
    Scene scene = scene_with_spots({{10, 30, 3, 50.f}, {200, 100, 2, 80.f}});
    std::vector<LightCandidate> a = environment_candidates(scene, 512);
    std::vector<LightCandidate> b = environment_candidates(scene, 512);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].direction, b[i].direction);
        EXPECT_EQ(a[i].samples, b[i].samples);
    }
}
