// tests/core/test_gltf_io.cpp — glTF import (gltf/gltf_import.h) plus the mesh and scene
// helpers it relies on. Every fixture is a tiny glTF written by the test itself into a
// temporary directory (JSON + base64 data URIs, or an external .bin, or a .glb); the
// Khronos/Bevy samples in ../shared/data are loaded when present. Last, the UDIM tile list
// of an anisotropyTexture's extras: each refusal by its message, the fallback, a tiled field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include "field/line_field.h"
#include "field/tangent.h"
#include "field/tangent_codec.h"
#include "field/texture_field.h"
#include "gltf/gltf_import.h"
#include "scene/scene.h"
#include "stats/test_support.h"
#include "util/error.h"
#include "util/image.h"
#include "util/image_io.h"

using namespace microsculpt;
using microsculpt::test::shared_data_path;
using microsculpt::test::TempDir;
using microsculpt::test::WarningCapture;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr int kFloat = 5126, kU8 = 5121, kU16 = 5123, kU32 = 5125;

/// Captures warnings for the lifetime of the object.
std::string base64(const std::vector<uint8_t> &data) {
    static const char *tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < data.size(); i += 3) {
        uint32_t v = uint32_t(data[i]) << 16 | uint32_t(data[i + 1]) << 8 | data[i + 2];
        for (int s = 18; s >= 0; s -= 6) out += tbl[(v >> s) & 63];
    }
    if (i + 1 == data.size()) {
        uint32_t v = uint32_t(data[i]) << 16;
        out += tbl[(v >> 18) & 63];
        out += tbl[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == data.size()) {
        uint32_t v = uint32_t(data[i]) << 16 | uint32_t(data[i + 1]) << 8;
        out += tbl[(v >> 18) & 63];
        out += tbl[(v >> 12) & 63];
        out += tbl[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

uint32_t crc32(const uint8_t *p, size_t n, uint32_t crc = 0) {
    crc = ~crc;
    for (size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

/// Appends v big-endian.
void put_be32(std::vector<uint8_t> *out, uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out->push_back(uint8_t(v >> s));
}

/// A minimal RGB 8-bit PNG (deflate "stored" blocks, no compression).
std::vector<uint8_t> make_png(int w, int h, const std::vector<uint8_t> &rgb) {
    std::vector<uint8_t> raw;
    for (int y = 0; y < h; ++y) {
        raw.push_back(0);  // filter: none
        raw.insert(raw.end(), rgb.begin() + y * w * 3, rgb.begin() + (y + 1) * w * 3);
    }
    std::vector<uint8_t> z = {0x78, 0x01, 0x01};  // zlib header; one final stored block
    uint16_t len = uint16_t(raw.size()), nlen = uint16_t(~len);
    for (uint16_t v : {len, nlen}) z.insert(z.end(), {uint8_t(v), uint8_t(v >> 8)});
    z.insert(z.end(), raw.begin(), raw.end());
    uint32_t a = 1, b = 0;
    for (uint8_t c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
    put_be32(&z, b << 16 | a);  // Adler-32
    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    auto chunk = [&](const char *type, const std::vector<uint8_t> &data) {
        put_be32(&png, uint32_t(data.size()));
        std::vector<uint8_t> td(type, type + 4);
        td.insert(td.end(), data.begin(), data.end());
        png.insert(png.end(), td.begin(), td.end());
        put_be32(&png, crc32(td.data(), td.size()));
    };
    std::vector<uint8_t> ihdr;
    put_be32(&ihdr, uint32_t(w));
    put_be32(&ihdr, uint32_t(h));
    ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit RGB, no interlace
    chunk("IHDR", ihdr);
    chunk("IDAT", z);
    chunk("IEND", {});
    return png;
}

/// Builds a glTF document with one binary buffer.
class GltfBuilder {
  public:
    json doc;
    std::vector<uint8_t> bin;

    GltfBuilder() {
        doc["asset"] = {{"version", "2.0"}};
        doc["bufferViews"] = json::array();
        doc["accessors"] = json::array();
    }

    /// Appends raw bytes (4-aligned) as a new bufferView; returns its index.
    int view(const void *data, size_t bytes, size_t stride = 0) {
        while (bin.size() % 4) bin.push_back(0);
        json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
        if (stride) v["byteStride"] = stride;
        const uint8_t *p = static_cast<const uint8_t *>(data);
        bin.insert(bin.end(), p, p + bytes);
        doc["bufferViews"].push_back(v);
        return int(doc["bufferViews"].size()) - 1;
    }
    int accessor(int view_index, int component_type, size_t count, const std::string &type,
                 size_t byte_offset = 0, bool normalized = false) {
        json a = {{"componentType", component_type}, {"count", count}, {"type", type}};
        if (view_index >= 0) a["bufferView"] = view_index;
        if (byte_offset) a["byteOffset"] = byte_offset;
        if (normalized) a["normalized"] = true;
        doc["accessors"].push_back(a);
        return int(doc["accessors"].size()) - 1;
    }
    int floats(const std::vector<float> &v, const std::string &type) {
        size_t nc = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : 4;
        return accessor(view(v.data(), v.size() * 4), kFloat, v.size() / nc, type);
    }
    int indices_u32(const std::vector<uint32_t> &v) {
        return accessor(view(v.data(), v.size() * 4), kU32, v.size(), "SCALAR");
    }
    int indices_u16(const std::vector<uint16_t> &v) {
        return accessor(view(v.data(), v.size() * 2), kU16, v.size(), "SCALAR");
    }
    int indices_u8(const std::vector<uint8_t> &v) {
        return accessor(view(v.data(), v.size()), kU8, v.size(), "SCALAR");
    }
    int mesh(const std::string &name, const json &primitives) {
        doc["meshes"].push_back({{"name", name}, {"primitives", primitives}});
        return int(doc["meshes"].size()) - 1;
    }
    int node(const json &n) {
        doc["nodes"].push_back(n);
        return int(doc["nodes"].size()) - 1;
    }
    void scene(const std::vector<int> &roots) {
        doc["scenes"] = json::array({{{"nodes", roots}}});
        doc["scene"] = 0;
    }
    void embed() {
        doc["buffers"] =
            json::array({{{"byteLength", bin.size()},
                          {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    }
    /// Writes NAME.gltf with the buffer as a data URI (or NAME.bin when external).
    std::string write_gltf(const TempDir &dir, const std::string &name, bool external = false) {
        if (external) {
            std::ofstream(dir.file(name + ".bin"), std::ios::binary)
                .write(reinterpret_cast<const char *>(bin.data()), std::streamsize(bin.size()));
            doc["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", name + ".bin"}}});
        } else {
            embed();
        }
        std::string path = dir.file(name + ".gltf");
        std::ofstream(path) << doc.dump(2);
        return path;
    }
    std::vector<uint8_t> glb_bytes() {
        json d = doc;
        while (bin.size() % 4) bin.push_back(0);
        d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        std::string js = d.dump();
        while (js.size() % 4) js += ' ';
        std::vector<uint8_t> out;
        auto u32 = [&](uint32_t v) {
            for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
        };
        out.insert(out.end(), {'g', 'l', 'T', 'F'});
        u32(2);
        u32(uint32_t(12 + 8 + js.size() + 8 + bin.size()));
        u32(uint32_t(js.size()));
        u32(0x4E4F534A);
        out.insert(out.end(), js.begin(), js.end());
        u32(uint32_t(bin.size()));
        u32(0x004E4942);
        out.insert(out.end(), bin.begin(), bin.end());
        return out;
    }
};

void write_bytes(const std::string &path, const std::vector<uint8_t> &b) {
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char *>(b.data()), std::streamsize(b.size()));
}

/// The unit quad [0,1]² in the XY plane, normal +Z, uv = (x, y).
struct Quad {
    std::vector<float> pos = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    std::vector<float> uv = {0, 0, 1, 0, 1, 1, 0, 1};
    std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
};

/// A one-node scene holding the quad; `extra` attributes are merged into the primitive.
GltfBuilder quad_builder(const Quad &q = Quad(), bool normals = true, bool uvs = true,
                         int material = -1) {
    GltfBuilder b;
    json attrs = {{"POSITION", b.floats(q.pos, "VEC3")}};
    if (normals) attrs["NORMAL"] = b.floats(q.nrm, "VEC3");
    if (uvs) attrs["TEXCOORD_0"] = b.floats(q.uv, "VEC2");
    json prim = {{"attributes", attrs}, {"indices", b.indices_u32(q.idx)}};
    if (material >= 0) prim["material"] = material;
    b.mesh("Quad", json::array({prim}));
    b.scene({b.node({{"mesh", 0}, {"name", "quad"}})});
    return b;
}

/// Loads and expects an Error whose message names the file and contains `needle`.
void expect_load_error(const std::string &path, const std::string &needle) {
    try {
        load_gltf(path);
        ADD_FAILURE() << "no error for " << path;
    } catch (const Error &e) {
        std::string msg = e.what();
        std::string fname = fs::path(path).filename().string();
        EXPECT_NE(msg.find(fname), std::string::npos) << msg;
        EXPECT_NE(msg.find(needle), std::string::npos) << "'" << needle << "' not in: " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "multi-line: " << msg;
    }
}

Vec3f xform(const Mat4f &m, const Vec3f &p) { return Vec3f(m * Vec4f(p, 1.f)); }

}  // namespace

// ---- basic geometry
// ----------------------------------------------------------------------

TEST(GltfIo, UnitQuadLoads) {
    TempDir dir("gltf");
    WarningCapture warnings;
    std::string path = quad_builder().write_gltf(dir, "quad");
    Scene s = load_gltf(path);
    EXPECT_EQ(s.path, path);
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.instances.size(), 1u);
    const Mesh &m = s.meshes[0];
    EXPECT_EQ(m.name, "Quad/0");
    EXPECT_EQ(m.gltf_mesh, 0);
    EXPECT_EQ(m.gltf_primitive, 0);
    EXPECT_EQ(m.material, -1);
    Quad q;
    ASSERT_EQ(m.vertex_count(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(m.positions[i], Vec3f(q.pos[3 * i], q.pos[3 * i + 1], q.pos[3 * i + 2]));
        EXPECT_EQ(m.normals[i], Vec3f(0, 0, 1));
        EXPECT_EQ(m.uv0[i], Vec2f(q.uv[2 * i], q.uv[2 * i + 1]));
        // Generated tangent: ∂p/∂u = +X; this quad's v grows along +Y, so B (toward
        // decreasing v, tangent.h) is −Y = −cross(N, T) → w = −1.
        EXPECT_NEAR(glm::length(Vec3f(m.tangents[i]) - Vec3f(1, 0, 0)), 0.f, 1e-6f);
        EXPECT_EQ(m.tangents[i].w, -1.f);
        EXPECT_NEAR(glm::length(m.direction[i] - Vec3f(1, 0, 0)), 0.f, 1e-6f);
        EXPECT_EQ(m.strength[i], 1.f);
    }
    EXPECT_EQ(m.indices, q.idx);
    EXPECT_TRUE(m.uv1.empty());
    EXPECT_TRUE(m.had_normals);
    EXPECT_FALSE(m.had_tangents);
    EXPECT_EQ(m.field_source, FieldSource::UvTangent);
    EXPECT_STREQ(to_string(m.field_source), "uv_tangent");
    EXPECT_EQ(m.loaded_direction, m.direction);
    EXPECT_EQ(m.loaded_strength, m.strength);
    EXPECT_FALSE(m.field_edited);
    EXPECT_EQ(s.instances[0].mesh, 0);
    EXPECT_EQ(s.instances[0].node, 0);
    EXPECT_EQ(s.instances[0].to_world, Mat4f(1.f));
    Bounds3f b = s.bounds();
    EXPECT_EQ(b.min, Vec3f(0, 0, 0));
    EXPECT_EQ(b.max, Vec3f(1, 1, 0));
    ASSERT_NE(s.source, nullptr);
    // No material: the glTF default (white, metallic 1, roughness 1).
    const Material &mat = s.material_of(m);
    EXPECT_EQ(&mat, &default_material());
    EXPECT_EQ(mat.base_color_factor, Vec4f(1.f));
    EXPECT_EQ(mat.metallic_factor, 1.f);
    EXPECT_EQ(mat.roughness_factor, 1.f);
    EXPECT_TRUE(warnings.messages.empty());
}

TEST(GltfIo, GlbLoadsSameAsGltf) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    std::string path = dir.file("quad.glb");
    write_bytes(path, b.glb_bytes());
    Scene s = load_gltf(path);
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].indices, Quad().idx);
    EXPECT_EQ(s.meshes[0].positions[2], Vec3f(1, 1, 0));
}

// A document in memory loads as the same bytes do from a file, and reads no file.
TEST(GltfIo, DocumentsInMemoryLoadLikeFilesAndReadNoFile) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    const std::vector<uint8_t> glb = b.glb_bytes();
    std::string path = dir.file("quad.glb");
    write_bytes(path, glb);
    Scene file = load_gltf(path);
    Scene memory = load_gltf_from_memory(glb.data(), glb.size(), "pickled.glb");
    EXPECT_EQ(memory.path, "pickled.glb");
    ASSERT_EQ(memory.meshes.size(), 1u);
    EXPECT_EQ(memory.meshes[0].positions, file.meshes[0].positions);
    EXPECT_EQ(memory.meshes[0].normals, file.meshes[0].normals);
    EXPECT_EQ(memory.meshes[0].uv0, file.meshes[0].uv0);
    EXPECT_EQ(memory.meshes[0].indices, file.meshes[0].indices);
    EXPECT_EQ(memory.meshes[0].direction, file.meshes[0].direction);
    ASSERT_TRUE(memory.source);

    // JSON text with its buffer as a data URI loads too.
    b.embed();
    const std::string text = b.doc.dump();
    Scene from_text = load_gltf_from_memory(reinterpret_cast<const unsigned char *>(text.data()),
                                            text.size(), "doc.gltf");
    EXPECT_EQ(from_text.meshes[0].positions, file.meshes[0].positions);

    // An external buffer is refused (no file is even looked for).
    GltfBuilder e = quad_builder();
    e.write_gltf(dir, "external", true);
    std::string ext_text;
    {
        std::ifstream in(dir.file("external.gltf"));
        ext_text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    std::string msg;
    try {
        load_gltf_from_memory(reinterpret_cast<const unsigned char *>(ext_text.data()),
                              ext_text.size(), "mem.gltf");
    } catch (const Error &err) {
        msg = err.what();
    }
    EXPECT_EQ(msg.compare(0, 10, "mem.gltf: "), 0) << msg;
    EXPECT_NE(msg.find("must embed its buffers and images"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;

    // The checks on the raw bytes apply as they do to files.
    std::vector<uint8_t> cut(glb.begin(), glb.begin() + 40);
    msg.clear();
    try {
        load_gltf_from_memory(cut.data(), cut.size(), "cut.glb");
    } catch (const Error &err) {
        msg = err.what();
    }
    EXPECT_EQ(msg.compare(0, 9, "cut.glb: "), 0) << msg;
}

TEST(GltfIo, NodeHierarchyAccumulatesTransforms) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    // parent: translate (1, 2, 3); child: rotate +90° about Y; grandchild: matrix
    // scale 2.
    float h = std::sqrt(0.5f);
    b.doc["nodes"] = json::array();
    int grandchild = 2;
    b.node({{"name", "parent"}, {"translation", {1, 2, 3}}, {"children", {1}}});
    b.node(
        {{"name", "child"}, {"rotation", {0, h, 0, h}}, {"mesh", 0}, {"children", {grandchild}}});
    b.node({{"name", "grandchild"},
            {"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1}},
            {"mesh", 0}});
    b.node({{"name", "other root"}, {"translation", {0, 0, -5}}, {"mesh", 0}});
    b.scene({0, 3});
    Scene s = load_gltf(b.write_gltf(dir, "tree"));
    ASSERT_EQ(s.meshes.size(), 1u);  // one primitive, shared by three instances
    ASSERT_EQ(s.instances.size(), 3u);
    // R_y(90°) maps +X to −Z, +Z to +X.
    const Mat4f &child = s.instances[0].to_world;
    EXPECT_EQ(s.instances[0].node, 1);
    EXPECT_NEAR(glm::length(xform(child, Vec3f(1, 0, 0)) - Vec3f(1, 2, 2)), 0.f, 1e-6f);
    EXPECT_NEAR(glm::length(xform(child, Vec3f(0, 0, 1)) - Vec3f(2, 2, 3)), 0.f, 1e-6f);
    const Mat4f &gc = s.instances[1].to_world;
    EXPECT_EQ(s.instances[1].node, 2);
    EXPECT_NEAR(glm::length(xform(gc, Vec3f(1, 0, 0)) - Vec3f(1, 2, 1)), 0.f, 1e-6f);
    EXPECT_NEAR(glm::length(xform(gc, Vec3f(0, 1, 0)) - Vec3f(1, 4, 3)), 0.f, 1e-6f);
    EXPECT_EQ(s.instances[2].node, 3);
    EXPECT_NEAR(glm::length(xform(s.instances[2].to_world, Vec3f(1, 1, 0)) - Vec3f(1, 1, -5)), 0.f,
                1e-6f);
    for (const Instance &i : s.instances) EXPECT_EQ(i.mesh, 0);
    // Bounds over all instances: x from 0 (other root) to 1 ... z from −5 to 3.
    Bounds3f bb = s.bounds();
    EXPECT_NEAR(bb.min.z, -5.f, 1e-6f);
    EXPECT_NEAR(bb.max.z, 3.f, 1e-6f);
    EXPECT_NEAR(bb.max.y, 4.f, 1e-6f);
}

TEST(GltfIo, NodeCycleIsAnError) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    b.doc["nodes"] = json::array();
    b.node({{"children", {1}}});
    b.node({{"children", {0}}, {"mesh", 0}});
    b.scene({0});
    expect_load_error(b.write_gltf(dir, "cycle"), "appears twice");
}

TEST(GltfIo, NonIndexedPrimitiveGetsGeneratedIndices) {
    TempDir dir("gltf");
    GltfBuilder b;
    std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    int a = b.floats(pos, "VEC3");
    b.mesh("Soup", json::array({{{"attributes", {{"POSITION", a}}}}}));
    b.scene({b.node({{"mesh", 0}})});
    WarningCapture w;
    Scene s = load_gltf(b.write_gltf(dir, "soup"));
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(s.meshes[0].field_source, FieldSource::Arbitrary);
    for (size_t i = 0; i < 6; ++i) {
        EXPECT_NEAR(glm::dot(s.meshes[0].direction[i], s.meshes[0].normals[i]), 0.f, 1e-6f);
        EXPECT_NEAR(glm::length(s.meshes[0].direction[i]), 1.f, 1e-6f);
    }
    EXPECT_TRUE(s.meshes[0].tangents.empty());
    EXPECT_EQ(w.count("has no normals"), 1);
}

TEST(GltfIo, StripsAndFansBecomeTrianglesAndPointsAreSkipped) {
    TempDir dir("gltf");
    GltfBuilder b;
    std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    int a = b.floats(pos, "VEC3");
    int strip_idx = b.indices_u16({0, 1, 2, 3});
    int fan_idx = b.indices_u8({0, 1, 3, 2});
    b.mesh("Strip",
           json::array({{{"attributes", {{"POSITION", a}}}, {"indices", strip_idx}, {"mode", 5}},
                        {{"attributes", {{"POSITION", a}}}, {"indices", fan_idx}, {"mode", 6}},
                        {{"attributes", {{"POSITION", a}}}, {"mode", 0}}}));
    b.scene({b.node({{"mesh", 0}})});
    WarningCapture w;
    Scene s = load_gltf(b.write_gltf(dir, "strip"));
    ASSERT_EQ(s.meshes.size(), 2u);
    EXPECT_EQ(s.instances.size(), 2u);
    EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
    EXPECT_EQ(s.meshes[1].indices, (std::vector<uint32_t>{1, 3, 0, 3, 2, 0}));
    // Both conversions keep a consistent (+Z) winding.
    for (const Mesh &m : s.meshes)
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            const Vec3f *p = m.positions.data();
            const uint32_t *i = &m.indices[3 * t];
            EXPECT_GT(glm::cross(p[i[1]] - p[i[0]], p[i[2]] - p[i[0]]).z, 0.f);
        }
    EXPECT_EQ(w.count("mode 0"), 1);
}

TEST(GltfIo, InterleavedStridesNormalisedUvsAndSparse) {
    TempDir dir("gltf");
    GltfBuilder b;
    // Interleaved position + normal with 4 bytes of padding: stride 28.
    struct Vtx {
        float p[3], n[3], pad;
    };
    std::vector<Vtx> v = {{{0, 0, 0}, {0, 0, 2}, 0},
                          {{1, 0, 0}, {0, 0, 3}, 0},
                          {{1, 1, 0}, {0, 0, 1}, 0},
                          {{0, 1, 0}, {0, 0, 0}, 0}};  // a zero normal: face normal used
    int view = b.view(v.data(), v.size() * sizeof(Vtx), sizeof(Vtx));
    int pa = b.accessor(view, kFloat, 4, "VEC3");
    int na = b.accessor(view, kFloat, 4, "VEC3", 12);
    std::vector<uint16_t> uv16 = {0, 0, 65535, 0, 65535, 65535, 0, 32768};
    int ua = b.accessor(b.view(uv16.data(), uv16.size() * 2), kU16, 4, "VEC2", 0, true);
    // TEXCOORD_1 as a sparse accessor over zeros: vertex 2 gets (0.25, 0.75).
    std::vector<uint8_t> sp_idx = {2, 0, 0, 0};
    std::vector<float> sp_val = {0.25f, 0.75f};
    int iv = b.view(sp_idx.data(), 1);
    int vv = b.view(sp_val.data(), 8);
    b.doc["accessors"].push_back({{"componentType", kFloat},
                                  {"count", 4},
                                  {"type", "VEC2"},
                                  {"sparse",
                                   {{"count", 1},
                                    {"indices", {{"bufferView", iv}, {"componentType", kU8}}},
                                    {"values", {{"bufferView", vv}}}}}});
    int u1 = int(b.doc["accessors"].size()) - 1;
    b.mesh(
        "Interleaved",
        json::array({{{"attributes",
                       {{"POSITION", pa}, {"NORMAL", na}, {"TEXCOORD_0", ua}, {"TEXCOORD_1", u1}}},
                      {"indices", b.indices_u8({0, 1, 2, 0, 2, 3})}}}));
    b.scene({b.node({{"mesh", 0}})});
    Scene s = load_gltf(b.write_gltf(dir, "interleaved"));
    const Mesh &m = s.meshes.at(0);
    EXPECT_EQ(m.positions[2], Vec3f(1, 1, 0));
    EXPECT_EQ(m.positions[3], Vec3f(0, 1, 0));
    for (const Vec3f &n : m.normals) EXPECT_NEAR(glm::length(n - Vec3f(0, 0, 1)), 0, 1e-6);
    EXPECT_EQ(m.uv0[1], Vec2f(1, 0));
    EXPECT_NEAR(m.uv0[3].y, 32768.f / 65535.f, 1e-7f);
    EXPECT_EQ(m.uv1[0], Vec2f(0, 0));
    EXPECT_EQ(m.uv1[2], Vec2f(0.25f, 0.75f));
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(GltfIo, MissingNormalsAreComputedWithAWarning) {
    TempDir dir("gltf");
    WarningCapture w;
    std::string path = quad_builder(Quad(), false).write_gltf(dir, "nonormals");
    Scene s = load_gltf(path);
    const Mesh &m = s.meshes.at(0);
    EXPECT_FALSE(m.had_normals);
    for (const Vec3f &n : m.normals) EXPECT_NEAR(glm::length(n - Vec3f(0, 0, 1)), 0, 1e-6);
    ASSERT_EQ(w.messages.size(), 1u);
    EXPECT_EQ(w.messages[0], path +
                                 ": mesh 'Quad' primitive 0 has no normals; computed "
                                 "from geometry");
}

TEST(GltfIo, ComputedNormalsAreAreaWeighted) {
    // Vertex 0 is shared by a triangle in the XY plane (area 2, +Z) and one in the XZ
    // plane (area 0.5, −Y... oriented +Y here): n ∝ 2·(0,0,1)·2 + 2·0.5·(0,1,0).
    std::vector<Vec3f> p = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}, {1, 0, 0}};
    std::vector<uint32_t> idx = {0, 1, 2, 0, 3, 4};
    std::vector<Vec3f> n = compute_vertex_normals(p, idx);
    Vec3f expected = glm::normalize(Vec3f(0, 0, 4) + Vec3f(0, 1, 0));
    EXPECT_NEAR(glm::length(n[0] - expected), 0.f, 1e-6f);
    EXPECT_NEAR(glm::length(n[1] - Vec3f(0, 0, 1)), 0.f, 1e-6f);
    EXPECT_NEAR(glm::length(n[3] - Vec3f(0, 1, 0)), 0.f, 1e-6f);
}

// ---- bad input
// -----------------------------------------------------------------------------

TEST(GltfIo, MalformedJsonIsAnError) {
    TempDir dir("gltf");
    std::string path = dir.file("broken.gltf");
    std::ofstream(path) << "{ \"asset\": { \"version\": \"2.0\" }, \"nodes\": [ {";
    expect_load_error(path, "");
    std::string not_object = dir.file("array.gltf");
    std::ofstream(not_object) << "[1, 2, 3]";
    expect_load_error(not_object, "");
}

TEST(GltfIo, MissingFileIsAnError) {
    TempDir dir("gltf");
    expect_load_error(dir.file("nothere.gltf"), "no such file");
}

TEST(GltfIo, TruncatedGlbIsAnError) {
    TempDir dir("gltf");
    std::vector<uint8_t> glb = quad_builder().glb_bytes();
    std::string full = dir.file("full.glb");
    write_bytes(full, glb);
    EXPECT_NO_THROW(load_gltf(full));
    for (size_t keep : {glb.size() - 8, glb.size() / 2, size_t(30), size_t(10)}) {
        std::string path = dir.file("trunc" + std::to_string(keep) + ".glb");
        write_bytes(path, std::vector<uint8_t>(glb.begin(), glb.begin() + long(keep)));
        expect_load_error(path, "");
    }
    std::string bad_magic = dir.file("magic.glb");
    std::vector<uint8_t> g2 = glb;
    g2[0] = 'x';
    write_bytes(bad_magic, g2);
    expect_load_error(bad_magic, "magic");
}

TEST(GltfIo, MissingBinIsAnError) {
    TempDir dir("gltf");
    std::string path = quad_builder().write_gltf(dir, "external", true);
    EXPECT_NO_THROW(load_gltf(path));
    fs::remove(dir.file("external.bin"));
    expect_load_error(path, "external.bin");
}

TEST(GltfIo, MissingImageIsAnError) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder(Quad(), true, true, 0);
    b.doc["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    b.doc["textures"] = json::array({{{"source", 0}}});
    b.doc["images"] = json::array({{{"uri", "missing_texture.png"}}});
    WarningCapture w;
    expect_load_error(b.write_gltf(dir, "noimage"), "missing_texture.png");
}

TEST(GltfIo, NanInPositionIsAnError) {
    TempDir dir("gltf");
    Quad q;
    q.pos[4] = std::nanf("");
    expect_load_error(quad_builder(q).write_gltf(dir, "nanpos"),
                      "mesh 'Quad' primitive 0: attribute POSITION: non-finite value (NaN) "
                      "at vertex 1");
}

TEST(GltfIo, InfInNormalIsAnError) {
    TempDir dir("gltf");
    Quad q;
    q.nrm[8] = std::numeric_limits<float>::infinity();
    expect_load_error(quad_builder(q).write_gltf(dir, "infnormal"),
                      "mesh 'Quad' primitive 0: attribute NORMAL: non-finite value (Inf) "
                      "at vertex 2");
}

TEST(GltfIo, NanInTexcoordIsAnError) {
    TempDir dir("gltf");
    Quad q;
    q.uv[7] = -std::numeric_limits<float>::infinity();
    expect_load_error(quad_builder(q).write_gltf(dir, "infuv"), "TEXCOORD_0");
}

TEST(GltfIo, IndexOutOfRangeIsAnError) {
    TempDir dir("gltf");
    Quad q;
    q.idx[4] = 4;
    expect_load_error(quad_builder(q).write_gltf(dir, "badindex"),
                      "mesh 'Quad' primitive 0: index 4 out of range (4 vertices)");
}

// DESIGN §4: what real exports carry is skipped with one warning per mesh and a count.
TEST(GltfIo, ZeroAreaTrianglesAreSkippedWithOneCountedWarning) {
    TempDir dir("gltf");
    Quad q;
    q.idx = {0, 1, 2, 0, 2, 2, 1, 1, 3, 0, 2, 3};  // triangles 1 and 2 repeat an index
    WarningCapture w;
    Scene s = load_gltf(quad_builder(q).write_gltf(dir, "repeated"));
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(w.count("mesh 'Quad' primitive 0: skipped 2 degenerate (zero-area) triangles"), 1);
    EXPECT_EQ(w.messages.size(), 1u);
    Quad c;
    c.pos[9] = 2, c.pos[10] = 2;  // vertex 3 at (2, 2, 0): collinear with 0 and 2
    WarningCapture w2;
    Scene s2 = load_gltf(quad_builder(c).write_gltf(dir, "collinear"));
    EXPECT_EQ(s2.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(w2.count("skipped 1 degenerate (zero-area) triangle"), 1);
}

TEST(GltfIo, IndexCountNotAMultipleOfThreeDropsTheTail) {
    TempDir dir("gltf");
    Quad q;
    q.idx = {0, 1, 2, 0, 2, 3, 0, 1};
    WarningCapture w;
    Scene s = load_gltf(quad_builder(q).write_gltf(dir, "tail"));
    EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(w.count("skipped 2 trailing indexes (the index count is not a multiple of 3)"), 1);
    EXPECT_EQ(w.messages.size(), 1u);
}

TEST(GltfIo, AllDegenerateMeshIsSkippedNotAnError) {
    TempDir dir("gltf");
    Quad q;
    q.idx = {0, 0, 1, 2, 2, 3, 1};
    WarningCapture w;
    Scene s = load_gltf(quad_builder(q).write_gltf(dir, "alldegen"));
    EXPECT_TRUE(s.meshes.empty());
    EXPECT_EQ(w.count("skipped 2 degenerate (zero-area) triangles and 1 trailing index"), 1);
    EXPECT_EQ(w.count("has no triangles; skipped"), 1);
}

TEST(GltfIo, AccessorPastEndOfBufferIsAnError) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    b.doc["accessors"][1]["count"] = 5;  // NORMAL: one element more than its view holds
    expect_load_error(b.write_gltf(dir, "pastend"), "past the end");
    GltfBuilder c = quad_builder();
    c.doc["accessors"][0]["byteOffset"] = 8;  // POSITION shifted past its view
    expect_load_error(c.write_gltf(dir, "offset"), "past the end");
    GltfBuilder d = quad_builder();
    d.doc["bufferViews"][3]["byteLength"] = 4096;  // the index view runs past the buffer
    expect_load_error(d.write_gltf(dir, "viewpastend"), "");
    GltfBuilder e = quad_builder();
    e.doc["bufferViews"][0]["byteStride"] = 8;  // stride smaller than a VEC3 float
    expect_load_error(e.write_gltf(dir, "stride"), "byteStride");
}

TEST(GltfIo, AttributeCountMismatchIsAnError) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    b.doc["accessors"][2]["count"] = 3;  // TEXCOORD_0 has 3 elements, POSITION 4
    expect_load_error(b.write_gltf(dir, "mismatch"),
                      "attribute TEXCOORD_0 has 3 elements but POSITION has 4");
}

