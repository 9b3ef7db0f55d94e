// tests/tracer/test_prepared_scene.cpp — PreparedScene: renders of a prepared scene equal
// renders of the scene bit for bit, also when several threads render crops of one
// prepared scene at once (a scene with an environment and an emissive quad).
#include <gtest/gtest.h>

#include <cstring>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "tracer/render.h"
#include "tracer_support.h"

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

}  // namespace
}  // namespace microsculpt
