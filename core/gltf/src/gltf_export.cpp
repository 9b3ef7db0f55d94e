// core/gltf/src/gltf_export.cpp — writing a Scene as glTF 2.0 with its direction field
// (gltf_export.h, DESIGN §6). It owns the output document: a copy of the loaded tinygltf
// model (or a new one built from the Scene) in which every edited mesh gets TANGENT,
// _MICROSCULPT_DIRECTION and _MICROSCULPT_STRENGTH accessors (vertex fields) and a material
// carrying KHR_materials_anisotropy with a texture baked by edit/tangent_map.h, or a
// texture field's texels re-encoded as a 16-bit PNG (duplicated when
// primitives with different fields share it); all input buffers merged into one, sparse
// accessors made dense (tinygltf does not write them), images carried over (bufferView,
// copied file or re-encoded PNG); and the files themselves: tinygltf serialises the
// document, nlohmann adds the buffer and image entries, and every file (.bin, PNGs,
// .gltf or .glb) goes to a temporary first and is renamed only when all are complete.
#include "gltf/gltf_export.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "gltf_source.h"
#include "util/budget.h"
#include "util/error.h"
#include "util/image_io.h"
#include "util/limits.h"

namespace microsculpt {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kFloatType = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kUIntType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;

/// %XX decoding of a relative URI.
std::string url_decode(const std::string &s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() &&
            std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
            out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

/// The files of one export: each written to a temporary, all renamed at the end.
class PendingFiles {
  public:
    ~PendingFiles() {
        for (const auto &f : m_files) discard_temp_file(f.second);
    }
    /// A temporary path for `target`, committed by commit_all().
    std::string add(const std::string &target) {
        std::string tmp = make_temp_path(target);
        m_files.emplace_back(target, tmp);
        return tmp;
    }
    /// Takes over a temporary written by someone else for `target`.
    void adopt(const std::string &target, const std::string &tmp) {
        m_files.emplace_back(target, tmp);
    }
    /// All or nothing: targets that exist are first moved aside, then every temporary
    /// is renamed; on any failure the new files are removed and the old ones restored.
    void commit_all() {
        namespace fs = std::filesystem;
        std::error_code ec;
        for (const auto &f : m_files)
            if (fs::is_directory(f.first, ec))
                throw Error(f.first + ": cannot write: is a directory");
        std::vector<std::pair<std::string, std::string>> moved;  // (target, backup)
        std::vector<std::string> committed;
        std::string current;
        try {
            for (const auto &f : m_files) {
                current = f.first;
                if (fs::exists(f.first, ec)) {
                    std::string backup = make_temp_path(f.first) + ".old";
                    fs::rename(f.first, backup);
                    moved.emplace_back(f.first, backup);
                }
                fs::rename(f.second, f.first);
                committed.push_back(f.first);
            }
        } catch (const std::exception &e) {
            for (const std::string &c : committed) fs::remove(c, ec);
            for (const auto &m : moved) fs::rename(m.second, m.first, ec);
            throw Error(current + ": cannot write: " + e.what());
        }
        for (const auto &m : moved) fs::remove(m.second, ec);
        m_files.clear();
    }

  private:
    std::vector<std::pair<std::string, std::string>> m_files;
};

void write_bytes(const std::string &path, const void *data, size_t n) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot write");
    out.write(static_cast<const char *>(data), std::streamsize(n));
    out.close();
    if (!out) throw Error(path + ": write error");
}

/// A vector w for the file such that `load(w)` (what the loader does to the attribute:
/// normalise, or project onto a tangent plane) gives back `target` bit for bit, so that
/// the reloaded scene renders with exactly the same data. Tries `target` itself, then
/// targets scaled by a few ulps, each also with one component moved by ±1 or ±2 ulps;
/// keeps `target` when none reproduces it.
template <typename Load>
Vec3f load_stable(const Vec3f &target, Load &&load) {
    for (int k = 0; k <= 16; ++k) {
        Float scale = 1.f + Float((k + 1) / 2) * ((k & 1) ? 0x1p-23f : -0x1p-24f);
        Vec3f base = k == 0 ? target : target * scale;
        for (int tweak = 0; tweak <= 12; ++tweak) {
            Vec3f w = base;
            if (tweak > 0) {
                int c = (tweak - 1) / 4, steps = (tweak - 1) % 4;
                Float toward = steps < 2 ? kInfinity : -kInfinity;
                for (int q = 0; q <= steps % 2; ++q) w[c] = std::nextafter(w[c], toward);
            }
            Vec3f back;
            if (load(w, &back) && back == target) return w;
        }
    }
    return target;
}

/// An image the export writes itself (baked, re-encoded or converted), as a PNG.
struct NewImage {
    std::string name;
    std::shared_ptr<Image> image;
    bool srgb = false;
    int bits = 8;
};

class Exporter {
  public:
    Exporter(const Scene &scene, const std::string &path, const GltfExportOptions &opts)
        : m_scene(scene), m_path(path), m_opts(opts) {
        for (const auto &[target, tmp] : opts.with_files) m_files.adopt(target, tmp);
        m_binary = file_extension(path) == ".glb";
        fs::path p(path);
        m_dir = p.parent_path().string();
        m_stem = p.stem().string();
    }

