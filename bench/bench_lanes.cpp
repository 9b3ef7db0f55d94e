// bench/bench_lanes.cpp — `microsculpt bench lanes`: nanoseconds per query of the batch kernels
// (sample_bsdfs and eval_pdf_bsdfs of render/bsdf.h, the batch EnvironmentMap::eval_pdf and
// ::sample, Distribution2D's batch sample) at
// each lane width util/simd.h offers on this CPU, against the scalar calls, in one run. The
// machine is shared, so the variants alternate inside every round (scalar, SSE2, AVX2,
// scalar, ...) and each prints the median and the best of its rounds, with the ratio of
// medians to SSE2. One thread; the queries are random glossy and diffuse BSDFs with wo above
// the horizon, eval wi from the BSDF's own samples, and uniform directions on the map
// (the studio map when ../shared/data is there, else a synthetic 1024 × 512 one).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "bench/bench.h"
#include "bench_common.h"
#include "render/bsdf.h"
#include "scene/envmap.h"
#include "util/image_io.h"
#include "util/rng.h"
#include "util/sampling.h"
#include "util/simd.h"

namespace microsculpt::bench {

namespace {

std::vector<BSDFSampleQuery> random_sample_queries(int n, uint64_t seed) {
    PCG32 rng(seed);
    std::vector<BSDFSampleQuery> q;
    for (int k = 0; k < n; ++k) {
        const Frame frame = Frame::from_xz(sample_uniform_sphere(rng.next_2d()),
                                           sample_uniform_sphere(rng.next_2d()));
        const Vec3f local = sample_uniform_hemisphere(rng.next_2d());
        const Color3f base(rng.next_float(), rng.next_float(), rng.next_float());
        const GltfBxDF bxdf(base, rng.next_float() < 0.5f ? 1.f : 0.f, rng.next_float(),
                            rng.next_float(), 1.f);
        q.push_back(BSDFSampleQuery{BSDF(frame, bxdf), frame.to_world(local), rng.next_float(),
                                    rng.next_2d()});
    }
    return q;
}

Image synthetic_map() {
    Image img(1024, 512, 3);
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 1024; ++x)
            img.set_rgb(x, y,
                        Color3f(0.2f + 0.001f * float(x), 0.5f, 0.1f + 0.01f * float(y % 97)));
    return img;
}

struct Variant {
    const char *name;
    simd::Level level;  ///< Scalar: the scalar calls
};

/// Prints one line per variant of `pass` (n queries): median and best ns per query over
/// `rounds`, and the ratio of SSE2's median to the variant's.
void time_variants(const char *label, const std::vector<Variant> &variants, int rounds, int n,
                   int repeats, const std::function<void(simd::Level)> &pass) {
    std::vector<std::vector<double>> ns(variants.size());
    for (int r = 0; r < rounds; ++r)
        for (size_t v = 0; v < variants.size(); ++v) {
            simd::set_level(variants[v].level == simd::Level::Scalar ? simd::Level::Sse2
                                                                     : variants[v].level);
            const auto t0 = Clock::now();
            for (int k = 0; k < repeats; ++k) pass(variants[v].level);
            ns[v].push_back(seconds_since(t0) * 1e9 / (double(n) * repeats));
        }
    std::vector<double> median(variants.size());
    for (size_t v = 0; v < variants.size(); ++v) {
        std::sort(ns[v].begin(), ns[v].end());
        median[v] = ns[v][ns[v].size() / 2];
    }
    const double sse2 = median[1];
    std::printf("  %s\n", label);
    for (size_t v = 0; v < variants.size(); ++v)
        std::printf("    %-6s %7.1f ns/query median, %7.1f best (%d rounds), SSE2 / this %.2fx\n",
                    variants[v].name, median[v], ns[v].front(), rounds, sse2 / median[v]);
}

}  // namespace

