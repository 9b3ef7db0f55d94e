// core/gltf/src/scene_state.cpp — a Scene as bytes and back (gltf/scene_state.h): the GLB made
// and read in memory, the state restored over it (meshes, fields, materials, instances,
// lights, cameras, path), the environment, and the checked reader behind all of it.
#include "gltf/scene_state.h"

#include <cmath>
#include <cstring>
#include <iterator>
#include <type_traits>
#include <utility>
#include <vector>

#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/field_state.h"
#include "util/error.h"

namespace microsculpt {

namespace {

constexpr uint32_t kSceneMagic = 0x4353534d;        // "MSSC"
constexpr uint32_t kEnvironmentMagic = 0x5645534d;  // "MSEV"
const char *const kGlbName = "scene state.glb";
// The fewest bytes a record takes (an empty name is its 8-byte length alone): what bounds
// a record count read from the bytes.
constexpr size_t kLightBytes = 4 + 8 + 3 * 12 + 2 * 4;
constexpr size_t kCameraBytes = 8 + 3 * 12 + 4;
constexpr size_t kInstanceBytes = 4 + 64 + 4;
constexpr size_t kMaterialBytes = 8 + 16 + 3 * 4 + 12 + 4 + 1 + 3 * 4 + 1;

// ---- a flat binary writer / reader of PODs, strings and vectors --------------------------------

class Writer {
  public:
    template <typename T>
    void pod(const T &v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const char *p = reinterpret_cast<const char *>(&v);
        m_out.insert(m_out.end(), p, p + sizeof(T));
    }
    void str(const std::string &s) {
        pod(uint64_t(s.size()));
        m_out += s;
    }
    template <typename T>
    void vec(const std::vector<T> &v) {
        static_assert(std::is_trivially_copyable_v<T>);
        pod(uint64_t(v.size()));
        const char *p = reinterpret_cast<const char *>(v.data());
        m_out.append(p, v.size() * sizeof(T));
    }
    void image(const Image *img) {
        pod(uint8_t(img != nullptr));
        if (!img) return;
        pod(int32_t(img->width()));
        pod(int32_t(img->height()));
        pod(int32_t(img->channels()));
        vec(img->data());
    }
    std::string &bytes() { return m_out; }

  private:
    std::string m_out;
};

/// Reads what Writer wrote. Every count is checked against the bytes left before anything
/// is allocated; any inconsistency is fail(), one Error.
class Reader {
  public:
    explicit Reader(const std::string &in) : m_in(in) {}
    template <typename T>
    T pod() {
        T v;
        take(&v, sizeof(T));
        return v;
    }
    bool flag() { return pod<uint8_t>() != 0; }
    std::string str() {
        uint64_t n = pod<uint64_t>();
        check(n, "a string");
        std::string s = m_in.substr(m_pos, size_t(n));
        m_pos += size_t(n);
        return s;
    }
    /// A length-prefixed run of bytes, in place (valid while the input lives).
    const unsigned char *span(size_t *size) {
        uint64_t n = pod<uint64_t>();
        check(n, "a byte string");
        const auto *p = reinterpret_cast<const unsigned char *>(m_in.data()) + m_pos;
        m_pos += size_t(n);
        *size = size_t(n);
        return p;
    }
    template <typename T>
    std::vector<T> vec() {
        uint64_t n = pod<uint64_t>();
        if (n > (m_in.size() - m_pos) / sizeof(T))
            fail("an array of " + std::to_string(n) + " elements runs past the end");
        std::vector<T> v(static_cast<size_t>(n));
        take(v.data(), v.size() * sizeof(T));
        return v;
    }
    /// A value made of Floats (Float, Vec2f..Vec4f, Color3f, Mat4f), every one finite: no
    /// scene holds a NaN or an infinity where the loader refuses one, and the state made
    /// from one would not load again.
    template <typename T>
    T finite(const char *what) {
        T v = pod<T>();
        require_finite(&v, 1, what);
        return v;
    }
    template <typename T>
    std::vector<T> finite_vec(const char *what) {
        std::vector<T> v = vec<T>();
        require_finite(v.data(), v.size(), what);
        return v;
    }
    /// An image; `channels` > 0 requires that many channels.
    std::shared_ptr<Image> image(int channels = 0) {
        if (!flag()) return nullptr;
        int32_t w = pod<int32_t>(), h = pod<int32_t>(), c = pod<int32_t>();
        std::vector<Float> data = finite_vec<Float>("an image");
        if (w < 1 || h < 1 || c < 1 || c > 4 || (channels > 0 && c != channels) ||
            uint64_t(w) * uint64_t(h) * uint64_t(c) != data.size())
            fail("an image of " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                 std::to_string(c) + " does not match its " + std::to_string(data.size()) +
                 " values");
        auto img = std::make_shared<Image>(w, h, c);
        img->data() = std::move(data);
        return img;
    }
    /// A count of records of at least `min_bytes` each: at most the bytes left allow.
    size_t count(const char *what, size_t min_bytes) {
        uint64_t n = pod<uint64_t>();
        if (n > (m_in.size() - m_pos) / min_bytes)
            fail(std::string("a count of ") + std::to_string(n) + " " + what +
                 " runs past the end");
        return size_t(n);
    }
    void expect_end() {
        if (m_pos != m_in.size())
            fail(std::to_string(m_in.size() - m_pos) + " bytes after the end of the state");
    }
    [[noreturn]] void fail(const std::string &why) const {
        throw Error("scene state: the bytes are damaged or truncated (" + why + ", at byte " +
                    std::to_string(m_pos) + " of " + std::to_string(m_in.size()) + ")");
    }

