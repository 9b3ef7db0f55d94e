// bindings/py_pickle.cpp — pickling of Scene, Environment, Camera and Light (DESIGN §9:
// scenes travel to Dask workers as their glTF bytes plus what the glTF does not hold).
//
// A Scene pickles as (format version, files, state, environment):
//  - files: {relative name: bytes}, what Scene.save() writes for it into a private
//    temporary directory — as a .glb, so buffers and images are embedded and the scene
//    loaded from it refers to no file that outlives the load. Unpickling writes them into
//    another one and loads them, so the worker's scene has a source document and can be
//    saved, sculpted and baked there.
//  - state: the in-memory values that a save/load round trip does not give back exactly,
//    restored over the loaded scene so that it renders, bakes and sculpts bit-identically:
//    every mesh's vertex data and field (texture fields are float in memory but 16-bit
//    PNGs in the file; vertex fields are projected on load; a tool's `loaded` data and
//    `field_edited`; every UDIM tile of a texture field), the instances, ALL lights and
//    cameras (those added in memory, e.g. --light style, are not in the source document
//    the exporter copies), the materials' factors (edited in memory) and the scene's path.
//    Texture images are not carried: they come back from the files unchanged.
//  - environment: None, or the map's float texels as raw bytes with its rotation (radians,
//    as stored), intensity and MIS-compensation flag — the map itself, never a path, so no
//    shared file system is needed.
// The carrying glTF bakes vertex-edited meshes' KHR textures at 16² only (the field
// itself travels in `state`; a later save() on the worker bakes again at its own size).
// Warnings of the internal save/load are dropped (they were given when the scene was
// loaded). Camera and Light pickle as free-standing values (a scene's element pickles as
// a copy, like .copy()); Environment as in a scene's state.
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "py_common.h"
#include "util/error.h"

namespace microsculpt::python {

namespace {

namespace fs = std::filesystem;

constexpr int kPickleVersion = 2;             // 2: UDIM texture-field tiles
constexpr uint32_t kStateMagic = 0x4b50534d;  // "MSPK"

// ---- a flat binary writer / reader of PODs, strings and vectors ------------------------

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
        m_out.insert(m_out.end(), s.begin(), s.end());
    }
    template <typename T>
    void vec(const std::vector<T> &v) {
        static_assert(std::is_trivially_copyable_v<T>);
        pod(uint64_t(v.size()));
        const char *p = reinterpret_cast<const char *>(v.data());
        m_out.insert(m_out.end(), p, p + v.size() * sizeof(T));
    }
    void image(const Image *img) {
        pod(uint8_t(img != nullptr));
        if (!img) return;
        pod(int32_t(img->width()));
        pod(int32_t(img->height()));
        pod(int32_t(img->channels()));
        vec(img->data());
    }
    const std::string &bytes() const { return m_out; }

  private:
    std::string m_out;
};

class Reader {
  public:
    explicit Reader(const std::string &in) : m_in(in) {}
    template <typename T>
    T pod() {
        T v;
        take(&v, sizeof(T));
        return v;
    }
    std::string str() {
        uint64_t n = pod<uint64_t>();
        check(n);
        std::string s = m_in.substr(m_pos, size_t(n));
        m_pos += size_t(n);
        return s;
    }
    template <typename T>
    std::vector<T> vec() {
        uint64_t n = pod<uint64_t>();
        if (n > (m_in.size() - m_pos) / sizeof(T)) fail();
        std::vector<T> v(static_cast<size_t>(n));
        take(v.data(), v.size() * sizeof(T));
        return v;
    }
    std::shared_ptr<Image> image() {
        if (!pod<uint8_t>()) return nullptr;
        int w = pod<int32_t>(), h = pod<int32_t>(), c = pod<int32_t>();
        std::vector<Float> data = vec<Float>();
        if (w < 0 || h < 0 || c < 0 || data.size() != size_t(w) * size_t(h) * size_t(c)) fail();
        auto img = std::make_shared<Image>(w, h, c);
        img->data() = std::move(data);
        return img;
    }
    /// An element count: at most the bytes left (every element takes at least one).
    size_t count() {
        uint64_t n = pod<uint64_t>();
        check(n);
        return size_t(n);
    }
    bool done() const { return m_pos == m_in.size(); }
    [[noreturn]] static void fail() {
        throw Error("unpickling a Scene: the pickled state is damaged or truncated");
    }