    void run() {
        if (m_scene.source) {
            m_model = m_scene.source->model;
            merge_buffers();
            densify_sparse();
            for (size_t i = 0; i < m_scene.meshes.size(); ++i) {
                const Mesh &m = m_scene.meshes[i];
                if (m.gltf_mesh < 0 || size_t(m.gltf_mesh) >= m_model.meshes.size() ||
                    m.gltf_primitive < 0 ||
                    size_t(m.gltf_primitive) >=
                        m_model.meshes[size_t(m.gltf_mesh)].primitives.size())
                    throw Error(m_path + ": mesh '" + m.name +
                                "' is not in the scene's source document");
                m_prim.push_back({m.gltf_mesh, m.gltf_primitive});
                if (m.field_edited || m.field_source == FieldSource::MicrosculptAttribute)
                    m_export_field.push_back(int(i));
            }
        } else {
            build_new_document();
            for (size_t i = 0; i < m_scene.meshes.size(); ++i) m_export_field.push_back(int(i));
        }
        for (int mi : m_export_field) add_field_attributes(mi);
        assign_materials();
        m_model.asset.version = "2.0";
        m_model.asset.generator = "microsculpt";
        json images = carry_images();
        write_document(std::move(images));
        m_files.commit_all();
    }

  private:
    // ---- buffers and accessors ----
    void align(size_t a) {
        while (m_bin.size() % a) m_bin.push_back(0);
    }

    int add_view(const void *data, size_t bytes, int target) {
        align(16);
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = m_bin.size();
        v.byteLength = bytes;
        v.target = target;
        const auto *p = static_cast<const unsigned char *>(data);
        m_bin.insert(m_bin.end(), p, p + bytes);
        m_model.bufferViews.push_back(v);
        return int(m_model.bufferViews.size()) - 1;
    }