TEST(GltfIo, WrongAccessorTypeIsAnError) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    b.doc["accessors"][1]["type"] = "VEC2";
    b.doc["accessors"][1]["count"] = 4;
    expect_load_error(b.write_gltf(dir, "wrongtype"), "expected VEC3");
}

TEST(GltfIo, RequiredUnsupportedExtensionIsAnError) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    b.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    expect_load_error(b.write_gltf(dir, "draco"),
                      "required extensions not supported: KHR_draco_mesh_compression");
}

TEST(GltfIo, UnrenderedExtensionsWarnOnce) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder(Quad(), true, true, 0);
    b.doc["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_texture_transform",
                               "KHR_materials_transmission", "KHR_materials_anisotropy"};
    b.doc["materials"] =
        json::array({{{"extensions",
                       {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1}}},
                        {"KHR_materials_transmission", {{"transmissionFactor", 1}}}}}}});
    WarningCapture w;
    std::string path = b.write_gltf(dir, "clearcoat");
    Scene s = load_gltf(path);
    EXPECT_EQ(w.count("extensions not rendered"), 1);
    EXPECT_EQ(w.count(path + ": extensions not rendered (the base material is used): "
                             "KHR_materials_clearcoat, KHR_materials_transmission"),
              1);
    EXPECT_EQ(w.messages.size(), 1u);
}

