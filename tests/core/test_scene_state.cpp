// tests/core/test_scene_state.cpp — gltf/scene_state.h: a scene turned into bytes and back is
// the same scene bit for bit — vertex data, an edited vertex field, an edited KHR texture
// field (with its source texels), a two-tile UDIM texture field, the loaded field, the
// flags, materials' factors, instances, added lights and cameras, the environment — both
// for a scene loaded from a file and for one made in memory; damaged, truncated and
// hostile bytes (huge counts) give one microsculpt::Error and allocate nothing.
// Equality is checked field by field with memcmp (bits, not values), independently of the
// serialiser.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "edit/field_setup.h"
#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "field/tangent.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "gltf/scene_state.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "util/error.h"

using namespace microsculpt;
using microsculpt::test::TempDir;

namespace {

template <typename T>
bool same_bits(const std::vector<T> &a, const std::vector<T> &b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
template <typename T>
bool same_bits(const T &a, const T &b) {
    static_assert(std::is_trivially_copyable_v<T>);
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

bool same_image(const std::shared_ptr<const Image> &a, const std::shared_ptr<const Image> &b) {
    if (!a || !b) return !a && !b;
    return a->width() == b->width() && a->height() == b->height() &&
           a->channels() == b->channels() && same_bits(a->data(), b->data());
}

void expect_same_mesh(const Mesh &a, const Mesh &b) {
    SCOPED_TRACE(a.name);
    EXPECT_EQ(a.name, b.name);
    EXPECT_TRUE(same_bits(a.positions, b.positions));
    EXPECT_TRUE(same_bits(a.normals, b.normals));
    EXPECT_TRUE(same_bits(a.uv0, b.uv0));
    EXPECT_TRUE(same_bits(a.uv1, b.uv1));
    EXPECT_TRUE(same_bits(a.tangents, b.tangents));
    EXPECT_EQ(a.indices, b.indices);
    EXPECT_TRUE(same_bits(a.direction, b.direction));
    EXPECT_TRUE(same_bits(a.strength, b.strength));
    EXPECT_TRUE(same_bits(a.loaded_direction, b.loaded_direction));
    EXPECT_TRUE(same_bits(a.loaded_strength, b.loaded_strength));
    EXPECT_EQ(a.field_source, b.field_source);
    EXPECT_EQ(a.field_edited, b.field_edited);
    EXPECT_EQ(a.had_normals, b.had_normals);
    EXPECT_EQ(a.had_tangents, b.had_tangents);
    const TextureField &f = a.texture_field, &g = b.texture_field;
    ASSERT_EQ(f.tile_count(), g.tile_count());
    if (f.empty()) return;
    EXPECT_EQ(f.width, g.width);
    EXPECT_EQ(f.height, g.height);
    EXPECT_EQ(f.udim, g.udim);
    EXPECT_EQ(f.wrap_s, g.wrap_s);
    EXPECT_EQ(f.wrap_t, g.wrap_t);
    EXPECT_EQ(f.nearest, g.nearest);
    EXPECT_EQ(f.mapping.texcoord, g.mapping.texcoord);
    EXPECT_TRUE(same_bits(f.mapping.offset, g.mapping.offset));
    EXPECT_TRUE(same_bits(f.mapping.scale, g.mapping.scale));
    EXPECT_TRUE(same_bits(f.mapping.rotation, g.mapping.rotation));
    for (int k = 0; k < f.tile_count(); ++k) {
        SCOPED_TRACE(k);
        EXPECT_EQ(f.tile_udim(k), g.tile_udim(k));
        EXPECT_TRUE(same_bits(f.tile_texels(k), g.tile_texels(k)));
        EXPECT_TRUE(same_bits(f.tile_loaded(k), g.tile_loaded(k)));
        EXPECT_TRUE(same_image(f.tile_source(k), g.tile_source(k)));
    }
}

void expect_same_scene(const Scene &a, const Scene &b) {
    EXPECT_EQ(a.path, b.path);
    ASSERT_EQ(a.meshes.size(), b.meshes.size());
    for (size_t i = 0; i < a.meshes.size(); ++i) expect_same_mesh(a.meshes[i], b.meshes[i]);
    // Materials keep their indices and values; a mesh's material is the one of the document
    // the export wrote (a copy where the export duplicated one), with the same values.
    ASSERT_GE(b.materials.size(), a.materials.size());
    for (size_t i = 0; i < a.meshes.size() + a.materials.size(); ++i) {
        const bool mesh = i < a.meshes.size();
        if (mesh && a.meshes[i].material < 0) continue;
        const Material &x = mesh ? a.material_of(a.meshes[i]) : a.materials[i - a.meshes.size()];
        const Material &y = mesh ? b.material_of(b.meshes[i]) : b.materials[i - a.meshes.size()];
        SCOPED_TRACE(x.name);
        EXPECT_EQ(x.name, y.name);
        EXPECT_TRUE(same_bits(x.base_color_factor, y.base_color_factor));
        EXPECT_TRUE(same_bits(x.metallic_factor, y.metallic_factor));
        EXPECT_TRUE(same_bits(x.roughness_factor, y.roughness_factor));
        EXPECT_TRUE(same_bits(x.emissive_factor, y.emissive_factor));
        EXPECT_TRUE(same_bits(x.anisotropy_strength, y.anisotropy_strength));
        EXPECT_TRUE(same_bits(x.anisotropy_rotation, y.anisotropy_rotation));
        EXPECT_TRUE(same_bits(x.specular_factor, y.specular_factor));
        EXPECT_EQ(x.has_anisotropy, y.has_anisotropy);
        EXPECT_EQ(x.double_sided, y.double_sided);
    }
    ASSERT_EQ(a.instances.size(), b.instances.size());
    for (size_t i = 0; i < a.instances.size(); ++i) {
        EXPECT_EQ(a.instances[i].mesh, b.instances[i].mesh);
        EXPECT_EQ(a.instances[i].node, b.instances[i].node);
        EXPECT_TRUE(same_bits(a.instances[i].to_world, b.instances[i].to_world));
    }
    ASSERT_EQ(a.lights.size(), b.lights.size());
    for (size_t i = 0; i < a.lights.size(); ++i) {
        const Light &x = a.lights[i], &y = b.lights[i];
        EXPECT_EQ(x.type, y.type);
        EXPECT_EQ(x.name, y.name);
        EXPECT_TRUE(same_bits(x.position, y.position));
        EXPECT_TRUE(same_bits(x.direction, y.direction));
        EXPECT_TRUE(same_bits(x.intensity, y.intensity));
        EXPECT_TRUE(same_bits(x.cos_inner, y.cos_inner));
        EXPECT_TRUE(same_bits(x.cos_outer, y.cos_outer));
    }
    ASSERT_EQ(a.cameras.size(), b.cameras.size());
    for (size_t i = 0; i < a.cameras.size(); ++i) {
        const Camera &x = a.cameras[i], &y = b.cameras[i];
        EXPECT_EQ(x.name, y.name);
        EXPECT_TRUE(same_bits(x.eye, y.eye));
        EXPECT_TRUE(same_bits(x.target, y.target));
        EXPECT_TRUE(same_bits(x.up, y.up));
        EXPECT_TRUE(same_bits(x.yfov, y.yfov));
    }
    ASSERT_EQ(bool(a.environment), bool(b.environment));
    if (a.environment) {
        EXPECT_TRUE(same_bits(a.environment->image().data(), b.environment->image().data()));
        EXPECT_EQ(a.environment->image().width(), b.environment->image().width());
        EXPECT_TRUE(same_bits(a.environment->rotation(), b.environment->rotation()));
        EXPECT_TRUE(same_bits(a.environment->intensity(), b.environment->intensity()));
        EXPECT_EQ(a.environment->mis_compensation(), b.environment->mis_compensation());
    }
}

/// Rotates a mesh's vertex directions about their normals (a brush's kind of edit).
void edit_vertex_field(Mesh *m) {
    for (size_t i = 0; i < m->vertex_count(); ++i) {
        const Vec3f &n = m->normals[i];
        Float a = 0.3f + m->positions[i].x;
        Vec3f d = std::cos(a) * m->direction[i] + std::sin(a) * glm::cross(n, m->direction[i]);
        project_to_tangent_plane(d, n, &m->direction[i]);
        m->strength[i] = 0.25f + 0.5f * std::abs(std::sin(3.f * m->positions[i].y));
    }
    m->field_edited = true;
}

/// Changes every third texel of every tile (the loaded texels stay as they were).
void edit_texture_field(Mesh *m) {
    for (int k = 0; k < m->texture_field.tile_count(); ++k) {
        std::vector<Vec3f> &t = m->texture_field.tile_texels(k);
        for (size_t i = 0; i < t.size(); i += 3)
            t[i] = Vec3f(std::cos(0.1f * Float(i + k)), std::sin(0.1f * Float(i + k)), 0.7f);
    }
    m->field_edited = true;
}

void add_lights_cameras_environment(Scene *s) {
    s->lights.push_back(Light::point(Vec3f(1, 2.5f, 3), Color3f(6, 5, 4)));
    s->lights.back().name = "added point";
    s->lights.push_back(
        Light::spot(Vec3f(0, 3, 2), glm::normalize(Vec3f(0, -1, -0.5f)), 0.2f, 0.45f, Color3f(9)));
    s->lights.push_back(Light::directional(glm::normalize(Vec3f(1, 1, 0)), Color3f(0.5f)));
    s->cameras.push_back(
        Camera::look_at(Vec3f(2, 1.5f, 4), Vec3f(0, 0.3f, 0), Vec3f(0, 1, 0), radians(33.f)));
    s->cameras.back().name = "extra";
    Image env(8, 4, 3);
    for (size_t i = 0; i < env.data().size(); ++i) env.data()[i] = 0.1f + 0.013f * Float(i);
    s->environment = std::make_shared<EnvironmentMap>(std::move(env), 0.6544f, 0.8f, true);
}

/// The demo scene from a file in which the disc's field is a KHR anisotropy texture, with
/// an edited vertex field (sphere), an edited texture field that keeps the texture's texels
/// as its source (disc), edited materials and additions.
Scene loaded_scene(const TempDir &dir) {
    Scene demo = load_gltf(write_demo_scene(dir.file("demo")).gltf);
    int d = find_mesh(demo, "disc");
    demo.meshes[size_t(d)].texture_field = make_texture_field(demo, d, 16);
    demo.meshes[size_t(d)].field_edited = true;
    save_gltf(demo, dir.file("khr.gltf"));
    Scene s = load_gltf(dir.file("khr.gltf"));
    edit_vertex_field(&s.meshes[size_t(find_mesh(s, "sphere"))]);
    Mesh &disc = s.meshes[size_t(find_mesh(s, "disc"))];
    EXPECT_EQ(disc.field_kind(), FieldKind::Texture);
    EXPECT_TRUE(disc.texture_field.tile_source(0));
    edit_texture_field(&disc);
    s.materials[0].roughness_factor = 0.41f;
    s.materials[0].base_color_factor = Vec4f(0.2f, 0.3f, 0.4f, 1.f);
    add_lights_cameras_environment(&s);
    return s;
}

/// A scene made in memory: a sphere with an edited vertex field and a plane whose uvs span
/// UDIM tiles 1001 and 1002, with a two-tile texture field, edited.
Scene generated_scene() {
    Scene s;
    Material brushed;
    brushed.name = "brushed";
    brushed.has_anisotropy = true;
    brushed.anisotropy_strength = 0.8f;
    brushed.metallic_factor = 0.9f;
    s.materials.push_back(brushed);
    s.meshes.push_back(make_uv_sphere(1.f, 8, 16));
    s.meshes.back().name = "sphere/0";
    s.meshes.push_back(make_plane(2.f, 6));
    Mesh &plane = s.meshes.back();
    plane.name = "plane/0";
    plane.material = 0;
    for (Vec2f &uv : plane.uv0) uv.x *= 2.f;
    plane.tangents = generate_tangents(plane.positions, plane.normals, plane.uv0, plane.indices);
    plane.direction =
        uv_tangent_directions(plane.positions, plane.normals, plane.uv0, plane.indices);
    plane.loaded_direction = plane.direction;
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    Mat4f t(1.f);
    t[3] = Vec4f(2.5f, 0, 0, 1);
    s.instances.push_back(Instance{1, t, -1});
    edit_vertex_field(&s.meshes[0]);
    plane.texture_field = make_texture_field(s, 1, 8, true);
    EXPECT_EQ(plane.texture_field.tile_count(), 2);
    edit_texture_field(&plane);
    add_lights_cameras_environment(&s);
    return s;
}

std::string error_of(const std::string &bytes) {
    try {
        deserialize_scene(bytes);
    } catch (const Error &e) {
        return e.what();
    }
    return "";
}

void put_u64(std::string *bytes, size_t at, uint64_t v) { std::memcpy(&(*bytes)[at], &v, 8); }
uint64_t get_u64(const std::string &bytes, size_t at) {
    uint64_t v;
    std::memcpy(&v, &bytes[at], 8);
    return v;
}

}  // namespace

TEST(SceneState, LoadedSceneRoundTripsBitForBit) {
    TempDir dir("scene_state");
    Scene s = loaded_scene(dir);
    std::string bytes = serialize_scene(s);
    Scene back = deserialize_scene(bytes);
    expect_same_scene(s, back);
    ASSERT_TRUE(back.source);  // it can be saved, sculpted and baked again
    EXPECT_GE(back.textures.size(), s.textures.size());
    // Twice over: the state of the copy is the state of the original.
    expect_same_scene(s, deserialize_scene(serialize_scene(back)));
}

TEST(SceneState, GeneratedSceneWithUdimTilesRoundTripsBitForBit) {
    Scene s = generated_scene();
    const Mesh &plane = s.meshes[1];
    ASSERT_EQ(plane.texture_field.tile_udim(1), 1002);
    // The edit left loaded texels different from the texels in both tiles.
    for (int k = 0; k < 2; ++k)
        EXPECT_FALSE(
            same_bits(plane.texture_field.tile_texels(k), plane.texture_field.tile_loaded(k)));
    Scene back = deserialize_scene(serialize_scene(s));
    expect_same_scene(s, back);
    EXPECT_FALSE(back.meshes[1].texture_field.tile_source(0));  // none, as in the original
}

// What the state adds: a plain GLB round trip does not give these bits back.
TEST(SceneState, TheStateIsWhatTheDocumentLoses) {
    Scene s = generated_scene();
    std::string bytes = serialize_scene(s);
    uint64_t glb_size = get_u64(bytes, 8);
    Scene doc_only = load_gltf_from_memory(reinterpret_cast<const unsigned char *>(&bytes[16]),
                                           size_t(glb_size), "doc.glb");
    EXPECT_FALSE(same_bits(doc_only.meshes[1].texture_field.tile_texels(0),
                           s.meshes[1].texture_field.tile_texels(0)));
    EXPECT_TRUE(doc_only.lights.size() == s.lights.size());  // a new document has them all
    EXPECT_FALSE(doc_only.environment);
}

TEST(SceneState, TruncatedAndDamagedBytesAreOneError) {
    Scene s = generated_scene();
    const std::string bytes = serialize_scene(s);
    ASSERT_GT(bytes.size(), 1000u);
    // Every cut, from the header to the last byte of the field hash.
    for (size_t cut : {size_t(0), size_t(3), size_t(7), size_t(12), size_t(20), bytes.size() / 2,
                       bytes.size() - 17, bytes.size() - 1}) {
        std::string msg = error_of(bytes.substr(0, cut));
        EXPECT_NE(msg.find("scene state: "), std::string::npos) << cut << ": " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
    for (size_t k = 1; k < 64; ++k) {
        size_t cut = 16 + get_u64(bytes, 8) + k * (bytes.size() - 16 - get_u64(bytes, 8)) / 64;
        EXPECT_NE(error_of(bytes.substr(0, cut)).find("damaged or truncated"), std::string::npos)
            << cut;
    }
    EXPECT_NE(error_of(bytes + "x").find("damaged or truncated"), std::string::npos);
    std::string bad = bytes;
    bad[0] = 'X';
    EXPECT_NE(error_of(bad).find("not a microsculpt scene state"), std::string::npos);
    bad = bytes;
    bad[4] = 9;
    EXPECT_NE(error_of(bad).find("format version 9"), std::string::npos);
    // A texel changed in the state is caught by the field hash.
    const std::vector<Vec3f> &tile = s.meshes[1].texture_field.tile_texels(1);
    const std::string texels(reinterpret_cast<const char *>(tile.data()), 12 * 16);
    size_t at = bytes.find(texels, 16 + get_u64(bytes, 8));
    ASSERT_NE(at, std::string::npos);
    bad = bytes;
    bad[at + 12 * 5 + 1] ^= 0x40;
    std::string msg = error_of(bad);
    EXPECT_NE(msg.find("the field does not match its hash"), std::string::npos) << msg;
    // Bytes flipped anywhere in the state: an Error or a scene, never anything else.
    for (size_t k = 0; k < 200; ++k) {
        std::string flipped = bytes;
        size_t at = 16 + get_u64(bytes, 8) + (k * 7919) % (bytes.size() - 16 - get_u64(bytes, 8));
        flipped[at] = char(~flipped[at]);
        try {
            deserialize_scene(flipped);
        } catch (const Error &) {
        }
    }
}

// Hostile counts fail on the count itself: nothing of that size is allocated (an
// allocation of 2^61 elements would be std::bad_alloc, not microsculpt::Error).
TEST(SceneState, HostileCountsAreRefusedBeforeAllocating) {
    Scene s = generated_scene();
    const std::string bytes = serialize_scene(s);
    const uint64_t huge = uint64_t(1) << 61;
    // The GLB's length.
    std::string bad = bytes;
    put_u64(&bad, 8, huge);
    std::string msg = error_of(bad);
    EXPECT_NE(msg.find("runs past the end"), std::string::npos) << msg;
    // The first mesh's positions: after the GLB, the path, the mesh count and the name.
    const size_t glb = size_t(get_u64(bytes, 8));
    size_t at = 16 + glb;
    const size_t path = size_t(get_u64(bytes, at));
    at += 8 + path;
    EXPECT_EQ(get_u64(bytes, at), 2u);  // the mesh count
    const size_t mesh_count_at = at;
    at += 8;
    EXPECT_EQ(get_u64(bytes, at), s.meshes[0].name.size());
    at += 8 + s.meshes[0].name.size();
    EXPECT_EQ(get_u64(bytes, at), s.meshes[0].positions.size());
    bad = bytes;
    put_u64(&bad, at, huge);
    msg = error_of(bad);
    EXPECT_NE(msg.find("an array of 2305843009213693952 elements runs past the end"),
              std::string::npos)
        << msg;
    // A mesh count that is not the document's.
    bad = bytes;
    put_u64(&bad, mesh_count_at, huge);
    msg = error_of(bad);
    EXPECT_NE(msg.find("meshes came back from its glTF"), std::string::npos) << msg;
}

// No scene holds a NaN or an infinity where the glTF loader refuses one, so a state
// with one is refused on reading: read as it was, its scene would serialise to a state
// that does not load (the carrying document's TANGENT or POSITION accessor would be
// refused), which fuzz_pickle found. A state that reads must also read again.
TEST(SceneState, NonFiniteValuesAreRefusedAndWhatReadsReadsAgain) {
    Scene s = generated_scene();
    const std::string bytes = serialize_scene(s);
    const size_t glb = size_t(get_u64(bytes, 8));
    size_t at = 16 + glb;
    at += 8 + size_t(get_u64(bytes, at));  // the path
    at += 8;                               // the mesh count
    at += 8 + size_t(get_u64(bytes, at));  // the first mesh's name
    ASSERT_EQ(get_u64(bytes, at), s.meshes[0].positions.size());
    const size_t positions = at + 8, normals = positions + 12 * s.meshes[0].positions.size() + 8;
    ASSERT_EQ(get_u64(bytes, normals - 8), s.meshes[0].normals.size());
    const float values[] = {std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity()};
    for (float v : values) {
        for (auto [where, what] : {std::pair{positions + 12 * 3 + 4, "positions (element 3)"},
                                   std::pair{normals + 12 * 5, "normals (element 5)"}}) {
            std::string bad = bytes;
            std::memcpy(&bad[where], &v, 4);
            std::string msg = error_of(bad);
            EXPECT_NE(msg.find(std::string("a non-finite value in ") + what), std::string::npos)
                << msg;
        }
    }
    // A light's intensity: after its type, name, position and direction.
    std::string key(8, '\0');
    put_u64(&key, 0, std::string("added point").size());
    key += "added point";
    size_t light = bytes.rfind(key);
    ASSERT_NE(light, std::string::npos);
    std::string bad = bytes;
    std::memcpy(&bad[light + key.size() + 24 + 4], &values[1], 4);
    std::string msg = error_of(bad);
    EXPECT_NE(msg.find("a non-finite value in a light's intensity"), std::string::npos) << msg;
    // Whatever reads, serialises to bytes that read again (the fuzz target's property),
    // here over single-float changes of the state to each non-finite value and to huge
    // finite ones.
    size_t reads = 0;
    for (size_t k = 0; k < 300; ++k) {
        std::string changed = bytes;
        size_t off = 16 + glb + 4 * ((k * 7919) % ((bytes.size() - 16 - glb) / 4));
        float v = k % 4 == 3 ? 3e38f : values[k % 3];
        std::memcpy(&changed[off], &v, 4);
        Scene back;
        try {
            back = deserialize_scene(changed);
        } catch (const Error &) {
            continue;
        }
        ++reads;
        std::string again;
        try {
            again = serialize_scene(back);
        } catch (const Error &) {
            continue;  // an export refusing what the state holds is a clean refusal
        }
        EXPECT_NO_THROW(deserialize_scene(again)) << "offset " << off;
    }
    EXPECT_GT(reads, 0u);
}

// The record counts (materials, lights, cameras) are bounded by the bytes that remain:
// an absurd count, or one just past what the rest of the state could hold, is refused on
// the count with its own message before any record is made (without the bound, 2^61
// lights would be std::length_error or bad_alloc, and a count a little too large would
// make the records and fail later on a value).
TEST(SceneState, AbsurdRecordCountsAreRefusedOnTheCount) {
    Scene s = generated_scene();
    const std::string bytes = serialize_scene(s);
    // A record list: its count (u64), then the first record, which starts with `lead`
    // bytes (a light's type) before the length-prefixed `name`.
    auto count_at = [&](const std::string &name, size_t lead) {
        std::string key(8, '\0');
        put_u64(&key, 0, name.size());
        key += name;
        size_t at = bytes.rfind(key);
        EXPECT_NE(at, std::string::npos) << name;
        return at - lead - 8;
    };
    struct Case {
        const char *what;
        size_t at;
        uint64_t count;
        size_t min_bytes;  // the fewest bytes of one record (scene_state.cpp)
    };
    const Case cases[] = {
        {"lights", count_at("added point", 4), s.lights.size(), 4 + 8 + 3 * 12 + 2 * 4},
        {"cameras", count_at("extra", 0), s.cameras.size(), 8 + 3 * 12 + 4},
        {"materials", count_at("brushed", 0), s.materials.size(),
         8 + 16 + 3 * 4 + 12 + 4 + 1 + 3 * 4 + 1},
    };
    for (const Case &c : cases) {
        SCOPED_TRACE(c.what);
        ASSERT_EQ(get_u64(bytes, c.at), c.count);
        const uint64_t left = bytes.size() - c.at - 8;
        for (uint64_t n : {uint64_t(1) << 61, ~uint64_t(0), left / c.min_bytes + 1}) {
            std::string bad = bytes;
            put_u64(&bad, c.at, n);
            std::string msg = error_of(bad);
            EXPECT_NE(
                msg.find("a count of " + std::to_string(n) + " " + c.what + " runs past the end"),
                std::string::npos)
                << msg;
        }
    }
}

TEST(SceneState, ValuesAloneRoundTrip) {
    Light spot =
        Light::spot(Vec3f(0, 3, 2), glm::normalize(Vec3f(0, -1, 0)), 0.1f, 0.4f, Color3f(9, 8, 7));
    spot.name = "s";
    Light l = deserialize_light(serialize_light(spot));
    EXPECT_EQ(l.type, LightType::Spot);
    EXPECT_EQ(l.name, "s");
    EXPECT_TRUE(same_bits(l.cos_outer, spot.cos_outer));
    EXPECT_TRUE(same_bits(l.intensity, spot.intensity));
    Camera cam = Camera::look_at(Vec3f(1, 2, 3), Vec3f(0, 0.5f, 0), Vec3f(0, 1, 0), 0.8f);
    cam.name = "c";
    Camera c = deserialize_camera(serialize_camera(cam));
    EXPECT_EQ(c.name, "c");
    EXPECT_TRUE(same_bits(c.eye, cam.eye) && same_bits(c.yfov, cam.yfov));
    Scene s;
    add_lights_cameras_environment(&s);
    std::shared_ptr<EnvironmentMap> e =
        deserialize_environment(serialize_environment(*s.environment));
    EXPECT_TRUE(same_bits(e->image().data(), s.environment->image().data()));
    EXPECT_TRUE(same_bits(e->rotation(), s.environment->rotation()));
    EXPECT_TRUE(e->mis_compensation());
    const Vec3f d = glm::normalize(Vec3f(0.3f, 0.5f, -0.8f));
    EXPECT_TRUE(same_bits(e->pdf(d), s.environment->pdf(d)));
    EXPECT_THROW(deserialize_light(serialize_light(spot).substr(0, 9)), Error);
    std::string bad_type = serialize_light(spot);
    bad_type[0] = 7;
    EXPECT_THROW(deserialize_light(bad_type), Error);
    EXPECT_THROW(deserialize_camera(serialize_camera(cam) + "?"), Error);
    EXPECT_THROW(deserialize_environment("MSEV"), Error);
}