  private:
    void check(uint64_t n) const {
        if (n > m_in.size() - m_pos) fail();
    }
    void take(void *dst, size_t n) {
        check(n);
        if (n) std::memcpy(dst, m_in.data() + m_pos, n);
        m_pos += n;
    }
    const std::string &m_in;
    size_t m_pos = 0;
};

// ---- the pieces of a scene's state --------------------------------------------------------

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
    t.offset = r.pod<Vec2f>();
    t.rotation = r.pod<Float>();
    t.scale = r.pod<Vec2f>();
    return t;
}

/// A texture field's `loaded` texels as the texels that differ from `texels` (a stroke
/// touches few of a large field's texels), or whole when most differ or the sizes do not
/// match. Exact either way: the differing texels are found by bit comparison.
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
    for (uint64_t i : at) values.push_back(loaded[size_t(i)]);
    w.pod(uint8_t(1));
    w.vec(at);
    w.vec(values);
}

std::vector<Vec3f> read_loaded(Reader &r, const std::vector<Vec3f> &texels) {
    if (r.pod<uint8_t>() == 0) return r.vec<Vec3f>();
    std::vector<uint64_t> at = r.vec<uint64_t>();
    std::vector<Vec3f> values = r.vec<Vec3f>();
    if (at.size() != values.size()) Reader::fail();
    std::vector<Vec3f> loaded = texels;
    for (size_t k = 0; k < at.size(); ++k) {
        if (at[k] >= loaded.size()) Reader::fail();
        loaded[size_t(at[k])] = values[k];
    }
    return loaded;
}

void write_mesh(Writer &w, const Mesh &m) {
    w.str(m.name);
    w.vec(m.positions);
    w.vec(m.normals);
    w.vec(m.uv0);
    w.vec(m.uv1);
    w.vec(m.tangents);
    w.vec(m.indices);
    w.vec(m.direction);
    w.vec(m.strength);
    w.pod(int32_t(m.field_source));
    w.vec(m.loaded_direction);
    w.vec(m.loaded_strength);
    w.pod(uint8_t(m.field_edited));
    w.pod(uint8_t(m.had_normals));
    w.pod(uint8_t(m.had_tangents));
    const TextureField &f = m.texture_field;
    w.pod(int32_t(f.width));
    w.pod(int32_t(f.height));
    // Tile 0 (an empty one for a vertex field), then the others.
    const TextureFieldTile none;
    const TextureFieldTile &first = f.empty() ? none : f.tiles.front();
    w.vec(first.texels);
    write_loaded(w, first.texels, first.loaded);
    w.image(first.source.get());
    w.pod(uint8_t(f.udim));
    w.pod(int32_t(first.udim));
    w.pod(uint64_t(f.empty() ? 0 : f.tiles.size() - 1));
    for (size_t k = 1; k < f.tiles.size(); ++k) {
        const TextureFieldTile &t = f.tiles[k];
        w.pod(int32_t(t.udim));
        w.vec(t.texels);
        write_loaded(w, t.texels, t.loaded);
        w.image(t.source.get());
    }
    write_ref(w, f.mapping);
    w.pod(int32_t(f.wrap_s));
    w.pod(int32_t(f.wrap_t));
    w.pod(uint8_t(f.nearest));
}

