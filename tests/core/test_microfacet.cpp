// tests/core/test_microfacet.cpp — tests of the anisotropic GGX distribution
// (render/microfacet.h): normalization of D and of the visible-normal distribution by
// deterministic quadrature, closed-form values of D and Λ and their orientation (alpha_x
// acts along x), masking bounds, the KHR roughness mapping, and chi² tests of the Heitz
// 2018 visible-normal sampler against d_visible. The chi² harness itself (tail
// probability, rejection of a wrong pdf) is checked here too, since the VNDF tests are
// the first to rely on it.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "render/microfacet.h"
#include "stats/chi2.h"
#include "util/frame.h"
#include "util/rng.h"

namespace microsculpt {
namespace {

constexpr double kPiD = 3.14159265358979323846;

Vec3f direction_deg(double theta_deg, double phi_deg) {
    double t = theta_deg * kPiD / 180.0, p = phi_deg * kPiD / 180.0;
    return Vec3f(Float(std::sin(t) * std::cos(p)), Float(std::sin(t) * std::sin(p)),
                 Float(std::cos(t)));
}

/// ∫ f(m) dω over the upper hemisphere, by the midpoint rule in (ψ, φ) with the
/// parametrization m = normalize(ax tanψ cosφ, ay tanψ sinφ, 1). Points on the plane
/// z = 1 have dω = dX dY / |p|³, and dX dY = ax ay r dr dφ with r = tanψ,
/// dr = dψ / cos²ψ. The grid follows the lobe's own scale, so very narrow and very
/// anisotropic lobes are resolved while every point is still a deterministic node.
double integrate_stretched(double ax, double ay, int n_psi, int n_phi,
                           const std::function<double(const Vec3f &)> &f) {
    double sum = 0;
    double dpsi = 0.5 * kPiD / n_psi, dphi = 2.0 * kPiD / n_phi;
    for (int i = 0; i < n_psi; ++i) {
        double psi = (i + 0.5) * dpsi;
        double r = std::tan(psi);
        double dr = dpsi / sqr(std::cos(psi));
        for (int j = 0; j < n_phi; ++j) {
            double phi = (j + 0.5) * dphi;
            double x = ax * r * std::cos(phi), y = ay * r * std::sin(phi);
            double len = std::sqrt(x * x + y * y + 1.0);
            Vec3f m(Float(x / len), Float(y / len), Float(1.0 / len));
            double domega = ax * ay * r * dr * dphi / (len * len * len);
            sum += f(m) * domega;
        }
    }
    return sum;
}

/// ∫ f(m) dω over the upper hemisphere on a plain uniform θ × φ grid (dω = sinθ dθ dφ).
double integrate_theta_phi(int n_theta, int n_phi, const std::function<double(const Vec3f &)> &f) {
    double sum = 0;
    double dtheta = 0.5 * kPiD / n_theta, dphi = 2.0 * kPiD / n_phi;
    for (int i = 0; i < n_theta; ++i) {
        double theta = (i + 0.5) * dtheta;
        for (int j = 0; j < n_phi; ++j) {
            double phi = (j + 0.5) * dphi;
            Vec3f m(Float(std::sin(theta) * std::cos(phi)), Float(std::sin(theta) * std::sin(phi)),
                    Float(std::cos(theta)));
            sum += f(m) * std::sin(theta) * dtheta * dphi;
        }
    }
    return sum;
}

const std::vector<std::pair<Float, Float>> kAlphaPairs = {
    {0.02f, 0.5f},  {0.5f, 0.02f}, {0.3f, 0.3f},  {1.f, 1.f},
    {0.05f, 0.05f}, {0.1f, 0.25f}, {0.7f, 0.15f}, {GGX::kMinAlpha * 10, 0.02f}};

const std::vector<Vec3f> kViewDirections = {direction_deg(0, 0),    direction_deg(30, 20),
                                            direction_deg(60, 135), direction_deg(85, 0),
                                            direction_deg(85, 90),  direction_deg(89, 250)};

TEST(Microfacet, DistributionIsNormalized) {
    // The integrand D(m) cosθm dω is sinψ cosψ dψ dφ / π in the stretched parametrization,
    // so the midpoint rule is accurate to ~1e-6 here; float evaluation adds ~1e-7.
    for (auto [ax, ay] : kAlphaPairs) {
        GGX ggx(ax, ay);
        double integral = integrate_stretched(
            ax, ay, 256, 512, [&](const Vec3f &m) { return double(ggx.d(m)) * m.z; });
        std::printf("  int D cos: alpha = (%g, %g): %.7f\n", ax, ay, integral);
        EXPECT_NEAR(integral, 1.0, 1e-4) << "alpha = (" << ax << ", " << ay << ")";
    }
    // An independent plain θ × φ grid for lobes wide enough to resolve with it.
    for (auto [ax, ay] : {std::pair<Float, Float>{0.3f, 0.3f}, {1.f, 1.f}, {0.5f, 0.25f}}) {
        GGX ggx(ax, ay);
        double integral =
            integrate_theta_phi(2000, 1000, [&](const Vec3f &m) { return double(ggx.d(m)) * m.z; });
        EXPECT_NEAR(integral, 1.0, 1e-4) << "theta-phi grid, alpha = (" << ax << ", " << ay << ")";
    }
}

TEST(Microfacet, VisibleDistributionIsNormalized) {
    // ∫ d_visible(w, m) dm = 1 holds only if Λ is the Smith Λ of this D: it checks the
    // pair. The max(0, w·m) kink limits the midpoint rule to ~1e-5 on this grid.
    double worst = 0;
    for (auto [ax, ay] : kAlphaPairs) {
        GGX ggx(ax, ay);
        for (const Vec3f &w : kViewDirections) {
            double integral = integrate_stretched(
                ax, ay, 256, 512, [&](const Vec3f &m) { return double(ggx.d_visible(w, m)); });
            worst = std::max(worst, std::abs(integral - 1.0));
            EXPECT_NEAR(integral, 1.0, 5e-4) << "alpha = (" << ax << ", " << ay << "), w = (" << w.x
                                             << ", " << w.y << ", " << w.z << ")";
        }
    }
    std::printf("  int d_visible: worst |integral - 1| = %.2e\n", worst);
    // w below the surface is mirrored: the integral stays 1.
    GGX ggx(0.2f, 0.6f);
    Vec3f below = -direction_deg(50, 30);
    double integral = integrate_stretched(
        0.2, 0.6, 256, 512, [&](const Vec3f &m) { return double(ggx.d_visible(below, m)); });
    EXPECT_NEAR(integral, 1.0, 5e-4);
}

TEST(Microfacet, ClosedFormValuesAndOrientation) {
    GGX ggx(0.1f, 0.4f);
    // D(n) = 1 / (π αx αy).
    EXPECT_NEAR(ggx.d(Vec3f(0, 0, 1)), 1.0 / (kPiD * 0.1 * 0.4), 1e-3);
    // At slope αx along x (and αy along y) the stretched radius is 1: D = |p|⁴ / (4π αx αy)
    // with |p|² = 1 + α². This pins alpha_x to x and alpha_y to y.
    for (int axis = 0; axis < 2; ++axis) {
        double a = axis == 0 ? 0.1 : 0.4;
        Vec3f m = glm::normalize(axis == 0 ? Vec3f(-0.1f, 0, 1) : Vec3f(0, -0.4f, 1));
        double expected = sqr(1.0 + a * a) / (4.0 * kPiD * 0.1 * 0.4);
        EXPECT_NEAR(ggx.d(m) / expected, 1.0, 1e-5) << "axis " << axis;
    }
    // The lobe is narrow along x: tilting the normal along x drops D faster than along y.
    Vec3f tilt_x = direction_deg(10, 0), tilt_y = direction_deg(10, 90);
    EXPECT_LT(ggx.d(tilt_x), 0.2f * ggx.d(tilt_y));
    EXPECT_EQ(ggx.d(Vec3f(0, 0, -1)), 0.f);

    // Λ = (−1 + sqrt(1 + α(φ)² tan²θ)) / 2 with α(φ)² = cos²φ αx² + sin²φ αy².
    for (double theta : {0.0, 20.0, 45.0, 70.0, 85.0, 89.9}) {
        for (double phi : {0.0, 30.0, 90.0, 200.0}) {
            Vec3f w = direction_deg(theta, phi);
            double t = theta * kPiD / 180, p = phi * kPiD / 180;
            double a2 = sqr(std::cos(p) * 0.1) + sqr(std::sin(p) * 0.4);
            double expected = 0.5 * (-1.0 + std::sqrt(1.0 + a2 * sqr(std::tan(t))));
            EXPECT_NEAR(ggx.lambda(w), expected, 1e-5 * (1 + expected))
                << "theta " << theta << " phi " << phi;
        }
    }
    EXPECT_EQ(ggx.g1(Vec3f(1, 0, 0)), 0.f);
    EXPECT_EQ(ggx.g1(Vec3f(0, 0, 1)), 1.f);
}

TEST(Microfacet, LambdaIsSymmetricInTheSignOfW) {
    PCG32 rng(7);
    for (int i = 0; i < 10000; ++i) {
        GGX ggx(0.001f + rng.next_float(), 0.001f + rng.next_float());
        Vec3f w = glm::normalize(
            Vec3f(2 * rng.next_float() - 1, 2 * rng.next_float() - 1, 2 * rng.next_float() - 1));
        ASSERT_EQ(ggx.lambda(w), ggx.lambda(-w));
        ASSERT_EQ(ggx.lambda(w), ggx.lambda(Vec3f(w.x, w.y, -w.z)));
        ASSERT_EQ(ggx.lambda(w), ggx.lambda(Vec3f(-w.x, -w.y, w.z)));
    }
}

TEST(Microfacet, MaskingIsBounded) {
    PCG32 rng(11);
    for (int i = 0; i < 100000; ++i) {
        Float ax = i % 10 == 0 ? GGX::kMinAlpha : rng.next_float();
        Float ay = i % 7 == 0 ? GGX::kMinAlpha : rng.next_float();
        GGX ggx(ax, ay);
        Vec3f wo = glm::normalize(
            Vec3f(2 * rng.next_float() - 1, 2 * rng.next_float() - 1, rng.next_float()));
        Vec3f wi = glm::normalize(
            Vec3f(2 * rng.next_float() - 1, 2 * rng.next_float() - 1, rng.next_float()));
        Float g1o = ggx.g1(wo), g1i = ggx.g1(wi), g = ggx.g(wo, wi);
        ASSERT_TRUE(g1o >= 0 && g1o <= 1) << g1o;
        ASSERT_TRUE(g1i >= 0 && g1i <= 1) << g1i;
        ASSERT_TRUE(g >= 0 && g <= std::min(g1o, g1i)) << g;
        ASSERT_TRUE(is_finite(ggx.lambda(wo)) || wo.z == 0);
    }
}

TEST(Microfacet, KhrRoughnessMapping) {
    GGX iso = ggx_from_khr(0.5f, 0.f);
    EXPECT_FLOAT_EQ(iso.alpha_x(), 0.25f);
    EXPECT_FLOAT_EQ(iso.alpha_y(), 0.25f);
    GGX full = ggx_from_khr(0.5f, 1.f);
    EXPECT_FLOAT_EQ(full.alpha_x(), 0.25f);  // along the groove: α
    EXPECT_FLOAT_EQ(full.alpha_y(), 1.f);    // along the stretch direction: 1
    GGX half = ggx_from_khr(0.5f, 0.5f);
    EXPECT_FLOAT_EQ(half.alpha_y(), 0.25f + 0.25f * 0.75f);  // mix(α, 1, strength²)
    GGX smooth = ggx_from_khr(0.f, 0.f);
    EXPECT_EQ(smooth.alpha_x(), GGX::kMinAlpha);
    EXPECT_EQ(smooth.alpha_y(), GGX::kMinAlpha);
    GGX rough = ggx_from_khr(1.f, 0.3f);
    EXPECT_FLOAT_EQ(rough.alpha_x(), 1.f);
    EXPECT_FLOAT_EQ(rough.alpha_y(), 1.f);
}

TEST(Microfacet, SampleVisibleReturnsVisibleUnitNormals) {
    PCG32 rng(3);
    for (int i = 0; i < 100000; ++i) {
        GGX ggx(i % 5 == 0 ? GGX::kMinAlpha : rng.next_float(), rng.next_float());
        Vec3f w = glm::normalize(
            Vec3f(2 * rng.next_float() - 1, 2 * rng.next_float() - 1, 2 * rng.next_float() - 1));
        Vec2f u = rng.next_2d();
        Vec3f wm = ggx.sample_visible(w, u);
        ASSERT_TRUE(is_finite(wm));
        ASSERT_NEAR(glm::length(wm), 1.f, 1e-5f);
        ASSERT_GT(wm.z, 0.f);
        // Below-surface w is mirrored first, so w and −w draw the same normal.
        if (w.z != 0) ASSERT_EQ(ggx.sample_visible(-w, u), wm) << i;
    }
}

struct VndfConfig {
    Float ax, ay;
    double theta_deg, phi_deg;
    bool below = false;  // query with the mirrored (below-surface) w
    int res_theta = 40, ires = 12;
};

const std::vector<VndfConfig> kVndfIsotropic = {{0.3f, 0.3f, 0, 0},
                                                {0.3f, 0.3f, 45, 30},
                                                {1.f, 1.f, 60, 0},
                                                {0.05f, 0.05f, 30, 0, false, 80, 16},
                                                {0.02f, 0.02f, 70, 300, false, 100, 16},
                                                {0.5f, 0.5f, 85, 45},
                                                {0.8f, 0.8f, 89, 170}};
const std::vector<VndfConfig> kVndfAnisotropic = {{0.02f, 0.5f, 0, 0, false, 60, 16},
                                                  {0.02f, 0.5f, 60, 30, false, 60, 16},
                                                  {0.5f, 0.02f, 85, 0, false, 60, 16},
                                                  {0.5f, 0.02f, 45, 90, false, 60, 16},
                                                  {0.1f, 0.25f, 85, 135},
                                                  {0.8f, 0.2f, 75, 200},
                                                  {0.3f, 0.6f, 50, 30, true}};
const int kVndfTests = int(kVndfIsotropic.size() + kVndfAnisotropic.size());

/// A frame that puts `center` on the equator of the chi² grid, where its cells are the
/// most regular (the cosθ × φ grid degenerates at the poles).
Frame equator_view(const Vec3f &center) {
    Vec3f helper = std::abs(center.y) < 0.9f ? Vec3f(0, 1, 0) : Vec3f(1, 0, 0);
    return Frame::from_z(glm::normalize(glm::cross(center, helper)));
}

stats::Chi2Result run_vndf_chi2(const VndfConfig &c, int index, int test_count) {
    GGX ggx(c.ax, c.ay);
    Vec3f w = direction_deg(c.theta_deg, c.phi_deg);
    if (c.below) w = -w;
    Vec3f wu = c.below ? -w : w;
    Frame view = equator_view(glm::normalize(Vec3f(0, 0, 1) + wu));
    PCG32 rng(1000 + index);
    stats::Chi2Options opts;
    opts.res_theta = c.res_theta;
    opts.integration_res = c.ires;
    opts.sample_count = 500000;
    opts.test_count = test_count;
    opts.dump_path = ::testing::TempDir() + "chi2_vndf_" + std::to_string(index) + ".txt";
    return stats::chi2_sphere(
        [&](int) -> std::optional<Vec3f> {
            return view.to_local(ggx.sample_visible(w, rng.next_2d()));
        },
        [&](const Vec3f &v) { return double(ggx.d_visible(w, view.to_world(v))); }, opts);
}

void check_vndf_configs(const std::vector<VndfConfig> &configs, int offset) {
    for (size_t i = 0; i < configs.size(); ++i) {
        const VndfConfig &c = configs[i];
        stats::Chi2Result r = run_vndf_chi2(c, offset + int(i), kVndfTests);
        std::printf(
            "  VNDF alpha = (%g, %g), wo = (%g deg, %g deg)%s: p = %.4f, dof = %d, "
            "integral = %.5f\n",
            c.ax, c.ay, c.theta_deg, c.phi_deg, c.below ? " below" : "", r.p_value, r.dof,
            r.pdf_integral);
        EXPECT_TRUE(r.passed) << r.message;
    }
}

TEST(Microfacet, SampleVisibleChi2Isotropic) { check_vndf_configs(kVndfIsotropic, 0); }

TEST(Microfacet, SampleVisibleChi2Anisotropic) {
    check_vndf_configs(kVndfAnisotropic, int(kVndfIsotropic.size()));
}

TEST(Microfacet, Chi2RejectsAWrongDensity) {
    // The same sampler against the density of a 10% rougher lobe, and against a density
    // scaled by 0.9: the harness must reject both.
    GGX ggx(0.3f, 0.3f), wrong(0.33f, 0.33f);
    Vec3f w = direction_deg(40, 0);
    Frame view = equator_view(Vec3f(0, 0, 1));
    stats::Chi2Options opts;
    opts.sample_count = 200000;
    PCG32 rng(5);
    auto sampler = [&](int) -> std::optional<Vec3f> {
        return view.to_local(ggx.sample_visible(w, rng.next_2d()));
    };
    stats::Chi2Result shape = stats::chi2_sphere(
        sampler, [&](const Vec3f &v) { return double(wrong.d_visible(w, view.to_world(v))); },
        opts);
    EXPECT_FALSE(shape.passed);
    EXPECT_LT(shape.p_value, 1e-6);
    stats::Chi2Result scale = stats::chi2_sphere(
        sampler, [&](const Vec3f &v) { return 0.9 * ggx.d_visible(w, view.to_world(v)); }, opts);
    EXPECT_FALSE(scale.passed);
    EXPECT_NEAR(scale.pdf_integral, 0.9, 2e-3);
}

/// Reference χ² upper tail for even dof = 2k: Q = e^{−x/2} Σ_{j<k} (x/2)^j / j!,
/// summed in log space so large dof do not overflow.
double chi2_survival_even(double x, int dof) {
    double h = 0.5 * x, max_log = -1e300;
    std::vector<double> logs;
    for (int j = 0; j < dof / 2; ++j) {
        logs.push_back(j * std::log(h) - std::lgamma(j + 1.0) - h);
        max_log = std::max(max_log, logs.back());
    }
    double sum = 0;
    for (double l : logs) sum += std::exp(l - max_log);
    return std::exp(max_log) * sum;
}

TEST(Microfacet, Chi2SurvivalMatchesClosedForms) {
    EXPECT_NEAR(stats::chi2_survival(3.0, 2), std::exp(-1.5), 1e-12);
    for (double x : {0.01, 0.5, 3.841458820694124, 10.0, 40.0})
        EXPECT_NEAR(stats::chi2_survival(x, 1), std::erfc(std::sqrt(0.5 * x)), 1e-12) << x;
    for (int dof : {4, 10, 40, 600, 3000}) {
        for (double ratio : {0.5, 0.9, 1.0, 1.1, 1.3}) {
            double x = ratio * dof, ref = chi2_survival_even(x, dof);
            EXPECT_NEAR(stats::chi2_survival(x, dof), ref, 1e-10 + 1e-8 * ref)
                << "dof " << dof << " x " << x;
        }
    }
    EXPECT_EQ(stats::chi2_survival(0.0, 5), 1.0);
}

}  // namespace
}  // namespace microsculpt
