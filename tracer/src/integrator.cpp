// tracer/src/integrator.cpp — the wavefront-per-tile path tracer (see integrator.h).
#include "integrator.h"

#include <chrono>

#include "util/sampling.h"

namespace microsculpt {

namespace {

constexpr uint32_t kDimsPerVertex = 7;
constexpr int kRouletteDepth = 3;

struct PathState {
    PathState() = default;
    /// A new path: sample `index` of tile pixel `pixel`, its stream a copy of `sampler`
    /// (not yet positioned).
    PathState(int pixel_, uint32_t index_, const Sampler &sampler_)
        : pixel(pixel_), index(index_), sampler(sampler_) {}
    int pixel = 0;       ///< index into the tile
    uint32_t index = 0;  ///< its sample index within the pixel
    Color3f throughput{1.f};
    Color3f spec_weight{0.f};  ///< share of throughput that left vertex 0 specularly
    Color3f L{0.f}, L_spec{0.f};
    Float prev_pdf = 0;  ///< BSDF pdf of the ray that reached this vertex
    Vec3f prev_p{0.f};   ///< the vertex that ray left (for area-light pdfs)
    Sampler sampler;     ///< positioned at this path's (pixel, sample index)
};

/// A shadow ray's payload: the path it belongs to and what it adds when unoccluded.
struct PendingShadow {
    int path = 0;
    Color3f contrib{0.f}, contrib_spec{0.f};
};

/// A shaded path vertex that continues: what its continuation and its next-event
/// estimation need besides its BSDF and wo (those are in TileBuffers::bsdf_queries at the
/// same index), with the path's weights as they were when the vertex was reached.
struct HitVertex {
    int path = 0;
    bool first = false;  ///< vertex 0: the specular AOV takes f_specular, not spec_weight · f
    Vec3f p, ng, ns;
    Color3f throughput, spec_weight;
};

/// An environment light sample of hit vertex `hit`, deferred to the batch after the
/// shading loop, where the radiance and pdf lookups of all of them run in SIMD lanes
/// (EnvironmentMap's batch sample). Its sample values and upper normal are in
/// TileBuffers::env_u / env_upper.
struct EnvRequest {
    uint32_t hit = 0;
    Float pmf = 0;  ///< selection pmf of the environment
};

/// An emissive triangle's light sample of hit vertex `hit`, drawn after the shading loop.
struct AreaRequest {
    uint32_t hit = 0;
    uint32_t light = 0;  ///< index into AreaLights
    Float pmf = 0;       ///< its selection pmf
    Vec2f u;             ///< the sample values of its point
};

/// A light sample of hit vertex `hit` waiting for the batch BSDF evaluation: light
/// arriving along wi with incident radiance-like Li over its sampling density light_pdf
/// (selection pmf included); a delta light has light_pdf 0 and weight delta_scale
/// (1 / its selection pmf) instead.
struct PendingLight {
    uint32_t hit = 0;
    Vec3f wi;
    Color3f Li;
    Float dist = 0, light_pdf = 0, delta_scale = 0;
};

struct TileBuffers {
    std::vector<PathState> paths;
    std::vector<RayQuery> rays, shadow_queries;
    std::vector<int> active, next_active;
    std::vector<int> hit_paths;  ///< the paths of `active` whose ray hit, in its order
    std::vector<SurfaceInteraction> interactions;  ///< their hits, set up in one batch
    std::vector<PendingShadow> shadows;
    std::vector<uint8_t> blocked;
    std::vector<Vec3f> escaped_dirs;  ///< directions of the escaped rays, in `active` order
    std::vector<Color3f> escaped_L;
    std::vector<Float> escaped_pdf;
    std::vector<EnvRequest> env_requests;
    std::vector<AreaRequest> area_requests;
    std::vector<AreaSampleQuery> area_queries;  ///< area_requests as AreaLights' batch takes them
    std::vector<std::optional<AreaLightSample>> area_samples;
    std::vector<Vec2f> env_u;
    std::vector<Vec3f> env_upper;
    std::vector<std::optional<EnvironmentSample>> env_samples;
    EnvironmentMap::SampleScratch env_scratch;
    std::vector<BSDFSampleQuery> bsdf_queries;
    std::vector<HitVertex> hits;
    std::vector<std::optional<BSDFSample>> bsdf_samples;
    std::vector<BSDFEvalQuery> eval_queries;
    std::vector<PendingLight> pending;
    std::vector<Color3f> eval_f, eval_f_spec;
    std::vector<Float> eval_pdf;
    std::vector<Sampler::PixelSeeds> pixel_seeds;
    std::vector<Vec2f> film_offsets;
    std::vector<Vec2f> pixel_origins;             ///< each tile pixel's film corner (x, y)
    std::vector<const Sampler *> vertex_streams;  ///< the streams of a depth's hits
    std::vector<Float> choice_u, lobe_u, spare_u, roulette_u;  ///< their values at a dimension
    std::vector<Vec2f> dir_u;                                  ///< and their BSDF directions' pairs
    std::vector<Vec2f> choice_pairs, light_u;  ///< the light choice's u, its light's u
    std::vector<std::optional<SampledLight>> light_choices;  ///< and the light chosen
    std::vector<int> camera_pixels;                          ///< a wavefront's paths' tile pixels
    std::vector<uint32_t> camera_indices;                    ///< and sample indices
};

Color3f safe_div(const Color3f &a, const Color3f &b) {
    return Color3f(b.x > 0 ? a.x / b.x : 0.f, b.y > 0 ? a.y / b.y : 0.f, b.z > 0 ? a.z / b.z : 0.f);
}

bool usable(const Color3f &c) { return is_finite(c) && !is_black(c); }

/// The stage timer of one tile (RenderStats::stage_seconds): a lap clock read once at each
/// stage boundary of a wavefront, never per ray — about ten reads per depth against tens of
/// microseconds of work per batch. std::chrono::steady_clock because it is monotonic (a
/// lap is never negative, unlike system_clock across an NTP step) and, on Linux with a TSC
/// clocksource, clock_gettime(CLOCK_MONOTONIC) in the vDSO without a system call (48 ns
/// a read on the project's loaded VM: ≤ 2 % of a demo render's time by arithmetic). A raw
/// rdtsc would be cheaper still but needs calibration to seconds and is not guaranteed
/// invariant in every VM. Laps are kept in integer clock ticks, so the stages' sum is the
/// clock's span exactly; a stage skipped because its batch was empty (`ran` false) reads
/// no clock and leaves its time to the next stage that does.
class StageClock {
  public:
    using Clock = std::chrono::steady_clock;
    StageClock() : start_(Clock::now()), last_(start_) {}
    /// Starts the laps here: what ran since construction is the tile's set-up.
    void restart() { last_ = Clock::now(); }
    void lap(RenderStage stage, bool ran = true) {
        if (!ran) return;
        const Clock::time_point now = Clock::now();
        ticks_[size_t(stage)] += (now - last_).count();
        last_ = now;
    }
    /// Writes the laps and the whole span since construction into *stats.
    void finish(RenderStats *stats) const {
        const auto seconds = [](Clock::rep t) {
            return std::chrono::duration<double>(Clock::duration(t)).count();
        };
        for (int k = 0; k < kRenderStageCount; ++k)
            stats->stage_seconds[size_t(k)] = seconds(ticks_[size_t(k)]);
        stats->tile_seconds = seconds((last_ - start_).count());
    }