/// Reads a mesh's state over `m` (the loaded mesh of the same index).
void read_mesh(Reader &r, Mesh *mp) {
    Mesh &m = *mp;
    std::string name = r.str();
    if (name != m.name)
        throw Error("unpickling a Scene: mesh '" + m.name + "' came back where '" + name + "' was");
    m.positions = r.vec<Vec3f>();
    m.normals = r.vec<Vec3f>();
    m.uv0 = r.vec<Vec2f>();
    m.uv1 = r.vec<Vec2f>();
    m.tangents = r.vec<Vec4f>();
    m.indices = r.vec<uint32_t>();
    m.direction = r.vec<Vec3f>();
    m.strength = r.vec<Float>();
    m.field_source = FieldSource(r.pod<int32_t>());
    m.loaded_direction = r.vec<Vec3f>();
    m.loaded_strength = r.vec<Float>();
    m.field_edited = r.pod<uint8_t>() != 0;
    m.had_normals = r.pod<uint8_t>() != 0;
    m.had_tangents = r.pod<uint8_t>() != 0;
    TextureField &f = m.texture_field;
    f.width = r.pod<int32_t>();
    f.height = r.pod<int32_t>();
    TextureFieldTile first;
    first.texels = r.vec<Vec3f>();
    first.loaded = read_loaded(r, first.texels);
    first.source = r.image();
    f.udim = r.pod<uint8_t>() != 0;
    first.udim = r.pod<int32_t>();
    f.tiles.clear();
    if (!first.texels.empty()) f.tiles.push_back(std::move(first));
    for (size_t k = r.count(); k > 0; --k) {
        TextureFieldTile t;
        t.udim = r.pod<int32_t>();
        t.texels = r.vec<Vec3f>();
        t.loaded = read_loaded(r, t.texels);
        t.source = r.image();
        f.tiles.push_back(std::move(t));
    }
    f.mapping = read_ref(r);
    f.wrap_s = WrapMode(r.pod<int32_t>());
    f.wrap_t = WrapMode(r.pod<int32_t>());
    f.nearest = r.pod<uint8_t>() != 0;
}

/// A material's values without its texture references (those index the reloaded
/// scene's textures, which the files give back).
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
        v.base_color_factor = r.pod<Vec4f>();
        v.metallic_factor = r.pod<Float>();
        v.roughness_factor = r.pod<Float>();
        v.normal_scale = r.pod<Float>();
        v.emissive_factor = r.pod<Color3f>();
        v.emissive_strength = r.pod<Float>();
        v.has_anisotropy = r.pod<uint8_t>() != 0;
        v.anisotropy_strength = r.pod<Float>();
        v.anisotropy_rotation = r.pod<Float>();
        v.specular_factor = r.pod<Float>();
        v.double_sided = r.pod<uint8_t>() != 0;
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
    int type = r.pod<int32_t>();
    if (type < 0 || type > int(LightType::Directional)) Reader::fail();
    l.type = LightType(type);
    l.name = r.str();
    l.position = r.pod<Vec3f>();
    l.direction = r.pod<Vec3f>();
    l.intensity = r.pod<Color3f>();
    l.cos_inner = r.pod<Float>();
    l.cos_outer = r.pod<Float>();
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
    c.eye = r.pod<Vec3f>();
    c.target = r.pod<Vec3f>();
    c.up = r.pod<Vec3f>();
    c.yfov = r.pod<Float>();
    return c;
}

