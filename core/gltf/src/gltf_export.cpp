// core/gltf/src/gltf_export.cpp — writing a Scene as glTF 2.0 with its direction field
// (gltf/gltf_export.h, DESIGN §6): the export's driver. It starts the output document from
// a copy of the loaded one (gltf_source_copy.cpp) or builds a new one (gltf_new_document.cpp),
// gives every mesh whose field is exported TANGENT, _MICROSCULPT_DIRECTION and
// _MICROSCULPT_STRENGTH accessors (vertex fields; written so that the loader's
// normalisation gives the same floats back) and a material carrying
// KHR_materials_anisotropy with a texture baked by edit/tangent_map.h, or a texture field's
// texels re-encoded as 16-bit PNGs (one per UDIM tile), duplicating a material shared by
// primitives with different fields; then the document is serialised
// (gltf_document_writer.cpp) into a GLB in memory, or into files committed all or nothing
// (util/atomic_file.h).
#include "gltf/gltf_export.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "field/tangent.h"
#include "gltf_export_document.h"
#include "gltf_source.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/image_io.h"
#include "util/limits.h"
#include "util/overwrite_guard.h"

namespace microsculpt {

namespace {

namespace fs = std::filesystem;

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

class Exporter {
  public:
    Exporter(const Scene &scene, const ExportTarget &target, const GltfExportOptions &opts)
        : m_scene(scene), m_target(target), m_opts(opts), m_model(m_doc.model) {}

    /// The .gltf text or the GLB bytes; files beside a .gltf go to the target's set.
    std::string run() {
        if (m_scene.source) {
            copy_source_document(*m_scene.source, m_target.path, &m_doc);
            for (size_t i = 0; i < m_scene.meshes.size(); ++i) {
                const Mesh &m = m_scene.meshes[i];
                if (m.gltf_mesh < 0 || size_t(m.gltf_mesh) >= m_model.meshes.size() ||
                    m.gltf_primitive < 0 ||
                    size_t(m.gltf_primitive) >=
                        m_model.meshes[size_t(m.gltf_mesh)].primitives.size())
                    throw Error(m_target.path + ": mesh '" + m.name +
                                "' is not in the scene's source document");
                m_doc.primitives.push_back({m.gltf_mesh, m.gltf_primitive});
                if (m.field_edited || m.field_source == FieldSource::MicrosculptAttribute)
                    m_export_field.push_back(int(i));
            }
        } else {
            build_new_document(m_scene, m_target.stem, &m_doc);
            for (size_t i = 0; i < m_scene.meshes.size(); ++i) m_export_field.push_back(int(i));
        }
        for (int mi : m_export_field) add_field_attributes(mi);
        assign_materials();
        m_model.asset.version = "2.0";
        m_model.asset.generator = "microsculpt";
        return serialise_document(&m_doc, m_scene.source.get(), m_target);
    }

  private:
    tinygltf::Primitive &primitive_of(int mi) {
        const std::pair<int, int> &p = m_doc.primitives[size_t(mi)];
        return m_model.meshes[size_t(p.first)].primitives[size_t(p.second)];
    }