  private:
    Clock::time_point start_, last_;
    std::array<Clock::rep, kRenderStageCount> ticks_{};
};

/// Queues the light sample (wi, Li, dist, light_pdf, delta_scale) of hit vertex h for
/// the batch evaluation, unless wi is below the geometric surface.
void queue_light(const std::vector<HitVertex> &hits, uint32_t h, const Vec3f &wi, const Color3f &Li,
                 Float dist, Float light_pdf, Float delta_scale,
                 std::vector<PendingLight> *pending) {
    if (glm::dot(wi, hits[h].ng) <= 0) return;
    pending->push_back(PendingLight{h, wi, Li, dist, light_pdf, delta_scale});
}

/// Adds the shadow ray of a pending light sample given f(wo, wi), its specular part and
/// the BSDF's pdf of wi, MIS-weighted against BSDF sampling unless a delta light.
void add_light(const PendingLight &l, const HitVertex &v, EnvStrategy strategy, const Color3f &f,
               const Color3f &f_spec, Float bsdf_pdf, std::vector<RayQuery> *shadow_queries,
               std::vector<PendingShadow> *shadows) {
    // The BSDF's pdf is needed only for the MIS weight.
    const bool mis = l.light_pdf > 0 && strategy == EnvStrategy::Mis;
    Float scale = l.delta_scale;
    if (l.light_pdf > 0) {
        const Float w = mis ? power_heuristic(1, l.light_pdf, 1, bsdf_pdf) : 1.f;
        if (!(w > 0)) return;
        scale = w / l.light_pdf;
    }
    if (is_black(f)) return;
    Float cos_i = std::abs(glm::dot(l.wi, v.ns));
    PendingShadow sr;
    sr.path = v.path;
    sr.contrib = v.throughput * f * l.Li * (cos_i * scale);
    if (!usable(sr.contrib)) return;
    sr.contrib_spec =
        v.first ? f_spec * l.Li * (cos_i * scale) : v.spec_weight * f * l.Li * (cos_i * scale);
    RayQuery sq;
    sq.o = offset_ray_origin(v.p, v.ng, l.wi);
    sq.d = l.wi;
    sq.tmax = std::isinf(l.dist) ? kInfinity : l.dist * (1.f - 1e-4f);
    shadow_queries->push_back(sq);
    shadows->push_back(sr);
}

}  // namespace

void render_tile(const TracerContext &ctx, int x0, int y0, int x1, int y1, TileAccumulator *acc,
                 RenderStats *stats) {
    const RenderOptions &opts = ctx.opts;
    const EnvironmentMap *env = ctx.scene.environment.get();
    const AreaLights &area = ctx.area_lights;
    const LightSampler &lights = ctx.light_sampler;
    StageClock clock;
    const int tw = x1 - x0, th = y1 - y0, n = tw * th;
    const bool want_aovs = !opts.aovs.empty();
    acc->x0 = x0;
    acc->y0 = y0;
    acc->width = tw;
    acc->height = th;
    acc->beauty.assign(n, Color3f(0.f));
    acc->specular.assign(n, Color3f(0.f));
    if (want_aovs) {
        acc->albedo.assign(n, Color3f(0.f));
        acc->normal.assign(n, Color3f(0.f));
        acc->direction.assign(n, Color3f(0.f));
        acc->uv.assign(n, Vec2f(0.f));
        acc->depth.assign(n, 0.f);
        acc->id.assign(n, Vec2i(-1, -1));
    }

    // Work arrays live as long as the worker thread: tiles reuse their capacity instead
    // of allocating (and page-faulting) afresh every tile.
    thread_local TileBuffers buffers;
    std::vector<PathState> &paths = buffers.paths;
    std::vector<RayQuery> &rays = buffers.rays;
    std::vector<int> &active = buffers.active, &next_active = buffers.next_active;
    std::vector<int> &hit_paths = buffers.hit_paths;
    std::vector<SurfaceInteraction> &interactions = buffers.interactions;
    std::vector<RayQuery> &shadow_queries = buffers.shadow_queries;
    std::vector<PendingShadow> &shadows = buffers.shadows;
    std::vector<uint8_t> &blocked = buffers.blocked;
    std::vector<Vec3f> &escaped_dirs = buffers.escaped_dirs;
    std::vector<Color3f> &escaped_L = buffers.escaped_L;
    std::vector<Float> &escaped_pdf = buffers.escaped_pdf;
    std::vector<EnvRequest> &env_requests = buffers.env_requests;
    std::vector<AreaRequest> &area_requests = buffers.area_requests;
    std::vector<AreaSampleQuery> &area_queries = buffers.area_queries;
    std::vector<std::optional<AreaLightSample>> &area_samples = buffers.area_samples;
    std::vector<std::optional<EnvironmentSample>> &env_samples = buffers.env_samples;
    std::vector<Vec2f> &env_u = buffers.env_u;
    std::vector<Vec3f> &env_upper = buffers.env_upper;
    std::vector<std::optional<BSDFSample>> &bsdf_samples = buffers.bsdf_samples;
    std::vector<BSDFSampleQuery> &bsdf_queries = buffers.bsdf_queries;
    std::vector<HitVertex> &hits = buffers.hits;
    std::vector<BSDFEvalQuery> &eval_queries = buffers.eval_queries;
    std::vector<PendingLight> &pending = buffers.pending;
    std::vector<Color3f> &eval_f = buffers.eval_f, &eval_f_spec = buffers.eval_f_spec;
    std::vector<Float> &eval_pdf = buffers.eval_pdf;
    paths.resize(n);
    rays.resize(n);
    active.reserve(n);
    next_active.reserve(n);
    const Sampler tile_sampler(opts.sampler, opts.seed, uint32_t(opts.spp));
    const CameraFrame camera = ctx.camera.frame(opts.width, opts.height);
    RenderStats local;
    clock.restart();
    // The per-pixel part of every pixel's sample streams, hashed once for all samples.
    std::vector<Sampler::PixelSeeds> &pixel_seeds = buffers.pixel_seeds;
    pixel_seeds.resize(n);
    std::vector<Vec2f> &film_offsets = buffers.film_offsets;
    film_offsets.resize(n);
    std::vector<Vec2f> &pixel_origins = buffers.pixel_origins;
    pixel_origins.resize(n);
    std::vector<const Sampler *> &vertex_streams = buffers.vertex_streams;
    std::vector<Float> &choice_u = buffers.choice_u, &lobe_u = buffers.lobe_u,
                       &spare_u = buffers.spare_u, &roulette_u = buffers.roulette_u;
    std::vector<Vec2f> &dir_u = buffers.dir_u;
    std::vector<Vec2f> &choice_pairs = buffers.choice_pairs, &light_u = buffers.light_u;
    std::vector<std::optional<SampledLight>> &light_choices = buffers.light_choices;
    std::vector<int> &camera_pixels = buffers.camera_pixels;
    std::vector<uint32_t> &camera_indices = buffers.camera_indices;
    camera_pixels.resize(n);
    camera_indices.resize(n);
    for (int i = 0; i < n; ++i) {
        const Vec2i pixel(x0 + i % tw, y0 + i / tw);
        pixel_seeds[i] = tile_sampler.pixel_seeds(pixel);
        pixel_origins[i] = Vec2f(pixel);
    }

    // The tile's n · spp paths run in wavefronts of n paths, pixel-major: path j of the
    // tile is sample j % spp of pixel j / spp, so a wavefront holds all the samples of a
    // few pixels. Their camera rays nearly coincide, and Embree's coherent stream traces
    // them as packets of one pixel: about 3× the rate of a wavefront of one sample of every
    // pixel, whose packets span 8 pixels (docs/performance.md, eighth round). Every path is
    // a pure function of (pixel, sample index), and each pixel's samples are still
    // accumulated in increasing sample index, so the image is the same bit for bit.
    const uint64_t spp = uint64_t(opts.spp), total = uint64_t(n) * spp;
    for (uint64_t first = 0; first < total; first += uint64_t(n)) {
        const int wave = int(std::min<uint64_t>(uint64_t(n), total - first));
        // Camera rays. The (pixel, sample) pair of path j is counted from the wavefront's
        // first path, not divided out of j (a 64-bit division per path cost more than the
        // rest of its set-up); then the film positions of the whole wavefront at once
        // (Sampler's batch: integer lanes where AVX2 is in use).
        int pixel = int(first / spp);
        uint32_t index = uint32_t(first % spp);
        for (int i = 0; i < wave; ++i) {
            PathState &path = paths[i];
            path = PathState(pixel, index, tile_sampler);
            // Positioned where get_pixel_2d() leaves a stream: at dimension 2, where the
            // first vertex's dimensions start.
            path.sampler.start_pixel_sample(pixel_seeds[size_t(pixel)], index, 2);
            camera_pixels[size_t(i)] = pixel;
            camera_indices[size_t(i)] = index;
            if (++index == uint32_t(spp)) {
                index = 0;
                ++pixel;
            }
        }
        tile_sampler.get_pixel_2d(pixel_seeds.data(), camera_pixels.data(), camera_indices.data(),
                                  size_t(wave), film_offsets.data());
        active.resize(size_t(wave));
        for (int i = 0; i < wave; ++i) {
            const Ray r =
                camera.generate_ray(pixel_origins[size_t(paths[i].pixel)] + film_offsets[i]);
            RayQuery &q = rays[i];
            q = RayQuery();
            q.o = r.o;
            q.d = r.d;
            active[size_t(i)] = i;
        }
        local.camera_rays += uint64_t(wave);
        clock.lap(RenderStage::CameraRays);

        for (int depth = 0; !active.empty(); ++depth) {
            // The first of this depth's 7 sampler dimensions (see integrator.h).
            const uint32_t dim = 2 + kDimsPerVertex * uint32_t(depth);
            // Intersect all active rays as one batch, in place: camera rays (every path is
            // active) as coherent, later bounces through the list of surviving paths.
            if (depth == 0)
                ctx.bvh.intersect(rays.data(), size_t(wave), true);
            else
                ctx.bvh.intersect(rays.data(), active.data(), active.size());
            clock.lap(RenderStage::Intersect);
            shadow_queries.clear();
            shadows.clear();
            env_requests.clear();
            area_requests.clear();
            env_u.clear();
            env_upper.clear();
            bsdf_queries.clear();
            eval_queries.clear();
            pending.clear();
            hits.clear();
            next_active.clear();

            // The environment seen by the escaped rays, looked up for all of them at once
            // (EnvironmentMap's batch eval_pdf: the same bits, several lookups side by side);
            // the loop below takes the results in the same order.
            escaped_dirs.clear();
            if (env)
                for (int i : active)
                    if (!rays[i].hit()) escaped_dirs.push_back(rays[i].d);
            escaped_L.resize(escaped_dirs.size());
            escaped_pdf.resize(escaped_dirs.size());
            if (!escaped_dirs.empty())
                env->eval_pdf(escaped_dirs.data(), escaped_dirs.size(), escaped_L.data(),
                              escaped_pdf.data());
            clock.lap(RenderStage::EscapedEnv, !escaped_dirs.empty());
            size_t escaped = 0;

            // The escaped paths take their environment; the others are listed for the hit
            // set-up batch.
            hit_paths.clear();
            for (int i : active) {
                if (rays[i].hit()) {
                    hit_paths.push_back(i);
                    continue;
                }
                if (!env) continue;
                // Escaped: the environment, MIS-weighted against its own sampling.
                PathState &path = paths[i];
                const Float env_pdf = escaped_pdf[escaped];
                const Color3f Le = escaped_L[escaped];
                ++escaped;
                Float w = 1.f;
                if (depth > 0) {
                    if (opts.env_strategy == EnvStrategy::LightOnly)
                        w = 0.f;
                    else if (opts.env_strategy == EnvStrategy::Mis)
                        w = power_heuristic(1, path.prev_pdf, 1,
                                            lights.pmf_environment() * env_pdf);
                }
                Color3f c = path.throughput * Le * w;
                if (is_finite(c)) {
                    path.L += c;
                    path.L_spec += path.spec_weight * Le * w;
                }
            }
            clock.lap(RenderStage::Shading);

            // Hit set-up as a batch of its own (compute_interaction for every hit, in the
            // order of `active`), so the stage table times it apart from the rest of the
            // shading. Prefetching each hit's triangle indices and vertex records a few hits
            // ahead was tried here and left out: no gain (docs/performance.md, seventh round).
            const size_t hit_count = hit_paths.size();
            // (Grown, never shrunk: compute_interaction writes every field, and a shrink
            // then a growth would construct the records again at every depth.)
            if (interactions.size() < hit_count) interactions.resize(hit_count);
            for (size_t k = 0; k < hit_count; ++k) {
                const RayQuery &q = rays[hit_paths[k]];
                compute_interaction(ctx.scene, ctx.geometry[q.instance], q.primitive, q.b1, q.b2,
                                    q.d, &interactions[k]);
            }
            clock.lap(RenderStage::HitSetup, hit_count > 0);

            // The sampler values of the vertices that continue, in batches (integer lanes):
            // the light choice's 2D, the lobe's 1D, the direction's multi-jittered 2D, and the
            // spare 1D where the lights use it; the roulette and spare values are drawn only where
            // they can be used (values are a pure function of the dimension, so skipping one
            // changes no other).
            if (depth < opts.max_depth && hit_count > 0) {
                vertex_streams.resize(hit_count);
                for (size_t j = 0; j < hit_count; ++j)
                    vertex_streams[j] = &paths[hit_paths[j]].sampler;
                choice_u.resize(2 * hit_count);
                lobe_u.resize(hit_count);
                Sampler::values_at(vertex_streams.data(), hit_count, dim, 2, choice_u.data());
                Sampler::values_at(vertex_streams.data(), hit_count, dim + 2, 1, lobe_u.data());
                dir_u.resize(hit_count);
                Sampler::multijittered_at(vertex_streams.data(), hit_count, dim + 3, dir_u.data());
                if (lights.uses_spare()) {
                    spare_u.resize(hit_count);
                    Sampler::values_at(vertex_streams.data(), hit_count, dim + 6, 1,
                                       spare_u.data());
                }
                // The light choices of all these vertices, in one batch.
                choice_pairs.resize(hit_count);
                for (size_t j = 0; j < hit_count; ++j)
                    choice_pairs[j] = Vec2f(choice_u[2 * j], choice_u[2 * j + 1]);
                light_choices.resize(hit_count);
                light_u.resize(hit_count);
                lights.sample(choice_pairs.data(), lights.uses_spare() ? spare_u.data() : nullptr,
                              hit_count, light_choices.data(), light_u.data());
            }

            // Emission, the vertex's sampler values and its light choice, in the order of
            // the hits.
            for (size_t j = 0; j < hit_count; ++j) {
                const int i = hit_paths[j];
                PathState &path = paths[i];
                const RayQuery &q = rays[i];
                const SurfaceInteraction &si = interactions[j];
                if (depth == 0 && want_aovs) {
                    int k = path.pixel;
                    acc->albedo[k] += si.bxdf().albedo();
                    acc->normal[k] += si.ns;
                    acc->direction[k] += si.groove;
                    acc->uv[k] += si.uv;
                    acc->depth[k] += q.tmax;
                    if (path.index == 0) acc->id[k] = Vec2i(si.mesh, si.primitive);
                }
                if (!is_black(si.emission)) {
                    // An emissive triangle (one-sided unless doubleSided): weight 1 when
                    // seen from the camera or when NEE could not have picked it, else
                    // MIS against the light-sampling density from the previous vertex.
                    const int li = area.light_index(q.instance, q.primitive);
                    Float w = 1.f;
                    if (li >= 0 && !area.emits_toward(size_t(li), si.wo)) {
                        w = 0.f;
                    } else if (li >= 0 && depth > 0) {
                        const Float light_pdf =
                            lights.pmf_area(li) * area.pdf(size_t(li), path.prev_p, si.p);
                        if (opts.env_strategy == EnvStrategy::LightOnly)
                            w = light_pdf > 0 ? 0.f : 1.f;
                        else if (opts.env_strategy == EnvStrategy::Mis)
                            w = power_heuristic(1, path.prev_pdf, 1, light_pdf);
                    }
                    if (w > 0) {
                        path.L += path.throughput * si.emission * w;
                        path.L_spec += path.spec_weight * si.emission * w;
                    }
                }
                if (depth >= opts.max_depth) continue;

                // The vertex's 7 dimensions (see integrator.h), from the batches above.
                const Float u_lobe = lobe_u[j];
                const Vec2f u_dir = dir_u[j];

                // The vertex: its BSDF sample for the continuation runs in one batch after
                // this loop.
                const uint32_t h = uint32_t(hits.size());
                bsdf_queries.push_back(BSDFSampleQuery{si.bsdf(), si.wo, u_lobe, u_dir});
                hits.push_back(HitVertex{i, depth == 0, si.p, si.ng, si.ns, path.throughput,
                                         path.spec_weight});

                // Next-event estimation: one light chosen by power (punctual, environment
                // or emissive triangle), MIS-weighted against BSDF sampling unless a delta.
                // Environment samples are drawn after this loop, in one batch.
                // (The light was chosen for all of them above.)
                const Vec2f &u_point = light_u[j];
                if (const auto &sl = light_choices[j]) {
                    if (sl->kind == LightKind::Punctual) {
                        if (auto ls = sample_light(ctx.scene.lights[size_t(sl->index)], si.p))
                            queue_light(hits, h, ls->wi, ls->Li, ls->dist, 0.f, 1.f / sl->pmf,
                                        &pending);
                    } else if (sl->kind == LightKind::Environment) {
                        env_requests.push_back(EnvRequest{h, sl->pmf});
                        env_u.push_back(u_point);
                        env_upper.push_back(si.ng);
                    } else {
                        area_requests.push_back(
                            AreaRequest{h, uint32_t(sl->index), sl->pmf, u_point});
                    }
                }
            }

            // The emissive triangles' light samples in one batch: each is a long chain of
            // double-precision arithmetic (util/sampling_spherical.h), run in SIMD lanes.
            if (!area_requests.empty()) {
                area_queries.resize(area_requests.size());
                area_samples.resize(area_requests.size());
                for (size_t k = 0; k < area_requests.size(); ++k) {
                    const AreaRequest &r = area_requests[k];
                    area_queries[k] = AreaSampleQuery{r.light, hits[r.hit].p, r.u};
                }
                area.sample(area_queries.data(), area_queries.size(), area_samples.data());
                for (size_t k = 0; k < area_requests.size(); ++k)
                    if (const auto &as = area_samples[k])
                        queue_light(hits, area_requests[k].hit, as->wi, as->Le, as->dist,
                                    area_requests[k].pmf * as->pdf, 0.f, &pending);
            }
            clock.lap(RenderStage::Shading);

            // The continuations: all BSDF samples of this wavefront at once (SIMD lanes,
            // the same bits as BSDF::sample), then each path's throughput, roulette and
            // next ray, in the order of `active`.
            bsdf_samples.resize(bsdf_queries.size());
            sample_bsdfs(bsdf_queries.data(), bsdf_queries.size(), bsdf_samples.data());
            clock.lap(RenderStage::BsdfSample, !bsdf_queries.empty());
            // The roulette's values for every vertex at once (a path that stops before the
            // roulette leaves its value unused: the values are pure functions of the
            // dimension).
            const bool roulette = depth + 1 >= kRouletteDepth;
            if (roulette && !hits.empty()) {
                vertex_streams.resize(hits.size());
                for (size_t k = 0; k < hits.size(); ++k)
                    vertex_streams[k] = &paths[hits[k].path].sampler;
                roulette_u.resize(hits.size());
                Sampler::values_at(vertex_streams.data(), hits.size(), dim + 5, 1,
                                   roulette_u.data());
            }
            for (size_t k = 0; k < hits.size(); ++k) {
                const HitVertex &c = hits[k];
                const std::optional<BSDFSample> &bs = bsdf_samples[k];
                if (!bs || glm::dot(bs->wi, c.ng) <= 0) continue;
                PathState &path = paths[c.path];
                Float cos_i = std::abs(glm::dot(bs->wi, c.ns));
                Color3f weight = bs->f * (cos_i / bs->pdf);
                if (!usable(weight)) continue;
                if (depth == 0)
                    path.spec_weight = path.throughput * weight * safe_div(bs->f_specular, bs->f);
                else
                    path.spec_weight *= weight;
                path.throughput *= weight;
                path.prev_pdf = bs->pdf;
                path.prev_p = c.p;
                if (roulette) {
                    const Float u_rr = roulette_u[k];
                    Float q_rr = std::max(0.05f, 1.f - max_component(path.throughput));
                    if (u_rr < q_rr) continue;
                    path.throughput /= (1.f - q_rr);
                    path.spec_weight /= (1.f - q_rr);
                }
                RayQuery &nq = rays[c.path];
                nq = RayQuery();
                nq.o = offset_ray_origin(c.p, c.ng, bs->wi);
                nq.d = bs->wi;
                next_active.push_back(c.path);
            }
            clock.lap(RenderStage::Continuation, !hits.empty());

            // The environment's light samples in one batch. Directions below the
            // geometric surface are discarded by queue_light: reject them before the
            // radiance lookup.
            env_samples.resize(env_requests.size());
            if (!env_requests.empty())
                env->sample(env_u.data(), env_upper.data(), env_requests.size(), env_samples.data(),
                            &buffers.env_scratch);
            for (size_t k = 0; k < env_requests.size(); ++k)
                if (const auto &es = env_samples[k])
                    queue_light(hits, env_requests[k].hit, es->wi, es->L, kInfinity,
                                env_requests[k].pmf * es->pdf, 0.f, &pending);
            clock.lap(RenderStage::EnvSample, !env_requests.empty());

            // The BSDF values of all light samples in one batch (SIMD lanes, the same bits
            // as BSDF::eval_pdf), then their shadow rays in the order they were queued.
            for (const PendingLight &l : pending)
                eval_queries.push_back(
                    BSDFEvalQuery{&bsdf_queries[l.hit].bsdf, bsdf_queries[l.hit].wo, l.wi});
            eval_f.resize(eval_queries.size());
            eval_f_spec.resize(eval_queries.size());
            eval_pdf.resize(eval_queries.size());
            eval_pdf_bsdfs(eval_queries.data(), eval_queries.size(), eval_f.data(),
                           eval_f_spec.data(), eval_pdf.data());
            for (size_t k = 0; k < pending.size(); ++k)
                add_light(pending[k], hits[pending[k].hit], opts.env_strategy, eval_f[k],
                          eval_f_spec[k], eval_pdf[k], &shadow_queries, &shadows);
            clock.lap(RenderStage::BsdfEval, !pending.empty());

            // Shadow rays as one batch.
            if (!shadow_queries.empty()) {
                blocked.resize(shadow_queries.size());
                ctx.bvh.occluded(shadow_queries.data(), shadow_queries.size(), blocked.data());
                for (size_t k = 0; k < shadows.size(); ++k) {
                    if (blocked[k]) continue;
                    PathState &path = paths[shadows[k].path];
                    path.L += shadows[k].contrib;
                    path.L_spec += shadows[k].contrib_spec;
                }
                local.shadow_rays += shadow_queries.size();
                clock.lap(RenderStage::ShadowRays);
            }
            local.bounce_rays += next_active.size();
            active.swap(next_active);
        }

        for (int i = 0; i < wave; ++i) {
            acc->beauty[paths[i].pixel] += paths[i].L;
            acc->specular[paths[i].pixel] += paths[i].L_spec;
        }
        clock.lap(RenderStage::Accumulate);
    }
    local.samples = uint64_t(n) * uint64_t(opts.spp);
    clock.finish(&local);
    stats->add_tile(local);
}

}  // namespace microsculpt
