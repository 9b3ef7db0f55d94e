// tests/core/test_bsdf.cpp — tests of the glTF metallic-roughness BSDF (render/bsdf.h):
// chi² of GltfBxDF::sample against pdf in the local frame and of BSDF::sample through
// random shading frames in world space, sample/eval/pdf consistency, reciprocity, white
// furnace and energy bounds estimated by importance sampling with a t-test style bound,
// the roughness-independent diffuse part against a quadrature of 1 − F, and a fuzz test
// that no input produces NaN, Inf or a non-positive sample pdf.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "render/bsdf.h"
#include "stats/chi2.h"
#include "util/frame.h"
#include "util/rng.h"
#include "util/sampling.h"

namespace microsculpt {
namespace {

constexpr double kPiD = 3.14159265358979323846;

Vec3f direction_deg(double theta_deg, double phi_deg) {
    double t = theta_deg * kPiD / 180.0, p = phi_deg * kPiD / 180.0;
    return Vec3f(Float(std::sin(t) * std::cos(p)), Float(std::sin(t) * std::sin(p)),
                 Float(std::cos(t)));
}

Vec3f random_unit(PCG32 &rng) { return sample_uniform_sphere(rng.next_2d()); }

/// A random right-handed orthonormal frame.
Frame random_frame(PCG32 &rng) {
    Vec3f z = random_unit(rng);
    return Frame::from_xz(random_unit(rng), z);
}

/// A frame that puts `center` on the equator of the chi² grid (regular cells there).
Frame equator_view(const Vec3f &center) {
    Vec3f helper = std::abs(center.y) < 0.9f ? Vec3f(0, 1, 0) : Vec3f(1, 0, 0);
    return Frame::from_z(glm::normalize(glm::cross(center, helper)));
}

struct MaterialConfig {
    Color3f base_color;
    Float metallic, roughness, strength;
    double theta_deg, phi_deg;
    int res_theta = 40, ires = 12;
};

std::string describe(const MaterialConfig &c) {
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "base (%.2f %.2f %.2f) metallic %.2f roughness %.2f aniso %.2f "
                  "wo (%g, %g)",
                  c.base_color.x, c.base_color.y, c.base_color.z, c.metallic, c.roughness,
                  c.strength, c.theta_deg, c.phi_deg);
    return buf;
}

const Color3f kGold(1.f, 0.78f, 0.34f);
const std::vector<MaterialConfig> kLocalConfigs = {
    {kGold, 1.f, 0.5f, 0.f, 30, 0},
    {kGold, 1.f, 0.3f, 0.8f, 60, 40, 60, 16},
    {Color3f(0.9f), 1.f, 0.7f, 0.5f, 85, 100},
    {Color3f(0.8f), 0.f, 0.4f, 0.f, 20, 0},
    {Color3f(0.9f, 0.2f, 0.1f), 0.f, 0.25f, 0.9f, 70, 200, 60, 16},
    {Color3f(0.5f), 0.f, 1.f, 0.f, 85, 0},
    {Color3f(0.6f, 0.7f, 0.2f), 0.5f, 0.5f, 0.5f, 45, 300},
    {Color3f(0.7f), 0.3f, 0.2f, 0.f, 10, 0, 80, 16},
    {Color3f(0.f), 0.f, 0.6f, 0.f, 50, 60},
    {kGold, 1.f, 0.15f, 1.f, 75, 20, 80, 16},
    {Color3f(0.3f, 0.5f, 0.9f), 0.8f, 0.8f, 0.3f, 0, 0},
    {Color3f(0.95f), 0.f, 0.15f, 0.f, 40, 120, 100, 16},
};
const std::vector<MaterialConfig> kWorldConfigs = {
    {kGold, 1.f, 0.5f, 0.7f, 40, 10},
    {Color3f(0.8f), 0.f, 0.6f, 0.f, 75, 80},
    {Color3f(0.4f, 0.8f, 0.3f), 0.5f, 0.45f, 1.f, 60, 230},
    {Color3f(0.9f), 0.f, 0.4f, 0.6f, 85, 0},
    {Color3f(1.f), 1.f, 0.8f, 0.f, 20, 0},
    {Color3f(0.2f, 0.3f, 0.9f), 0.2f, 0.7f, 0.4f, 0, 0},
};
const int kChi2Tests = int(kLocalConfigs.size() + kWorldConfigs.size());

stats::Chi2Options chi2_options(const MaterialConfig &c, const std::string &tag) {
    stats::Chi2Options opts;
    opts.res_theta = c.res_theta;
    opts.integration_res = c.ires;
    opts.sample_count = 300000;
    opts.test_count = kChi2Tests;
    opts.dump_path = ::testing::TempDir() + "chi2_bsdf_" + tag + ".txt";
    return opts;
}

void report(const char *what, const MaterialConfig &c, const stats::Chi2Result &r) {
    std::printf("  %s %s: p = %.4f, dof = %d, integral = %.5f\n", what, describe(c).c_str(),
                r.p_value, r.dof, r.pdf_integral);
}

TEST(Bsdf, SampleChi2LocalFrame) {
    for (size_t i = 0; i < kLocalConfigs.size(); ++i) {
        const MaterialConfig &c = kLocalConfigs[i];
        GltfBxDF bxdf(c.base_color, c.metallic, c.roughness, c.strength);
        Vec3f wo = direction_deg(c.theta_deg, c.phi_deg);
        // The specular peak near the mirror direction goes to the grid's equator.
        Frame view = equator_view(Vec3f(-wo.x, -wo.y, wo.z));
        PCG32 rng(200 + i);
        stats::Chi2Result r = stats::chi2_sphere(
            [&](int) -> std::optional<Vec3f> {
                Float u_lobe = rng.next_float();
                std::optional<BSDFSample> s = bxdf.sample(wo, u_lobe, rng.next_2d());
                if (!s) return std::nullopt;
                return view.to_local(s->wi);
            },
            [&](const Vec3f &v) { return double(bxdf.pdf(wo, view.to_world(v))); },
            chi2_options(c, "local_" + std::to_string(i)));
        report("local", c, r);
        EXPECT_TRUE(r.passed) << describe(c) << ": " << r.message;
    }
}

TEST(Bsdf, SampleChi2WorldFrame) {
    PCG32 frames(99);
    for (size_t i = 0; i < kWorldConfigs.size(); ++i) {
        const MaterialConfig &c = kWorldConfigs[i];
        BSDF bsdf(random_frame(frames),
                  GltfBxDF(c.base_color, c.metallic, c.roughness, c.strength));
        Vec3f wo = bsdf.frame().to_world(direction_deg(c.theta_deg, c.phi_deg));
        PCG32 rng(300 + i);
        stats::Chi2Result r = stats::chi2_sphere(
            [&](int) -> std::optional<Vec3f> {
                Float u_lobe = rng.next_float();
                std::optional<BSDFSample> s = bsdf.sample(wo, u_lobe, rng.next_2d());
                if (!s) return std::nullopt;
                return s->wi;
            },
            [&](const Vec3f &w) { return double(bsdf.pdf(wo, w)); },
            chi2_options(c, "world_" + std::to_string(i)));
        report("world", c, r);
        EXPECT_TRUE(r.passed) << describe(c) << ": " << r.message;
    }
}

bool near_rel(const Color3f &a, const Color3f &b, Float rel) {
    for (int k = 0; k < 3; ++k)
        if (!(std::abs(a[k] - b[k]) <= rel * std::max(std::abs(a[k]), std::abs(b[k])) + 1e-12f))
            return false;
    return true;
}

TEST(Bsdf, SampleAgreesWithEvalAndPdf) {
    PCG32 rng(17);
    int checked = 0;
    for (int i = 0; i < 20000; ++i) {
        GltfBxDF bxdf(Color3f(rng.next_float(), rng.next_float(), rng.next_float()),
                      rng.next_float(), rng.next_float(), rng.next_float());
        Vec3f wo = sample_uniform_hemisphere(rng.next_2d());
        Float u_lobe = rng.next_float();
        std::optional<BSDFSample> s = bxdf.sample(wo, u_lobe, rng.next_2d());
        if (!s) continue;
        ++checked;
        ASSERT_TRUE(near_rel(s->f, bxdf.eval(wo, s->wi), 1e-4f)) << i;
        ASSERT_TRUE(near_rel(s->f_specular, bxdf.eval_specular(wo, s->wi), 1e-4f)) << i;
        ASSERT_NEAR(s->pdf, bxdf.pdf(wo, s->wi), 1e-4f * s->pdf) << i;
        ASSERT_EQ(s->lobe,
                  u_lobe < bxdf.spec_probability(wo) ? LobeFlags::Glossy : LobeFlags::Diffuse);
    }
    EXPECT_GT(checked, 15000);

    // Through the world-space wrapper: wo and wi are rotated back and forth, so allow for
    // the rounding of the frame (~1e-7). That error is amplified by 1 / |wo + wi| in the
    // half vector, so near-opposite grazing pairs are skipped (roughness >= 0.3 keeps the
    // lobes wide compared with the rest).
    int world_checked = 0;
    for (int i = 0; i < 20000; ++i) {
        BSDF bsdf(random_frame(rng),
                  GltfBxDF(Color3f(rng.next_float(), rng.next_float(), rng.next_float()),
                           rng.next_float(), 0.3f + 0.7f * rng.next_float(), rng.next_float()));
        Vec3f wo = bsdf.frame().to_world(sample_uniform_hemisphere(rng.next_2d()));
        std::optional<BSDFSample> s = bsdf.sample(wo, rng.next_float(), rng.next_2d());
        if (!s) continue;
        if (bsdf.frame().to_local(s->wi).z < 1e-3f || glm::length(wo + s->wi) < 0.05f) continue;
        ++world_checked;
        ASSERT_TRUE(near_rel(s->f, bsdf.eval(wo, s->wi), 1e-3f)) << i;
        ASSERT_TRUE(near_rel(s->f_specular, bsdf.eval_specular(wo, s->wi), 1e-3f)) << i;
        ASSERT_NEAR(s->pdf, bsdf.pdf(wo, s->wi), 1e-3f * s->pdf) << i;
        ASSERT_NEAR(glm::length(s->wi), 1.f, 1e-5f);
    }
    EXPECT_GT(world_checked, 15000);
}

// eval_pdf (one half vector, one D) is what next-event estimation calls; it must give the
// bits of the separate eval() and pdf() calls, in the local frame and through the
// world-space wrapper, including pairs below the horizon (all zero).
TEST(Bsdf, EvalPdfEqualsSeparateCalls) {
    PCG32 rng(29);
    int nonzero = 0;
    for (int i = 0; i < 20000; ++i) {
        GltfBxDF bxdf(Color3f(rng.next_float(), rng.next_float(), rng.next_float()),
                      rng.next_float(), rng.next_float(), rng.next_float());
        Vec3f wo = sample_uniform_hemisphere(rng.next_2d());
        Vec3f wi = sample_uniform_sphere(rng.next_2d());
        Color3f f_spec, f_spec_ref;
        Float pdf;
        Color3f f = bxdf.eval_pdf(wo, wi, &f_spec, &pdf);
        Color3f f_ref = bxdf.eval(wo, wi, &f_spec_ref);
        ASSERT_EQ(f, f_ref) << i;
        ASSERT_EQ(f_spec, f_spec_ref) << i;
        ASSERT_EQ(pdf, bxdf.pdf(wo, wi)) << i;
        BSDF bsdf(random_frame(rng), bxdf);
        Vec3f wo_w = bsdf.frame().to_world(wo), wi_w = bsdf.frame().to_world(wi);
        f = bsdf.eval_pdf(wo_w, wi_w, &f_spec, &pdf);
        f_ref = bsdf.eval(wo_w, wi_w, &f_spec_ref);
        ASSERT_EQ(f, f_ref) << i;
        ASSERT_EQ(f_spec, f_spec_ref) << i;
        ASSERT_EQ(pdf, bsdf.pdf(wo_w, wi_w)) << i;
        if (pdf > 0 && !is_black(f)) ++nonzero;
    }
    EXPECT_GT(nonzero, 8000);  // about half the pairs have wi above the horizon
}

TEST(Bsdf, Reciprocity) {
    // Metal: F(wo·wm) with wo·wm = wi·wm; dielectric: the Lambert weight 1 − F(wo·wm) has
    // the same symmetry, so glTF's fresnel_mix is reciprocal too.
    PCG32 rng(23);
    for (Float metallic : {1.f, 0.f, 0.4f}) {
        for (int i = 0; i < 20000; ++i) {
            GltfBxDF bxdf(Color3f(rng.next_float(), rng.next_float(), rng.next_float()), metallic,
                          rng.next_float(), rng.next_float());
            Vec3f wo = sample_uniform_hemisphere(rng.next_2d());
            Vec3f wi = sample_uniform_hemisphere(rng.next_2d());
            ASSERT_TRUE(near_rel(bxdf.eval(wo, wi), bxdf.eval(wi, wo), 1e-5f))
                << "metallic " << metallic << " sample " << i;
            ASSERT_TRUE(near_rel(bxdf.eval_specular(wo, wi), bxdf.eval_specular(wi, wo), 1e-5f));
        }
    }
}

struct Estimate {
    double mean = 0, std_error = 0;
};

/// Running mean and standard error of i.i.d. estimates.
class Accumulator {
  public:
    void add(double x) {
        m_sum += x;
        m_sum2 += x * x;
    }
    Estimate estimate(int n) const {
        Estimate e;
        e.mean = m_sum / n;
        e.std_error = std::sqrt(std::max(0.0, m_sum2 / n - e.mean * e.mean) / (n - 1));
        return e;
    }

