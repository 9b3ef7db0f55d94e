// tests/core/test_bsdf_batch.cpp — sample_bsdfs and eval_pdf_bsdfs (core/render/src/bsdf_batch.cpp,
// SIMD lanes) against BSDF::sample and BSDF::eval_pdf bit for bit, at each lane width the
// build and the CPU have (SSE2's 4 and AVX2's 8, util/simd.h), and the polynomial
// sine/cosine of util/poly_fit.h that both use against libm.
//
// The queries cover what the integrator hands the batch and what it could: random
// materials (metals, dielectrics, specular weight 0, roughness from the GGX floor to 1,
// anisotropy 0 to 1), random frames, wo in every direction (below the shading horizon
// and on it too), u on the stratum edges (0, 0.5, the largest float below 1) where the
// concentric map and the quadrant split change branch, u_lobe at the lobe probability,
// and NaN / Inf inputs. The oracle is the scalar code path; the two share no lane code.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "render/bsdf.h"
#include "stats/simd_levels.h"
#include "util/poly_fit.h"
#include "util/rng.h"
#include "util/sampling.h"

namespace microsculpt {
namespace {

bool same_bits(const void *a, const void *b, size_t n) { return std::memcmp(a, b, n) == 0; }

bool same_sample(const std::optional<BSDFSample> &a, const std::optional<BSDFSample> &b) {
    if (a.has_value() != b.has_value()) return false;
    if (!a) return true;
    return same_bits(&a->wi, &b->wi, sizeof a->wi) && same_bits(&a->f, &b->f, sizeof a->f) &&
           same_bits(&a->f_specular, &b->f_specular, sizeof a->f_specular) &&
           same_bits(&a->pdf, &b->pdf, sizeof a->pdf) && a->lobe == b->lobe;
}

Float edge_or_random(PCG32 &rng) {
    static const Float edges[] = {0.f, 0.5f, 0.25f, 0.75f, 0.125f, kOneMinusEpsilon};
    if (rng.next_float() < 0.1f) return edges[rng.next_u32() % 6];
    return rng.next_float();
}

GltfBxDF random_material(PCG32 &rng) {
    const Color3f base(rng.next_float(), rng.next_float(), rng.next_float());
    const Float metallic = rng.next_float() < 0.3f   ? 1.f
                           : rng.next_float() < 0.5f ? 0.f
                                                     : rng.next_float();
    const Float roughness = rng.next_float() < 0.1f ? 0.f : rng.next_float();
    const Float anisotropy = rng.next_float() < 0.3f ? 0.f : rng.next_float();
    const Float specular = rng.next_float() < 0.1f ? 0.f : 1.f;
    return GltfBxDF(base, metallic, roughness, anisotropy, specular);
}

std::vector<BSDFSampleQuery> random_queries(size_t n, uint64_t seed) {
    PCG32 rng(seed);
    std::vector<BSDFSampleQuery> q;
    q.reserve(n);
    for (size_t k = 0; k < n; ++k) {
        const Vec3f z = sample_uniform_sphere(rng.next_2d());
        const Frame frame = Frame::from_xz(sample_uniform_sphere(rng.next_2d()), z);
        Vec3f wo = sample_uniform_sphere(rng.next_2d());
        if (rng.next_float() < 0.02f) wo = frame.to_world(Vec3f(1.f, 0.f, 0.f));  // horizon
        if (rng.next_float() < 0.05f) wo = frame.z;                               // normal
        const GltfBxDF bxdf = random_material(rng);
        Float u_lobe = edge_or_random(rng);
        if (rng.next_float() < 0.05f) {
            // Exactly at the lobe probability, where `<` decides.
            u_lobe = bxdf.spec_probability(frame.to_local(wo));
        }
        q.push_back(BSDFSampleQuery{BSDF(frame, bxdf), wo, u_lobe,
                                    Vec2f(edge_or_random(rng), edge_or_random(rng))});
    }
    return q;
}

int count_differing(const std::vector<BSDFSampleQuery> &q, size_t n) {
    std::vector<std::optional<BSDFSample>> out(n + 1);
    BSDFSample sentinel;
    sentinel.pdf = -1.f;
    out[n] = sentinel;
    sample_bsdfs(q.data(), n, out.data());
    int differing = 0;
    for (size_t k = 0; k < n; ++k)
        differing += !same_sample(out[k], q[k].bsdf.sample(q[k].wo, q[k].u_lobe, q[k].u));
    EXPECT_TRUE(out[n].has_value() && out[n]->pdf == -1.f) << "written past n";
    return differing;
}

TEST(BsdfBatch, BothWidthsRunWhereTheCpuHasAvx2) {
    // Otherwise the loops over test::simd_levels() below would test the 4-lane path only.
    const std::vector<simd::Level> levels = test::simd_levels();
    ASSERT_FALSE(levels.empty());
    EXPECT_EQ(levels.front(), simd::Level::Sse2);
#if defined(__x86_64__)  // where core/CMakeLists.txt builds the AVX2 kernels
    EXPECT_EQ(levels.size(), test::cpu_has_avx2() ? 2u : 1u);
#endif
}

TEST(BsdfBatch, EqualsScalarBitForBit) {
    const std::vector<BSDFSampleQuery> q = random_queries(40000, 7);
    int valid = 0, glossy = 0;
    for (const BSDFSampleQuery &e : q)
        if (auto s = e.bsdf.sample(e.wo, e.u_lobe, e.u)) {
            ++valid;
            glossy += s->lobe == LobeFlags::Glossy;
        }
    // Both lobes and both outcomes must be exercised for the comparison to mean much.
    EXPECT_GT(valid, 15000);
    EXPECT_GT(glossy, 5000);
    EXPECT_GT(valid - glossy, 5000);
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        EXPECT_EQ(count_differing(q, q.size()), 0);
        // Partial groups: n mod 8 goes to a group of four and then the scalar path, n mod 4
        // to the scalar path, the rest to the widest lanes.
        for (size_t n : {0, 1, 3, 5, 7, 8, 9, 12, 13, 15, 17, 39997})
            EXPECT_EQ(count_differing(q, n), 0) << n;
    }
}

TEST(BsdfBatch, EvalPdfEqualsScalarBitForBit) {
    // wi from the BSDF's own sampling (where f and pdf are large), uniform on the sphere
    // (half below the horizon), on the horizon, equal to wo and opposite to it.
    const std::vector<BSDFSampleQuery> s = random_queries(40000, 9);
    PCG32 rng(10);
    std::vector<BSDFEvalQuery> q;
    for (const BSDFSampleQuery &e : s) {
        Vec3f wi = sample_uniform_sphere(rng.next_2d());
        const Float pick = rng.next_float();
        if (pick < 0.4f) {
            if (auto bs = e.bsdf.sample(e.wo, e.u_lobe, e.u)) wi = bs->wi;
        } else if (pick < 0.42f) {
            wi = e.bsdf.frame().to_world(Vec3f(0.f, 1.f, 0.f));
        } else if (pick < 0.44f) {
            wi = e.wo;
        } else if (pick < 0.45f) {
            wi = -e.wo;
        }
        q.push_back(BSDFEvalQuery{&e.bsdf, e.wo, wi});
    }
    const Float nan = std::numeric_limits<Float>::quiet_NaN();
    q[1].wi = Vec3f(nan, 0.f, 1.f);
    q[6].wo = Vec3f(0.f, std::numeric_limits<Float>::infinity(), 0.f);
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        for (size_t n : {q.size(), size_t(0), size_t(1), size_t(6), size_t(8), size_t(13),
                         size_t(15), size_t(17), q.size() - 3}) {
            std::vector<Color3f> f(n + 1, Color3f(-1.f)), fs(n + 1, Color3f(-1.f));
            std::vector<Float> pdf(n + 1, -1.f);
            eval_pdf_bsdfs(q.data(), n, f.data(), fs.data(), pdf.data());
            int differing = 0, nonzero = 0;
            for (size_t k = 0; k < n; ++k) {
                Color3f g, gs;
                Float p;
                g = q[k].bsdf->eval_pdf(q[k].wo, q[k].wi, &gs, &p);
                differing += !same_bits(&g, &f[k], sizeof g) ||
                             !same_bits(&gs, &fs[k], sizeof gs) ||
                             !same_bits(&p, &pdf[k], sizeof p);
                nonzero += p > 0;
            }
            EXPECT_EQ(differing, 0) << n;
            if (n == q.size()) EXPECT_GT(nonzero, 10000);
            EXPECT_EQ(pdf[n], -1.f) << "written past n";
        }
    }
}