int run_lanes_bench(const LanesBenchOptions &o) {
    const int n = std::max(8, o.queries), rounds = std::max(1, o.rounds);
    const int repeats = std::max(1, 400000 / n);  // ~0.4M queries per timed pass
    std::vector<Variant> variants = {{"scalar", simd::Level::Scalar}, {"sse2", simd::Level::Sse2}};
    const simd::Level before = simd::set_level(simd::Level::Avx2);
    if (simd::level() == simd::Level::Avx2) variants.push_back({"avx2", simd::Level::Avx2});
    std::printf("bench lanes: %d queries per batch, 1 thread, kernels %s (default lanes: %s)\n", n,
                variants.size() > 2 ? "scalar / sse2 / avx2" : "scalar / sse2 (no AVX2)",
                simd::level_name(before));

    const std::vector<BSDFSampleQuery> sq = random_sample_queries(n, 1);
    const size_t count = size_t(n);
    std::vector<std::optional<BSDFSample>> samples(count);
    time_variants("BSDF sample (sample_bsdfs)", variants, rounds, n, repeats, [&](simd::Level l) {
        if (l == simd::Level::Scalar)
            for (int k = 0; k < n; ++k)
                samples[size_t(k)] = sq[size_t(k)].bsdf.sample(
                    sq[size_t(k)].wo, sq[size_t(k)].u_lobe, sq[size_t(k)].u);
        else
            sample_bsdfs(sq.data(), size_t(n), samples.data());
    });

    std::vector<BSDFEvalQuery> eq;
    for (size_t k = 0; k < sq.size(); ++k) {
        const auto s = sq[k].bsdf.sample(sq[k].wo, sq[k].u_lobe, sq[k].u);
        eq.push_back(BSDFEvalQuery{&sq[k].bsdf, sq[k].wo, s ? s->wi : sq[k].bsdf.frame().z});
    }
    std::vector<Color3f> f(count), fs(count);
    std::vector<Float> pdf(count);
    time_variants("BSDF eval + pdf (eval_pdf_bsdfs)", variants, rounds, n, repeats,
                  [&](simd::Level l) {
                      if (l == simd::Level::Scalar)
                          for (size_t k = 0; k < eq.size(); ++k)
                              f[k] = eq[k].bsdf->eval_pdf(eq[k].wo, eq[k].wi, &fs[k], &pdf[k]);
                      else
                          eval_pdf_bsdfs(eq.data(), eq.size(), f.data(), fs.data(), pdf.data());
                  });

    const std::string path = o.env_path.empty() ? shared_studio_map() : o.env_path;
    const EnvironmentMap env(path.empty() ? synthetic_map() : read_image(path));
    PCG32 rng(3);
    std::vector<Vec3f> dirs(count);
    for (Vec3f &d : dirs) d = sample_uniform_sphere(rng.next_2d());
    char label[160];
    std::snprintf(label, sizeof label, "environment eval + pdf (batch eval_pdf), %dx%d %s map",
                  env.image().width(), env.image().height(), path.empty() ? "synthetic" : "studio");
    time_variants(label, variants, rounds, n, repeats, [&](simd::Level l) {
        if (l == simd::Level::Scalar)
            for (size_t k = 0; k < dirs.size(); ++k) f[k] = env.eval_pdf(dirs[k], &pdf[k]);
        else
            env.eval_pdf(dirs.data(), dirs.size(), f.data(), pdf.data());
    });

    // The light samples of the map: its table (Distribution2D over the texels' luminance
    // × sin θ, as EnvironmentMap builds it, here from the texel values) and the whole
    // EnvironmentMap::sample batch. The scalar variant calls sample(u) one at a time, SSE2
    // the staged batch, AVX2 the table's lanes.
    const Image &img = env.image();
    std::vector<Float> weights(size_t(img.width()) * size_t(img.height()));
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            weights[size_t(y) * size_t(img.width()) + size_t(x)] =
                luminance(img.rgb(x, y)) * std::sin(kPi * (Float(y) + 0.5f) / Float(img.height()));
    const Distribution2D table(weights, img.width(), img.height());
    std::vector<Vec2f> us(count), uv(count);
    std::vector<int> rows(count);
    std::vector<Vec3f> upper(count);
    for (size_t k = 0; k < count; ++k) {
        us[k] = rng.next_2d();
        upper[k] = sample_uniform_sphere(rng.next_2d());
    }
    std::snprintf(label, sizeof label, "environment table sample (Distribution2D batch), %dx%d",
                  img.width(), img.height());
    time_variants(label, variants, rounds, n, repeats, [&](simd::Level l) {
        if (l == simd::Level::Scalar)
            for (size_t k = 0; k < count; ++k) uv[k] = table.sample(us[k], &pdf[k]);
        else
            table.sample(us.data(), count, uv.data(), pdf.data(), rows.data());
    });
    std::vector<std::optional<EnvironmentSample>> env_samples(count);
    EnvironmentMap::SampleScratch scratch;
    time_variants("environment light sample (batch EnvironmentMap::sample)", variants, rounds, n,
                  repeats, [&](simd::Level l) {
                      if (l == simd::Level::Scalar)
                          for (size_t k = 0; k < count; ++k)
                              env_samples[k] = env.sample(us[k], upper[k]);
                      else
                          env.sample(us.data(), upper.data(), count, env_samples.data(), &scratch);
                  });
    simd::set_level(before);
    return 0;
}

}  // namespace microsculpt::bench
