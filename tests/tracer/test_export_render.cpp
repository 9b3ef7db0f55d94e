// tests/tracer/test_export_render.cpp — "loading the export renders the same image as the
// edited scene" (DESIGN §6): the demo scene with edited fields (every direction of the
// disc and the sphere turned about its normal, field_edited set, as the brush engine
// leaves them) is rendered, exported (.gltf and .glb), reloaded and rendered again with
// the same camera, environment and options; the images must agree within 1e-5 relative
// per pixel. The Khronos AnisotropyRotationTest (KHR texture, TANGENT, rotation) is
// checked the same way with one edited mesh and the others unedited.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "stats/test_support.h"
#include "tracer/render.h"

namespace microsculpt {
namespace {

using test::shared_data_path;
using test::TempDir;

namespace fs = std::filesystem;

void rotate_field(Mesh *m, Float angle) {
    for (size_t i = 0; i < m->vertex_count(); ++i) {
        const Vec3f &n = m->normals[i];
        Vec3f v = m->direction[i];
        Float a = angle * (1.f + 0.5f * m->positions[i].y);
        Vec3f r = std::cos(a) * v + std::sin(a) * glm::cross(n, v) +
                  (1 - std::cos(a)) * glm::dot(n, v) * n;
        project_to_tangent_plane(r, n, &m->direction[i]);
    }
    m->field_edited = true;
}

/// Largest per-pixel relative difference max|a − b| / max(|a|, 1e-3) over RGB.
double max_relative_difference(const Image &a, const Image &b, int *differing) {
    double worst = 0;
    *differing = 0;
    for (size_t i = 0; i < a.data().size(); ++i) {
        double x = a.data()[i], y = b.data()[i];
        double d = std::abs(x - y) / std::max(std::max(std::abs(x), std::abs(y)), 1e-3);
        worst = std::max(worst, d);
        *differing += x != y;
    }
    return worst;
}

RenderOptions small_options() {
    RenderOptions o;
    o.width = 96;
    o.height = 64;
    o.spp = 8;
    o.max_depth = 4;
    return o;
}

void expect_same_render(const Scene &edited, const std::string &path, const Camera &cam) {
    GltfExportOptions eo;
    eo.texture_size = 64;
    save_gltf(edited, path, eo);
    Scene back = load_gltf(path);
    back.environment = edited.environment;
    for (const Light &l : edited.lights)
        if (back.lights.size() < edited.lights.size()) back.lights.push_back(l);
    RenderResult a = render(edited, cam, small_options());
    RenderResult b = render(back, cam, small_options());
    ASSERT_EQ(a.beauty.data().size(), b.beauty.data().size());
    int differing = 0;
    double worst = max_relative_difference(a.beauty, b.beauty, &differing);
    std::printf(
        "[ export render ] %s: max relative difference %.3g, %d of %zu values "
        "differ\n",
        fs::path(path).filename().c_str(), worst, differing, a.beauty.data().size());
    EXPECT_LE(worst, 1e-5) << path;
}

TEST(ExportRender, EditedDemoSceneRendersTheSame) {
    TempDir dir("exprender");
    DemoScenePaths paths = write_demo_scene(dir.file("demo"));
    Scene scene = load_gltf(paths.gltf);
    scene.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(paths.environment));
    rotate_field(&scene.meshes[find_mesh(scene, "disc")], 0.6f);
    rotate_field(&scene.meshes[find_mesh(scene, "sphere")], -0.8f);
    ASSERT_FALSE(scene.cameras.empty());
    const Camera cam = scene.cameras.front();
    expect_same_render(scene, dir.file("edited.gltf"), cam);
    expect_same_render(scene, dir.file("edited.glb"), cam);
}

TEST(ExportRender, KhronosRotationTestRendersTheSame) {
    if (!fs::is_directory(std::string(MICROSCULPT_SOURCE_DIR) + "/../shared/data")) {
        const char *req = std::getenv("MICROSCULPT_REQUIRE_SHARED");
        if (req && std::string(req) == "1") FAIL() << "../shared/data missing";
        GTEST_SKIP() << "../shared/data not found";
    }
    TempDir dir("exprender");
    DemoScenePaths paths = write_demo_scene(dir.file("demo"));
    Scene scene =
        load_gltf(shared_data_path("gltf/AnisotropyRotationTest/AnisotropyRotationTest.glb"));
    scene.environment = std::make_shared<EnvironmentMap>(EnvironmentMap::load(paths.environment));
    rotate_field(&scene.meshes[find_mesh(scene, "Aniso Mesh Tan + Rotation")], 0.4f);
    Camera cam = Camera::look_at(Vec3f(0, 0, 9), Vec3f(0.f), Vec3f(0, 1, 0), radians(40.f));
    expect_same_render(scene, dir.file("rotation.gltf"), cam);
}

/// A copy of an exported .gltf without the private _MICROSCULPT_* attributes: the scene
/// as other viewers see it (TANGENT + the KHR_materials_anisotropy texture).
std::string strip_private_attributes(const std::string &gltf, const std::string &out) {
    std::ifstream in(gltf);
    nlohmann::json doc = nlohmann::json::parse(in);
    int removed = 0;
    for (auto &mesh : doc["meshes"])
        for (auto &prim : mesh["primitives"])
            for (const char *name : {"_MICROSCULPT_DIRECTION", "_MICROSCULPT_STRENGTH"})
                removed += int(prim["attributes"].erase(name));
    EXPECT_GT(removed, 0);
    std::ofstream(out) << doc.dump(1);
    return out;
}

/// Mean |a − b| over all values divided by the mean of |a|.
double mean_relative_difference(const Image &a, const Image &b) {
    double diff = 0, ref = 0;
    for (size_t i = 0; i < a.data().size(); ++i) {
        diff += std::abs(double(a.data()[i]) - b.data()[i]);
        ref += std::abs(double(a.data()[i]));
    }
    return diff / std::max(ref, 1e-12);
}

// The export rendered through the KHR texture path (the private attributes removed): it
// must look like the edited scene, much closer to it than to the unedited one.
TEST(ExportRender, EditedDemoSceneRendersTheSameThroughTheKhrTexture) {
    TempDir dir("exprender");
    DemoScenePaths paths = write_demo_scene(dir.file("demo"));
    Scene original = load_gltf(paths.gltf);
    auto env = std::make_shared<EnvironmentMap>(EnvironmentMap::load(paths.environment));
    original.environment = env;
    Scene edited = load_gltf(paths.gltf);
    edited.environment = env;
    rotate_field(&edited.meshes[find_mesh(edited, "disc")], 0.6f);
    rotate_field(&edited.meshes[find_mesh(edited, "sphere")], -0.8f);
    const Camera cam = edited.cameras.front();
    GltfExportOptions eo;
    eo.texture_size = 512;
    save_gltf(edited, dir.file("edited.gltf"), eo);
    Scene khr =
        load_gltf(strip_private_attributes(dir.file("edited.gltf"), dir.file("edited_khr.gltf")));
    khr.environment = env;
    int khr_meshes = 0;
    for (const Mesh &m : khr.meshes) {
        EXPECT_NE(m.field_source, FieldSource::MicrosculptAttribute) << m.name;
        khr_meshes += m.field_source == FieldSource::KhrAnisotropy;
    }
    EXPECT_GE(khr_meshes, 2);
    RenderOptions o = small_options();
    o.spp = 16;
    RenderResult want = render(edited, cam, o);
    RenderResult got = render(khr, cam, o);
    RenderResult before = render(original, cam, o);
    double err = mean_relative_difference(want.beauty, got.beauty);
    double edit = mean_relative_difference(want.beauty, before.beauty);
    std::printf(
        "[ export render ] KHR texture path: mean relative difference %.4f "
        "(the edit itself changes the image by %.4f)\n",
        err, edit);
    EXPECT_LT(err, 0.02);
    EXPECT_LT(err, 0.25 * edit);
}

}  // namespace
}  // namespace microsculpt