TEST(BsdfBatch, NonFiniteInputsGiveNoSample) {
    std::vector<BSDFSampleQuery> q = random_queries(8, 11);
    const Float nan = std::numeric_limits<Float>::quiet_NaN();
    const Float inf = std::numeric_limits<Float>::infinity();
    q[0].wo = Vec3f(nan, 0.f, 1.f);
    q[1].wo = Vec3f(0.f, 0.f, inf);
    q[2].wo = Vec3f(0.f);
    q[3].wo = -q[3].bsdf.frame().z;  // below the shading horizon
    q[4].wo = q[4].bsdf.frame().z;
    q[5].wo = q[5].bsdf.frame().z;
    q[6].wo = q[6].bsdf.frame().z;
    q[7].wo = q[7].bsdf.frame().z;
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        std::vector<std::optional<BSDFSample>> out(q.size());
        sample_bsdfs(q.data(), q.size(), out.data());
        for (int k = 0; k < 4; ++k) EXPECT_FALSE(out[size_t(k)].has_value()) << k;
        for (size_t k = 0; k < q.size(); ++k)
            EXPECT_TRUE(same_sample(out[k], q[k].bsdf.sample(q[k].wo, q[k].u_lobe, q[k].u))) << k;
    }
}

TEST(BsdfBatch, ChangingOneLaneInputChangesOnlyThatLane) {
    // Lanes must not leak into each other: perturbing query 2 or 6 of a group of eight (one
    // group of 8 lanes, or two of 4) changes that output and leaves the others bit-identical.
    for (simd::Level level : test::simd_levels()) {
        test::SimdLevel lanes(level);
        SCOPED_TRACE(simd::level_name(level));
        for (size_t changed : {2, 6}) {
            std::vector<BSDFSampleQuery> q = random_queries(8, 13);
            for (BSDFSampleQuery &e : q) e.wo = e.bsdf.frame().z;  // all valid
            std::vector<std::optional<BSDFSample>> a(8), b(8);
            sample_bsdfs(q.data(), 8, a.data());
            q[changed].u = Vec2f(q[changed].u.x * 0.5f, q[changed].u.y);
            sample_bsdfs(q.data(), 8, b.data());
            for (size_t k = 0; k < 8; ++k)
                EXPECT_EQ(same_sample(a[k], b[k]), k != changed) << changed << " " << k;
        }
    }
}

TEST(PolyFit, SinCosMatchLibm) {
    double worst = 0;
    for (int k = 0; k <= 100000; ++k) {
        const Float u = Float(k) / 100000.f;
        Float s, c;
        poly_fit::sincos_turn(u, &s, &c);
        const double phi = 2.0 * 3.14159265358979323846 * double(u);
        worst = std::max(
            {worst, std::abs(double(s) - std::sin(phi)), std::abs(double(c) - std::cos(phi))});
        const Float x = (Float(k) / 50000.f - 1.f) * kPiOver4;
        poly_fit::sincos_eighth(x, &s, &c);
        worst = std::max({worst, std::abs(double(s) - std::sin(double(x))),
                          std::abs(double(c) - std::cos(double(x)))});
    }
    EXPECT_LT(worst, 3e-7);
    // Exact values where the quadrant split lands on an axis.
    Float s, c;
    poly_fit::sincos_turn(0.25f, &s, &c);
    EXPECT_EQ(s, 1.f);
    EXPECT_EQ(std::abs(c), 0.f);
    poly_fit::sincos_turn(0.5f, &s, &c);
    EXPECT_EQ(c, -1.f);
    EXPECT_EQ(std::abs(s), 0.f);
}

}  // namespace
}  // namespace microsculpt