std::string scene_state(const Scene &s) {
    Writer w;
    w.pod(kStateMagic);
    w.str(s.path);
    w.pod(uint64_t(s.meshes.size()));
    for (const Mesh &m : s.meshes) {
        write_mesh(w, m);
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
    return w.bytes();
}

void restore_state(Scene *sp, const std::string &bytes) {
    Scene &s = *sp;
    Reader r(bytes);
    if (r.pod<uint32_t>() != kStateMagic) Reader::fail();
    s.path = r.str();
    uint64_t meshes = r.pod<uint64_t>();
    if (meshes != s.meshes.size())
        throw Error("unpickling a Scene: " + std::to_string(s.meshes.size()) +
                    " meshes came back from its glTF where it had " + std::to_string(meshes));
    std::vector<std::pair<int, MaterialValues>> per_mesh;
    for (Mesh &m : s.meshes) {
        read_mesh(r, &m);
        bool has = r.pod<uint8_t>() != 0;
        MaterialValues v = MaterialValues::read(r);
        if (has) per_mesh.emplace_back(m.material, std::move(v));
    }
    // The original materials first (the export keeps them at their indices), then, for
    // a mesh whose material the export duplicated, its own material's values.
    uint64_t materials = r.pod<uint64_t>();
    for (uint64_t k = 0; k < materials; ++k) {
        MaterialValues v = MaterialValues::read(r);
        if (k < s.materials.size()) v.apply(&s.materials[size_t(k)]);
    }
    for (const auto &[index, v] : per_mesh)
        if (index >= 0 && size_t(index) < s.materials.size()) v.apply(&s.materials[size_t(index)]);
    s.instances.resize(r.count());
    for (Instance &i : s.instances) {
        i.mesh = r.pod<int32_t>();
        i.to_world = r.pod<Mat4f>();
        i.node = r.pod<int32_t>();
        if (i.mesh < 0 || size_t(i.mesh) >= s.meshes.size()) Reader::fail();
    }
    s.lights.resize(r.count());
    for (Light &l : s.lights) l = read_light(r);
    s.cameras.resize(r.count());
    for (Camera &c : s.cameras) c = read_camera(r);
    if (!r.done()) Reader::fail();
}

// ---- the environment ------------------------------------------------------------------------

py::object env_state(const std::shared_ptr<const EnvironmentMap> &env) {
    if (!env) return py::none();
    const Image &img = env->image();
    py::bytes texels(reinterpret_cast<const char *>(img.data().data()),
                     img.data().size() * sizeof(Float));
    return py::make_tuple(img.width(), img.height(), img.channels(), texels, env->rotation(),
                          env->intensity(), env->mis_compensation());
}

std::shared_ptr<EnvironmentMap> env_from_state(py::handle state) {
    if (state.is_none()) return nullptr;
    auto t = state.cast<py::tuple>();
    if (t.size() != 7) throw py::value_error("unpickling an Environment: bad state");
    int w = t[0].cast<int>(), h = t[1].cast<int>(), c = t[2].cast<int>();
    std::string texels = t[3].cast<std::string>();
    Float rotation = t[4].cast<Float>(), intensity = t[5].cast<Float>();
    bool mis = t[6].cast<bool>();
    if (w < 1 || h < 1 || c < 1 || texels.size() != size_t(w) * h * c * sizeof(Float))
        throw py::value_error("unpickling an Environment: bad state");
    Image img(w, h, c);
    std::memcpy(img.data().data(), texels.data(), texels.size());
    return without_gil(
        [&] { return std::make_shared<EnvironmentMap>(std::move(img), rotation, intensity, mis); });
}

// ---- files through a private temporary directory ------------------------------------------

/// A fresh directory under the system's temporary directory, removed with its contents.
class TempDir {
  public:
    TempDir() {
        std::string pattern = (fs::temp_directory_path() / "microsculpt-pickle-XXXXXX").string();
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        if (!mkdtemp(buf.data()))
            throw Error(pattern + ": cannot create a temporary directory for pickling");
        m_path = buf.data();
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(m_path, ec);
    }
    const fs::path &path() const { return m_path; }

  private:
    fs::path m_path;
};

std::string read_bytes(const fs::path &p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) throw Error(p.string() + ": cannot read");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

constexpr const char *kSceneFile = "scene.glb";

/// Runs f() without the GIL and drops the library's warnings it queued: the internal
/// save/load of a pickle repeats what the user was told when the scene was loaded.
template <typename F>
void quietly_without_gil(F &&f) {
    try {
        py::gil_scoped_release release;
        f();
    } catch (...) {
        discard_warnings();
        throw;
    }
    discard_warnings();
}

py::tuple scene_getstate(const Scene &scene) {
    Scene copy = scene;
    std::vector<std::pair<std::string, std::string>> files;
    std::string state;
    quietly_without_gil([&] {
        TempDir dir;
        GltfExportOptions o;
        o.texture_size = 16;
        o.supersample = 1;
        o.padding = 0;
        save_gltf(copy, (dir.path() / kSceneFile).string(), o);
        for (const fs::directory_entry &e : fs::recursive_directory_iterator(dir.path()))
            if (e.is_regular_file())
                files.emplace_back(fs::relative(e.path(), dir.path()).generic_string(),
                                   read_bytes(e.path()));
        state = scene_state(copy);
    });
    py::dict out;
    for (const auto &[name, bytes] : files) out[py::str(name)] = py::bytes(bytes);
    return py::make_tuple(kPickleVersion, out, py::bytes(state), env_state(scene.environment));
}

std::shared_ptr<Scene> scene_setstate(py::tuple t) {
    if (t.size() != 4 || t[0].cast<int>() != kPickleVersion)
        throw py::value_error("unpickling a Scene: not a microsculpt " +
                              std::to_string(kPickleVersion) + " scene pickle");
    std::vector<std::pair<std::string, std::string>> files;
    for (auto item : t[1].cast<py::dict>()) {
        std::string name = item.first.cast<std::string>();
        fs::path rel(name);
        if (rel.is_absolute() || name.find("..") != std::string::npos)
            throw py::value_error("unpickling a Scene: bad file name '" + name + "'");
        files.emplace_back(name, item.second.cast<std::string>());
    }
    std::string state = t[2].cast<std::string>();
    std::shared_ptr<Scene> scene;
    quietly_without_gil([&] {
        TempDir dir;
        for (const auto &[name, bytes] : files) {
            fs::path p = dir.path() / name;
            fs::create_directories(p.parent_path());
            std::ofstream out(p, std::ios::binary);
            out.write(bytes.data(), std::streamsize(bytes.size()));
            if (!out) throw Error(p.string() + ": cannot write while unpickling");
        }
        scene = std::make_shared<Scene>(load_gltf((dir.path() / kSceneFile).string()));
        restore_state(scene.get(), state);
    });
    scene->environment = env_from_state(t[3]);
    return scene;
}

}  // namespace

