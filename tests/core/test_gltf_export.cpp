// tests/core/test_gltf_export.cpp — glTF export (gltf/gltf_export.h): an edited field
// survives export and reload (TANGENT, _MICROSCULPT_DIRECTION/_STRENGTH, the frame it was
// baked against); unedited KHR meshes are written as they were; a material shared by
// primitives with different fields is duplicated; KHR_materials_anisotropy with a baked
// texture is listed in extensionsUsed; .gltf (+ .bin + PNG) and .glb; the Khronos .glb
// samples (images in bufferViews) re-export; scenes without a source; errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "util/error.h"
#include "util/image_io.h"

using namespace microsculpt;
using microsculpt::test::shared_data_path;
using microsculpt::test::TempDir;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

Vec3f rotate_about(const Vec3f &v, const Vec3f &n, Float angle) {
    return std::cos(angle) * v + std::sin(angle) * glm::cross(n, v) +
           (1 - std::cos(angle)) * glm::dot(n, v) * n;
}

/// Rotates every direction of the mesh about its normal (the brush engine's kind of
/// edit).
void edit_field(Mesh *m, Float angle) {
    for (size_t i = 0; i < m->vertex_count(); ++i) {
        Vec3f d =
            rotate_about(m->direction[i], m->normals[i], angle * (1.f + 0.5f * m->positions[i].x));
        project_to_tangent_plane(d, m->normals[i], &m->direction[i]);
        m->strength[i] = 0.5f + 0.4f * std::sin(3.f * m->positions[i].y);
    }
    m->field_edited = true;
}

json read_json(const std::string &path) {
    std::ifstream in(path);
    return json::parse(in);
}

Float max_angle_deg(const std::vector<Vec3f> &a, const std::vector<Vec3f> &b) {
    Float worst = 0;
    for (size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, degrees(std::atan2(glm::length(glm::cross(a[i], b[i])),
                                                   std::abs(glm::dot(a[i], b[i])))));
    return worst;
}

struct DemoFixture {
    TempDir dir{"export"};
    Scene scene;
    DemoFixture() { scene = load_gltf(write_demo_scene(dir.file("in")).gltf); }
};

}  // namespace

TEST(GltfExport, EditedFieldSurvivesReload) {
    DemoFixture f;
    int disc = find_mesh(f.scene, "disc");
    int sphere = find_mesh(f.scene, "sphere");
    ASSERT_EQ(f.scene.meshes[disc].field_source, FieldSource::KhrAnisotropy);
    edit_field(&f.scene.meshes[disc], 0.5f);
    GltfExportOptions o;
    o.texture_size = 64;
    std::string out = f.dir.file("out/scene.gltf");
    fs::create_directories(f.dir.file("out"));
    save_gltf(f.scene, out, o);
    EXPECT_TRUE(fs::exists(f.dir.file("out/scene.bin")));
    std::string png = f.dir.file("out/scene_anisotropy_" + std::to_string(disc) + ".png");
    ASSERT_TRUE(fs::exists(png));
    Image baked = read_image(png);
    EXPECT_EQ(baked.width(), 64);

    json doc = read_json(out);
    auto used = doc["extensionsUsed"];
    EXPECT_NE(std::find(used.begin(), used.end(), "KHR_materials_anisotropy"), used.end());

    Scene back = load_gltf(out);
    ASSERT_EQ(back.meshes.size(), f.scene.meshes.size());
    const Mesh &a = f.scene.meshes[disc], &b = back.meshes[disc];
    EXPECT_EQ(b.field_source, FieldSource::MicrosculptAttribute);
    EXPECT_LT(max_angle_deg(a.direction, b.direction), 1e-3f);
    for (size_t i = 0; i < a.vertex_count(); ++i) {
        EXPECT_NEAR(a.strength[i], b.strength[i], 1e-6f);
        EXPECT_NEAR(glm::length(Vec3f(a.tangents[i]) - Vec3f(b.tangents[i])), 0.f, 1e-5f);
        EXPECT_EQ(a.tangents[i].w, b.tangents[i].w);
    }
    EXPECT_TRUE(b.had_tangents);
    // The disc's material now carries the baked texture, its strength and rotation.
    const Material &ma = f.scene.material_of(a), &mb = back.material_of(b);
    EXPECT_TRUE(mb.has_anisotropy);
    EXPECT_TRUE(mb.anisotropy_texture.valid());
    EXPECT_FLOAT_EQ(mb.anisotropy_strength, ma.anisotropy_strength);
    EXPECT_FLOAT_EQ(mb.anisotropy_rotation, ma.anisotropy_rotation);
    // The texture decodes (with the material's rotation) to the vertex field.
    int checked = 0;
    for (size_t i = 0; i < b.vertex_count(); ++i) {
        const Vec2f &uv = b.uv0[i];
        if (uv.x < 0.05f || uv.x > 0.95f || uv.y < 0.05f || uv.y > 0.95f) continue;
        Vec4f t = back.textures[mb.anisotropy_texture.index].sample(uv);
        TangentFrame fr;
        make_tangent_frame(b.normals[i], Vec3f(b.tangents[i]), b.tangents[i].w, &fr);
        Vec3f g;
        Float s;
        ASSERT_TRUE(
            decode_texel(TangentEncoding::Khr, t, fr, false, &g, &s, mb.anisotropy_rotation));
        EXPECT_LT(max_angle_deg({g}, {b.direction[i]}), 3.f);
        EXPECT_NEAR(s, b.strength[i], 0.05f);
        ++checked;
    }
    EXPECT_GT(checked, 50);
    // Unedited meshes are written as they were: the sphere keeps its KHR field.
    EXPECT_EQ(back.meshes[sphere].field_source, FieldSource::KhrAnisotropy);
    EXPECT_LT(max_angle_deg(f.scene.meshes[sphere].direction, back.meshes[sphere].direction),
              1e-3f);
    EXPECT_EQ(back.materials.size(), f.scene.materials.size());  // disc's was not shared
}