  private:
    template <typename T>
    void require_finite(const T *v, size_t n, const char *what) const {
        static_assert(sizeof(T) % sizeof(Float) == 0);
        constexpr size_t per = sizeof(T) / sizeof(Float);
        for (size_t i = 0; i < n; ++i) {
            Float f[per];
            std::memcpy(f, &v[i], sizeof(T));
            for (size_t c = 0; c < per; ++c)
                if (!std::isfinite(f[c]))
                    fail(std::string("a non-finite value in ") + what + " (element " +
                         std::to_string(i) + ")");
        }
    }
    void check(uint64_t n, const char *what) const {
        if (n > m_in.size() - m_pos)
            fail(std::string(what) + " of " + std::to_string(n) + " bytes runs past the end");
    }
    void take(void *dst, size_t n) {
        check(n, "a value");
        if (n) std::memcpy(dst, m_in.data() + m_pos, n);
        m_pos += n;
    }
    const std::string &m_in;
    size_t m_pos = 0;
};

// ---- lights, cameras, texture references ----------------------------------------------------

void write_light(Writer &w, const Light &l) {
    w.pod(int32_t(l.type));
    w.str(l.name);
    w.pod(l.position);
    w.pod(l.direction);
    w.pod(l.intensity);
    w.pod(l.cos_inner);
    w.pod(l.cos_outer);
}

Light read_light(Reader &r) {
    Light l;
    int32_t type = r.pod<int32_t>();
    if (type < 0 || type > int32_t(LightType::Directional))
        r.fail("light type " + std::to_string(type));
    l.type = LightType(type);
    l.name = r.str();
    l.position = r.finite<Vec3f>("a light's position");
    l.direction = r.finite<Vec3f>("a light's direction");
    l.intensity = r.finite<Color3f>("a light's intensity");
    l.cos_inner = r.finite<Float>("a light's cone");
    l.cos_outer = r.finite<Float>("a light's cone");
    return l;
}

void write_camera(Writer &w, const Camera &c) {
    w.str(c.name);
    w.pod(c.eye);
    w.pod(c.target);
    w.pod(c.up);
    w.pod(c.yfov);
}

Camera read_camera(Reader &r) {
    Camera c;
    c.name = r.str();
    c.eye = r.finite<Vec3f>("a camera");
    c.target = r.finite<Vec3f>("a camera");
    c.up = r.finite<Vec3f>("a camera");
    c.yfov = r.finite<Float>("a camera");
    return c;
}

void write_ref(Writer &w, const TextureRef &r) {
    w.pod(int32_t(r.index));
    w.pod(int32_t(r.texcoord));
    w.pod(r.offset);
    w.pod(r.rotation);
    w.pod(r.scale);
}

TextureRef read_ref(Reader &r) {
    TextureRef t;
    t.index = r.pod<int32_t>();
    t.texcoord = r.pod<int32_t>();
    t.offset = r.finite<Vec2f>("a texture transform");
    t.rotation = r.finite<Float>("a texture transform");
    t.scale = r.finite<Vec2f>("a texture transform");
    return t;
}

WrapMode read_wrap(Reader &r) {
    int32_t w = r.pod<int32_t>();
    if (w != int32_t(WrapMode::Repeat) && w != int32_t(WrapMode::ClampToEdge) &&
        w != int32_t(WrapMode::MirroredRepeat))
        r.fail("wrap mode " + std::to_string(w));
    return WrapMode(w);
}

// ---- the environment ------------------------------------------------------------------------

void write_environment(Writer &w, const EnvironmentMap &env) {
    w.pod(kEnvironmentMagic);
    w.image(&env.image());
    w.pod(env.rotation());
    w.pod(env.intensity());
    w.pod(uint8_t(env.mis_compensation()));
}

std::shared_ptr<EnvironmentMap> read_environment(Reader &r) {
    if (r.pod<uint32_t>() != kEnvironmentMagic) r.fail("not an environment");
    std::shared_ptr<Image> img = r.image();
    if (!img) r.fail("an environment without texels");
    Float rotation = r.finite<Float>("the environment's rotation");
    Float intensity = r.finite<Float>("the environment's intensity");
    bool mis = r.flag();
    return std::make_shared<EnvironmentMap>(std::move(*img), rotation, intensity, mis);
}

// ---- texture fields ---------------------------------------------------------------------------

/// A tile's `loaded` texels as the texels that differ from `texels` (a stroke touches few
/// of a large field's texels), or whole when most differ or the sizes do not match. Exact
/// either way: the differing texels are found by bit comparison.
void write_loaded(Writer &w, const std::vector<Vec3f> &texels, const std::vector<Vec3f> &loaded) {
    std::vector<uint64_t> at;
    if (loaded.size() == texels.size())
        for (size_t i = 0; i < loaded.size() && at.size() * 2 < loaded.size(); ++i)
            if (std::memcmp(&loaded[i], &texels[i], sizeof(Vec3f)) != 0) at.push_back(i);
    if (loaded.size() != texels.size() || at.size() * 2 >= loaded.size()) {
        w.pod(uint8_t(0));
        w.vec(loaded);
        return;
    }
    std::vector<Vec3f> values;
    values.reserve(at.size());
    for (uint64_t i : at) values.push_back(loaded[size_t(i)]);
    w.pod(uint8_t(1));
    w.vec(at);
    w.vec(values);
}

std::vector<Vec3f> read_loaded(Reader &r, const std::vector<Vec3f> &texels) {
    if (!r.flag()) return r.finite_vec<Vec3f>("loaded texels");
    std::vector<uint64_t> at = r.vec<uint64_t>();
    std::vector<Vec3f> values = r.finite_vec<Vec3f>("loaded texels");
    if (at.size() != values.size()) r.fail("loaded texels without their values");
    std::vector<Vec3f> loaded = texels;
    for (size_t k = 0; k < at.size(); ++k) {
        if (at[k] >= loaded.size()) r.fail("loaded texel " + std::to_string(at[k]));
        loaded[size_t(at[k])] = values[k];
    }
    return loaded;
}

/// The texture field beside its FieldState part (the texels): layout, every tile's number,
/// loaded texels and source.
void write_texture_field(Writer &w, const TextureField &f) {
    if (f.empty()) return;
    w.pod(int32_t(f.width));
    w.pod(int32_t(f.height));
    w.pod(uint8_t(f.udim));
    write_ref(w, f.mapping);
    w.pod(int32_t(f.wrap_s));
    w.pod(int32_t(f.wrap_t));
    w.pod(uint8_t(f.nearest));
    for (int k = 0; k < f.tile_count(); ++k) {
        w.pod(int32_t(f.tile_udim(k)));
        write_loaded(w, f.tile_texels(k), f.tile_loaded(k));
        w.image(f.tile_source(k).get());
    }
}

/// The texture field of `tiles` (the FieldState texels; none: a vertex field).
TextureField read_texture_field(Reader &r, std::vector<std::vector<Vec3f>> tiles) {
    TextureField f;
    if (tiles.empty()) return f;
    f.width = r.pod<int32_t>();
    f.height = r.pod<int32_t>();
    if (f.width < 1 || f.height < 1 || uint64_t(f.width) * uint64_t(f.height) != tiles[0].size())
        r.fail("a texture field of " + std::to_string(f.width) + "x" + std::to_string(f.height) +
               " with " + std::to_string(tiles[0].size()) + " texels");
    f.udim = r.flag();
    f.mapping = read_ref(r);
    f.wrap_s = read_wrap(r);
    f.wrap_t = read_wrap(r);
    f.nearest = r.flag();
    if (!f.udim && tiles.size() != 1)
        r.fail(std::to_string(tiles.size()) + " tiles in a field without UDIM");
    const size_t texels = tiles[0].size();
    std::vector<TextureFieldTile> out(tiles.size());
    for (size_t k = 0; k < tiles.size(); ++k) {
        TextureFieldTile &t = out[k];
        t.udim = r.pod<int32_t>();
        if (f.udim &&
            (t.udim < kUdimFirst || t.udim > kUdimLast || (k > 0 && t.udim <= out[k - 1].udim)))
            r.fail("UDIM tile " + std::to_string(t.udim));
        if (tiles[k].size() != texels) r.fail("tiles of different sizes in one texture field");
        t.texels = std::move(tiles[k]);
        t.loaded = read_loaded(r, t.texels);
        t.source = r.image(3);
    }
    f.tiles = std::move(out);
    return f;
}

// ---- meshes and materials ---------------------------------------------------------------------

/// A mesh: vertex data, then its field as scene/field_state.h has it (directions,
/// strengths, edited flag, every tile's texels), then the rest of the field.
void write_mesh(Writer &w, const Mesh &m, const MeshFieldState &field) {
    w.str(m.name);
    w.vec(m.positions);
    w.vec(m.normals);
    w.vec(m.uv0);
    w.vec(m.uv1);
    w.vec(m.tangents);
    w.vec(m.indices);
    w.pod(int32_t(m.field_source));
    w.pod(uint8_t(m.had_normals));
    w.pod(uint8_t(m.had_tangents));
    w.vec(field.direction);
    w.vec(field.strength);
    w.pod(uint8_t(field.edited));
    w.pod(uint64_t(field.tiles.size()));
    for (const std::vector<Vec3f> &t : field.tiles) w.vec(t);
    w.vec(m.loaded_direction);
    w.vec(m.loaded_strength);
    write_texture_field(w, m.texture_field);
}

/// Reads a mesh's state over `m` (the loaded mesh of the same index).
void read_mesh(Reader &r, Mesh *mp) {
    Mesh &m = *mp;
    std::string name = r.str();
    if (name != m.name)
        throw Error("scene state: mesh '" + m.name + "' came back from the glTF where '" + name +
                    "' was");
    m.positions = r.finite_vec<Vec3f>("positions");
    m.normals = r.finite_vec<Vec3f>("normals");
    m.uv0 = r.finite_vec<Vec2f>("texture coordinates");
    m.uv1 = r.finite_vec<Vec2f>("texture coordinates");
    m.tangents = r.finite_vec<Vec4f>("tangents");
    m.indices = r.vec<uint32_t>();
    int32_t source = r.pod<int32_t>();
    if (source < 0 || source > int32_t(FieldSource::Arbitrary))
        r.fail("field source " + std::to_string(source));
    m.field_source = FieldSource(source);
    m.had_normals = r.flag();
    m.had_tangents = r.flag();
    m.direction = r.finite_vec<Vec3f>("the field's directions");
    m.strength = r.finite_vec<Float>("the field's strengths");
    m.field_edited = r.flag();
    std::vector<std::vector<Vec3f>> tiles(r.count("tiles", sizeof(uint64_t)));
    for (std::vector<Vec3f> &t : tiles) t = r.finite_vec<Vec3f>("the field's texels");
    m.loaded_direction = r.finite_vec<Vec3f>("the loaded field");
    m.loaded_strength = r.finite_vec<Float>("the loaded field");
    m.texture_field = read_texture_field(r, std::move(tiles));

    // What every consumer indexes by vertex and triangle must agree.
    const size_t n = m.positions.size();
    auto per_vertex = [&](size_t size, bool optional) { return size == n || (optional && !size); };
    bool ok = per_vertex(m.normals.size(), false) && per_vertex(m.uv0.size(), true) &&
              per_vertex(m.uv1.size(), true) && per_vertex(m.tangents.size(), true) &&
              per_vertex(m.direction.size(), false) && per_vertex(m.strength.size(), false) &&
              per_vertex(m.loaded_direction.size(), true) &&
              per_vertex(m.loaded_strength.size(), true) && m.indices.size() % 3 == 0;
    for (uint32_t i : m.indices) ok = ok && i < n;
    if (!ok) r.fail("mesh '" + name + "' with inconsistent vertex data");
}

/// A material's values without its texture references (those index the reloaded
/// scene's textures, which the document gives back).
void write_material(Writer &w, const Material &m) {
    w.str(m.name);
    w.pod(m.base_color_factor);
    w.pod(m.metallic_factor);
    w.pod(m.roughness_factor);
    w.pod(m.normal_scale);
    w.pod(m.emissive_factor);
    w.pod(m.emissive_strength);
    w.pod(uint8_t(m.has_anisotropy));
    w.pod(m.anisotropy_strength);
    w.pod(m.anisotropy_rotation);
    w.pod(m.specular_factor);
    w.pod(uint8_t(m.double_sided));
}

/// A material's values as write_material wrote them, kept with the texture references of
/// the material they are applied to.
struct MaterialValues {
    std::string name;
    Vec4f base_color_factor;
    Float metallic_factor, roughness_factor, normal_scale;
    Color3f emissive_factor;
    Float emissive_strength;
    bool has_anisotropy;
    Float anisotropy_strength, anisotropy_rotation, specular_factor;
    bool double_sided;