void declare_pickle(py::module_ &m) {
    auto scene_cls =
        py::reinterpret_borrow<py::class_<Scene, std::shared_ptr<Scene>>>(m.attr("Scene"));
    scene_cls.def(py::pickle([](const Scene &s) { return scene_getstate(s); },
                             [](py::tuple t) { return scene_setstate(std::move(t)); }));

    auto env_cls =
        py::reinterpret_borrow<py::class_<EnvironmentMap, std::shared_ptr<EnvironmentMap>>>(
            m.attr("Environment"));
    env_cls.def(py::pickle(
        [](const EnvironmentMap &e) {
            // A shared_ptr that does not own: the state is built before this returns.
            std::shared_ptr<const EnvironmentMap> p(&e, [](const EnvironmentMap *) {});
            return py::make_tuple(env_state(p));
        },
        [](py::tuple t) {
            if (t.size() != 1 || t[0].is_none())
                throw py::value_error("unpickling an Environment: bad state");
            return env_from_state(t[0]);
        }));

    auto camera_cls = py::reinterpret_borrow<py::class_<SceneItem<Camera>>>(m.attr("Camera"));
    camera_cls.def(py::pickle(
        [](const SceneItem<Camera> &c) {
            Writer w;
            write_camera(w, c.get());
            return py::make_tuple(py::bytes(w.bytes()));
        },
        [](py::tuple t) {
            std::string bytes = t[0].cast<std::string>();
            Reader r(bytes);
            Camera c = read_camera(r);
            if (!r.done()) Reader::fail();
            return SceneItem<Camera>(c);
        }));

    auto light_cls = py::reinterpret_borrow<py::class_<SceneItem<Light>>>(m.attr("Light"));
    light_cls.def(py::pickle(
        [](const SceneItem<Light> &l) {
            Writer w;
            write_light(w, l.get());
            return py::make_tuple(py::bytes(w.bytes()));
        },
        [](py::tuple t) {
            std::string bytes = t[0].cast<std::string>();
            Reader r(bytes);
            Light l = read_light(r);
            if (!r.done()) Reader::fail();
            return SceneItem<Light>(l);
        }));
}

}  // namespace microsculpt::python
