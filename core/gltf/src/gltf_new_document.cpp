// core/gltf/src/gltf_new_document.cpp — the glTF document of a Scene that has no source (made in
// memory: the demo, procedural scenes, Scene() from Python): materials with their textures
// as new PNG images, one mesh of one primitive per Scene mesh, and a node for every
// instance, camera and light (gltf_export_document.h).
#include <algorithm>
#include <cmath>
#include <map>

#include "gltf_export_document.h"
#include "util/math.h"

namespace microsculpt {

namespace {

std::vector<double> matrix_of(const Mat4f &m) {
    std::vector<double> out(16);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out[size_t(c * 4 + r)] = m[c][r];
    return out;
}

/// A node transform whose −Z axis points along `dir`, placed at `pos`.
Mat4f frame_looking(const Vec3f &pos, const Vec3f &dir) {
    Vec3f z = -glm::normalize(dir), x, y;
    coordinate_system(z, &x, &y);
    Mat4f m(1.f);
    m[0] = Vec4f(x, 0);
    m[1] = Vec4f(y, 0);
    m[2] = Vec4f(z, 0);
    m[3] = Vec4f(pos, 1);
    return m;
}

class NewDocument {
  public:
    NewDocument(const Scene &scene, const std::string &stem, ExportDocument *doc)
        : m_scene(scene), m_stem(stem), m_doc(*doc), m_model(doc->model) {}

    void build() {
        for (const Material &mat : m_scene.materials) add_material(mat);
        if (m_uses_transform) m_doc.add_used("KHR_texture_transform");
        tinygltf::Scene gs;
        AccessorWriter acc = m_doc.accessors();
        for (size_t i = 0; i < m_scene.meshes.size(); ++i) {
            const Mesh &m = m_scene.meshes[i];
            m_doc.primitives.push_back({int(i), 0});
            tinygltf::Primitive prim;
            size_t n = m.vertex_count();
            prim.mode = TINYGLTF_MODE_TRIANGLES;
            prim.material = m.material;
            prim.attributes["POSITION"] =
                acc.add_float_accessor(&m.positions[0].x, n, TINYGLTF_TYPE_VEC3, 3, true);
            if (m.uv0.size() == n)
                prim.attributes["TEXCOORD_0"] =
                    acc.add_float_accessor(&m.uv0[0].x, n, TINYGLTF_TYPE_VEC2, 2);
            if (m.uv1.size() == n)
                prim.attributes["TEXCOORD_1"] =
                    acc.add_float_accessor(&m.uv1[0].x, n, TINYGLTF_TYPE_VEC2, 2);
            prim.indices = acc.add_index_accessor(m.indices);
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
        for (const Camera &c : m_scene.cameras) add_camera(c, &gs);
        for (const Light &l : m_scene.lights) add_light(l, &gs);
        m_model.scenes.push_back(gs);
        m_model.defaultScene = 0;
    }

  private:
    void add_material(const Material &mat) {
        tinygltf::Material gm;
        gm.name = mat.name;
        auto &pbr = gm.pbrMetallicRoughness;
        pbr.baseColorFactor = {mat.base_color_factor.x, mat.base_color_factor.y,
                               mat.base_color_factor.z, mat.base_color_factor.w};
        pbr.metallicFactor = mat.metallic_factor;
        pbr.roughnessFactor = mat.roughness_factor;
        if (mat.base_color_texture.valid())
            set_texture(&pbr.baseColorTexture, mat.base_color_texture, true);
        if (mat.metallic_roughness_texture.valid())
            set_texture(&pbr.metallicRoughnessTexture, mat.metallic_roughness_texture, false);
        if (mat.normal_texture.valid()) {
            set_texture(&gm.normalTexture, mat.normal_texture, false);
            gm.normalTexture.scale = mat.normal_scale;
        }
        gm.emissiveFactor = {mat.emissive_factor.x, mat.emissive_factor.y, mat.emissive_factor.z};
        if (mat.emissive_texture.valid())
            set_texture(&gm.emissiveTexture, mat.emissive_texture, true);
        if (mat.emissive_strength != 1.f) {
            tinygltf::Value::Object es;
            es["emissiveStrength"] = tinygltf::Value(double(mat.emissive_strength));
            gm.extensions["KHR_materials_emissive_strength"] = tinygltf::Value(es);
            m_doc.add_used("KHR_materials_emissive_strength");
        }
        if (mat.has_anisotropy) {
            tinygltf::Value::Object ext;
            ext["anisotropyStrength"] = tinygltf::Value(double(mat.anisotropy_strength));
            ext["anisotropyRotation"] = tinygltf::Value(double(mat.anisotropy_rotation));
            gm.extensions["KHR_materials_anisotropy"] = tinygltf::Value(ext);
            m_doc.add_used("KHR_materials_anisotropy");
        }
        gm.doubleSided = mat.double_sided;
        m_model.materials.push_back(gm);
    }

    /// The glTF texture of Scene texture `ref.index` in a colour space (a new PNG image
    /// and sampler), made once per pair.
    int texture_info(const TextureRef &ref, bool srgb) {
        if (!ref.valid()) return -1;
        auto key = std::make_pair(ref.index, srgb);
        auto it = m_textures.find(key);
        if (it != m_textures.end()) return it->second;
        const Texture &t = m_scene.textures[size_t(ref.index)];
        NewImage ni;
        ni.name = m_stem + "_texture" + std::to_string(ref.index) + (srgb ? "_srgb" : "") + ".png";
        ni.image = t.image;
        ni.srgb = srgb;
        int image = m_doc.add_new_image(std::move(ni), "texture" + std::to_string(ref.index));
        tinygltf::Sampler s;
        s.wrapS = gltf_wrap_mode(t.wrap_s);
        s.wrapT = gltf_wrap_mode(t.wrap_t);
        s.magFilter = t.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST : TINYGLTF_TEXTURE_FILTER_LINEAR;
        m_model.samplers.push_back(s);
        tinygltf::Texture tex;
        tex.sampler = int(m_model.samplers.size()) - 1;
        tex.source = image;
        m_model.textures.push_back(tex);
        return m_textures[key] = int(m_model.textures.size()) - 1;
    }

    template <typename Info>
    void set_texture(Info *info, const TextureRef &ref, bool srgb) {
        info->index = texture_info(ref, srgb);
        info->texCoord = ref.texcoord;
        if (ref.has_transform()) {
            info->extensions["KHR_texture_transform"] = texture_transform_value(ref);
            m_uses_transform = true;
        }
    }

    void add_camera(const Camera &c, tinygltf::Scene *gs) {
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
        gs->nodes.push_back(int(m_model.nodes.size()) - 1);
    }

    void add_light(const Light &l, tinygltf::Scene *gs) {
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
        node.extensions["KHR_lights_punctual"] = tinygltf::Value(
            tinygltf::Value::Object{{"light", tinygltf::Value(int(m_model.lights.size()) - 1)}});
        m_model.nodes.push_back(node);
        gs->nodes.push_back(int(m_model.nodes.size()) - 1);
    }

    const Scene &m_scene;
    const std::string &m_stem;
    ExportDocument &m_doc;
    tinygltf::Model &m_model;
    std::map<std::pair<int, bool>, int> m_textures;
    bool m_uses_transform = false;
};

}  // namespace

void build_new_document(const Scene &scene, const std::string &stem, ExportDocument *doc) {
    NewDocument(scene, stem, doc).build();
}

}  // namespace microsculpt