    /// A tightly packed float accessor of `count` elements of `nc` components.
    int add_float_accessor(const float *data, size_t count, int type, int nc, bool minmax = false) {
        tinygltf::Accessor a;
        a.bufferView = add_view(data, count * size_t(nc) * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
        a.componentType = kFloatType;
        a.count = count;
        a.type = type;
        if (minmax && count > 0) {
            a.minValues.assign(size_t(nc), std::numeric_limits<double>::infinity());
            a.maxValues.assign(size_t(nc), -std::numeric_limits<double>::infinity());
            for (size_t i = 0; i < count; ++i)
                for (int c = 0; c < nc; ++c) {
                    double v = data[i * size_t(nc) + size_t(c)];
                    a.minValues[size_t(c)] = std::min(a.minValues[size_t(c)], v);
                    a.maxValues[size_t(c)] = std::max(a.maxValues[size_t(c)], v);
                }
        }
        m_model.accessors.push_back(a);
        return int(m_model.accessors.size()) - 1;
    }

    /// All input buffers become one (each at a 16-byte aligned offset, so accessor
    /// alignment is kept); new data is appended after them.
    void merge_buffers() {
        std::vector<size_t> offset(m_model.buffers.size());
        for (size_t b = 0; b < m_model.buffers.size(); ++b) {
            align(16);
            offset[b] = m_bin.size();
            const auto &d = m_model.buffers[b].data;
            m_bin.insert(m_bin.end(), d.begin(), d.end());
        }
        for (tinygltf::BufferView &v : m_model.bufferViews) {
            if (v.buffer < 0 || size_t(v.buffer) >= offset.size())
                throw Error(m_path + ": bufferView refers to a missing buffer");
            v.byteOffset += offset[size_t(v.buffer)];
            v.buffer = 0;
        }
        m_model.buffers.clear();
    }

    /// The byte stride of `view` for elements of `elem` bytes.
    size_t view_stride(int view, size_t elem) const {
        if (view < 0 || size_t(view) >= m_model.bufferViews.size()) return elem;
        size_t s = m_model.bufferViews[size_t(view)].byteStride;
        return s ? s : elem;
    }
    /// Fails unless `count` elements of `elem` bytes, `stride` apart, from `offset` in
    /// bufferView `view` lie inside the view and the merged buffer (without overflow).
    void check_span(int view, size_t offset, size_t count, size_t elem, size_t stride,
                    const std::string &what) const {
        if (view < 0 || size_t(view) >= m_model.bufferViews.size())
            throw Error(what + ": bufferView " + std::to_string(view) + " out of range");
        const tinygltf::BufferView &v = m_model.bufferViews[size_t(view)];
        bool ok = v.byteOffset <= m_bin.size() && v.byteLength <= m_bin.size() - v.byteOffset;
        if (ok && count > 0)
            ok = stride >= elem && offset <= v.byteLength && elem <= v.byteLength - offset &&
                 count - 1 <= (v.byteLength - offset - elem) / stride;
        if (!ok)
            throw Error(what + ": data lies past the end of bufferView " + std::to_string(view));
    }

    /// Sparse accessors written dense, every index and byte range checked first (the
    /// loader checks only the accessors that primitives use).
    void densify_sparse() {
        for (tinygltf::Accessor &a : m_model.accessors) {
            if (!a.sparse.isSparse) continue;
            int cs = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
            int nc = tinygltf::GetNumComponentsInType(uint32_t(a.type));
            if (cs <= 0 || nc <= 0) throw Error(m_path + ": sparse accessor of unknown type");
            size_t elem = size_t(cs) * size_t(nc);
            const std::string what = m_path + ": sparse accessor '" + a.name + "'";
            check_memory_budget(a.count, elem, what);
            const auto &sp = a.sparse;
            int ics = tinygltf::GetComponentSizeInBytes(uint32_t(sp.indices.componentType));
            if (ics != 1 && ics != 2 && ics != 4)
                throw Error(what + ": sparse indices of unknown component type");
            if (sp.count < 0 || size_t(sp.count) > a.count || sp.indices.byteOffset < 0 ||
                sp.values.byteOffset < 0)
                throw Error(what + ": sparse count or offsets out of range");
            std::vector<unsigned char> dense(a.count * elem, 0);
            if (a.bufferView >= 0) {
                size_t stride = view_stride(a.bufferView, elem);
                check_span(a.bufferView, a.byteOffset, a.count, elem, stride, what);
                const tinygltf::BufferView &v = m_model.bufferViews[size_t(a.bufferView)];
                for (size_t i = 0; i < a.count; ++i)
                    std::memcpy(&dense[i * elem], &m_bin[v.byteOffset + a.byteOffset + i * stride],
                                elem);
            }
            check_span(sp.indices.bufferView, size_t(sp.indices.byteOffset), size_t(sp.count),
                       size_t(ics), size_t(ics), what + " indices");
            check_span(sp.values.bufferView, size_t(sp.values.byteOffset), size_t(sp.count), elem,
                       elem, what + " values");
            const tinygltf::BufferView &iv = m_model.bufferViews[size_t(sp.indices.bufferView)];
            const tinygltf::BufferView &vv = m_model.bufferViews[size_t(sp.values.bufferView)];
            for (int k = 0; k < sp.count; ++k) {
                const unsigned char *ip =
                    &m_bin[iv.byteOffset + size_t(sp.indices.byteOffset) + size_t(k) * size_t(ics)];
                uint32_t idx = 0;
                if (ics == 1)
                    idx = *ip;
                else if (ics == 2) {
                    uint16_t s;
                    std::memcpy(&s, ip, 2);
                    idx = s;
                } else
                    std::memcpy(&idx, ip, 4);
                if (idx >= a.count)
                    throw Error(what + ": sparse index " + std::to_string(idx) + " out of range (" +
                                std::to_string(a.count) + " elements)");
                std::memcpy(&dense[size_t(idx) * elem],
                            &m_bin[vv.byteOffset + size_t(sp.values.byteOffset) + size_t(k) * elem],
                            elem);
            }
            a.bufferView = add_view(dense.data(), dense.size(), -1);
            a.byteOffset = 0;
            a.sparse = tinygltf::Accessor().sparse;
        }
    }

    tinygltf::Primitive &primitive_of(int mi) {
        const std::pair<int, int> &p = m_prim[size_t(mi)];
        return m_model.meshes[size_t(p.first)].primitives[size_t(p.second)];
    }

    void add_field_attributes(int mi) {
        const Mesh &m = m_scene.meshes[size_t(mi)];
        tinygltf::Primitive &prim = primitive_of(mi);
        size_t n = m.vertex_count();
        // Written so that the loader's normalisation / projection gives the same floats.
        auto normalise = [](const Vec3f &w, Vec3f *out) {
            Float len2 = glm::dot(w, w);
            if (!(len2 > 1e-24f && std::isfinite(len2))) return false;
            *out = w * (1.f / std::sqrt(len2));
            return true;
        };
        if (!m.had_normals || !prim.attributes.count("NORMAL")) {
            std::vector<Vec3f> normals(n);
            for (size_t i = 0; i < n; ++i) normals[i] = load_stable(m.normals[i], normalise);
            prim.attributes["NORMAL"] = add_float_accessor(&normals[0].x, n, TINYGLTF_TYPE_VEC3, 3);
        }
        if (m.tangents.size() == n) {
            std::vector<Vec4f> tangents(n);
            for (size_t i = 0; i < n; ++i) {
                const Vec3f &nv = m.normals[i];
                Vec3f t = load_stable(Vec3f(m.tangents[i]), [&](const Vec3f &w, Vec3f *out) {
                    return project_to_tangent_plane(w, nv, out);
                });
                tangents[i] = Vec4f(t, m.tangents[i].w < 0 ? -1.f : 1.f);
            }
            prim.attributes["TANGENT"] =
                add_float_accessor(&tangents[0].x, n, TINYGLTF_TYPE_VEC4, 4);
        }
        // A texture field is exported as its KHR texture alone (DESIGN §6): the loader
        // then makes the same texture field again.
        if (m.field_kind() == FieldKind::Texture) return;
        std::vector<Vec3f> direction(n);
        for (size_t i = 0; i < n; ++i) {
            const Vec3f &nv = m.normals[i];
            direction[i] = load_stable(m.direction[i], [&](const Vec3f &w, Vec3f *out) {
                return project_to_tangent_plane(w, nv, out);
            });
        }
        prim.attributes["_MICROSCULPT_DIRECTION"] =
            add_float_accessor(&direction[0].x, n, TINYGLTF_TYPE_VEC3, 3);
        std::vector<float> strength(n, 1.f);
        for (size_t i = 0; i < n && i < m.strength.size(); ++i) strength[i] = m.strength[i];
        prim.attributes["_MICROSCULPT_STRENGTH"] =
            add_float_accessor(strength.data(), n, TINYGLTF_TYPE_SCALAR, 1);
    }

    // ---- materials and baked textures ----
    void assign_materials() {
        // Users of each material (scene material index, −1 for the default).
        std::map<int, std::vector<int>> users, baked;
        for (size_t i = 0; i < m_scene.meshes.size(); ++i)
            users[m_scene.meshes[i].material].push_back(int(i));
        for (int mi : m_export_field) {
            const Mesh &m = m_scene.meshes[size_t(mi)];
            if (m.uv0.size() == m.vertex_count() && m.vertex_count() > 0)
                baked[m.material].push_back(mi);
        }
        int sampler = -1;
        for (auto &[mat, list] : baked) {
            bool in_place = mat >= 0 && list.size() == users[mat].size();
            for (size_t k = 0; k < list.size(); ++k) {
                const Mesh &m = m_scene.meshes[size_t(list[k])];
                int target = mat;
                if (!(in_place && k == 0)) {
                    tinygltf::Material copy =
                        mat >= 0 ? m_model.materials[size_t(mat)] : tinygltf::Material();
                    std::string base = mat >= 0 ? copy.name : std::string("default");
                    copy.name = (base.empty() ? "material" : base) + " (" + m.name + ")";
                    if (mat < 0) copy.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
                    m_model.materials.push_back(copy);
                    target = int(m_model.materials.size()) - 1;
                    primitive_of(list[k]).material = target;
                }
                const bool texture_field = m.field_kind() == FieldKind::Texture;
                int tex_sampler;
                if (texture_field) {
                    // The field's own sampler: it is read with these wrap modes and filter.
                    const TextureField &tf = m.texture_field;
                    tinygltf::Sampler s;
                    // UDIM tiles are read clamped at their borders (texture_field.h).
                    s.wrapS = wrap_mode(tf.udim ? WrapMode::ClampToEdge : tf.wrap_s);
                    s.wrapT = wrap_mode(tf.udim ? WrapMode::ClampToEdge : tf.wrap_t);
                    s.magFilter = tf.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST
                                             : TINYGLTF_TEXTURE_FILTER_LINEAR;
                    s.minFilter = tf.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST
                                             : TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
                    m_model.samplers.push_back(s);
                    tex_sampler = int(m_model.samplers.size()) - 1;
                } else {
                    if (sampler < 0) {
                        tinygltf::Sampler s;
                        s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
                        s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
                        m_model.samplers.push_back(s);
                        sampler = int(m_model.samplers.size()) - 1;
                    }
                    tex_sampler = sampler;
                }
                // A UDIM texture field: one image and texture per tile, the KHR texture
                // is tile 1001 (else the first), the tiles listed in its extras.
                std::vector<std::pair<int, int>> udim_textures;  // (tile, texture)
                const bool udim_field = texture_field && m.texture_field.udim;
                const int ntiles = udim_field ? m.texture_field.tile_count() : 1;
                int primary = -1;
                for (int tile = 0; tile < ntiles; ++tile) {
                    tinygltf::Texture tex;
                    tex.sampler = tex_sampler;
                    tex.source = udim_field ? tile_image(list[k], tile) : bake_image(list[k]);
                    m_model.textures.push_back(tex);
                    const int ti = int(m_model.textures.size()) - 1;
                    if (udim_field) {
                        const int udim = m.texture_field.tile_udim(tile);
                        udim_textures.push_back({udim, ti});
                        if (primary < 0 || udim == kUdimFirst) primary = ti;
                    } else {
                        primary = ti;
                    }
                }
                set_anisotropy(&m_model.materials[size_t(target)], m_scene.material_of(m), primary,
                               texture_field ? &m.texture_field.mapping : nullptr, udim_textures);
            }
        }
        if (!baked.empty() &&
            std::find(m_model.extensionsUsed.begin(), m_model.extensionsUsed.end(),
                      "KHR_materials_anisotropy") == m_model.extensionsUsed.end())
            m_model.extensionsUsed.push_back("KHR_materials_anisotropy");
    }

    static int wrap_mode(WrapMode w) {
        return w == WrapMode::ClampToEdge      ? TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE
               : w == WrapMode::MirroredRepeat ? TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT
                                               : TINYGLTF_TEXTURE_WRAP_REPEAT;
    }

    /// KHR_materials_anisotropy with `texture`; `mapping` (a texture field's texcoord set
    /// and KHR_texture_transform) is kept when given.
    void set_anisotropy(tinygltf::Material *gm, const Material &mat, int texture,
                        const TextureRef *mapping,
                        const std::vector<std::pair<int, int>> &udim_textures = {}) {
        tinygltf::Value::Object tex;
        tex["index"] = tinygltf::Value(texture);
        if (!udim_textures.empty()) {
            // glTF has no UDIM: the tiles ride in the textureInfo's extras
            // (docs/conventions.md); viewers that ignore them show tile 1001.
            tinygltf::Value::Array tiles;
            for (const auto &[udim, ti] : udim_textures) {
                tinygltf::Value::Object t;
                t["udim"] = tinygltf::Value(udim);
                t["index"] = tinygltf::Value(ti);
                tiles.push_back(tinygltf::Value(t));
            }
            tinygltf::Value::Object extras;
            extras[kUdimExtrasKey] = tinygltf::Value(tiles);
            tex["extras"] = tinygltf::Value(extras);
        }
        if (mapping) {
            if (mapping->texcoord != 0) tex["texCoord"] = tinygltf::Value(mapping->texcoord);
            if (mapping->offset != Vec2f(0.f) || mapping->rotation != 0 ||
                mapping->scale != Vec2f(1.f)) {
                tinygltf::Value::Object t;
                t["offset"] = tinygltf::Value(
                    tinygltf::Value::Array{tinygltf::Value(double(mapping->offset.x)),
                                           tinygltf::Value(double(mapping->offset.y))});
                t["scale"] = tinygltf::Value(
                    tinygltf::Value::Array{tinygltf::Value(double(mapping->scale.x)),
                                           tinygltf::Value(double(mapping->scale.y))});
                t["rotation"] = tinygltf::Value(double(mapping->rotation));
                tinygltf::Value::Object e;
                e["KHR_texture_transform"] = tinygltf::Value(t);
                tex["extensions"] = tinygltf::Value(e);
                add_used("KHR_texture_transform");
            }
        }
        tinygltf::Value::Object ext;
        ext["anisotropyStrength"] = tinygltf::Value(double(mat.anisotropy_strength));
        ext["anisotropyRotation"] = tinygltf::Value(double(mat.anisotropy_rotation));
        ext["anisotropyTexture"] = tinygltf::Value(tex);
        gm->extensions["KHR_materials_anisotropy"] = tinygltf::Value(ext);
    }

    /// Tile `tile` of mesh mi's UDIM texture field as a 16-bit PNG `<name>.<UDIM>.png`;
    /// returns the image index.
    int tile_image(int mi, int tile) {
        const Mesh &mesh = m_scene.meshes[size_t(mi)];
        const int udim = mesh.texture_field.tile_udim(tile);
        NewImage ni;
        ni.name = udim_path(m_stem + "_anisotropy_" + std::to_string(mi) + ".png", udim);
        ni.image = std::make_shared<Image>(texture_field_to_khr_image(mesh.texture_field, tile));
        ni.bits = 16;
        return add_new_image(std::move(ni), mesh.name + " anisotropy " + std::to_string(udim));
    }

    /// Bakes mesh `mi` (khr, relative to its material's rotation) and registers the PNG
    /// as a new image; returns the image index.
    int bake_image(int mi) {
        const Mesh &mesh = m_scene.meshes[size_t(mi)];
        if (mesh.field_kind() == FieldKind::Texture) {
            // Its texels re-encoded, no re-rasterisation (DESIGN §6), 16-bit PNG.
            NewImage ni;
            ni.name = m_stem + "_anisotropy_" + std::to_string(mi) + ".png";
            ni.image = std::make_shared<Image>(texture_field_to_khr_image(mesh.texture_field));
            ni.bits = 16;
            return add_new_image(std::move(ni), mesh.name + " anisotropy");
        }
        BakeOptions o;
        o.size = m_opts.texture_size;
        o.supersample = m_opts.supersample;
        o.padding = m_opts.padding;
        o.encoding = TangentEncoding::Khr;
        o.relative_to_material_rotation = true;
        Image img = bake_mesh_to_image(m_scene, mi, o);
        std::string name = m_stem + "_anisotropy_" + std::to_string(mi) + ".png";
        NewImage ni;
        ni.name = name;
        ni.image = std::make_shared<Image>(std::move(img));
        return add_new_image(std::move(ni), mesh.name + " anisotropy");
    }

    /// Registers an image written by carry_images(); returns its index.
    int add_new_image(NewImage ni, const std::string &image_name) {
        m_new_images.push_back(std::move(ni));
        tinygltf::Image gi;
        gi.name = image_name;
        gi.mimeType = "image/png";
        m_model.images.push_back(gi);
        m_new_image_index.push_back(int(m_model.images.size()) - 1);
        return m_new_image_index.back();
    }

    // ---- images ----
    std::string out_file(const std::string &name) const {
        return (fs::path(m_dir) / name).string();
    }

    /// A PNG of `img` (8 bit, linear codes, or sRGB-encoded) at a temporary path for
    /// `target`; returns the temporary path (committed with the rest).
    std::string write_png(const std::string &target, const Image &img, bool srgb, int bits) {
        std::string tmp = m_files.add(target);
        LdrOptions lo;
        lo.srgb = srgb;
        lo.bits = bits;
        write_ldr(tmp, img, lo);
        return tmp;
    }

    /// Embeds `bytes` as a bufferView (GLB) and returns the image JSON.
    json embedded_image(const std::vector<unsigned char> &bytes, const std::string &mime,
                        const std::string &name) {
        json j;
        j["bufferView"] = add_view(bytes.data(), bytes.size(), -1);
        j["mimeType"] = mime;
        if (!name.empty()) j["name"] = name;
        return j;
    }

    /// PNG bytes of `img` (through a temporary file, discarded).
    std::vector<unsigned char> png_bytes(const Image &img, bool srgb, int bits) {
        std::string tmp = make_temp_path(out_file(m_stem + "_embed.png"));
        try {
            LdrOptions lo;
            lo.srgb = srgb;
            lo.bits = bits;
            write_ldr(tmp, img, lo);
            std::vector<unsigned char> b = read_file_bytes(tmp);
            discard_temp_file(tmp);
            return b;
        } catch (...) {
            discard_temp_file(tmp);
            throw;
        }
    }

    /// The decoded pixels of a glTF image as an Image normalised to [0,1].
    static Image pixels_of(const tinygltf::Image &gi) {
        Image img(gi.width, gi.height, gi.component);
        size_t n = size_t(gi.width) * size_t(gi.height) * size_t(gi.component);
        for (size_t i = 0; i < n; ++i) {
            if (gi.bits == 16) {
                uint16_t v;
                std::memcpy(&v, &gi.image[2 * i], 2);
                img.data()[i] = Float(v) / 65535.f;
            } else {
                img.data()[i] = Float(gi.image[i]) / 255.f;
            }
        }
        return img;
    }

    std::string unique_name(std::string name) {
        std::string stem = fs::path(name).stem().string(),
                    ext = fs::path(name).extension().string();
        for (int k = 1; m_used_names.count(name); ++k) name = stem + "_" + std::to_string(k) + ext;
        m_used_names.insert(name);
        return name;
    }

    json carry_images() {
        json images = json::array();
        m_used_names.insert(m_stem + (m_binary ? ".glb" : ".gltf"));
        m_used_names.insert(m_stem + ".bin");
        size_t next_new = 0;
        for (size_t i = 0; i < m_model.images.size(); ++i) {
            const tinygltf::Image &gi = m_model.images[i];
            if (next_new < m_new_image_index.size() && int(i) == m_new_image_index[next_new]) {
                const NewImage &ni = m_new_images[next_new++];
                if (m_binary) {
                    images.push_back(embedded_image(png_bytes(*ni.image, ni.srgb, ni.bits),
                                                    "image/png", gi.name));
                } else {
                    std::string name = unique_name(ni.name);
                    write_png(out_file(name), *ni.image, ni.srgb, ni.bits);
                    images.push_back({{"uri", name}, {"name", gi.name}});
                }
                continue;
            }
            json j;
            if (gi.bufferView >= 0) {
                j["bufferView"] = gi.bufferView;
                j["mimeType"] = gi.mimeType.empty() ? std::string("image/png") : gi.mimeType;
            } else if (!gi.uri.empty()) {
                fs::path src =
                    fs::path(m_scene.source ? m_scene.source->base_dir : ".") / url_decode(gi.uri);
                std::string mime = gi.mimeType;
                if (mime.empty())
                    mime = file_extension(gi.uri) == ".png" ? "image/png" : "image/jpeg";
                if (m_binary) {
                    j = embedded_image(read_file_bytes(src.string()), mime, "");
                } else {
                    std::error_code ec;
                    fs::path dst = fs::path(m_dir.empty() ? "." : m_dir) / url_decode(gi.uri);
                    if (fs::exists(dst, ec) && fs::equivalent(src, dst, ec)) {
                        j["uri"] = gi.uri;  // already beside the output
                    } else {
                        std::string name = unique_name(src.filename().string());
                        std::vector<unsigned char> bytes = read_file_bytes(src.string());
                        write_bytes(m_files.add(out_file(name)), bytes.data(), bytes.size());
                        j["uri"] = name;
                    }
                }
            } else {
                // A data URI: the pixels were decoded at load; re-encoded losslessly.
                Image px = pixels_of(gi);
                int bits = gi.bits == 16 ? 16 : 8;
                if (m_binary) {
                    j = embedded_image(png_bytes(px, false, bits), "image/png", "");
                } else {
                    std::string name = unique_name(m_stem + "_image" + std::to_string(i) + ".png");
                    write_png(out_file(name), px, false, bits);
                    j["uri"] = name;
                }
            }
            if (!gi.name.empty()) j["name"] = gi.name;
            images.push_back(std::move(j));
        }
        m_model.images.clear();
        return images;
    }

    // ---- the document ----
    void write_document(json images) {
        std::ostringstream ss;
        tinygltf::TinyGLTF ctx;
        if (!ctx.WriteGltfSceneToStream(&m_model, ss, false, false))
            throw Error(m_path + ": could not serialise the glTF document");
        json doc = json::parse(ss.str());
        // tinygltf writes an object with no members (a scene without nodes, an empty
        // node) as null, which glTF and its own loader refuse: write {} (found by
        // fuzz_export).
        for (auto &kv : doc.items())
            if (kv.value().is_array())
                for (json &e : kv.value())
                    if (e.is_null()) e = json::object();
        // tinygltf writes "zfar": 0 for a camera without zfar (an infinite perspective);
        // glTF requires zfar > znear when present, so an absent zfar stays absent.
        if (doc.contains("cameras"))
            for (json &c : doc["cameras"])
                if (c.contains("perspective") && c["perspective"].contains("zfar") &&
                    !(c["perspective"]["zfar"].get<double>() > 0))
                    c["perspective"].erase("zfar");
        align(4);
        if (!images.empty()) doc["images"] = std::move(images);
        if (!m_bin.empty()) {
            json buffer = {{"byteLength", m_bin.size()}};
            if (!m_binary) {
                std::string bin_name = m_stem + ".bin";
                buffer["uri"] = bin_name;
                write_bytes(m_files.add(out_file(bin_name)), m_bin.data(), m_bin.size());
            }
            doc["buffers"] = json::array({buffer});
        }
        std::string text = doc.dump(m_binary ? -1 : 1);
        std::string tmp = m_files.add(m_path);
        if (!m_binary) {
            write_bytes(tmp, text.data(), text.size());
            return;
        }
        while (text.size() % 4) text += ' ';
        std::vector<unsigned char> glb;
        auto put32 = [&](uint32_t v) {
            for (int k = 0; k < 4; ++k) glb.push_back(uint8_t(v >> (8 * k)));
        };
        const uint32_t total =
            12 + 8 + uint32_t(text.size()) + (m_bin.empty() ? 0 : 8 + uint32_t(m_bin.size()));
        put32(0x46546C67u);  // "glTF"
        put32(2);
        put32(total);
        put32(uint32_t(text.size()));
        put32(0x4E4F534Au);  // "JSON"
        glb.insert(glb.end(), text.begin(), text.end());
        if (!m_bin.empty()) {
            put32(uint32_t(m_bin.size()));
            put32(0x004E4942u);  // "BIN\0"
            glb.insert(glb.end(), m_bin.begin(), m_bin.end());
        }
        write_bytes(tmp, glb.data(), glb.size());
    }

    // ---- a scene without a source ----
    static std::vector<double> matrix_of(const Mat4f &m) {
        std::vector<double> out(16);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) out[size_t(c * 4 + r)] = m[c][r];
        return out;
    }