    static MaterialValues read(Reader &r) {
        MaterialValues v;
        v.name = r.str();
        const char *what = "a material";
        v.base_color_factor = r.finite<Vec4f>(what);
        v.metallic_factor = r.finite<Float>(what);
        v.roughness_factor = r.finite<Float>(what);
        v.normal_scale = r.finite<Float>(what);
        v.emissive_factor = r.finite<Color3f>(what);
        v.emissive_strength = r.finite<Float>(what);
        v.has_anisotropy = r.flag();
        v.anisotropy_strength = r.finite<Float>(what);
        v.anisotropy_rotation = r.finite<Float>(what);
        v.specular_factor = r.finite<Float>(what);
        v.double_sided = r.flag();
        return v;
    }
    void apply(Material *m) const {
        m->name = name;
        m->base_color_factor = base_color_factor;
        m->metallic_factor = metallic_factor;
        m->roughness_factor = roughness_factor;
        m->normal_scale = normal_scale;
        m->emissive_factor = emissive_factor;
        m->emissive_strength = emissive_strength;
        m->has_anisotropy = has_anisotropy;
        m->anisotropy_strength = anisotropy_strength;
        m->anisotropy_rotation = anisotropy_rotation;
        m->specular_factor = specular_factor;
        m->double_sided = double_sided;
    }
};

// ---- the scene ------------------------------------------------------------------------------

/// The carrying document: the .glb save_gltf would write, with vertex-edited meshes baked
/// at 16² only (their field travels in the state).
std::string carrying_glb(const Scene &scene) {
    GltfExportOptions o;
    o.texture_size = 16;
    o.supersample = 1;
    o.padding = 0;
    return export_glb(scene, o, kGlbName);
}

void write_state(Writer &w, const Scene &s) {
    const FieldState field = FieldState::capture(s);
    w.str(s.path);
    w.pod(uint64_t(s.meshes.size()));
    for (size_t i = 0; i < s.meshes.size(); ++i) {
        const Mesh &m = s.meshes[i];
        write_mesh(w, m, field.meshes()[i]);
        w.pod(uint8_t(m.material >= 0 && size_t(m.material) < s.materials.size()));
        write_material(w, s.material_of(m));
    }
    w.pod(uint64_t(s.materials.size()));
    for (const Material &m : s.materials) write_material(w, m);
    w.pod(uint64_t(s.instances.size()));
    for (const Instance &i : s.instances) {
        w.pod(int32_t(i.mesh));
        w.pod(i.to_world);
        w.pod(int32_t(i.node));
    }
    w.pod(uint64_t(s.lights.size()));
    for (const Light &l : s.lights) write_light(w, l);
    w.pod(uint64_t(s.cameras.size()));
    for (const Camera &c : s.cameras) write_camera(w, c);
    w.pod(uint8_t(s.environment != nullptr));
    if (s.environment) write_environment(w, *s.environment);
}

void read_state(Reader &r, Scene *sp) {
    Scene &s = *sp;
    s.path = r.str();
    uint64_t meshes = r.pod<uint64_t>();
    if (meshes != s.meshes.size())
        throw Error("scene state: " + std::to_string(s.meshes.size()) +
                    " meshes came back from its glTF where it had " + std::to_string(meshes));
    std::vector<std::pair<int, MaterialValues>> per_mesh;
    for (Mesh &m : s.meshes) {
        read_mesh(r, &m);
        bool has = r.flag();
        MaterialValues v = MaterialValues::read(r);
        if (has) per_mesh.emplace_back(m.material, std::move(v));
    }
    // The original materials first (the export keeps them at their indices), then, for
    // a mesh whose material the export duplicated, its own material's values.
    size_t materials = r.count("materials", kMaterialBytes);
    for (size_t k = 0; k < materials; ++k) {
        MaterialValues v = MaterialValues::read(r);
        if (k < s.materials.size()) v.apply(&s.materials[k]);
    }
    for (const auto &[index, v] : per_mesh)
        if (index >= 0 && size_t(index) < s.materials.size()) v.apply(&s.materials[size_t(index)]);
    s.instances.resize(r.count("instances", kInstanceBytes));
    for (Instance &i : s.instances) {
        i.mesh = r.pod<int32_t>();
        i.to_world = r.finite<Mat4f>("an instance's transform");
        i.node = r.pod<int32_t>();
        if (i.mesh < 0 || size_t(i.mesh) >= s.meshes.size())
            r.fail("an instance of mesh " + std::to_string(i.mesh));
    }
    s.lights.resize(r.count("lights", kLightBytes));
    for (Light &l : s.lights) l = read_light(r);
    s.cameras.resize(r.count("cameras", kCameraBytes));
    for (Camera &c : s.cameras) c = read_camera(r);
    s.environment = r.flag() ? read_environment(r) : nullptr;
}

/// One value alone: its record, and the record read back with nothing after it.
template <typename T, typename Write>
std::string value_bytes(const T &value, Write write) {
    Writer w;
    write(w, value);
    return std::move(w.bytes());
}
template <typename Read>
auto value_of(const std::string &bytes, Read read) {
    Reader r(bytes);
    auto value = read(r);
    r.expect_end();
    return value;
}

}  // namespace

std::string serialize_scene(const Scene &scene) {
    Writer w;
    w.pod(kSceneMagic);
    w.pod(kSceneStateVersion);
    w.str(carrying_glb(scene));
    write_state(w, scene);
    w.str(field_hash(scene));
    return std::move(w.bytes());
}

Scene deserialize_scene(const std::string &bytes) {
    Reader r(bytes);
    if (r.pod<uint32_t>() != kSceneMagic) r.fail("not a microsculpt scene state");
    uint32_t version = r.pod<uint32_t>();
    if (version != kSceneStateVersion)
        throw Error("scene state: format version " + std::to_string(version) +
                    " (this build reads version " + std::to_string(kSceneStateVersion) + ")");
    size_t glb_size = 0;
    const unsigned char *glb = r.span(&glb_size);
    Scene scene = load_gltf_from_memory(glb, glb_size, kGlbName);
    read_state(r, &scene);
    std::string hash = r.str();
    r.expect_end();
    if (hash != field_hash(scene)) r.fail("the field does not match its hash");
    return scene;
}

std::string serialize_environment(const EnvironmentMap &env) {
    return value_bytes(env, write_environment);
}
std::shared_ptr<EnvironmentMap> deserialize_environment(const std::string &bytes) {
    return value_of(bytes, read_environment);
}
std::string serialize_camera(const Camera &camera) { return value_bytes(camera, write_camera); }
Camera deserialize_camera(const std::string &bytes) { return value_of(bytes, read_camera); }
std::string serialize_light(const Light &light) { return value_bytes(light, write_light); }
Light deserialize_light(const std::string &bytes) { return value_of(bytes, read_light); }

}  // namespace microsculpt