namespace {

/// A .gltf + .bin with one mesh of two quad primitives (UVs, normals) sharing material
/// 0, which has KHR_materials_anisotropy (strength 0.6, no texture).
std::string write_shared_material_gltf(const TempDir &dir) {
    std::vector<float> data;
    const float pos[4][3] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    const float uv[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    for (auto &p : pos) data.insert(data.end(), p, p + 3);
    for (int i = 0; i < 4; ++i) data.insert(data.end(), {0.f, 0.f, 1.f});
    for (auto &t : uv) data.insert(data.end(), t, t + 2);
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    std::string bin(reinterpret_cast<const char *>(data.data()), data.size() * 4);
    bin.append(reinterpret_cast<const char *>(idx), sizeof idx);
    std::ofstream(dir.file("shared.bin"), std::ios::binary) << bin;
    json prim = {{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
                 {"indices", 3},
                 {"material", 0}};
    json doc = {
        {"asset", {{"version", "2.0"}}},
        {"extensionsUsed", {"KHR_materials_anisotropy"}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes", {{{"name", "pair"}, {"primitives", {prim, prim}}}}},
        {"materials",
         {{{"name", "shared"},
           {"extensions", {{"KHR_materials_anisotropy", {{"anisotropyStrength", 0.6}}}}}}}},
        {"buffers", {{{"uri", "shared.bin"}, {"byteLength", bin.size()}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
          {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
          {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 32}},
          {{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 24}}}},
        {"accessors",
         {{{"bufferView", 0},
           {"componentType", 5126},
           {"count", 4},
           {"type", "VEC3"},
           {"min", {-1, -1, 0}},
           {"max", {1, 1, 0}}},
          {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
          {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
          {{"bufferView", 3}, {"componentType", 5125}, {"count", 6}, {"type", "SCALAR"}}}},
    };
    std::ofstream(dir.file("shared.gltf")) << doc.dump();
    return dir.file("shared.gltf");
}

}  // namespace

TEST(GltfExport, SharedMaterialIsDuplicated) {
    // Two primitives sharing one KHR material: editing one gives it its own material
    // (with the baked texture), the other keeps the original untouched; editing both
    // gives two distinct textured materials.
    TempDir dir{"export"};
    Scene loaded = load_gltf(write_shared_material_gltf(dir));
    ASSERT_EQ(loaded.meshes.size(), 2u);
    ASSERT_EQ(loaded.meshes[0].material, 0);
    ASSERT_EQ(loaded.meshes[1].material, 0);
    Scene one_edit = loaded;
    edit_field(&one_edit.meshes[1], 0.7f);
    GltfExportOptions o;
    o.texture_size = 16;
    std::string one = dir.file("one.gltf");
    save_gltf(one_edit, one, o);
    Scene r1 = load_gltf(one);
    EXPECT_EQ(r1.meshes[0].material, 0);
    EXPECT_EQ(r1.meshes[1].material, 1);
    EXPECT_EQ(r1.meshes[0].field_source, FieldSource::KhrAnisotropy);
    EXPECT_FALSE(r1.materials[0].anisotropy_texture.valid());
    EXPECT_TRUE(r1.materials[1].anisotropy_texture.valid());
    EXPECT_FLOAT_EQ(r1.materials[1].anisotropy_strength, 0.6f);

    Scene two_edits = one_edit;
    edit_field(&two_edits.meshes[0], -0.3f);
    std::string both = dir.file("both.gltf");
    save_gltf(two_edits, both, o);
    Scene r2 = load_gltf(both);
    ASSERT_NE(r2.meshes[0].material, r2.meshes[1].material);
    const Material &m0 = r2.material_of(r2.meshes[0]), &m1 = r2.material_of(r2.meshes[1]);
    ASSERT_TRUE(m0.anisotropy_texture.valid() && m1.anisotropy_texture.valid());
    EXPECT_NE(m0.anisotropy_texture.index, m1.anisotropy_texture.index);
    EXPECT_EQ(r2.materials.size(), 2u);  // the first took the original in place
}

TEST(GltfExport, GlbIsOneFile) {
    DemoFixture f;
    int disc = find_mesh(f.scene, "disc");
    edit_field(&f.scene.meshes[disc], -0.4f);
    fs::create_directories(f.dir.file("glb"));
    std::string out = f.dir.file("glb/scene.glb");
    GltfExportOptions o;
    o.texture_size = 32;
    save_gltf(f.scene, out, o);
    int files = 0;
    for (const auto &e : fs::directory_iterator(f.dir.file("glb"))) (void)e, ++files;
    EXPECT_EQ(files, 1);
    Scene back = load_gltf(out);
    EXPECT_EQ(back.meshes[disc].field_source, FieldSource::MicrosculptAttribute);
    EXPECT_LT(max_angle_deg(f.scene.meshes[disc].direction, back.meshes[disc].direction), 1e-3f);
    EXPECT_TRUE(back.material_of(back.meshes[disc]).anisotropy_texture.valid());
    EXPECT_EQ(back.lights.size(), f.scene.lights.size());
    EXPECT_EQ(back.cameras.size(), f.scene.cameras.size());
}

// export_glb gives in memory the bytes save_gltf writes to a .glb (embedded PNGs encoded in
// memory too), for a scene with a source and one without; nothing is written.
std::string file_bytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(GltfExport, GlbInMemoryIsTheFileBytes) {
    DemoFixture f;
    edit_field(&f.scene.meshes[find_mesh(f.scene, "disc")], 0.7f);
    Scene generated;
    generated.meshes.push_back(make_uv_sphere(1.f, 6, 12));
    generated.instances.push_back(Instance{0, Mat4f(1.f), -1});
    generated.textures.push_back(Texture{std::make_shared<Image>(4, 2, 3, 0.25f)});
    Material m;
    m.base_color_texture.index = 0;
    generated.materials.push_back(m);
    generated.meshes[0].material = 0;
    GltfExportOptions o;
    o.texture_size = 16;
    fs::create_directories(f.dir.file("out"));
    for (const Scene *s : {&f.scene, &generated}) {
        save_gltf(*s, f.dir.file("out/scene.glb"), o);
        std::string memory = export_glb(*s, o);
        EXPECT_EQ(memory, file_bytes(f.dir.file("out/scene.glb")));
        EXPECT_EQ(memory.compare(0, 4, "glTF"), 0);
        Scene back = load_gltf_from_memory(reinterpret_cast<const unsigned char *>(memory.data()),
                                           memory.size(), "memory.glb");
        EXPECT_EQ(back.meshes.size(), s->meshes.size());
        EXPECT_EQ(back.textures.size() > 0, true);
    }
    int files = 0;
    for (const auto &e : fs::directory_iterator(f.dir.file("out"))) (void)e, ++files;
    EXPECT_EQ(files, 1);
    o.with_files.push_back({f.dir.file("out/x.png"), f.dir.file("out/.x.tmp")});
    EXPECT_THROW(export_glb(f.scene, o), Error);
}

TEST(GltfExport, KhronosGlbReexports) {
    MICROSCULPT_REQUIRE_SHARED_DATA();
    Scene s = load_gltf(shared_data_path("gltf/AnisotropyRotationTest/AnisotropyRotationTest.glb"));
    int edited = find_mesh(s, "Aniso Mesh Tan + Rotation");
    int kept = find_mesh(s, "Aniso Mesh Tan + Texture");
    edit_field(&s.meshes[edited], 0.3f);
    TempDir dir{"export"};
    GltfExportOptions o;
    o.texture_size = 32;
    for (const char *name : {"rot.gltf", "rot.glb"}) {
        std::string out = dir.file(name);
        save_gltf(s, out, o);
        Scene back = load_gltf(out);
        ASSERT_EQ(back.meshes.size(), s.meshes.size()) << name;
        EXPECT_EQ(back.textures.size(), s.textures.size() + 1) << name;
        EXPECT_EQ(back.meshes[kept].field_source, FieldSource::KhrAnisotropy);
        EXPECT_LT(max_angle_deg(s.meshes[kept].direction, back.meshes[kept].direction), 1e-3f);
        EXPECT_LT(max_angle_deg(s.meshes[edited].direction, back.meshes[edited].direction), 1e-3f);
        // The unedited mesh's anisotropy texture is the original image, bit for bit.
        const Material &mk = back.material_of(back.meshes[kept]);
        const Material &mo = s.material_of(s.meshes[kept]);
        ASSERT_TRUE(mk.anisotropy_texture.valid());
        EXPECT_TRUE(back.textures[mk.anisotropy_texture.index].image->data() ==
                    s.textures[mo.anisotropy_texture.index].image->data());
    }
}

TEST(GltfExport, SceneWithoutSource) {
    Scene s;
    s.meshes.push_back(make_uv_sphere(1.f, 8, 16));
    s.meshes.push_back(make_torus(1.f, 0.3f, 16, 8));
    s.meshes[0].material = 0;
    edit_field(&s.meshes[1], 0.2f);
    Material m;
    m.name = "brushed";
    m.has_anisotropy = true;
    m.anisotropy_strength = 0.8f;
    m.anisotropy_rotation = 0.25f;
    s.materials.push_back(m);
    Mat4f t(1.f);
    t[3] = Vec4f(2, 0, 0, 1);
    s.instances = {Instance{0, Mat4f(1.f), -1}, Instance{1, t, -1}};
    s.cameras.push_back(Camera::look_at(Vec3f(0, 1, 5), Vec3f(0.f), Vec3f(0, 1, 0), 0.6f));
    s.lights.push_back(Light::point(Vec3f(1, 2, 3), Color3f(5, 4, 3)));
    s.lights.push_back(Light::directional(glm::normalize(Vec3f(0, 1, 1)), Color3f(2.f)));
    TempDir dir{"export"};
    GltfExportOptions o;
    o.texture_size = 16;
    std::string out = dir.file("gen.gltf");
    save_gltf(s, out, o);
    Scene back = load_gltf(out);
    ASSERT_EQ(back.meshes.size(), 2u);
    ASSERT_EQ(back.instances.size(), 2u);
    EXPECT_NEAR(back.instances[1].to_world[3].x, 2.f, 1e-6f);
    for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(back.meshes[i].field_source, FieldSource::MicrosculptAttribute);
        EXPECT_LT(max_angle_deg(s.meshes[i].direction, back.meshes[i].direction), 1e-3f);
        EXPECT_EQ(back.meshes[i].indices, s.meshes[i].indices);
    }
    EXPECT_FLOAT_EQ(back.material_of(back.meshes[0]).anisotropy_rotation, 0.25f);
    ASSERT_EQ(back.cameras.size(), 1u);
    EXPECT_NEAR(glm::length(back.cameras[0].eye - s.cameras[0].eye), 0.f, 1e-5f);
    ASSERT_EQ(back.lights.size(), 2u);
    EXPECT_NEAR(glm::length(back.lights[0].intensity - s.lights[0].intensity), 0.f, 1e-5f);
    EXPECT_NEAR(glm::length(back.lights[1].direction - s.lights[1].direction), 0.f, 1e-5f);
}

TEST(GltfExport, Errors) {
    DemoFixture f;
    EXPECT_THROW(save_gltf(f.scene, f.dir.file("x.obj")), Error);
    EXPECT_THROW(save_gltf(f.scene, f.dir.file("missing/dir/x.gltf")), Error);
    GltfExportOptions o;
    o.texture_size = 0;
    EXPECT_THROW(save_gltf(f.scene, f.dir.file("y.gltf"), o), Error);
    EXPECT_FALSE(fs::exists(f.dir.file("y.gltf")));
    EXPECT_FALSE(fs::exists(f.dir.file("missing")));
}

namespace {
/// The demo scene's .gltf with one extra accessor that no primitive uses: a sparse VEC3
/// whose index (a u32 in a new bufferView at the end of the .bin) is `index`. The loader
/// never reads unused accessors; the export rewrites every sparse accessor densely.
std::string with_unused_sparse_accessor(DemoFixture &f, uint32_t index, uint32_t count) {
    std::string gltf = write_demo_scene(f.dir.file("sparse")).gltf;
    json doc = read_json(gltf);
    std::string bin = (fs::path(gltf).parent_path() / doc["buffers"][0]["uri"]).string();
    size_t offset = fs::file_size(bin);
    while (offset % 4) ++offset;
    fs::resize_file(bin, offset);
    {
        std::ofstream out(bin, std::ios::binary | std::ios::app);
        out.write(reinterpret_cast<const char *>(&index), 4);
        float v[3] = {1, 2, 3};
        out.write(reinterpret_cast<const char *>(v), 12);
    }
    doc["buffers"][0]["byteLength"] = offset + 16;
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", 4}});
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset + 4}, {"byteLength", 12}});
    int iv = int(doc["bufferViews"].size()) - 2;
    doc["accessors"].push_back({{"componentType", 5126},
                                {"type", "VEC3"},
                                {"count", count},
                                {"sparse",
                                 {{"count", 1},
                                  {"indices", {{"bufferView", iv}, {"componentType", 5125}}},
                                  {"values", {{"bufferView", iv + 1}}}}}});
    std::ofstream(gltf) << doc.dump(1);
    return gltf;
}
}  // namespace

// The export checked sparse indices only where the loader had (accessors primitives
// use): an unused sparse accessor with index 0xFFFFFFF0 was a write 48 GB past the dense
// copy (issue 10).
TEST(GltfExport, SparseIndicesAreCheckedBeforeWriting) {
    DemoFixture f;
    Scene ok = load_gltf(with_unused_sparse_accessor(f, 2, 4));
    EXPECT_NO_THROW(save_gltf(ok, f.dir.file("ok.gltf")));
    json out = read_json(f.dir.file("ok.gltf"));
    EXPECT_FALSE(out["accessors"].back().contains("sparse"));  // written dense
    Scene bad = load_gltf(with_unused_sparse_accessor(f, 0xFFFFFFF0u, 4));
    try {
        save_gltf(bad, f.dir.file("bad.gltf"));
        ADD_FAILURE() << "no error";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("sparse index 4294967280 out of range (4 elements)"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_FALSE(fs::exists(f.dir.file("bad.gltf")));
    EXPECT_FALSE(fs::exists(f.dir.file("bad.bin")));
}

// Found by fuzz_export: a scene without nodes and an empty node were written as null
// ("scenes": [null]), which the loader (and glTF) refuse.
TEST(GltfExport, EmptyScenesAndNodesAreWrittenAsObjects) {
    DemoFixture f;
    std::string gltf = write_demo_scene(f.dir.file("empty")).gltf;
    json doc = read_json(gltf);
    doc["scenes"].push_back(json::object());
    doc["nodes"].push_back(json::object());
    doc["scenes"][0]["nodes"].push_back(int(doc["nodes"].size()) - 1);
    std::ofstream(gltf) << doc.dump(1);
    Scene scene = load_gltf(gltf);
    for (const char *name : {"out.gltf", "out.glb"}) {
        save_gltf(scene, f.dir.file(name));
        Scene back = load_gltf(f.dir.file(name));
        EXPECT_EQ(back.meshes.size(), scene.meshes.size()) << name;
    }
    json out = read_json(f.dir.file("out.gltf"));
    ASSERT_EQ(out["scenes"].size(), 2u);
    EXPECT_TRUE(out["scenes"][1].is_object());
    EXPECT_TRUE(out["nodes"].back().is_object());
}