  private:
    double m_sum = 0, m_sum2 = 0;
};

/// Directional albedos ∫ g_k(f) cosθi dωi of `bxdf` at wo for every g_k, by importance
/// sampling with n samples shared by all g_k: the mean of g_k(f)·cosθi/pdf (failed
/// samples count as 0) and its standard error.
using SampleFunction = std::function<double(const BSDFSample &)>;

std::vector<Estimate> albedos(const GltfBxDF &bxdf, const Vec3f &wo, int n, uint64_t seed,
                              const std::vector<SampleFunction> &g) {
    PCG32 rng(seed);
    std::vector<Accumulator> acc(g.size());
    for (int i = 0; i < n; ++i) {
        Float u_lobe = rng.next_float();
        std::optional<BSDFSample> s = bxdf.sample(wo, u_lobe, rng.next_2d());
        for (size_t k = 0; k < g.size(); ++k) acc[k].add(s ? g[k](*s) * s->wi.z / s->pdf : 0.0);
    }
    std::vector<Estimate> out;
    for (const Accumulator &a : acc) out.push_back(a.estimate(n));
    return out;
}

Estimate albedo(const GltfBxDF &bxdf, const Vec3f &wo, int n, uint64_t seed,
                const SampleFunction &g) {
    return albedos(bxdf, wo, n, seed, {g})[0];
}

double red(const BSDFSample &s) { return s.f.x; }
double specular_red(const BSDFSample &s) { return s.f_specular.x; }

const std::vector<double> kFurnaceAngles = {0, 15, 30, 45, 60, 75, 85, 89};

TEST(Bsdf, WhiteFurnaceConductor) {
    // baseColor 1 and metallic 1 make F = 1: the albedo is the GGX lobe's energy after
    // masking, ≤ 1 everywhere, and ≥ 0.95 for α ≤ 0.1 and θo ≤ 60° (the missing energy
    // is only multiple scattering, a few tenths of a percent there).
    struct Rough {
        Float roughness, strength;
    };
    const std::vector<Rough> roughs = {{0.f, 0.f}, {0.1f, 0.f},  {0.3f, 0.f},  {0.5f, 0.f},
                                       {1.f, 0.f}, {0.3f, 0.8f}, {0.15f, 1.f}, {0.6f, 0.5f}};
    int seed = 0;
    for (const Rough &r : roughs) {
        GltfBxDF bxdf(Color3f(1.f), 1.f, r.roughness, r.strength);
        Float ax = bxdf.distribution().alpha_x(), ay = bxdf.distribution().alpha_y();
        std::printf("  conductor alpha (%.3g, %.3g):", ax, ay);
        for (double theta : kFurnaceAngles) {
            Vec3f wo = direction_deg(theta, 30);
            Estimate e = albedo(bxdf, wo, 100000, 500 + seed++, red);
            std::printf(" %g:%.4f", theta, e.mean);
            EXPECT_LE(e.mean, 1.0 + 3.0 * e.std_error + 1e-6)
                << "alpha (" << ax << ", " << ay << ") theta " << theta;
            if (std::max(ax, ay) <= 0.1f && theta <= 60)
                EXPECT_GE(e.mean, 0.95) << "alpha (" << ax << ", " << ay << ") theta " << theta;
        }
        std::printf("\n");
    }
}

TEST(Bsdf, ConductorAlbedoMatchesCosineSampling) {
    // An estimate that does not use the BSDF's own pdf: cosine-weighted directions and
    // eval() only. Both estimators are unbiased, so they agree within their errors.
    for (Float roughness : {0.6f, 0.9f}) {
        GltfBxDF bxdf(Color3f(1.f), 1.f, roughness, 0.4f);
        for (double theta : {20.0, 70.0}) {
            Vec3f wo = direction_deg(theta, 45);
            Estimate vndf = albedo(bxdf, wo, 100000, 77, red);
            PCG32 rng(78);
            Accumulator acc;
            const int n = 200000;
            for (int i = 0; i < n; ++i) {
                Vec3f wi = sample_cosine_hemisphere(rng.next_2d());
                acc.add(wi.z > 0 ? kPiD * bxdf.eval(wo, wi).x : 0.0);
            }
            Estimate cosine = acc.estimate(n);
            double mean = cosine.mean, se = cosine.std_error;
            std::printf(
                "  conductor roughness %.1f theta %g: VNDF %.4f +- %.4f, "
                "cosine %.4f +- %.4f\n",
                roughness, theta, vndf.mean, vndf.std_error, mean, se);
            EXPECT_NEAR(vndf.mean, mean, 4.0 * std::hypot(vndf.std_error, se));
        }
    }
}

/// ∫ F_schlick(0.04, wo·h(wi)) cosθi/π dωi by the midpoint rule on a θ × φ grid: the
/// cosine-weighted average Fresnel that the Lambert base loses.
double average_fresnel(const Vec3f &wo) {
    const int nt = 400, np = 800;
    double sum = 0;
    for (int i = 0; i < nt; ++i) {
        double t = (i + 0.5) * 0.5 * kPiD / nt;
        for (int j = 0; j < np; ++j) {
            double p = (j + 0.5) * 2 * kPiD / np;
            Vec3f wi(Float(std::sin(t) * std::cos(p)), Float(std::sin(t) * std::sin(p)),
                     Float(std::cos(t)));
            Vec3f h = glm::normalize(wo + wi);
            sum += fresnel_schlick(0.04f, glm::dot(wo, h)) * std::cos(t) * std::sin(t);
        }
    }
    return sum * (0.5 * kPiD / nt) * (2 * kPiD / np) / kPiD;
}

TEST(Bsdf, DiffusePartIsRoughnessIndependent) {
    // The Lambert part (1 − metallic)(1 − F(wo·wm)) ρ/π has directional albedo
    // ρ (1 − F̄(wo)), F̄ the cosine-weighted mean Fresnel, whatever the roughness.
    // Estimated with cosine-weighted wi (weight π f_diffuse); the tolerance is 4 standard
    // errors (two-sided false-failure rate 6e-5) plus the quadrature error (< 1e-5).
    const Float rho = 0.7f;
    const int n = 100000;
    for (double theta : {0.0, 45.0, 80.0, 89.0}) {
        Vec3f wo = direction_deg(theta, 10);
        double expected = rho * (1.0 - average_fresnel(wo));
        std::vector<double> means;
        for (Float roughness : {0.05f, 0.5f, 1.f}) {
            GltfBxDF bxdf(Color3f(rho), 0.f, roughness, 0.3f);
            PCG32 rng(31);
            Accumulator acc;
            for (int i = 0; i < n; ++i) {
                Vec3f wi = sample_cosine_hemisphere(rng.next_2d());
                acc.add(wi.z > 0 ? kPiD * double(bxdf.eval(wo, wi).y - bxdf.eval_specular(wo, wi).y)
                                 : 0.0);
            }
            double mean = acc.estimate(n).mean, se = acc.estimate(n).std_error;
            means.push_back(mean);
            EXPECT_NEAR(mean, expected, 4.0 * se + 1e-5)
                << "theta " << theta << " roughness " << roughness;
        }
        std::printf(
            "  diffuse albedo theta %g: expected rho(1-Fbar) = %.5f, measured %.5f "
            "%.5f %.5f\n",
            theta, expected, means[0], means[1], means[2]);
        // Same wi for every roughness: only the cancellation f − f_specular differs.
        EXPECT_NEAR(means[0], means[2], 1e-3 * expected);
    }
}

TEST(Bsdf, DielectricEnergy) {
    // Dielectric over Lambert, baseColor 1. glTF's fresnel_mix weights the Lambert base by
    // 1 − F(wo·wm) per wi, which does not subtract what the specular lobe reflects: the
    // sum exceeds 1 at grazing wo for smooth lobes (about 1.84 at 89° for roughness
    // 0.05). What the model does guarantee, and what is checked here:
    //  - the specular part (F ≤ 1 pointwise) is at most the F = 1 conductor's albedo E_c;
    //  - so the total is at most E_c + ρ(1 − F̄) (the diffuse part, measured exactly in
    //    DiffusePartIsRoughnessIndependent);
    //  - up to θo = 45° the total stays ≤ 1.01 for every roughness.
    // Every bound is a one-sided t-test: estimate ≤ bound + 3 standard errors.
    const int n = 100000;
    std::vector<double> diffuse;  // ρ(1 − F̄(wo)) per angle, roughness-independent
    for (double theta : kFurnaceAngles)
        diffuse.push_back(1.0 - average_fresnel(direction_deg(theta, 0)));
    int seed = 0;
    for (Float roughness : {0.05f, 0.3f, 0.6f, 1.f}) {
        GltfBxDF dielectric(Color3f(1.f), 0.f, roughness, 0.f);
        GltfBxDF conductor(Color3f(1.f), 1.f, roughness, 0.f);
        std::printf("  dielectric roughness %.2f (theta:total/specular):", roughness);
        for (size_t a = 0; a < kFurnaceAngles.size(); ++a) {
            double theta = kFurnaceAngles[a];
            Vec3f wo = direction_deg(theta, 0);
            std::vector<Estimate> e = albedos(dielectric, wo, n, 900 + seed, {red, specular_red});
            const Estimate &total = e[0], &spec = e[1];
            Estimate cond = albedo(conductor, wo, n, 1900 + seed, red);
            ++seed;
            std::printf(" %g:%.4f/%.4f", theta, total.mean, spec.mean);
            double spec_error = std::hypot(spec.std_error, cond.std_error);
            EXPECT_LE(spec.mean, cond.mean + 3.0 * spec_error)
                << "roughness " << roughness << " theta " << theta;
            EXPECT_LE(total.mean,
                      cond.mean + diffuse[a] + 3.0 * std::hypot(total.std_error, cond.std_error))
                << "roughness " << roughness << " theta " << theta;
            if (theta <= 45)
                EXPECT_LE(total.mean, 1.01 + 3.0 * total.std_error)
                    << "roughness " << roughness << " theta " << theta;
        }
        std::printf("\n");
    }
}

TEST(Bsdf, FuzzNeverProducesNaN) {
    PCG32 rng(2024);
    auto pick = [&](Float special) {
        Float u = rng.next_float();
        return u < 0.15f ? special : rng.next_float();
    };
    auto nasty_direction = [&]() {
        Float u = rng.next_float();
        if (u < 0.05f) return Vec3f(0, 0, 1);
        if (u < 0.1f) return glm::normalize(Vec3f(1.f, rng.next_float() - 0.5f, 0.f));
        if (u < 0.2f)
            return glm::normalize(
                Vec3f(rng.next_float() - 0.5f, rng.next_float() - 0.5f, 1e-7f * rng.next_float()));
        return random_unit(rng);
    };
    int samples = 0;
    for (int i = 0; i < 100000; ++i) {
        Color3f base(pick(0.f), pick(1.f), pick(0.f));
        Float metallic = pick(rng.next_float() < 0.5f ? 0.f : 1.f);
        GltfBxDF bxdf(base, metallic, pick(0.f), pick(1.f));
        Vec3f wo = nasty_direction(), wi = nasty_direction();
        Color3f f = bxdf.eval(wo, wi), fs = bxdf.eval_specular(wo, wi);
        Float pdf = bxdf.pdf(wo, wi);
        ASSERT_TRUE(is_finite(f) && f.x >= 0 && f.y >= 0 && f.z >= 0) << i;
        ASSERT_TRUE(is_finite(fs) && fs.x >= 0 && fs.y >= 0 && fs.z >= 0) << i;
        ASSERT_TRUE(is_finite(pdf) && pdf >= 0) << i;
        ASSERT_TRUE(is_finite(bxdf.albedo()));
        Float p = bxdf.spec_probability(wo);
        ASSERT_TRUE(p >= 0 && p <= 1) << i;
        Float u_lobe = rng.next_float();
        if (std::optional<BSDFSample> s = bxdf.sample(wo, u_lobe, rng.next_2d())) {
            ++samples;
            ASSERT_TRUE(is_finite(s->wi) && s->wi.z > 0) << i;
            ASSERT_TRUE(is_finite(s->f) && is_finite(s->f_specular)) << i;
            ASSERT_TRUE(is_finite(s->pdf) && s->pdf > 0) << i;
        }
        BSDF bsdf(random_frame(rng), bxdf);
        Vec3f wo_w = bsdf.frame().to_world(wo), wi_w = bsdf.frame().to_world(wi);
        ASSERT_TRUE(is_finite(bsdf.eval(wo_w, wi_w)));
        ASSERT_TRUE(is_finite(bsdf.eval_specular(wo_w, wi_w)));
        Float pdf_w = bsdf.pdf(wo_w, wi_w);
        ASSERT_TRUE(is_finite(pdf_w) && pdf_w >= 0);
        Float u_lobe_w = rng.next_float();
        if (std::optional<BSDFSample> s = bsdf.sample(wo_w, u_lobe_w, rng.next_2d())) {
            ASSERT_TRUE(is_finite(s->wi) && is_finite(s->f) && s->pdf > 0 && is_finite(s->pdf))
                << i;
            ASSERT_GT(glm::dot(s->wi, bsdf.frame().z), 0.f) << i;
        }
        // Directions on or below the shading horizon give nothing.
        Vec3f below =
            bsdf.frame().to_world(glm::normalize(Vec3f(wi.x, wi.y, -std::abs(wi.z) - 0.01f)));
        ASSERT_TRUE(is_black(bsdf.eval(wo_w, below)));
        ASSERT_EQ(bsdf.pdf(wo_w, below), 0.f);
        ASSERT_FALSE(bsdf.sample(below, 0.5f, Vec2f(0.5f)).has_value());
    }
    EXPECT_GT(samples, 50000);
}

TEST(Bsdf, LobeSelectionAndAlbedo) {
    GltfBxDF metal(kGold, 1.f, 0.4f, 0.f), dielectric(Color3f(0.5f), 0.f, 0.4f, 0.f);
    GltfBxDF black(Color3f(0.f), 0.f, 0.4f, 0.f), mixed(Color3f(0.8f), 0.5f, 0.4f, 0.f);
    Vec3f wo = direction_deg(30, 0);
    EXPECT_EQ(metal.spec_probability(wo), 1.f);  // no diffuse lobe at all
    EXPECT_EQ(black.spec_probability(wo), 1.f);
    // Dielectric at 30°: ws = F(0.04, cos30°) ≈ 0.0401, wd = 0.5 (1 − ws): p ≈ 0.074.
    Float ws = fresnel_schlick(0.04f, wo.z), wd = 0.5f * (1 - ws);
    EXPECT_NEAR(dielectric.spec_probability(wo), ws / (ws + wd), 1e-6f);
    // White dielectric at normal incidence: 0.04 / (0.04 + 0.96) is clamped up to 0.05.
    GltfBxDF white(Color3f(1.f), 0.f, 0.4f, 0.f);
    EXPECT_EQ(white.spec_probability(Vec3f(0, 0, 1)), 0.05f);
    Float pm = mixed.spec_probability(wo);
    EXPECT_TRUE(pm > 0.05f && pm < 0.95f) << pm;
    // albedo(): (1 − metallic)(1 − 0.04) baseColor + mix(0.04, baseColor, metallic).
    EXPECT_NEAR(dielectric.albedo().x, 0.96f * 0.5f + 0.04f, 1e-6f);
    EXPECT_NEAR(metal.albedo().z, kGold.z, 1e-6f);
    EXPECT_NEAR(mixed.albedo().y, 0.5f * 0.96f * 0.8f + 0.5f * (0.04f + 0.8f), 1e-6f);
}

}  // namespace
}  // namespace microsculpt
