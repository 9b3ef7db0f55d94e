// tests/core/test_demo_scene.cpp — the built-in demo scene: the three files are written
// atomically (nothing else is left in the folder), the glTF document is structurally what
// the Khronos validator asks for (aligned, targeted bufferViews, POSITION min/max equal to
// the data), load_gltf reads it back as 4 meshes / 4 materials (3 anisotropic) / 1 point
// light / the camera "front" framing all three objects, and the studio environment
// follows the DESIGN §2 lat-long mapping with bright softboxes over a dim, non-black room.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kPiD = 3.14159265358979323846;

/// A fresh temporary folder, removed when the fixture ends.
class DemoScene : public ::testing::Test {
  protected:
    void SetUp() override {
        m_root = fs::temp_directory_path() /
                 ("microsculpt_demo_test_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(m_root);
        fs::create_directories(m_root);
    }
    void TearDown() override { fs::remove_all(m_root); }
    fs::path m_root;
};

std::vector<unsigned char> read_bytes(const fs::path &p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

/// Direction → lat-long pixel (DESIGN §2).
Vec2i env_pixel(Vec3f d, int width, int height) {
    d = glm::normalize(d);
    double u = std::atan2(double(d.x), -double(d.z)) / (2 * kPiD);
    if (u < 0) u += 1;
    double v = std::acos(std::clamp(double(d.y), -1.0, 1.0)) / kPiD;
    return Vec2i(std::min(int(u * width), width - 1), std::min(int(v * height), height - 1));
}

Bounds3f world_bounds(const Scene &scene, const Instance &inst) {
    Bounds3f b;
    for (const Vec3f &p : scene.meshes[inst.mesh].positions)
        b.expand(Vec3f(inst.to_world * Vec4f(p, 1.f)));
    return b;
}

TEST_F(DemoScene, WritesThreeFilesAtomically) {
    fs::path dir = m_root / "nested" / "out";
    DemoScenePaths paths = write_demo_scene(dir.string());
    EXPECT_EQ(fs::path(paths.gltf), dir / "demo.gltf");
    EXPECT_EQ(fs::path(paths.environment), dir / "studio.exr");
    std::set<std::string> names;
    for (const auto &entry : fs::directory_iterator(dir))
        names.insert(entry.path().filename().string());
    EXPECT_EQ(names, (std::set<std::string>{"demo.bin", "demo.gltf", "studio.exr"}));
    for (const std::string &n : names) EXPECT_GT(fs::file_size(dir / n), 1000u) << n;
    // Writing again over existing files works and still leaves exactly three files.
    write_demo_scene(dir.string());
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 3);
}

TEST_F(DemoScene, RefusesAFileAsDirectory) {
    fs::path file = m_root / "not_a_dir";
    std::ofstream(file) << "x";
    EXPECT_THROW(write_demo_scene(file.string()), Error);
}

TEST_F(DemoScene, GltfDocumentIsWellFormed) {
    DemoScenePaths paths = write_demo_scene(m_root.string());
    std::ifstream in(paths.gltf);
    json doc = json::parse(in);
    EXPECT_EQ(doc["asset"]["version"], "2.0");
    EXPECT_EQ(doc["asset"]["generator"], "microsculpt");
    std::set<std::string> used(doc["extensionsUsed"].begin(), doc["extensionsUsed"].end());
    EXPECT_EQ(used, (std::set<std::string>{"KHR_materials_anisotropy", "KHR_lights_punctual"}));
    EXPECT_FALSE(doc.contains("extensionsRequired"));

    ASSERT_EQ(doc["buffers"].size(), 1u);
    EXPECT_EQ(doc["buffers"][0]["uri"], "demo.bin");
    std::vector<unsigned char> bin = read_bytes(m_root / "demo.bin");
    ASSERT_EQ(bin.size(), doc["buffers"][0]["byteLength"].get<size_t>());

    // bufferViews: inside the buffer, 4-byte aligned, a target, no byteStride (each view
    // holds one tightly packed accessor).
    for (const json &view : doc["bufferViews"]) {
        size_t offset = view["byteOffset"], length = view["byteLength"];
        EXPECT_EQ(offset % 4, 0u);
        EXPECT_LE(offset + length, bin.size());
        EXPECT_TRUE(view.contains("target"));
        EXPECT_FALSE(view.contains("byteStride"));
    }
    std::vector<int> view_users(doc["bufferViews"].size(), 0);
    for (const json &acc : doc["accessors"]) ++view_users[acc["bufferView"].get<int>()];
    for (int users : view_users) EXPECT_EQ(users, 1);

    // Every primitive: the four attributes with the right types, u32 indices, and
    // POSITION min/max exactly equal to the stored floats.
    ASSERT_EQ(doc["meshes"].size(), 4u);
    for (const json &mesh : doc["meshes"]) {
        SCOPED_TRACE(mesh["name"].get<std::string>());
        const json &prim = mesh["primitives"][0];
        const json &attr = prim["attributes"];
        const json &acc_p = doc["accessors"][attr["POSITION"].get<int>()];
        EXPECT_EQ(acc_p["type"], "VEC3");
        EXPECT_EQ(doc["accessors"][attr["NORMAL"].get<int>()]["type"], "VEC3");
        EXPECT_EQ(doc["accessors"][attr["TEXCOORD_0"].get<int>()]["type"], "VEC2");
        EXPECT_EQ(doc["accessors"][attr["TANGENT"].get<int>()]["type"], "VEC4");
        const json &acc_i = doc["accessors"][prim["indices"].get<int>()];
        EXPECT_EQ(acc_i["componentType"], 5125);
        EXPECT_EQ(doc["bufferViews"][acc_i["bufferView"].get<int>()]["target"], 34963);
        EXPECT_EQ(doc["bufferViews"][acc_p["bufferView"].get<int>()]["target"], 34962);

        const json &view = doc["bufferViews"][acc_p["bufferView"].get<int>()];
        size_t count = acc_p["count"];
        ASSERT_EQ(view["byteLength"].get<size_t>(), count * 12);
        std::vector<float> xyz(count * 3);
        std::memcpy(xyz.data(), bin.data() + view["byteOffset"].get<size_t>(), count * 12);
        for (int c = 0; c < 3; ++c) {
            float lo = xyz[c], hi = xyz[c];
            for (size_t i = 0; i < count; ++i) {
                lo = std::min(lo, xyz[3 * i + c]);
                hi = std::max(hi, xyz[3 * i + c]);
            }
            EXPECT_EQ(acc_p["min"][c].get<double>(), double(lo));
            EXPECT_EQ(acc_p["max"][c].get<double>(), double(hi));
        }
    }
    for (const json &m : doc["materials"]) EXPECT_EQ(m["doubleSided"], false);
    // Node rotations are unit quaternions (the validator checks it).
    for (const json &node : doc["nodes"]) {
        if (!node.contains("rotation")) continue;
        double n2 = 0;
        for (const json &c : node["rotation"]) n2 += sqr(c.get<double>());
        EXPECT_NEAR(n2, 1.0, 1e-6);
    }
}

TEST_F(DemoScene, LoadsBackWithTheDocumentedContent) {
    DemoScenePaths paths = write_demo_scene(m_root.string());
    Scene scene = load_gltf(paths.gltf);
    ASSERT_EQ(scene.meshes.size(), 4u);
    ASSERT_EQ(scene.instances.size(), 4u);
    ASSERT_EQ(scene.materials.size(), 4u);
    int anisotropic = 0;
    for (const Material &m : scene.materials) {
        if (!m.has_anisotropy) continue;
        ++anisotropic;
        EXPECT_EQ(m.metallic_factor, 1.f);
        EXPECT_GE(m.anisotropy_strength, 0.7f);
        EXPECT_LE(m.anisotropy_strength, 0.9f);
    }
    EXPECT_EQ(anisotropic, 3);
    ASSERT_EQ(scene.lights.size(), 1u);
    EXPECT_EQ(scene.lights[0].type, LightType::Point);
    EXPECT_NEAR(scene.lights[0].intensity.x, 30.f, 1e-4f);
    EXPECT_GT(scene.lights[0].intensity.x, scene.lights[0].intensity.z);  // warm
    ASSERT_EQ(scene.cameras.size(), 1u);
    EXPECT_EQ(scene.cameras[0].name, "front");
    EXPECT_EQ(scene.find_camera("front"), 0);
    EXPECT_NEAR(degrees(scene.cameras[0].yfov), 35.f, 0.01f);

    // Scene bounds: the 8 × 8 floor at y = 0, the tallest object (the upright disc) at
    // 0.57 + 0.55 = 1.12.
    Bounds3f b = scene.bounds();
    EXPECT_NEAR(b.min.x, -4.f, 1e-4f);
    EXPECT_NEAR(b.max.x, 4.f, 1e-4f);
    EXPECT_NEAR(b.min.z, -4.f, 1e-4f);
    EXPECT_NEAR(b.max.z, 4.f, 1e-4f);
    EXPECT_NEAR(b.min.y, 0.f, 1e-4f);
    EXPECT_NEAR(b.max.y, 1.12f, 1e-3f);

    // The three objects: above the floor, apart from each other, left to right in the
    // view, and all of them inside a 512 × 512 frame of the "front" camera.
    const Camera &cam = scene.cameras[0];
    Vec3f right, up, forward;
    cam.basis(&right, &up, &forward);
    EXPECT_LT(forward.y, -0.05f);  // looking slightly down
    EXPECT_GT(forward.y, -0.5f);
    std::vector<Bounds3f> objects;
    std::vector<std::string> order;
    for (const Instance &inst : scene.instances) {
        const Mesh &mesh = scene.meshes[inst.mesh];
        if (mesh.name.rfind("plane", 0) == 0) continue;
        objects.push_back(world_bounds(scene, inst));
        order.push_back(mesh.name.substr(0, mesh.name.find('/')));
    }
    ASSERT_EQ(objects.size(), 3u);
    std::vector<size_t> by_x = {0, 1, 2};
    std::sort(by_x.begin(), by_x.end(), [&](size_t a, size_t c) {
        return glm::dot(objects[a].center(), right) < glm::dot(objects[c].center(), right);
    });
    EXPECT_EQ(order[by_x[0]], "sphere");
    EXPECT_EQ(order[by_x[1]], "disc");
    EXPECT_EQ(order[by_x[2]], "torus");
    Vec2f lo(kInfinity), hi(-kInfinity);
    for (size_t k = 0; k < 3; ++k) {
        const Bounds3f &o = objects[by_x[k]];
        EXPECT_GT(o.min.y, -1e-4f) << order[by_x[k]];
        EXPECT_LT(o.min.y, 0.03f) << order[by_x[k]] << " rests on the floor";
        if (k > 0) EXPECT_GT(o.min.x, objects[by_x[k - 1]].max.x + 0.05f);
        for (int corner = 0; corner < 8; ++corner) {
            Vec3f p((corner & 1) ? o.max.x : o.min.x, (corner & 2) ? o.max.y : o.min.y,
                    (corner & 4) ? o.max.z : o.min.z);
            Vec2f film;
            Float depth;
            ASSERT_TRUE(cam.project(p, 512, 512, &film, &depth));
            lo = glm::min(lo, film);
            hi = glm::max(hi, film);
            EXPECT_GT(film.x, 16.f);
            EXPECT_LT(film.x, 496.f);
            EXPECT_GT(film.y, 16.f);
            EXPECT_LT(film.y, 496.f);
        }
    }

    // The group fills a good part of the frame width.
    EXPECT_GT(hi.x - lo.x, 0.6f * 512) << "film x " << lo.x << " .. " << hi.x;
    RecordProperty("film_x_range", std::to_string(lo.x) + " .. " + std::to_string(hi.x));
    RecordProperty("film_y_range", std::to_string(lo.y) + " .. " + std::to_string(hi.y));

    // The disc stands upright facing the camera (+Z), and its grooves (the field the
    // loader derives from the TANGENT frame + KHR rotation) run in concentric circles.
    for (const Instance &inst : scene.instances) {
        const Mesh &mesh = scene.meshes[inst.mesh];
        if (mesh.name.rfind("disc", 0) != 0) continue;
        Vec3f n = glm::normalize(Mat3f(inst.to_world) * mesh.normals[0]);
        EXPECT_GT(n.z, 0.999f);
        ASSERT_EQ(mesh.direction.size(), mesh.vertex_count());
        int radial = 0, used = 0;
        for (size_t i = 0; i < mesh.vertex_count(); ++i) {
            Float r = glm::length(mesh.positions[i]);
            if (r < 0.1f) continue;
            ++used;
            if (std::abs(glm::dot(mesh.direction[i], mesh.positions[i] / r)) > 0.05f) ++radial;
        }
        EXPECT_GT(used, 100);
        EXPECT_EQ(radial, 0);
    }
}

TEST_F(DemoScene, EnvironmentReadsBackBrightAndFinite) {
    DemoScenePaths paths = write_demo_scene(m_root.string());
    Image env = read_image(paths.environment);  // throws on NaN/Inf
    ASSERT_EQ(env.width(), 512);
    ASSERT_EQ(env.height(), 256);
    ASSERT_GE(env.channels(), 3);
    double sum = 0, max_value = 0, min_value = kInfinity;
    for (int y = 0; y < env.height(); ++y)
        for (int x = 0; x < env.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                double v = env.at(x, y, c);
                sum += v;
                max_value = std::max(max_value, v);
                min_value = std::min(min_value, v);
            }
    double mean = sum / (3.0 * env.width() * env.height());
    EXPECT_GT(max_value, 10 * mean) << "max " << max_value << " mean " << mean;
    EXPECT_LE(max_value, 50.0);
    EXPECT_GT(min_value, 0.01) << "nothing is pure black";
}

TEST(DemoSceneEnvironment, LayoutFollowsTheLatLongMapping) {
    Image env = make_studio_environment(256);
    ASSERT_EQ(env.width(), 256);
    ASSERT_EQ(env.height(), 128);
    auto lum = [&](const Vec3f &d) {
        Vec2i p = env_pixel(d, env.width(), env.height());
        return luminance(env.rgb(p.x, p.y));
    };
    // Softbox centres (front-left key, behind-right rim, ceiling) are bright; the key is
    // warm and the rim cool.
    EXPECT_GT(lum(Vec3f(-0.55f, 0.55f, 0.65f)), 20.f);
    EXPECT_GT(lum(Vec3f(0.75f, 0.25f, -0.6f)), 15.f);
    EXPECT_GT(lum(Vec3f(0.f, 1.f, 0.f)), 5.f);
    Vec2i key = env_pixel(Vec3f(-0.55f, 0.55f, 0.65f), env.width(), env.height());
    Vec2i rim = env_pixel(Vec3f(0.75f, 0.25f, -0.6f), env.width(), env.height());
    EXPECT_GT(env.rgb(key.x, key.y).x, env.rgb(key.x, key.y).z);
    EXPECT_LT(env.rgb(rim.x, rim.y).x, env.rgb(rim.x, rim.y).z);
    // The mirror directions of the key and the rim (x → −x) are dim room, and the floor
    // is darker than the walls but not black.
    EXPECT_LT(lum(Vec3f(0.55f, 0.55f, 0.65f)), 1.f);
    EXPECT_LT(lum(Vec3f(-0.75f, 0.25f, -0.6f)), 1.f);
    Float floor = lum(Vec3f(0.1f, -1.f, 0.2f)), wall = lum(Vec3f(0.f, 0.3f, -1.f));
    EXPECT_GT(floor, 0.01f);
    EXPECT_LT(floor, wall);
    // Soft edges: between the key's centre and the dim room the value passes through
    // intermediate levels instead of jumping.
    int intermediate = 0;
    for (int k = 0; k <= 200; ++k) {
        Float t = Float(k) / 200;
        Vec3f d = glm::normalize(lerp(t, Vec3f(-0.55f, 0.55f, 0.65f), Vec3f(0.3f, 0.55f, 0.9f)));
        Float l = lum(d);
        if (l > 2.f && l < 20.f) ++intermediate;
    }
    EXPECT_GE(intermediate, 2);
}

}  // namespace
}  // namespace microsculpt
