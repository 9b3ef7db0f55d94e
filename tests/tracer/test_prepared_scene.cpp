// tests/tracer/test_prepared_scene.cpp — PreparedScene and the tile loop: renders of a
// prepared scene equal renders of the scene bit for bit, also when several threads render
// crops of one prepared scene at once (a scene with an environment and an emissive quad);
// a borrowed scene's field edit reaches renders through refresh_field() and only then;
// the SceneQueries answers against an analytic plane; the build statistic; the tile grid
// (coverage, order, render()'s errors); cancellation between tiles; the raw-Embree
// benchmark baseline's rays.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "tracer/prepared_scene.h"
#include "tracer/ray_benchmark.h"
#include "tracer/render.h"
#include "tracer_support.h"
#include "util/error.h"
#include "util/rng.h"

namespace microsculpt {
namespace {

/// An anisotropic metal sphere under a two-tone environment, lit by an emissive quad
/// above it (its two triangles become area lights).
std::shared_ptr<Scene> lit_sphere() {
    auto s = std::make_shared<Scene>();
    s->meshes.push_back(make_uv_sphere(1.f, 32, 64));
    s->meshes[0].material = 0;
    s->materials.push_back(test::brushed_metal(0.35f, 0.8f, Color3f(0.9f, 0.7f, 0.5f)));
    // A plane facing −Y (rotated about X) at height 2: a softbox above the sphere.
    s->meshes.push_back(make_plane(1.f, 1));
    s->meshes[1].material = 1;
    Material emitter;
    emitter.base_color_factor = Vec4f(0.f, 0.f, 0.f, 1.f);
    emitter.metallic_factor = 0.f;
    emitter.emissive_factor = Color3f(1.f);
    emitter.emissive_strength = 4.f;
    s->materials.push_back(emitter);
    s->instances.push_back(Instance{0, Mat4f(1.f), -1});
    s->instances.push_back(Instance{
        1,
        glm::translate(Mat4f(1.f), Vec3f(0, 2, 0)) * glm::rotate(Mat4f(1.f), kPi, Vec3f(1, 0, 0)),
        -1});
    Image sky(32, 16, 3);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x)
            sky.set_rgb(x, y, y < 8 ? Color3f(0.6f, 0.7f, 0.9f) : Color3f(0.1f, 0.08f, 0.05f));
    s->environment = std::make_shared<EnvironmentMap>(sky);
    return s;
}

Camera front() {
    return Camera::look_at(Vec3f(0, 0.3f, 4), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
}

bool same_bits(const Image &a, const Image &b) {
    return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
           std::memcmp(a.data().data(), b.data().data(), a.data().size() * sizeof(Float)) == 0;
}

TEST(PreparedScene, RendersEqualThoseOfTheScene) {
    std::shared_ptr<Scene> scene = lit_sphere();
    RenderOptions o;
    o.width = 40;
    o.height = 32;
    o.spp = 8;
    o.aovs = parse_aov_list("all");
    const RenderResult ref = render(*scene, front(), o);
    EXPECT_GT(ref.stats.build_seconds, 0.0);
    const PreparedScene prepared(scene);
    for (int run = 0; run < 2; ++run) {
        const RenderResult r = render(prepared, front(), o);
        EXPECT_EQ(r.stats.build_seconds, 0.0);
        EXPECT_EQ(r.stats.rays(), ref.stats.rays());
        EXPECT_TRUE(same_bits(r.beauty, ref.beauty));
        ASSERT_EQ(r.aovs.size(), ref.aovs.size());
        for (const auto &[name, img] : ref.aovs)
            EXPECT_TRUE(same_bits(r.aovs.at(name), img)) << name;
    }
    // Equality is not that of two black frames.
    double sum = 0;
    for (int x = 0; x < o.width; ++x) sum += ref.beauty.at(x, 8, 0);
    EXPECT_GT(sum, 0.0);
}

TEST(PreparedScene, ConcurrentCropsEqualTheFrame) {
    const PreparedScene prepared(lit_sphere(), 1);
    RenderOptions o;
    o.width = 48;
    o.height = 36;
    o.spp = 4;
    o.threads = 1;
    const RenderResult frame = render(prepared, front(), o);
    // Four threads render the four quadrants of the frame from the same PreparedScene.
    RenderResult parts[4];
    std::vector<std::thread> workers;
    for (int k = 0; k < 4; ++k)
        workers.emplace_back([&, k] {
            RenderOptions c = o;
            c.crop = CropWindow{(k % 2) * 24, (k / 2) * 18, (k % 2) * 24 + 24, (k / 2) * 18 + 18};
            parts[k] = render(prepared, front(), c);
        });
    for (std::thread &t : workers) t.join();
    int differing = 0;
    for (int k = 0; k < 4; ++k)
        for (int y = 0; y < 18; ++y)
            for (int x = 0; x < 24; ++x)
                for (int c = 0; c < 3; ++c)
                    differing += parts[k].beauty.at(x, y, c) !=
                                 frame.beauty.at((k % 2) * 24 + x, (k / 2) * 18 + y, c);
    EXPECT_EQ(differing, 0);
}

TEST(PreparedScene, BorrowedSceneFollowsItsFieldAfterRefresh) {
    std::shared_ptr<Scene> scene = lit_sphere();
    PreparedScene prepared(*scene);  // borrowed: the field is edited in place below
    RenderOptions o;
    o.width = 40;
    o.height = 32;
    o.spp = 4;
    const RenderResult before = render(prepared, front(), o);
    // Turn every groove of the sphere by 90° about its normal: a different highlight.
    Mesh &sphere = scene->meshes[0];
    for (size_t v = 0; v < sphere.vertex_count(); ++v)
        sphere.direction[v] = glm::normalize(glm::cross(sphere.normals[v], sphere.direction[v]));
    const uint64_t builds = PreparedScene::build_count();
    // Until the refresh the prepared scene renders the field it read at the build...
    EXPECT_TRUE(same_bits(render(prepared, front(), o).beauty, before.beauty));
    prepared.refresh_field();
    EXPECT_EQ(PreparedScene::build_count(), builds);  // the refresh builds no BVH
    // ...after it, exactly what a fresh preparation of the edited scene renders.
    const RenderResult after = render(prepared, front(), o);
    EXPECT_TRUE(same_bits(after.beauty, render(*scene, front(), o).beauty));
    EXPECT_FALSE(same_bits(after.beauty, before.beauty));
}

TEST(PreparedScene, BuildCountCountsBuildsOnly) {
    std::shared_ptr<Scene> scene = lit_sphere();
    RenderOptions o;
    o.width = o.height = 8;
    o.spp = 1;
    const uint64_t b0 = PreparedScene::build_count();
    const PreparedScene prepared(scene);
    EXPECT_EQ(PreparedScene::build_count(), b0 + 1);
    render(prepared, front(), o);
    render(prepared, front(), o);
    EXPECT_EQ(PreparedScene::build_count(), b0 + 1);
    render(*scene, front(), o);  // prepares the scene for the call
    EXPECT_EQ(PreparedScene::build_count(), b0 + 2);
}

/// The plane y = 0, |x|, |z| <= 1 (make_plane(2)), lifted by `height`.
Scene plane_at(Float height) {
    Scene s;
    s.meshes.push_back(make_plane(2.f, 4));
    s.meshes[0].material = 0;
    s.materials.push_back(test::brushed_metal());
    s.instances.push_back(Instance{0, glm::translate(Mat4f(1.f), Vec3f(0, height, 0)), -1});
    return s;
}

TEST(PreparedScene, AnswersSceneQueriesOnItsBvh) {
    const Scene scene = plane_at(0.25f);
    const PreparedScene prepared(scene);
    const SceneQueries &queries = prepared;  // what the brush engine is handed
    // Rays straight down from y = 1.25 (the plane is 1 below) at random (x, z), clear of
    // the plane's edges, with tmax short of it or past it: 700 rays, so the batch spans
    // several chunks of the implementation.
    PCG32 rng(11);
    std::vector<ShadowRay> rays;
    std::vector<uint8_t> expected;
    while (rays.size() < 700) {
        const Vec2f u = rng.next_2d();
        const Float x = 4.f * u.x - 2.f, z = 4.f * u.y - 2.f;
        if (std::abs(std::abs(x) - 1.f) < 0.01f || std::abs(std::abs(z) - 1.f) < 0.01f) continue;
        ShadowRay r;
        r.o = Vec3f(x, 1.25f, z);
        r.d = Vec3f(0, -1, 0);
        r.tmax = rays.size() % 3 == 0 ? 0.5f : 1.5f;
        expected.push_back(std::abs(x) < 1.f && std::abs(z) < 1.f && r.tmax > 1.f);
        rays.push_back(r);
    }
    std::vector<uint8_t> got(rays.size(), 7);
    queries.occluded(rays.data(), rays.size(), got.data());
    EXPECT_EQ(got, expected);
    size_t blocked = 0;
    for (uint8_t b : expected) blocked += b;
    EXPECT_GT(blocked, 100u);  // both answers occur
    EXPECT_LT(blocked, 600u);
    // Each ray is answered on its own: the same rays in reverse order, the same answers.
    std::vector<ShadowRay> reversed(rays.rbegin(), rays.rend());
    std::vector<uint8_t> got_reversed(rays.size(), 7);
    queries.occluded(reversed.data(), reversed.size(), got_reversed.data());
    EXPECT_TRUE(std::equal(got_reversed.rbegin(), got_reversed.rend(), expected.begin()));
}

TEST(TileGrid, CoversTheWindowOnceInRowMajorOrder) {
    RenderOptions o;
    o.width = 70;
    o.height = 45;
    for (CropWindow crop : {CropWindow{}, CropWindow{5, 3, 61, 40}, CropWindow{0, 0, 1, 1}})
        for (int tile : {1, 16, 17, 64}) {
            o.crop = crop;
            const TileGrid grid = tile_grid(o, tile);
            const CropWindow w = crop.x1 < 0 ? CropWindow{0, 0, 70, 45} : crop;
            EXPECT_EQ(grid.window.x0, w.x0);
            EXPECT_EQ(grid.window.y1, w.y1);
            std::vector<int> cover(70 * 45, 0);
            int last_x0 = -1, last_y0 = -1;
            for (int t = 0; t < grid.count(); ++t) {
                const CropWindow c = grid[t];
                ASSERT_TRUE(c.x0 < c.x1 && c.y0 < c.y1 && c.x1 - c.x0 <= tile &&
                            c.y1 - c.y0 <= tile);
                // Row-major: a new row starts at the window's left edge, lower down.
                if (c.y0 == last_y0)
                    EXPECT_GT(c.x0, last_x0);
                else
                    EXPECT_TRUE(c.y0 > last_y0 && c.x0 == w.x0);
                last_x0 = c.x0;
                last_y0 = c.y0;
                for (int y = c.y0; y < c.y1; ++y)
                    for (int x = c.x0; x < c.x1; ++x) ++cover[size_t(y * 70 + x)];
            }
            for (int y = 0; y < 45; ++y)
                for (int x = 0; x < 70; ++x) {
                    const bool inside = x >= w.x0 && x < w.x1 && y >= w.y0 && y < w.y1;
                    ASSERT_EQ(cover[size_t(y * 70 + x)], inside ? 1 : 0) << x << "," << y;
                }
        }
}

/// The message of the Error that f() throws ("" when it throws none).
template <typename F>
std::string error_of(F &&f) {
    try {
        f();
    } catch (const Error &e) {
        return e.what();
    }
    return "";
}

TEST(TileGrid, ChecksTheOptionsAsRenderDoes) {
    const Scene scene = plane_at(0.f);
    RenderOptions o;
    o.width = 48;
    o.height = 36;
    o.spp = 1;
    o.crop = CropWindow{0, 0, 49, 36};
    const std::string crop_error = error_of([&] { tile_grid(o, 8); });
    EXPECT_EQ(crop_error,
              "crop window 0,0,49,36 is not inside the 48x36 frame (x0,y0,x1,y1 with x0 < x1, y0 "
              "< y1)");
    EXPECT_EQ(error_of([&] { render(scene, front(), o); }), crop_error);
    o.crop = CropWindow{};
    o.spp = 0;
    EXPECT_EQ(error_of([&] { tile_grid(o, 8); }), "spp 0 is out of range (1..1048576)");
    EXPECT_EQ(error_of([&] { render(scene, front(), o); }), "spp 0 is out of range (1..1048576)");
    o.spp = 1;
    EXPECT_EQ(error_of([&] { tile_grid(o, 0); }), "tile size 0 must be >= 1");
    EXPECT_EQ(error_of([&] { tile_grid(o, 8); }), "");
}

TEST(Render, CancelStopsBetweenTiles) {
    std::shared_ptr<Scene> scene = lit_sphere();
    const PreparedScene prepared(scene, 1);
    RenderOptions o;
    o.width = 40;
    o.height = 32;
    o.spp = 2;
    o.threads = 1;  // one worker: the predicate's answers decide exactly which tiles run
    o.tile_size = 8;
    const RenderResult full = render(prepared, front(), o);
    EXPECT_FALSE(full.cancelled);
    std::atomic<int> asked{0}, done{0};
    o.cancel = [&] { return ++asked > 3; };
    o.progress = [&](int, int) { ++done; };
    const RenderResult part = render(prepared, front(), o);
    EXPECT_TRUE(part.cancelled);
    EXPECT_EQ(done.load(), 3);
    // Every tile is either the full frame's, bit for bit, or untouched (zero).
    const TileGrid grid = tile_grid(o, o.tile_size);
    int rendered = 0;
    for (int t = 0; t < grid.count(); ++t) {
        const CropWindow c = grid[t];
        bool same = true, zero = true;
        for (int y = c.y0; y < c.y1; ++y)
            for (int x = c.x0; x < c.x1; ++x)
                for (int k = 0; k < 3; ++k) {
                    same = same && part.beauty.at(x, y, k) == full.beauty.at(x, y, k);
                    zero = zero && part.beauty.at(x, y, k) == 0.f;
                }
        EXPECT_TRUE(same != zero) << t;  // the full frame has no black pixel
        rendered += same;
    }
    EXPECT_EQ(rendered, 3);
}

TEST(RawRayBaseline, TracesTheCameraRaysAndOneBounceOfEachHit) {
    // Looking straight down at a plane that fills the view: every camera ray hits, and
    // each hit adds a bounce; looking up, nothing is hit.
    const Scene scene = plane_at(0.f);
    const PreparedScene prepared(scene);
    const Camera down =
        Camera::look_at(Vec3f(0, 0.5f, 0), Vec3f(0.f), Vec3f(0, 0, -1), radians(40.f));
    const Camera up =
        Camera::look_at(Vec3f(0, 0.5f, 0), Vec3f(0, 1, 0), Vec3f(0, 0, -1), radians(40.f));
    RawRayBaseline hits(prepared, down, 12, 1);
    EXPECT_EQ(hits.ray_count(), 2u * 12 * 12);
    RawRayBaseline misses(prepared, up, 12, 1);
    EXPECT_EQ(misses.ray_count(), 12u * 12);
    EXPECT_EQ(hits.camera_ray_count(), 12u * 12);
    EXPECT_GT(hits.trial(0.0), 0.0);

    // Streams: kStreamSamplesPerPixel jittered camera rays per pixel, each hit bouncing.
    constexpr size_t k = RawRayBaseline::kStreamSamplesPerPixel;
    RawRayBaseline stream_hits(prepared, down, 12, 1, RawRayBaseline::Mode::Streams);
    EXPECT_EQ(stream_hits.camera_ray_count(), 12u * 12 * k);
    EXPECT_EQ(stream_hits.ray_count(), 2u * 12 * 12 * k);
    RawRayBaseline stream_misses(prepared, up, 12, 1, RawRayBaseline::Mode::Streams);
    EXPECT_EQ(stream_misses.ray_count(), 12u * 12 * k);
    EXPECT_GT(stream_hits.trial(0.0), 0.0);
}

}  // namespace
}  // namespace microsculpt