    // ---- field accessors ----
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
            prim.attributes["NORMAL"] =
                m_doc.accessors().add_float_accessor(&normals[0].x, n, TINYGLTF_TYPE_VEC3, 3);
        }
        if (m.tangents.size() == n) {
            std::vector<Vec4f> tangents(n);
            for (size_t i = 0; i < n; ++i) {
                const Vec3f &nv = m.normals[i];
                Vec3f t = load_stable(Vec3f(m.tangents[i]), [&](const Vec3f &w, Vec3f *out) {
                    return project_to_tangent_plane(w, nv, out);
                });
                // A file never carries a non-finite tangent (the loader refuses one): a
                // tangent that is not finite here is written as the loader's own fallback.
                if (!is_finite(t)) t = arbitrary_tangent(nv);
                tangents[i] = Vec4f(t, m.tangents[i].w < 0 ? -1.f : 1.f);
            }
            prim.attributes["TANGENT"] =
                m_doc.accessors().add_float_accessor(&tangents[0].x, n, TINYGLTF_TYPE_VEC4, 4);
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
            m_doc.accessors().add_float_accessor(&direction[0].x, n, TINYGLTF_TYPE_VEC3, 3);
        std::vector<float> strength(n, 1.f);
        for (size_t i = 0; i < n && i < m.strength.size(); ++i) strength[i] = m.strength[i];
        prim.attributes["_MICROSCULPT_STRENGTH"] =
            m_doc.accessors().add_float_accessor(strength.data(), n, TINYGLTF_TYPE_SCALAR, 1);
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
                    s.wrapS = gltf_wrap_mode(tf.udim ? WrapMode::ClampToEdge : tf.wrap_s);
                    s.wrapT = gltf_wrap_mode(tf.udim ? WrapMode::ClampToEdge : tf.wrap_t);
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
        if (!baked.empty()) m_doc.add_used("KHR_materials_anisotropy");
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
            if (mapping->has_transform()) {
                tinygltf::Value::Object e;
                e["KHR_texture_transform"] = texture_transform_value(*mapping);
                tex["extensions"] = tinygltf::Value(e);
                m_doc.add_used("KHR_texture_transform");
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
        ni.name = udim_path(m_target.stem + "_anisotropy_" + std::to_string(mi) + ".png", udim);
        ni.image = std::make_shared<Image>(texture_field_to_khr_image(mesh.texture_field, tile));
        ni.bits = 16;
        return m_doc.add_new_image(std::move(ni),
                                   mesh.name + " anisotropy " + std::to_string(udim));
    }

    /// Bakes mesh `mi` (khr, relative to its material's rotation) and registers the PNG
    /// as a new image; returns the image index.
    int bake_image(int mi) {
        const Mesh &mesh = m_scene.meshes[size_t(mi)];
        if (mesh.field_kind() == FieldKind::Texture) {
            // Its texels re-encoded, no re-rasterisation (DESIGN §6), 16-bit PNG.
            NewImage ni;
            ni.name = m_target.stem + "_anisotropy_" + std::to_string(mi) + ".png";
            ni.image = std::make_shared<Image>(texture_field_to_khr_image(mesh.texture_field));
            ni.bits = 16;
            return m_doc.add_new_image(std::move(ni), mesh.name + " anisotropy");
        }
        BakeOptions o;
        o.size = m_opts.texture_size;
        o.supersample = m_opts.supersample;
        o.padding = m_opts.padding;
        o.encoding = TangentEncoding::Khr;
        o.relative_to_material_rotation = true;
        Image img = bake_mesh_to_image(m_scene, mi, o);
        std::string name = m_target.stem + "_anisotropy_" + std::to_string(mi) + ".png";
        NewImage ni;
        ni.name = name;
        ni.image = std::make_shared<Image>(std::move(img));
        return m_doc.add_new_image(std::move(ni), mesh.name + " anisotropy");
    }

    const Scene &m_scene;
    const ExportTarget &m_target;
    GltfExportOptions m_opts;
    ExportDocument m_doc;
    tinygltf::Model &m_model;
    std::vector<int> m_export_field;
};

void check_export_options(const std::string &path, const GltfExportOptions &opts) {
    if (opts.texture_size < 1 || opts.texture_size > kMaxImageSide)
        throw Error(path + ": texture size " + std::to_string(opts.texture_size) +
                    " must be in 1.." + std::to_string(kMaxImageSide));
}

}  // namespace

void save_gltf(const Scene &scene, const std::string &path, const GltfExportOptions &opts) {
    std::string ext = file_extension(path);
    if (ext != ".gltf" && ext != ".glb") throw Error(path + ": glTF export writes .gltf or .glb");
    check_export_options(path, opts);
    check_output_directory(path);  // fails early when the directory does not exist
    AtomicFileSet files;
    for (const auto &[target, tmp] : opts.with_files) files.adopt(target, tmp);
    ExportTarget target;
    target.path = path;
    target.dir = fs::path(path).parent_path().string();
    target.stem = fs::path(path).stem().string();
    target.binary = ext == ".glb";
    target.files = &files;
    std::string document = Exporter(scene, target, opts).run();
    files.add_bytes(path, document.data(), document.size());
    for (const auto &f : files.files()) refuse_overwriting_inputs(f.first, opts.protect);
    files.commit();
}

std::string export_glb(const Scene &scene, const GltfExportOptions &opts, const std::string &name) {
    if (!opts.with_files.empty())
        throw Error(name + ": an export into memory commits no other files");
    check_export_options(name, opts);
    ExportTarget target;
    target.path = name;
    target.stem = fs::path(name).stem().string();
    target.binary = true;
    return Exporter(scene, target, opts).run();
}

}  // namespace microsculpt