    /// A node transform whose −Z axis points along `dir`, placed at `pos`.
    static Mat4f frame_looking(const Vec3f &pos, const Vec3f &dir) {
        Vec3f z = -glm::normalize(dir), x, y;
        coordinate_system(z, &x, &y);
        Mat4f m(1.f);
        m[0] = Vec4f(x, 0);
        m[1] = Vec4f(y, 0);
        m[2] = Vec4f(z, 0);
        m[3] = Vec4f(pos, 1);
        return m;
    }

    int texture_info(const TextureRef &ref, bool srgb, std::map<std::pair<int, bool>, int> *done) {
        if (!ref.valid()) return -1;
        auto key = std::make_pair(ref.index, srgb);
        auto it = done->find(key);
        if (it != done->end()) return it->second;
        const Texture &t = m_scene.textures[size_t(ref.index)];
        tinygltf::Image gi;
        gi.name = "texture" + std::to_string(ref.index);
        gi.mimeType = "image/png";
        m_model.images.push_back(gi);
        NewImage ni;
        ni.name = m_stem + "_texture" + std::to_string(ref.index) + (srgb ? "_srgb" : "") + ".png";
        ni.image = std::const_pointer_cast<Image>(t.image);
        ni.srgb = srgb;
        m_new_images.push_back(ni);
        m_new_image_index.push_back(int(m_model.images.size()) - 1);
        tinygltf::Sampler s;
        s.wrapS = wrap_mode(t.wrap_s);
        s.wrapT = wrap_mode(t.wrap_t);
        s.magFilter = t.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST : TINYGLTF_TEXTURE_FILTER_LINEAR;
        m_model.samplers.push_back(s);
        tinygltf::Texture tex;
        tex.sampler = int(m_model.samplers.size()) - 1;
        tex.source = int(m_model.images.size()) - 1;
        m_model.textures.push_back(tex);
        return (*done)[key] = int(m_model.textures.size()) - 1;
    }