// ---- materials and textures
// ----------------------------------------------------------------

TEST(GltfIo, MaterialFactorsAndTexturesPerColourSpace) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder(Quad(), true, true, 0);
    std::vector<uint8_t> rgb = {128, 64, 255, 128, 64, 255, 128, 64, 255, 128, 64, 255};
    std::string uri = "data:image/png;base64," + base64(make_png(2, 2, rgb));
    b.doc["images"] = json::array({{{"uri", uri}}});
    b.doc["samplers"] = json::array({{{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33648}}});
    b.doc["textures"] = json::array({{{"source", 0}, {"sampler", 0}}, {{"source", 0}}});
    json transform = {
        {"offset", {0.5, 0.25}}, {"rotation", 0.3}, {"scale", {2, 3}}, {"texCoord", 1}};
    b.doc["materials"] =
        json::array({{{"name", "brushed"},
                      {"doubleSided", true},
                      {"emissiveFactor", {0.1, 0.2, 0.3}},
                      {"emissiveTexture", {{"index", 0}}},
                      {"normalTexture", {{"index", 1}, {"scale", 0.5}}},
                      {"pbrMetallicRoughness",
                       {{"baseColorFactor", {0.5, 0.6, 0.7, 0.8}},
                        {"metallicFactor", 0.25},
                        {"roughnessFactor", 0.75},
                        {"baseColorTexture",
                         {{"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}}},
                        {"metallicRoughnessTexture", {{"index", 0}}}}},
                      {"extensions",
                       {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}},
                        {"KHR_materials_anisotropy",
                         {{"anisotropyStrength", 0.6},
                          {"anisotropyRotation", 0.0},
                          {"anisotropyTexture", {{"index", 0}}}}}}}},
                     {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    b.doc["extensionsUsed"] = {"KHR_materials_anisotropy", "KHR_texture_transform",
                               "KHR_materials_emissive_strength"};
    WarningCapture w;
    Scene s = load_gltf(b.write_gltf(dir, "materials"));
    EXPECT_TRUE(w.messages.empty());
    ASSERT_EQ(s.materials.size(), 2u);
    const Material &m = s.materials[0];
    EXPECT_EQ(m.name, "brushed");
    EXPECT_TRUE(m.double_sided);
    EXPECT_EQ(m.base_color_factor, Vec4f(0.5f, 0.6f, 0.7f, 0.8f));
    EXPECT_EQ(m.metallic_factor, 0.25f);
    EXPECT_EQ(m.roughness_factor, 0.75f);
    EXPECT_EQ(m.emissive_factor, Color3f(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(m.emissive_strength, 4.f);
    EXPECT_EQ(m.normal_scale, 0.5f);
    EXPECT_TRUE(m.has_anisotropy);
    EXPECT_FLOAT_EQ(m.anisotropy_strength, 0.6f);
    EXPECT_EQ(m.base_color_texture.offset, Vec2f(0.5f, 0.25f));
    EXPECT_EQ(m.base_color_texture.scale, Vec2f(2, 3));
    EXPECT_FLOAT_EQ(m.base_color_texture.rotation, 0.3f);
    EXPECT_EQ(m.base_color_texture.texcoord, 1);
    // Textures: (0, sRGB) for base colour, emissive and material 1's base colour;
    // (0, linear) for metallic-roughness and anisotropy; (1, linear) for the normal map.
    ASSERT_EQ(s.textures.size(), 3u);
    EXPECT_EQ(m.base_color_texture.index, m.emissive_texture.index);
    EXPECT_EQ(s.materials[1].base_color_texture.index, m.base_color_texture.index);
    EXPECT_EQ(m.metallic_roughness_texture.index, m.anisotropy_texture.index);
    EXPECT_NE(m.base_color_texture.index, m.anisotropy_texture.index);
    EXPECT_NE(m.normal_texture.index, m.anisotropy_texture.index);
    const Texture &srgb = s.textures[size_t(m.base_color_texture.index)];
    const Texture &lin = s.textures[size_t(m.anisotropy_texture.index)];
    const Texture &nrm = s.textures[size_t(m.normal_texture.index)];
    EXPECT_EQ(lin.image, nrm.image);  // one decoded image per (image, colour space)
    ASSERT_EQ(srgb.image->channels(), 3);
    EXPECT_FLOAT_EQ(srgb.image->at(1, 1, 0), srgb_to_linear(128 / 255.f));
    EXPECT_FLOAT_EQ(srgb.image->at(0, 1, 2), 1.f);
    EXPECT_FLOAT_EQ(lin.image->at(1, 0, 0), 128 / 255.f);
    EXPECT_FLOAT_EQ(lin.image->at(1, 0, 1), 64 / 255.f);
    EXPECT_TRUE(srgb.nearest);
    EXPECT_EQ(srgb.wrap_s, WrapMode::ClampToEdge);
    EXPECT_EQ(srgb.wrap_t, WrapMode::MirroredRepeat);
    EXPECT_FALSE(nrm.nearest);
    EXPECT_EQ(nrm.wrap_s, WrapMode::Repeat);
    // The anisotropy texture drives the field: RG = (128, 64)/255·2 − 1 in (T, B) with
    // T = +X, B = −Y (generated; the quad's v grows along +Y), strength multiplier =
    // B channel = 1.
    const Mesh &mesh = s.meshes.at(0);
    EXPECT_EQ(mesh.field_source, FieldSource::KhrAnisotropy);
    Vec2f d = glm::normalize(Vec2f(128 / 255.f * 2 - 1, 64 / 255.f * 2 - 1));
    Vec3f groove = glm::cross(Vec3f(d.x, -d.y, 0), Vec3f(0, 0, 1));
    for (size_t i = 0; i < mesh.vertex_count(); ++i) {
        EXPECT_NEAR(std::abs(glm::dot(mesh.direction[i], groove)), 1.f, 1e-5f);
        EXPECT_FLOAT_EQ(mesh.strength[i], 1.f);
    }
}

/// The quad with TANGENT = (1, 0, 0, w) and a KHR_materials_anisotropy material.
GltfBuilder anisotropic_quad(float rotation, float w, bool ms_attributes = false) {
    GltfBuilder b = quad_builder(Quad(), true, true, 0);
    std::vector<float> tan = {1, 0, 0, w, 1, 0, 0, w, 1, 0, 0, w, 1, 0, 0, w};
    json &attrs = b.doc["meshes"][0]["primitives"][0]["attributes"];
    attrs["TANGENT"] = b.floats(tan, "VEC4");
    if (ms_attributes) {
        attrs["_MICROSCULPT_DIRECTION"] =
            b.floats({1, 1, 0.5f, 1, 1, 0.5f, 1, 1, 0.5f, 1, 1, 0.5f}, "VEC3");
        attrs["_MICROSCULPT_STRENGTH"] = b.floats({0.25f, 0.5f, 0.75f, 1}, "SCALAR");
    }
    b.doc["extensionsUsed"] = {"KHR_materials_anisotropy"};
    b.doc["materials"] =
        json::array({{{"extensions",
                       {{"KHR_materials_anisotropy",
                         {{"anisotropyStrength", 0.5}, {"anisotropyRotation", rotation}}}}}}});
    return b;
}

TEST(GltfIo, TangentNearTheFloatRangeLoadsAsAUnitTangent) {
    // Finite but too long to square: it loads as the unit tangent it points along, as
    // other loaders normalise it, and the field built on it is finite.
    TempDir dir("gltf");
    WarningCapture w;
    GltfBuilder b = anisotropic_quad(0.f, 1.f);
    std::vector<float> tan;
    for (int i = 0; i < 4; ++i) tan.insert(tan.end(), {3e38f, 1e38f, 0, 1});
    b.doc["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = b.floats(tan, "VEC4");
    Scene s = load_gltf(b.write_gltf(dir, "big_tangent"));
    const Mesh &m = s.meshes.at(0);
    const Vec3f t = glm::normalize(Vec3f(3, 1, 0));
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR(Vec3f(m.tangents[i]).x, t.x, 1e-6f) << i;
        EXPECT_NEAR(Vec3f(m.tangents[i]).y, t.y, 1e-6f) << i;
        EXPECT_TRUE(std::isfinite(m.direction[i].x) && std::isfinite(m.direction[i].y)) << i;
        EXPECT_NEAR(glm::length(m.direction[i]), 1.f, 1e-5f) << i;
    }
}

TEST(GltfIo, KhrAnisotropyBecomesGrooveField) {
    TempDir dir("gltf");
    WarningCapture w;
    // Rotation 0: stretch = T = +X, groove = (+X) × (+Z) = −Y.
    Scene s0 = load_gltf(anisotropic_quad(0.f, 1.f).write_gltf(dir, "aniso0"));
    const Mesh &m0 = s0.meshes.at(0);
    EXPECT_EQ(m0.field_source, FieldSource::KhrAnisotropy);
    EXPECT_TRUE(m0.had_tangents);
    EXPECT_TRUE(s0.material_of(m0).has_anisotropy);
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR(std::abs(glm::dot(m0.direction[i], Vec3f(0, 1, 0))), 1.f, 1e-6f);
        // And back: the groove's stretch is ±T.
        EXPECT_NEAR(std::abs(groove_to_stretch(m0.direction[i], m0.normals[i]).x), 1.f, 1e-6f);
        EXPECT_EQ(m0.strength[i], 1.f);
    }
    // Rotation π/2: stretch = B = +Y, groove ∥ X.
    Scene s1 = load_gltf(anisotropic_quad(kPiOver2, 1.f).write_gltf(dir, "aniso90"));
    for (const Vec3f &d : s1.meshes.at(0).direction)
        EXPECT_NEAR(std::abs(glm::dot(d, Vec3f(1, 0, 0))), 1.f, 1e-6f);
    // Rotation π/4 tells the handedness apart: w = +1 → stretch (1, 1), groove ∥ (1, −1);
    // w = −1 → B = −Y, stretch (1, −1), groove ∥ (1, 1).
    Vec3f diag_minus = glm::normalize(Vec3f(1, -1, 0)), diag_plus = glm::normalize(Vec3f(1, 1, 0));
    Scene sp = load_gltf(anisotropic_quad(kPiOver4, 1.f).write_gltf(dir, "aniso45p"));
    Scene sm = load_gltf(anisotropic_quad(kPiOver4, -1.f).write_gltf(dir, "aniso45m"));
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR(std::abs(glm::dot(sp.meshes[0].direction[i], diag_minus)), 1.f, 1e-6f);
        EXPECT_NEAR(std::abs(glm::dot(sm.meshes[0].direction[i], diag_plus)), 1.f, 1e-6f);
        EXPECT_EQ(sm.meshes[0].tangents[i].w, -1.f);
    }
    EXPECT_TRUE(w.messages.empty());
}

TEST(GltfIo, MicrosculptAttributeTakesPriority) {
    TempDir dir("gltf");
    Scene s = load_gltf(anisotropic_quad(0.f, 1.f, true).write_gltf(dir, "ms"));
    const Mesh &m = s.meshes.at(0);
    EXPECT_EQ(m.field_source, FieldSource::MicrosculptAttribute);
    Vec3f expected = glm::normalize(Vec3f(1, 1, 0));  // (1, 1, 0.5) projected on z = 0
    const float strengths[] = {0.25f, 0.5f, 0.75f, 1.f};
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR(glm::length(m.direction[i] - expected), 0.f, 1e-6f);
        EXPECT_EQ(m.strength[i], strengths[i]);
    }
    EXPECT_EQ(m.loaded_direction, m.direction);
    EXPECT_EQ(m.loaded_strength, m.strength);
    EXPECT_FALSE(m.field_edited);
}

// ---- lights and cameras
// --------------------------------------------------------------------

TEST(GltfIo, LightsAndCamerasFromNodes) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    float h = std::sqrt(0.5f);
    b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
    b.doc["extensions"]["KHR_lights_punctual"]["lights"] =
        json::array({{{"name", "bulb"},
                      {"type", "point"},
                      {"intensity", 10},
                      {"color", {1, 0.5, 0.25}},
                      {"range", 20}},
                     {{"name", "cone"},
                      {"type", "spot"},
                      {"intensity", 3},
                      {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
                     {{"name", "sun"}, {"type", "directional"}, {"intensity", 2}}});
    b.doc["cameras"] =
        json::array({{{"name", "cam"},
                      {"type", "perspective"},
                      {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}},
                     {{"name", "ortho"},
                      {"type", "orthographic"},
                      {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}}});
    int bulb = b.node(
        {{"translation", {0, 5, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    // Spot: rotated −90° about X, so its −Z axis points down −Y; child of a translated
    // parent.
    int cone = b.node(
        {{"rotation", {-h, 0, 0, h}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
    int cone_parent = b.node({{"translation", {1, 4, 1}}, {"children", {cone}}});
    int sun = b.node(
        {{"rotation", {-h, 0, 0, h}}, {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
    int cam = b.node({{"translation", {0, 0, 5}}, {"camera", 0}});
    int ortho = b.node({{"camera", 1}});
    b.scene({0, bulb, cone_parent, sun, cam, ortho});
    WarningCapture w;
    Scene s = load_gltf(b.write_gltf(dir, "lights"));
    ASSERT_EQ(s.lights.size(), 3u);
    const Light &p = s.lights[0];
    EXPECT_EQ(p.type, LightType::Point);
    EXPECT_EQ(p.name, "bulb");
    EXPECT_EQ(p.position, Vec3f(0, 5, 0));
    EXPECT_EQ(p.intensity, Color3f(10, 5, 2.5f));
    const Light &sp = s.lights[1];
    EXPECT_EQ(sp.type, LightType::Spot);
    EXPECT_EQ(sp.position, Vec3f(1, 4, 1));
    EXPECT_NEAR(glm::length(sp.direction - Vec3f(0, -1, 0)), 0.f, 1e-6f);
    EXPECT_NEAR(sp.cos_inner, std::cos(0.2f), 1e-6f);
    EXPECT_NEAR(sp.cos_outer, std::cos(0.5f), 1e-6f);
    EXPECT_EQ(sp.intensity, Color3f(3));
    const Light &d = s.lights[2];
    EXPECT_EQ(d.type, LightType::Directional);
    // The node's +Z, rotated −90° about X, is +Y: the light shines from above.
    EXPECT_NEAR(glm::length(d.direction - Vec3f(0, 1, 0)), 0.f, 1e-6f);
    EXPECT_EQ(d.intensity, Color3f(2));
    EXPECT_EQ(w.count("'range' is ignored"), 1);
    ASSERT_EQ(s.cameras.size(), 1u);
    EXPECT_EQ(s.find_camera("cam"), 0);
    EXPECT_EQ(s.find_camera("ortho"), -1);
    EXPECT_EQ(w.count("camera 'ortho' is orthographic"), 1);
    const Camera &c = s.cameras[0];
    EXPECT_FLOAT_EQ(c.yfov, 0.8f);
    EXPECT_NEAR(glm::length(c.eye - Vec3f(0, 0, 5)), 0.f, 1e-6f);
    Vec3f fwd = glm::normalize(c.target - c.eye);
    EXPECT_NEAR(glm::length(fwd - Vec3f(0, 0, -1)), 0.f, 1e-6f);
    EXPECT_EQ(w.messages.size(), 2u);
}

// ---- the shared glTF samples
// -----------------------------------------------------------------

TEST(GltfIo, SharedSamplesLoadWithConsistentFields) {
    MICROSCULPT_REQUIRE_SHARED_DATA();
    struct Sample {
        const char *file;
        size_t min_vertices;
        bool anisotropic;
    };
    const Sample samples[] = {
        {"gltf/AnisotropyDiscTest/AnisotropyDiscTest.glb", 100, true},
        {"gltf/AnisotropyRotationTest/AnisotropyRotationTest.glb", 1000, true},
        {"gltf/AnisotropyStrengthTest/AnisotropyStrengthTest.glb", 1000, true},
        {"gltf/NormalTangentTest/NormalTangentTest.glb", 1000, false},
        {"gltf/Sphere/sphere.gltf", 1000, false},
    };
    for (const Sample &smp : samples) {
        SCOPED_TRACE(smp.file);
        WarningCapture w;
        Scene s = load_gltf(shared_data_path(smp.file));
        EXPECT_TRUE(w.messages.empty()) << w.messages.front();
        ASSERT_FALSE(s.meshes.empty());
        EXPECT_GE(s.instances.size(), s.meshes.size());
        size_t vertices = 0;
        int khr_meshes = 0;
        for (const Mesh &m : s.meshes) {
            vertices += m.vertex_count();
            ASSERT_EQ(m.direction.size(), m.vertex_count());
            ASSERT_EQ(m.strength.size(), m.vertex_count());
            ASSERT_EQ(m.normals.size(), m.vertex_count());
            EXPECT_GT(m.triangle_count(), 0u);
            khr_meshes += m.field_source == FieldSource::KhrAnisotropy;
            float worst_len = 0, worst_dot = 0;
            for (size_t i = 0; i < m.vertex_count(); ++i) {
                worst_len = std::max(worst_len, std::abs(glm::length(m.direction[i]) - 1.f));
                worst_dot = std::max(worst_dot, std::abs(glm::dot(m.direction[i], m.normals[i])));
                ASSERT_TRUE(std::isfinite(m.strength[i]));
            }
            EXPECT_LT(worst_len, 1e-5f) << m.name;
            EXPECT_LT(worst_dot, 1e-4f) << m.name;
            if (!m.tangents.empty()) {
                ASSERT_EQ(m.tangents.size(), m.vertex_count());
                for (size_t i = 0; i < m.vertex_count(); ++i) {
                    EXPECT_LT(std::abs(glm::dot(Vec3f(m.tangents[i]), m.normals[i])), 1e-4f);
                    EXPECT_EQ(std::abs(m.tangents[i].w), 1.f);
                }
            }
        }
        EXPECT_GE(vertices, smp.min_vertices);
        bool any_anisotropic = false;
        for (const Material &mat : s.materials) any_anisotropic |= mat.has_anisotropy;
        EXPECT_EQ(any_anisotropic, smp.anisotropic);
        if (smp.anisotropic) EXPECT_GT(khr_meshes, 0);
    }
}

TEST(GltfIo, SharedSampleDetails) {
    MICROSCULPT_REQUIRE_SHARED_DATA();
    Scene nt = load_gltf(shared_data_path("gltf/NormalTangentTest/NormalTangentTest.glb"));
    ASSERT_EQ(nt.meshes.size(), 1u);
    const Mesh &m = nt.meshes[0];
    EXPECT_EQ(m.vertex_count(), 3983u);
    EXPECT_EQ(m.triangle_count(), 7774u);
    EXPECT_FALSE(m.had_tangents);
    EXPECT_EQ(m.tangents.size(), m.vertex_count());
    EXPECT_EQ(m.field_source, FieldSource::UvTangent);
    ASSERT_EQ(nt.materials.size(), 1u);
    EXPECT_TRUE(nt.materials[0].normal_texture.valid());
    EXPECT_TRUE(nt.materials[0].double_sided);

    Scene sphere = load_gltf(shared_data_path("gltf/Sphere/sphere.gltf"));
    ASSERT_EQ(sphere.meshes.size(), 1u);
    EXPECT_EQ(sphere.meshes[0].vertex_count(), 2143u);
    EXPECT_EQ(sphere.meshes[0].triangle_count(), 3968u);
    Bounds3f b = sphere.bounds();
    EXPECT_NEAR(b.min.y, -1.f, 1e-5f);
    EXPECT_NEAR(b.max.x, 1.f, 1e-5f);
    // Every vertex of a unit sphere has its normal along its position.
    for (size_t i = 0; i < sphere.meshes[0].vertex_count(); ++i)
        EXPECT_GT(glm::dot(sphere.meshes[0].normals[i], sphere.meshes[0].positions[i]), 0.99f);

    Scene rot =
        load_gltf(shared_data_path("gltf/AnisotropyRotationTest/AnisotropyRotationTest.glb"));
    int with_texture = 0;
    for (const Material &mat : rot.materials) {
        if (!mat.has_anisotropy) continue;
        EXPECT_FLOAT_EQ(mat.anisotropy_strength, 0.5f);
        with_texture += mat.anisotropy_texture.valid();
    }
    EXPECT_EQ(with_texture, 2);
    for (const Mesh &mesh : rot.meshes) EXPECT_TRUE(mesh.had_tangents);
}

// ---- container, JSON and file-system checks before tinygltf (issue 10) ----------------

namespace {
void set_le32(std::vector<uint8_t> *b, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) (*b)[at + size_t(i)] = uint8_t(v >> (8 * i));
}
uint32_t get_le32(const std::vector<uint8_t> &b, size_t at) {
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
           uint32_t(b[at + 3]) << 24;
}
}  // namespace

TEST(GltfIo, GlbChunkLengthsAreCheckedAgainstTheFile) {
    TempDir dir("gltf");
    std::vector<uint8_t> glb = quad_builder().glb_bytes();
    size_t bin_at = 20 + get_le32(glb, 12);
    // The BIN chunk overstated by 8 bytes (was a heap-buffer-overflow in tinygltf).
    std::vector<uint8_t> over = glb;
    set_le32(&over, bin_at, get_le32(glb, bin_at) + 8);
    write_bytes(dir.file("binover.glb"), over);
    expect_load_error(dir.file("binover.glb"), "runs past the end of the file");
    // The JSON chunk overstated.
    std::vector<uint8_t> json_over = glb;
    set_le32(&json_over, 12, uint32_t(glb.size()));
    write_bytes(dir.file("jsonover.glb"), json_over);
    expect_load_error(dir.file("jsonover.glb"), "GLB JSON chunk length");
    // The header length larger than the file.
    std::vector<uint8_t> len_over = glb;
    set_le32(&len_over, 8, uint32_t(glb.size() + 100));
    write_bytes(dir.file("lenover.glb"), len_over);
    expect_load_error(dir.file("lenover.glb"), "GLB header declares");
}

TEST(GltfIo, GlbVersion1AndGltfAssetVersion1AreRefused) {
    TempDir dir("gltf");
    std::vector<uint8_t> glb = quad_builder().glb_bytes();
    set_le32(&glb, 4, 1);
    write_bytes(dir.file("v1.glb"), glb);
    expect_load_error(dir.file("v1.glb"), "GLB version 1 (glTF 1.0) is not supported");
    set_le32(&glb, 4, 7);
    write_bytes(dir.file("v7.glb"), glb);
    expect_load_error(dir.file("v7.glb"), "unsupported GLB version 7");
    GltfBuilder b = quad_builder();
    b.doc["asset"]["version"] = "1.0";
    expect_load_error(b.write_gltf(dir, "asset1"), "asset.version '1.0' is not supported");
    b.doc["asset"]["version"] = "2.1";
    EXPECT_NO_THROW(load_gltf(b.write_gltf(dir, "asset21")));
}

TEST(GltfIo, DeeplyNestedJsonIsRefusedBeforeParsing) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    // 200 000 levels in extras: overflowed the stack of the recursive parsers.
    std::string deep(200000, '[');
    deep += std::string(200000, ']');
    b.embed();
    std::string js = b.doc.dump();
    js.insert(js.size() - 1, ",\"extras\":" + deep);
    std::ofstream(dir.file("deep.gltf")) << js;
    expect_load_error(dir.file("deep.gltf"), "JSON nested deeper than 128 levels");
    // Brackets inside strings do not count.
    GltfBuilder ok = quad_builder();
    ok.doc["extras"] = {{"note", std::string(1000, '[')}};
    EXPECT_NO_THROW(load_gltf(ok.write_gltf(dir, "brackets")));
}

TEST(GltfIo, DirectoriesAreRefusedWithTheirName) {
    TempDir dir("gltf");
    fs::create_directory(dir.file("scene.gltf"));
    expect_load_error(dir.file("scene.gltf"), "is a directory");
    // A buffer URI naming a directory (was std::bad_alloc).
    GltfBuilder b = quad_builder();
    std::string path = b.write_gltf(dir, "bufdir", true);
    fs::remove(dir.file("bufdir.bin"));
    fs::create_directory(dir.file("bufdir.bin"));
    expect_load_error(path, "bufdir.bin");
    try {
        load_gltf(path);
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
    }
    // An image URI naming a directory.
    GltfBuilder t = quad_builder(Quad(), true, true, 0);
    t.doc["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    t.doc["textures"] = json::array({{{"source", 0}}});
    t.doc["images"] = json::array({{{"uri", "imgdir.png"}}});
    fs::create_directory(dir.file("imgdir.png"));
    expect_load_error(t.write_gltf(dir, "imgdir"), "imgdir.png");
}

TEST(GltfIo, NodeTransformsBeyondTheFloatRangeAreErrors) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    b.doc["nodes"][0]["matrix"] = {1e308, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    expect_load_error(b.write_gltf(dir, "m308"), "node 0: matrix value 1e+308");
    GltfBuilder t = quad_builder();
    t.doc["nodes"][0]["translation"] = {0, -1e39, 0};
    expect_load_error(t.write_gltf(dir, "t39"), "node 0: translation value -1e+39");
}

TEST(GltfIo, DegenerateCameraNodesAreErrors) {
    TempDir dir("gltf");
    auto with_camera = [&](const json &node, double yfov, const std::string &name) {
        GltfBuilder b = quad_builder();
        b.doc["cameras"] = json::array(
            {{{"type", "perspective"}, {"perspective", {{"yfov", yfov}, {"znear", 0.1}}}}});
        json n = node;
        n["camera"] = 0;
        int ni = b.node(n);
        b.scene({0, ni});
        return b.write_gltf(dir, name);
    };
    expect_load_error(with_camera({{"scale", {0, 0, 0}}}, 0.7, "scale0"),
                      "camera 'camera0' (node 1)");
    expect_load_error(with_camera({{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 4, 1}}},
                                  0.7, "singular"),
                      "camera 'camera0' (node 1)");
    expect_load_error(with_camera({{"translation", {0, 0, 3e38}}}, 0.7, "far"), "within");
    expect_load_error(with_camera({{"translation", {0, 0, 4}}}, 3.5, "wide"), "field of view");
    expect_load_error(with_camera({{"translation", {0, 0, 4}}}, 0.0, "zero"), "field of view");
    Scene ok = load_gltf(with_camera({{"translation", {0, 0, 4}}}, 0.7, "ok"));
    ASSERT_EQ(ok.cameras.size(), 1u);
    EXPECT_EQ(ok.cameras[0].problem(), "");
}

TEST(GltfIo, ImagesDeclaringHugeSizesAreRefusedBeforeDecoding) {
    TempDir dir("gltf");
    // A PNG whose IHDR claims 100000 x 100000 texels (the pixel data is 1 x 1).
    std::vector<uint8_t> png = make_png(1, 1, {255, 0, 0});
    for (int k = 0; k < 2; ++k) {
        size_t at = 16 + 4 * size_t(k);
        png[at] = 0, png[at + 1] = 0x01, png[at + 2] = 0x86, png[at + 3] = 0xA0;  // 100000
    }
    std::vector<uint8_t> td(png.begin() + 12, png.begin() + 29);
    uint32_t crc = crc32(td.data(), td.size());
    for (int i = 0; i < 4; ++i) png[29 + size_t(i)] = uint8_t(crc >> (24 - 8 * i));
    write_bytes(dir.file("huge.png"), png);
    GltfBuilder t = quad_builder(Quad(), true, true, 0);
    t.doc["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    t.doc["textures"] = json::array({{{"source", 0}}});
    t.doc["images"] = json::array({{{"uri", "huge.png"}}});
    expect_load_error(t.write_gltf(dir, "hugeimg"), "memory budget");
}

// stb_image decodes a JPEG cut short as grey without a word; the loader refuses it, and the
// whole file still loads (its texel values are the written ones within JPEG's error).
TEST(GltfIo, TruncatedJpegTexturesAreErrors) {
    TempDir dir("gltf");
    Image img(32, 32, 3);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            img.at(x, y, 0) = x < 16 ? 0.8f : 0.2f;
            img.at(x, y, 1) = 0.5f;
            img.at(x, y, 2) = 0.1f;
        }
    const std::string full = dir.file("full.jpg");
    write_ldr(full, img, {0.f, false, 8});
    std::ifstream in(full, std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 400u);
    auto scene_with = [&](const std::string &uri, const std::string &name) {
        GltfBuilder t = quad_builder(Quad(), true, true, 0);
        t.doc["materials"] =
            json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
        t.doc["textures"] = json::array({{{"source", 0}}});
        t.doc["images"] = json::array({{{"uri", uri}}});
        return t.write_gltf(dir, name);
    };
    write_bytes(dir.file("cut.jpg"),
                std::vector<uint8_t>(bytes.begin(), bytes.begin() + bytes.size() * 3 / 5));
    expect_load_error(scene_with("cut.jpg", "cutjpg"), "truncated JPEG");
    write_bytes(dir.file("cut_head.jpg"), std::vector<uint8_t>(bytes.begin(), bytes.begin() + 30));
    expect_load_error(scene_with("cut_head.jpg", "cutheadjpg"), "truncated JPEG");
    Scene ok = load_gltf(scene_with("full.jpg", "fulljpg"));
    ASSERT_EQ(ok.textures.size(), 1u);
    const Vec4f left = ok.textures[0].sample(Vec2f(0.25f, 0.5f));
    const Vec4f right = ok.textures[0].sample(Vec2f(0.75f, 0.5f));
    EXPECT_GT(left.x, right.x + 0.3f);  // 0.8 vs 0.2 as written (linear or sRGB-decoded)
}

TEST(GltfIo, NodeChainsDeeperThanTheCapAreErrors) {
    TempDir dir("gltf");
    auto chain = [&](int depth, const std::string &name) {
        GltfBuilder b = quad_builder();
        b.doc["nodes"] = json::array();
        for (int i = 0; i < depth; ++i) {
            json n = {{"translation", {0, 0, 0.001}}};
            if (i + 1 < depth) n["children"] = {i + 1};
            if (i + 1 == depth) n["mesh"] = 0;
            b.doc["nodes"].push_back(n);
        }
        b.scene({0});
        return b.write_gltf(dir, name);
    };
    Scene ok = load_gltf(chain(1024, "deep1024"));
    ASSERT_EQ(ok.instances.size(), 1u);
    EXPECT_NEAR(ok.instances[0].to_world[3].z, 1.024f, 1e-4f);
    expect_load_error(chain(1025, "deep1025"), "node hierarchy is deeper than 1024 levels");
}

TEST(GltfIo, LightNumbersBeyondTheFloatRangeAreErrors) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder();
    b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
    b.doc["extensions"]["KHR_lights_punctual"]["lights"] =
        json::array({{{"type", "point"}, {"intensity", 1e300}}});
    b.doc["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0;
    expect_load_error(b.write_gltf(dir, "light300"), "light 0: value 1e+300");
    b.doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = -2;
    expect_load_error(b.write_gltf(dir, "lightneg"), "light 0: intensity -2 is negative");
}

// Found by fuzz_export: an image in a bufferView longer than its buffer reached the
// decoder past the end of the buffer (tinygltf does not check; heap-buffer-overflow).
TEST(GltfIo, ImageBufferViewPastItsBufferIsAnError) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder(Quad(), true, true, 0);
    std::vector<uint8_t> png = make_png(2, 2, std::vector<uint8_t>(12, 200));
    int view = b.view(png.data(), png.size());
    b.doc["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    b.doc["textures"] = json::array({{{"source", 0}}});
    b.doc["images"] = json::array({{{"bufferView", view}, {"mimeType", "image/png"}}});
    std::string ok = dir.file("imgview.glb");
    write_bytes(ok, b.glb_bytes());
    EXPECT_EQ(load_gltf(ok).textures.size(), 1u);
    b.doc["bufferViews"][size_t(view)]["byteLength"] = 1 << 20;
    write_bytes(dir.file("imgview_long.glb"), b.glb_bytes());
    expect_load_error(dir.file("imgview_long.glb"), "image 0: bufferView 4");
    expect_load_error(dir.file("imgview_long.glb"), "lies past the end of buffer 0");
    b.doc["bufferViews"][size_t(view)]["byteLength"] = png.size();
    b.doc["bufferViews"][size_t(view)]["byteOffset"] = int64_t(1000000000);
    expect_load_error(b.write_gltf(dir, "imgview_far"), "lies past the end of buffer 0");
}

// The schema's integer properties (gltf_schema_types.cpp): tinygltf reads one it cannot
// parse as absent, so each of these loaded silently (an accessor of zeros, an offset of 0,
// triangles for mode -1) until checked on the JSON (found by scripts/sweep_adversarial.py).
TEST(GltfIo, SchemaIntegerPropertiesMustBeIntegersInRange) {
    TempDir dir("gltf");
    const GltfBuilder good = quad_builder(Quad(), true, true, 0);
    auto with = [&](const std::function<void(json &)> &edit) {
        GltfBuilder b = good;
        b.doc["materials"] = json::array({{{"name", "m"}}});
        edit(b.doc);
        return b;
    };
    EXPECT_EQ(load_gltf(with([](json &) {}).write_gltf(dir, "ok")).meshes.size(), 1u);
    struct Case {
        const char *name;
        std::function<void(json &)> edit;
        const char *needle;
    };
    const std::vector<Case> cases = {
        {"view_2p31", [](json &d) { d["accessors"][1]["bufferView"] = int64_t(1) << 31; },
         "accessors[1].bufferView is 2147483648, outside 0..2147483647"},
        {"mesh_1e308", [](json &d) { d["nodes"][0]["mesh"] = 1e308; },
         "nodes[0].mesh must be an integer in 0..2147483647 (got 1e+308)"},
        {"scene_negative", [](json &d) { d["scene"] = -1; }, "scene is -1, outside 0..2147483647"},
        {"scene_node_string", [](json &d) { d["scenes"][0]["nodes"][0] = "x"; },
         "scenes[0].nodes[0] must be an integer"},
        {"mode_minus_1", [](json &d) { d["meshes"][0]["primitives"][0]["mode"] = -1; },
         "meshes[0].primitives[0].mode is -1, outside 0..6"},
        {"material_string", [](json &d) { d["meshes"][0]["primitives"][0]["material"] = "x"; },
         "meshes[0].primitives[0].material must be an integer"},
        {"attribute_fraction",
         [](json &d) { d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1.5; },
         "meshes[0].primitives[0].attributes.NORMAL must be an integer"},
        {"offset_string", [](json &d) { d["bufferViews"][1]["byteOffset"] = "x"; },
         "bufferViews[1].byteOffset must be an integer"},
        {"offset_float", [](json &d) { d["accessors"][1]["byteOffset"] = 1e308; },
         "accessors[1].byteOffset must be an integer"},
        {"stride_minus_1", [](json &d) { d["bufferViews"][1]["byteStride"] = -1; },
         "bufferViews[1].byteStride is -1, outside 4..252"},
        {"texture_index_2p31",
         [](json &d) {
             d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] = int64_t(1)
                                                                                      << 31;
         },
         "materials[0].pbrMetallicRoughness.baseColorTexture.index is 2147483648"},
        {"anisotropy_texcoord",
         [](json &d) {
             d["materials"][0]["extensions"]["KHR_materials_anisotropy"]["anisotropyTexture"] = {
                 {"index", 0}, {"texCoord", "0"}};
         },
         "materials[0].extensions.KHR_materials_anisotropy.anisotropyTexture.texCoord must be "
         "an integer"},
    };
    for (const Case &c : cases) {
        SCOPED_TRACE(c.name);
        GltfBuilder b = with(c.edit);
        expect_load_error(b.write_gltf(dir, c.name), c.needle);
        write_bytes(dir.file(std::string(c.name) + ".glb"), b.glb_bytes());
        expect_load_error(dir.file(std::string(c.name) + ".glb"), c.needle);
    }
}

// Factors the schema bounds to [0, 1] are clamped with one warning naming the material.
TEST(GltfIo, UnitFactorsOutsideTheirRangeAreClampedWithAWarning) {
    TempDir dir("gltf");
    GltfBuilder b = quad_builder(Quad(), true, true, 0);
    b.doc["materials"] = json::array(
        {{{"name", "brushed"},
          {"pbrMetallicRoughness",
           {{"roughnessFactor", 18446744073709551615.0}, {"metallicFactor", -0.5}}},
          {"extensions", {{"KHR_materials_anisotropy", {{"anisotropyStrength", -1.0}}}}}}});
    b.doc["extensionsUsed"] = {"KHR_materials_anisotropy"};
    test::WarningCapture w;
    const Scene scene = load_gltf(b.write_gltf(dir, "factors"));
    ASSERT_EQ(scene.materials.size(), 1u);
    EXPECT_EQ(scene.materials[0].roughness_factor, 1.f);
    EXPECT_EQ(scene.materials[0].metallic_factor, 0.f);
    EXPECT_EQ(scene.materials[0].anisotropy_strength, 0.f);
    EXPECT_EQ(w.count("material 'brushed': roughnessFactor 1.84467e+19 is outside [0, 1]; "
                      "clamped to 1"),
              1);
    EXPECT_EQ(w.count("material 'brushed': metallicFactor -0.5 is outside [0, 1]; clamped to 0"),
              1);
    EXPECT_EQ(w.count("material 'brushed': anisotropyStrength -1 is outside [0, 1]"), 1);
    EXPECT_EQ(w.messages.size(), 3u);
}

// A GLB longer than its header says: the declared length is read, with one warning.
TEST(GltfIo, GlbTrailingBytesAreIgnoredWithAWarning) {
    TempDir dir("gltf");
    std::vector<uint8_t> bytes = quad_builder().glb_bytes();
    const size_t declared = bytes.size();
    bytes.insert(bytes.end(), 16, 0xAB);
    write_bytes(dir.file("trailing.glb"), bytes);
    test::WarningCapture w;
    EXPECT_EQ(load_gltf(dir.file("trailing.glb")).meshes.size(), 1u);
    EXPECT_EQ(w.count("GLB header declares " + std::to_string(declared) +
                      " bytes but the file has " + std::to_string(declared + 16)),
              1);
}

// ---- UDIM tiles in the anisotropyTexture's extras (gltf_import.cpp udim_tiles) ----

namespace {

/// The anisotropic quad with three 2 × 2 PNG textures (0: RG = (255, 128), 1: RG =
/// (128, 255), 2: the same as 0 but 4 × 4) and an anisotropyTexture (texture 0) whose
/// extras list the tiles `tiles`.
GltfBuilder udim_quad(const json &tiles) {
    GltfBuilder b = anisotropic_quad(0.f, 1.f);
    auto png = [](int n, uint8_t r, uint8_t g) {
        std::vector<uint8_t> rgb;
        for (int i = 0; i < n * n; ++i) rgb.insert(rgb.end(), {r, g, 255});
        return "data:image/png;base64," + base64(make_png(n, n, rgb));
    };
    b.doc["images"] = json::array(
        {{{"uri", png(2, 255, 128)}}, {{"uri", png(2, 128, 255)}}, {{"uri", png(4, 255, 128)}}});
    b.doc["textures"] = json::array({{{"source", 0}}, {{"source", 1}}, {{"source", 2}}});
    json &an = b.doc["materials"][0]["extensions"]["KHR_materials_anisotropy"];
    an["anisotropyTexture"] = {{"index", 0}, {"extras", {{kUdimExtrasKey, tiles}}}};
    return b;
}

}  // namespace

TEST(GltfIo, UdimExtrasMakeATiledField) {
    TempDir dir("gltf");
    WarningCapture w;
    Scene s = load_gltf(
        udim_quad(json::array({{{"udim", 1001}, {"index", 0}}, {{"udim", 1012}, {"index", 1}}}))
            .write_gltf(dir, "udim"));
    EXPECT_TRUE(w.messages.empty()) << w.messages.front();
    const TextureField &f = s.meshes.at(0).texture_field;
    ASSERT_TRUE(f.udim);
    ASSERT_EQ(f.tile_count(), 2);
    EXPECT_EQ(f.tile_udim(0), 1001);
    EXPECT_EQ(f.tile_udim(1), 1012);
    EXPECT_EQ(f.width, 2);
    // Each tile holds its own image: (255, 128) and (128, 255), as the PNG bytes say.
    const Vec3f want[2] = {Vec3f(1.f, 128 / 255.f, 1.f), Vec3f(128 / 255.f, 1.f, 1.f)};
    for (int k = 0; k < 2; ++k) {
        ASSERT_TRUE(f.tile_source(k));
        for (size_t i = 0; i < f.tile_texels(k).size(); ++i) {
            EXPECT_EQ(f.tile_source(k)->rgb(int(i % 2), int(i / 2)), want[k]) << k;
            EXPECT_EQ(f.tile_texels(k)[i], khr_texel_to_field(want[k])) << k;
        }
    }
}

TEST(GltfIo, MalformedUdimExtrasAreErrorsNamingTheProblem) {
    TempDir dir("gltf");
    const std::string key = std::string("anisotropyTexture extras.") + kUdimExtrasKey;
    auto tile = [](const json &udim, const json &index) {
        json t = json::object();
        if (!udim.is_null()) t["udim"] = udim;
        if (!index.is_null()) t["index"] = index;
        return t;
    };
    const json none;
    const std::vector<std::pair<json, std::string>> cases = {
        {json(5), key + " must be an array of 1 to 999 tiles"},
        {json(std::vector<json>(1000, tile(1001, 0))), key + " must be an array of 1 to 999"},
        {json::array({3}), key + "[0] is not an object"},
        {json::array({tile(1001, 0), "x"}), key + "[1] is not an object"},
        {json::array({tile(1000, 0)}), "tile 1000 is not a UDIM number in 1001-2000"},
        {json::array({tile(2001, 0)}), "tile 2001 is not a UDIM number in 1001-2000"},
        {json::array({tile(none, 0)}), "tile -1 is not a UDIM number"},
        {json::array({tile(1001, 0), tile(1001, 1)}),
         "tile 1001 is not a UDIM number in 1001-2000 after the previous tile"},
        {json::array({tile(1002, 0), tile(1001, 1)}),
         "tile 1001 is not a UDIM number in 1001-2000 after the previous tile"},
        {json::array({tile(1001.5, 0)}), key + " udim is not a valid index"},
        {json::array({tile("1001", 0)}), key + " udim is not a valid index"},
        {json::array({tile(1001, none)}), "tile 1001 has no texture index"},
        {json::array({tile(1001, -1)}), "tile 1001 has no texture index"},
        {json::array({tile(1001, 0.5)}), key + " index is not a valid index"},
        {json::array({tile(1001, 0), tile(1002, 3)}), "texture 3 out of range (3 textures)"},
    };
    for (size_t k = 0; k < cases.size(); ++k) {
        SCOPED_TRACE(cases[k].first.dump());
        expect_load_error(udim_quad(cases[k].first).write_gltf(dir, "bad" + std::to_string(k)),
                          cases[k].second);
    }
}

TEST(GltfIo, EmptyUdimExtrasReadAsNoTileList) {
    // tinygltf drops empty objects and arrays from extras, so an empty list reaches the
    // importer as no list at all: the anisotropy texture is the single-tile field.
    TempDir dir("gltf");
    for (const json &empty : {json::array(), json::object()}) {
        WarningCapture w;
        Scene s = load_gltf(udim_quad(empty).write_gltf(dir, "empty"));
        EXPECT_TRUE(w.messages.empty());
        const TextureField &f = s.meshes.at(0).texture_field;
        EXPECT_FALSE(f.udim) << empty.dump();
        EXPECT_EQ(f.tile_count(), 1) << empty.dump();
    }
}

TEST(GltfIo, UdimTilesOfAnotherSizeFallBackToOneTileWithAWarning) {
    TempDir dir("gltf");
    WarningCapture w;
    // Tile 1002 is 4 × 4, tile 1001 2 × 2: the texture is read as the single tile it names.
    Scene s = load_gltf(
        udim_quad(json::array({{{"udim", 1001}, {"index", 0}}, {{"udim", 1002}, {"index", 2}}}))
            .write_gltf(dir, "sizes"));
    ASSERT_EQ(w.messages.size(), 1u);
    EXPECT_NE(w.messages[0].find("sizes.gltf"), std::string::npos) << w.messages[0];
    EXPECT_NE(w.messages[0].find("UDIM tile 1002 has no image or another size than the first"),
              std::string::npos)
        << w.messages[0];
    const TextureField &f = s.meshes.at(0).texture_field;
    EXPECT_FALSE(f.udim);
    ASSERT_EQ(f.tile_count(), 1);
    EXPECT_EQ(f.width, 2);
    EXPECT_EQ(f.tile_texels(0)[0], khr_texel_to_field(Vec3f(1.f, 128 / 255.f, 1.f)));
}