    template <typename Info>
    void set_texture(Info *info, const TextureRef &ref, bool srgb,
                     std::map<std::pair<int, bool>, int> *done) {
        info->index = texture_info(ref, srgb, done);
        info->texCoord = ref.texcoord;
        if (ref.offset != Vec2f(0.f) || ref.rotation != 0 || ref.scale != Vec2f(1.f)) {
            tinygltf::Value::Object t;
            t["offset"] = tinygltf::Value(tinygltf::Value::Array{
                tinygltf::Value(double(ref.offset.x)), tinygltf::Value(double(ref.offset.y))});
            t["scale"] = tinygltf::Value(tinygltf::Value::Array{
                tinygltf::Value(double(ref.scale.x)), tinygltf::Value(double(ref.scale.y))});
            t["rotation"] = tinygltf::Value(double(ref.rotation));
            info->extensions["KHR_texture_transform"] = tinygltf::Value(t);
            m_uses_transform = true;
        }
    }

    void build_new_document() {
        std::map<std::pair<int, bool>, int> textures;
        for (const Material &mat : m_scene.materials) {
            tinygltf::Material gm;
            gm.name = mat.name;
            auto &pbr = gm.pbrMetallicRoughness;
            pbr.baseColorFactor = {mat.base_color_factor.x, mat.base_color_factor.y,
                                   mat.base_color_factor.z, mat.base_color_factor.w};
            pbr.metallicFactor = mat.metallic_factor;
            pbr.roughnessFactor = mat.roughness_factor;
            if (mat.base_color_texture.valid())
                set_texture(&pbr.baseColorTexture, mat.base_color_texture, true, &textures);
            if (mat.metallic_roughness_texture.valid())
                set_texture(&pbr.metallicRoughnessTexture, mat.metallic_roughness_texture, false,
                            &textures);
            if (mat.normal_texture.valid()) {
                set_texture(&gm.normalTexture, mat.normal_texture, false, &textures);
                gm.normalTexture.scale = mat.normal_scale;
            }
            gm.emissiveFactor = {mat.emissive_factor.x, mat.emissive_factor.y,
                                 mat.emissive_factor.z};
            if (mat.emissive_texture.valid())
                set_texture(&gm.emissiveTexture, mat.emissive_texture, true, &textures);
            if (mat.emissive_strength != 1.f) {
                tinygltf::Value::Object es;
                es["emissiveStrength"] = tinygltf::Value(double(mat.emissive_strength));
                gm.extensions["KHR_materials_emissive_strength"] = tinygltf::Value(es);
                add_used("KHR_materials_emissive_strength");
            }
            if (mat.has_anisotropy) {
                tinygltf::Value::Object ext;
                ext["anisotropyStrength"] = tinygltf::Value(double(mat.anisotropy_strength));
                ext["anisotropyRotation"] = tinygltf::Value(double(mat.anisotropy_rotation));
                gm.extensions["KHR_materials_anisotropy"] = tinygltf::Value(ext);
                add_used("KHR_materials_anisotropy");
            }
            gm.doubleSided = mat.double_sided;
            m_model.materials.push_back(gm);
        }
        if (m_uses_transform) add_used("KHR_texture_transform");
        tinygltf::Scene gs;
        for (size_t i = 0; i < m_scene.meshes.size(); ++i) {
            const Mesh &m = m_scene.meshes[i];
            m_prim.push_back({int(i), 0});
            tinygltf::Primitive prim;
            size_t n = m.vertex_count();
            prim.mode = TINYGLTF_MODE_TRIANGLES;
            prim.material = m.material;
            prim.attributes["POSITION"] =
                add_float_accessor(&m.positions[0].x, n, TINYGLTF_TYPE_VEC3, 3, true);
            if (m.uv0.size() == n)
                prim.attributes["TEXCOORD_0"] =
                    add_float_accessor(&m.uv0[0].x, n, TINYGLTF_TYPE_VEC2, 2);
            if (m.uv1.size() == n)
                prim.attributes["TEXCOORD_1"] =
                    add_float_accessor(&m.uv1[0].x, n, TINYGLTF_TYPE_VEC2, 2);
            tinygltf::Accessor ia;
            ia.bufferView = add_view(m.indices.data(), m.indices.size() * 4,
                                     TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            ia.componentType = kUIntType;
            ia.count = m.indices.size();
            ia.type = TINYGLTF_TYPE_SCALAR;
            m_model.accessors.push_back(ia);
            prim.indices = int(m_model.accessors.size()) - 1;
            tinygltf::Mesh gm;
            gm.name = m.name.substr(0, m.name.rfind('/'));
            gm.primitives.push_back(prim);
            m_model.meshes.push_back(gm);
        }
        for (const Instance &inst : m_scene.instances) {
            tinygltf::Node node;
            node.mesh = inst.mesh;
            node.matrix = matrix_of(inst.to_world);
            m_model.nodes.push_back(node);
            gs.nodes.push_back(int(m_model.nodes.size()) - 1);
        }
        for (const Camera &c : m_scene.cameras) {
            Vec3f r, u, f;
            c.basis(&r, &u, &f);
            Mat4f m(1.f);
            m[0] = Vec4f(r, 0);
            m[1] = Vec4f(u, 0);
            m[2] = Vec4f(-f, 0);
            m[3] = Vec4f(c.eye, 1);
            tinygltf::Camera gc;
            gc.name = c.name;
            gc.type = "perspective";
            gc.perspective.yfov = c.yfov;
            gc.perspective.znear = 0.01;
            m_model.cameras.push_back(gc);
            tinygltf::Node node;
            node.name = c.name;
            node.camera = int(m_model.cameras.size()) - 1;
            node.matrix = matrix_of(m);
            m_model.nodes.push_back(node);
            gs.nodes.push_back(int(m_model.nodes.size()) - 1);
        }
        for (const Light &l : m_scene.lights) {
            tinygltf::Light gl;
            gl.name = l.name;
            Float k = std::max(max_component(l.intensity), 0.f);
            Color3f col = k > 0 ? l.intensity / k : Color3f(1.f);
            gl.color = {col.x, col.y, col.z};
            gl.intensity = k;
            Mat4f m(1.f);
            m[3] = Vec4f(l.position, 1);
            if (l.type == LightType::Point) {
                gl.type = "point";
            } else if (l.type == LightType::Spot) {
                gl.type = "spot";
                gl.spot.innerConeAngle = std::acos(std::clamp(l.cos_inner, -1.f, 1.f));
                gl.spot.outerConeAngle = std::acos(std::clamp(l.cos_outer, -1.f, 1.f));
                m = frame_looking(l.position, l.direction);
            } else {
                gl.type = "directional";
                m = frame_looking(Vec3f(0.f), -l.direction);
            }
            m_model.lights.push_back(gl);
            tinygltf::Node node;
            node.name = l.name;
            node.matrix = matrix_of(m);
            node.extensions["KHR_lights_punctual"] = tinygltf::Value(tinygltf::Value::Object{
                {"light", tinygltf::Value(int(m_model.lights.size()) - 1)}});
            m_model.nodes.push_back(node);
            gs.nodes.push_back(int(m_model.nodes.size()) - 1);
        }
        m_model.scenes.push_back(gs);
        m_model.defaultScene = 0;
    }

    void add_used(const std::string &e) {
        if (std::find(m_model.extensionsUsed.begin(), m_model.extensionsUsed.end(), e) ==
            m_model.extensionsUsed.end())
            m_model.extensionsUsed.push_back(e);
    }

    const Scene &m_scene;
    std::string m_path, m_dir, m_stem;
    GltfExportOptions m_opts;
    bool m_binary = false;
    bool m_uses_transform = false;
    tinygltf::Model m_model;
    std::vector<unsigned char> m_bin;
    std::vector<int> m_export_field;
    std::vector<std::pair<int, int>> m_prim;  ///< (glTF mesh, primitive) of each mesh
    std::vector<NewImage> m_new_images;
    std::vector<int> m_new_image_index;
    std::set<std::string> m_used_names;
    PendingFiles m_files;
};

}  // namespace

void save_gltf(const Scene &scene, const std::string &path, const GltfExportOptions &opts) {
    std::string ext = file_extension(path);
    if (ext != ".gltf" && ext != ".glb") throw Error(path + ": glTF export writes .gltf or .glb");
    if (opts.texture_size < 1 || opts.texture_size > kMaxImageSide)
        throw Error(path + ": texture size " + std::to_string(opts.texture_size) +
                    " must be in 1.." + std::to_string(kMaxImageSide));
    make_temp_path(path);  // fails early when the directory does not exist
    Exporter(scene, path, opts).run();
}

}  // namespace microsculpt
