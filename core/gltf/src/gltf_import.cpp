// core/gltf/src/gltf_import.cpp — the loader: a parsed tinygltf document → Scene (gltf_import.h).
// It owns the conversion of materials, textures and images, primitives (attributes read
// through gltf_accessors.h, indices checked, strips and fans unrolled, degenerate
// triangles dropped, normals and tangents completed), the node hierarchy with its
// transforms, lights and cameras, and the entry points that read a file or a document in
// memory: the raw bytes are checked first (gltf_hardening.h), tinygltf parses them, and
// each mesh's field is then set up in DESIGN §4's order (gltf_field_source.h).
#include "gltf/gltf_import.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "field/tangent.h"
#include "field/udim.h"
#include "gltf_accessors.h"
#include "gltf_field_source.h"
#include "gltf_hardening.h"
#include "gltf_primitive.h"
#include "gltf_source.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

namespace {

/// Deepest node hierarchy accepted: real scenes stay below a few dozen levels; a
/// million-level chain would cost a matrix product per level per node for nothing.
constexpr int kMaxNodeDepth = 1024;

/// Extensions whose content the loader turns into scene data.
const std::set<std::string> &supported_extensions() {
    static const std::set<std::string> s = {"KHR_materials_anisotropy", "KHR_lights_punctual",
                                            "KHR_materials_emissive_strength",
                                            "KHR_texture_transform", "KHR_mesh_quantization"};
    return s;
}

std::string directory_of(const std::string &path) {
    size_t slash = path.find_last_of("/\\");
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

bool ends_with_ci(const std::string &s, const std::string &suffix) {
    if (s.size() < suffix.size()) return false;
    for (size_t i = 0; i < suffix.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i])
            return false;
    return true;
}

/// A number from the file as float, clamped to the float range (NaN becomes 0), so that
/// no conversion overflows.
float to_float(double v) {
    if (std::isnan(v)) return 0.f;
    constexpr double kMax = std::numeric_limits<float>::max();
    return float(std::clamp(v, -kMax, kMax));
}

// Reading of extension objects (tinygltf::Value) with type checks.
const tinygltf::Value *member(const tinygltf::Value &obj, const std::string &key) {
    if (!obj.IsObject() || !obj.Has(key)) return nullptr;
    return &obj.Get(key);
}
const tinygltf::Value *extension(const tinygltf::ExtensionMap &ext, const std::string &name) {
    auto it = ext.find(name);
    return it == ext.end() ? nullptr : &it->second;
}
double number_or(const tinygltf::Value &obj, const std::string &key, double fallback) {
    const tinygltf::Value *v = member(obj, key);
    return v && v->IsNumber() ? v->GetNumberAsDouble() : fallback;
}
bool vec2_member(const tinygltf::Value &obj, const std::string &key, Vec2f *out) {
    const tinygltf::Value *v = member(obj, key);
    if (!v || !v->IsArray() || v->ArrayLen() != 2) return false;
    if (!v->Get(0).IsNumber() || !v->Get(1).IsNumber()) return false;
    *out = Vec2f(to_float(v->Get(0).GetNumberAsDouble()), to_float(v->Get(1).GetNumberAsDouble()));
    return true;
}

/// Column-major rotation matrix of the quaternion (x, y, z, w), normalised first.
Mat4f quaternion_matrix(double x, double y, double z, double w) {
    double len = std::sqrt(x * x + y * y + z * z + w * w);
    if (!(len > 0)) return Mat4f(1.f);
    x /= len, y /= len, z /= len, w /= len;
    Mat4f m(1.f);
    m[0][0] = float(1 - 2 * (y * y + z * z));
    m[0][1] = float(2 * (x * y + z * w));
    m[0][2] = float(2 * (x * z - y * w));
    m[1][0] = float(2 * (x * y - z * w));
    m[1][1] = float(1 - 2 * (x * x + z * z));
    m[1][2] = float(2 * (y * z + x * w));
    m[2][0] = float(2 * (x * z + y * w));
    m[2][1] = float(2 * (y * z - x * w));
    m[2][2] = float(1 - 2 * (x * x + y * y));
    return m;
}

/// The node's local transform: its matrix, or T · R · S.
Mat4f local_transform(const tinygltf::Node &node) {
    if (node.matrix.size() == 16) {
        Mat4f m;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = to_float(node.matrix[size_t(c * 4 + r)]);
        return m;
    }
    Mat4f t(1.f), r(1.f), s(1.f);
    if (node.translation.size() == 3)
        t[3] = Vec4f(to_float(node.translation[0]), to_float(node.translation[1]),
                     to_float(node.translation[2]), 1.f);
    if (node.rotation.size() == 4)
        r = quaternion_matrix(node.rotation[0], node.rotation[1], node.rotation[2],
                              node.rotation[3]);
    if (node.scale.size() == 3) {
        s[0][0] = to_float(node.scale[0]);
        s[1][1] = to_float(node.scale[1]);
        s[2][2] = to_float(node.scale[2]);
    }
    return t * r * s;
}

WrapMode wrap_mode(int gl) {
    switch (gl) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return WrapMode::ClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return WrapMode::MirroredRepeat;
    default: return WrapMode::Repeat;
    }
}

/// The glTF → Scene conversion of one file. Every check names `path`.
class Loader {
  public:
    /// `image_warnings`: tinygltf's messages about images it could not load, by index.
    Loader(const std::string &path, GltfSource &src, Scene &scene,
           std::map<int, std::string> image_warnings)
        : m_path(path),
          m_src(src),
          m_model(src.model),
          m_scene(scene),
          m_reader(src.model, path + ": "),
          m_image_warnings(std::move(image_warnings)) {}

    void run() {
        check_extensions();
        check_images();
        for (size_t i = 0; i < m_model.materials.size(); ++i)
            m_scene.materials.push_back(convert_material(int(i)));
        m_src.scene_mesh.resize(m_model.meshes.size());
        for (size_t m = 0; m < m_model.meshes.size(); ++m) {
            const tinygltf::Mesh &mesh = m_model.meshes[m];
            m_src.scene_mesh[m].assign(mesh.primitives.size(), -1);
            for (size_t p = 0; p < mesh.primitives.size(); ++p) {
                Mesh out;
                PrimitiveFieldAttributes attributes;
                if (!convert_primitive(m_path, m_model, m_reader, int(m), int(p), &out,
                                       &attributes))
                    continue;
                auto udim = m_udim_tiles.find(out.material);
                init_field(m_path, m_scene, udim != m_udim_tiles.end() ? &udim->second : nullptr,
                           attributes.has_direction ? &attributes.direction : nullptr,
                           attributes.has_strength ? &attributes.strength : nullptr, &out);
                m_src.scene_mesh[m][p] = int(m_scene.meshes.size());
                m_src.primitives.push_back({int(m), int(p)});
                m_scene.meshes.push_back(std::move(out));
            }
        }
        traverse_nodes();
        if (m_range_ignored)
            warning(m_path +
                    ": KHR_lights_punctual 'range' is ignored (lights fall off "
                    "with the inverse square of the distance)");
    }

  private:
    [[noreturn]] void fail(const std::string &msg) const { throw Error(m_path + ": " + msg); }

    /// An integer member of an extension object (`fallback` when absent); anything but a
    /// whole number ≥ −1 in int range is an error.
    int index_member(const tinygltf::Value &obj, const std::string &key, int fallback,
                     const std::string &what) const {
        const tinygltf::Value *v = member(obj, key);
        if (!v) return fallback;
        double d = v->IsNumber() ? v->GetNumberAsDouble() : 0.5;
        if (!(d >= -1 && d <= double(std::numeric_limits<int>::max()) && d == std::floor(d)))
            fail(what + " is not a valid index");
        return int(d);
    }

    // ---- extensions ----
    void check_extensions() {
        std::string unsupported;
        for (const std::string &e : m_model.extensionsRequired)
            if (!supported_extensions().count(e))
                unsupported += (unsupported.empty() ? "" : ", ") + e;
        if (!unsupported.empty()) fail("required extensions not supported: " + unsupported);
        std::string unrendered;
        std::set<std::string> seen;
        for (const std::string &e : m_model.extensionsUsed) {
            if (supported_extensions().count(e) || !seen.insert(e).second) continue;
            unrendered += (unrendered.empty() ? "" : ", ") + e;
        }
        if (!unrendered.empty())
            warning(m_path +
                    ": extensions not rendered (the base material is used): " + unrendered);
    }

    // ---- images and textures ----
    std::string image_label(int index) const {
        const tinygltf::Image &img = m_model.images[size_t(index)];
        bool named = !img.uri.empty() && img.uri.compare(0, 5, "data:") != 0;
        return "image " + std::to_string(index) + (named ? " ('" + img.uri + "')" : "");
    }

    /// Every image must have been found and decoded (tinygltf only warns).
    void check_images() const {
        for (size_t i = 0; i < m_model.images.size(); ++i) {
            const tinygltf::Image &img = m_model.images[i];
            if (!img.image.empty() && img.width > 0 && img.height > 0) continue;
            auto w = m_image_warnings.find(int(i));
            fail(image_label(int(i)) + " could not be loaded: " +
                 (w != m_image_warnings.end() ? w->second : std::string("no pixel data")));
        }
    }

    /// The float image of glTF image `index`, sRGB-decoded or not; decoded once per pair.
    std::shared_ptr<const Image> image(int index, bool srgb) {
        auto key = std::make_pair(index, srgb);
        auto it = m_images.find(key);
        if (it != m_images.end()) return it->second;
        const tinygltf::Image &img = m_model.images[size_t(index)];
        std::string label = image_label(index);
        if (img.bits != 8 && img.bits != 16)
            fail(label + ": unsupported bit depth " + std::to_string(img.bits));
        if (img.component < 1 || img.component > 4)
            fail(label + ": unsupported channel count " + std::to_string(img.component));
        size_t bytes = size_t(img.bits / 8);
        size_t pixels = size_t(img.width) * size_t(img.height);
        if (img.image.size() < pixels * size_t(img.component) * bytes)
            fail(label + ": pixel data shorter than " + std::to_string(img.width) + "x" +
                 std::to_string(img.height));
        // Grey + alpha becomes RGBA so that channel 1 is never mistaken for green.
        int out_channels = img.component == 2 ? 4 : img.component;
        auto out = std::make_shared<Image>(img.width, img.height, out_channels);
        std::array<Float, 256> lut8;
        for (int v = 0; v < 256; ++v)
            lut8[size_t(v)] = srgb ? srgb_to_linear(v / 255.f) : v / 255.f;
        auto value = [&](size_t sample, bool colour) -> Float {
            if (bytes == 1) {
                uint8_t v = img.image[sample];
                return colour ? lut8[v] : v / 255.f;
            }
            uint16_t v;
            std::memcpy(&v, &img.image[sample * 2], 2);
            Float f = v / 65535.f;
            return colour && srgb ? srgb_to_linear(f) : f;
        };
        std::vector<Float> &data = out->data();
        for (size_t p = 0; p < pixels; ++p) {
            size_t in = p * size_t(img.component), o = p * size_t(out_channels);
            if (img.component == 2) {
                Float g = value(in, true);
                data[o] = data[o + 1] = data[o + 2] = g;
                data[o + 3] = value(in + 1, false);
                continue;
            }
            for (int c = 0; c < img.component; ++c)
                data[o + size_t(c)] = value(in + size_t(c), c < 3);
        }
        m_images[key] = out;
        return out;
    }

    /// Scene::textures index of glTF texture `index` in the given colour space, or −1
    /// (with a warning) when the texture has no image source.
    int texture(int index, bool srgb) {
        if (index < 0 || size_t(index) >= m_model.textures.size())
            fail("texture " + std::to_string(index) + " out of range (" +
                 std::to_string(m_model.textures.size()) + " textures)");
        auto key = std::make_pair(index, srgb);
        auto it = m_textures.find(key);
        if (it != m_textures.end()) return it->second;
        const tinygltf::Texture &tex = m_model.textures[size_t(index)];
        int result = -1;
        if (tex.source < 0) {
            warning(m_path + ": texture " + std::to_string(index) +
                    " has no image source; ignored");
        } else {
            if (size_t(tex.source) >= m_model.images.size())
                fail("texture " + std::to_string(index) + ": image " + std::to_string(tex.source) +
                     " out of range");
            Texture t;
            t.image = image(tex.source, srgb);
            if (tex.sampler >= 0) {
                if (size_t(tex.sampler) >= m_model.samplers.size())
                    fail("texture " + std::to_string(index) + ": sampler " +
                         std::to_string(tex.sampler) + " out of range");
                const tinygltf::Sampler &s = m_model.samplers[size_t(tex.sampler)];
                t.wrap_s = wrap_mode(s.wrapS);
                t.wrap_t = wrap_mode(s.wrapT);
                t.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
            }
            result = int(m_scene.textures.size());
            m_scene.textures.push_back(std::move(t));
            m_src.textures.push_back({index, srgb});
        }
        m_textures[key] = result;
        return result;
    }

    /// A material's texture reference with KHR_texture_transform applied.
    TextureRef texture_ref(int index, int texcoord, const tinygltf::Value *transform, bool srgb) {
        TextureRef ref;
        if (index < 0) return ref;
        ref.index = texture(index, srgb);
        ref.texcoord = texcoord;
        if (transform && transform->IsObject()) {
            vec2_member(*transform, "offset", &ref.offset);
            vec2_member(*transform, "scale", &ref.scale);
            ref.rotation = to_float(number_or(*transform, "rotation", 0.0));
            ref.texcoord =
                index_member(*transform, "texCoord", texcoord, "KHR_texture_transform texCoord");
        }
        return ref;
    }
    TextureRef texture_ref(const tinygltf::TextureInfo &info, bool srgb) {
        return texture_ref(info.index, info.texCoord,
                           extension(info.extensions, "KHR_texture_transform"), srgb);
    }

    /// The tiles of a UDIM texture field (microsculpt's extras of a KHR anisotropyTexture,
    /// field/texture_field.h): (UDIM number, Scene::textures index), ascending; anything
    /// malformed is an error naming the material's texture.
    UdimTiles udim_tiles(const tinygltf::Value &list) {
        const std::string what = std::string("anisotropyTexture extras.") + kUdimExtrasKey;
        if (!list.IsArray() || list.ArrayLen() == 0 || list.ArrayLen() > 999)
            fail(what + " must be an array of 1 to 999 tiles");
        UdimTiles out;
        for (size_t k = 0; k < list.ArrayLen(); ++k) {
            const tinygltf::Value &t = list.Get(int(k));
            if (!t.IsObject()) fail(what + "[" + std::to_string(k) + "] is not an object");
            int udim = index_member(t, "udim", -1, what + " udim");
            int ti = index_member(t, "index", -1, what + " index");
            if (udim < kUdimFirst || udim > kUdimLast || (!out.empty() && udim <= out.back().first))
                fail(what + ": tile " + std::to_string(udim) + " is not a UDIM number in " +
                     std::to_string(kUdimFirst) + "-" + std::to_string(kUdimLast) +
                     " after the previous tile");
            if (ti < 0) fail(what + ": tile " + std::to_string(udim) + " has no texture index");
            out.push_back({udim, texture(ti, false)});
        }
        return out;
    }

    // ---- materials ----
    /// A factor the schema bounds to [0, 1] (metallic, roughness, base colour, anisotropy
    /// strength): outside it, clamped with a warning naming the material (DESIGN §4: what
    /// other renderers tolerate is repaired, not refused); NaN cannot come from JSON.
    float unit_factor(double v, const std::string &material, const char *what) const {
        if (v >= 0.0 && v <= 1.0) return float(v);
        const float clamped = v < 0.0 ? 0.f : 1.f;
        warning(m_path + ": material '" + material + "': " + what + " " + format_number(v) +
                " is outside [0, 1]; clamped to " + format_number(clamped));
        return clamped;
    }

    /// emissiveFactor and KHR_materials_emissive_strength are finite, non-negative floats
    /// whose product is a finite float, like a light's colour and intensity (a clamped
    /// 1e39 would emit FLT_MAX, a product past the float range infinite radiance).
    void check_emissive_numbers(int index, const tinygltf::Material &gm) const {
        constexpr double kMax = std::numeric_limits<float>::max();
        const std::string what = "material " + std::to_string(index) + ": ";
        double strength = 1.0;
        if (const tinygltf::Value *es = extension(gm.extensions, "KHR_materials_emissive_strength"))
            strength = number_or(*es, "emissiveStrength", 1.0);
        std::vector<double> numbers = gm.emissiveFactor;
        numbers.push_back(strength);
        for (double v : numbers) {
            if (!(std::fabs(v) <= kMax))
                fail(what + "emissive value " + format_number(v) + " is not a finite float");
            if (v < 0) fail(what + "emissive value " + format_number(v) + " is negative");
        }
        for (double f : gm.emissiveFactor)
            if (!(f * strength <= kMax))
                fail(what + "emissiveFactor " + format_number(f) + " times emissiveStrength " +
                     format_number(strength) + " is not a finite float");
    }

    Material convert_material(int index) {
        const tinygltf::Material &gm = m_model.materials[size_t(index)];
        const tinygltf::PbrMetallicRoughness &pbr = gm.pbrMetallicRoughness;
        check_emissive_numbers(index, gm);
        Material m;
        m.name = gm.name;
        if (pbr.baseColorFactor.size() == 4)
            m.base_color_factor =
                Vec4f(unit_factor(pbr.baseColorFactor[0], gm.name, "baseColorFactor"),
                      unit_factor(pbr.baseColorFactor[1], gm.name, "baseColorFactor"),
                      unit_factor(pbr.baseColorFactor[2], gm.name, "baseColorFactor"),
                      unit_factor(pbr.baseColorFactor[3], gm.name, "baseColorFactor"));
        m.base_color_texture = texture_ref(pbr.baseColorTexture, true);
        m.metallic_factor = unit_factor(pbr.metallicFactor, gm.name, "metallicFactor");
        m.roughness_factor = unit_factor(pbr.roughnessFactor, gm.name, "roughnessFactor");
        m.metallic_roughness_texture = texture_ref(pbr.metallicRoughnessTexture, false);
        const tinygltf::NormalTextureInfo &nt = gm.normalTexture;
        m.normal_texture = texture_ref(nt.index, nt.texCoord,
                                       extension(nt.extensions, "KHR_texture_transform"), false);
        m.normal_scale = to_float(nt.scale);
        if (gm.emissiveFactor.size() == 3)
            m.emissive_factor =
                Color3f(to_float(gm.emissiveFactor[0]), to_float(gm.emissiveFactor[1]),
                        to_float(gm.emissiveFactor[2]));
        m.emissive_texture = texture_ref(gm.emissiveTexture, true);
        if (const tinygltf::Value *es = extension(gm.extensions, "KHR_materials_emissive_strength"))
            m.emissive_strength = to_float(number_or(*es, "emissiveStrength", 1.0));
        if (const tinygltf::Value *an = extension(gm.extensions, "KHR_materials_anisotropy")) {
            m.has_anisotropy = true;
            m.anisotropy_strength = unit_factor(number_or(*an, "anisotropyStrength", 0.0), gm.name,
                                                "anisotropyStrength");
            m.anisotropy_rotation = to_float(number_or(*an, "anisotropyRotation", 0.0));
            if (const tinygltf::Value *tex = member(*an, "anisotropyTexture")) {
                int ti = index_member(*tex, "index", -1, "anisotropyTexture index");
                int tc = index_member(*tex, "texCoord", 0, "anisotropyTexture texCoord");
                const tinygltf::Value *ext = member(*tex, "extensions");
                const tinygltf::Value *tt = ext ? member(*ext, "KHR_texture_transform") : nullptr;
                m.anisotropy_texture = texture_ref(ti, tc, tt, false);
                if (const tinygltf::Value *ex = member(*tex, "extras"))
                    if (const tinygltf::Value *tiles = member(*ex, kUdimExtrasKey))
                        m_udim_tiles[index] = udim_tiles(*tiles);
            }
        }
        m.double_sided = gm.doubleSided;
        return m;
    }

    // ---- nodes, lights, cameras ----
    void traverse_nodes() {
        std::vector<int> roots;
        int scene = m_model.defaultScene;
        if (scene >= 0 && size_t(scene) >= m_model.scenes.size())
            fail("default scene " + std::to_string(scene) + " out of range (" +
                 std::to_string(m_model.scenes.size()) + " scenes)");
        if (scene < 0 && !m_model.scenes.empty()) scene = 0;
        if (scene >= 0) {
            roots = m_model.scenes[size_t(scene)].nodes;
        } else {
            // No scene at all: every node that is nobody's child is a root.
            std::vector<bool> is_child(m_model.nodes.size(), false);
            for (const tinygltf::Node &n : m_model.nodes)
                for (int c : n.children)
                    if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = true;
            for (size_t i = 0; i < m_model.nodes.size(); ++i)
                if (!is_child[i]) roots.push_back(int(i));
        }
        std::vector<bool> visited(m_model.nodes.size(), false);
        // Depth-first, pre-order, children in file order (an explicit stack: no recursion
        // depth limit on deep hierarchies).
        struct Pending {
            int index;
            Mat4f parent;
            int depth;
        };
        std::vector<Pending> stack;
        for (auto it = roots.rbegin(); it != roots.rend(); ++it)
            stack.push_back({*it, Mat4f(1.f), 1});
        while (!stack.empty()) {
            auto [index, parent, depth] = stack.back();
            stack.pop_back();
            if (depth > kMaxNodeDepth)
                fail("node " + std::to_string(index) + ": the node hierarchy is deeper than " +
                     std::to_string(kMaxNodeDepth) + " levels");
            if (index < 0 || size_t(index) >= m_model.nodes.size())
                fail("node " + std::to_string(index) + " out of range (" +
                     std::to_string(m_model.nodes.size()) + " nodes)");
            if (visited[size_t(index)])
                fail("node " + std::to_string(index) +
                     " appears twice in the hierarchy (a cycle or a shared child)");
            visited[size_t(index)] = true;
            const tinygltf::Node &node = m_model.nodes[size_t(index)];
            check_node_numbers(index, node);
            Mat4f world = parent * local_transform(node);
            for (int c = 0; c < 4; ++c)
                if (!is_finite(Vec3f(world[c])) || !std::isfinite(world[c].w))
                    fail("node " + std::to_string(index) + ": non-finite transform");
            visit_node(index, node, world);
            for (auto c = node.children.rbegin(); c != node.children.rend(); ++c)
                stack.push_back({*c, world, depth + 1});
        }
        // Without a scene every node that is nobody's child is a root; a node still not
        // reached has an endless chain of parents: it is in or below a cycle, which would
        // otherwise load as an empty scene.
        if (scene < 0)
            for (size_t i = 0; i < visited.size(); ++i)
                if (!visited[i])
                    fail("node " + std::to_string(i) +
                         " is in or below a cycle of the node hierarchy (the document has no "
                         "scene, and no node of the cycle is a root)");
    }

    /// Every number of a node's transform is finite and within the float range (1e308
    /// would otherwise be clamped into a meaningless transform).
    void check_node_numbers(int index, const tinygltf::Node &node) const {
        constexpr double kMax = std::numeric_limits<float>::max();
        auto check = [&](const std::vector<double> &values, const char *what) {
            for (double v : values)
                if (!(std::fabs(v) <= kMax))
                    fail("node " + std::to_string(index) + ": " + what + " value " +
                         format_number(v) + " is not a finite float");
        };
        check(node.matrix, "matrix");
        check(node.translation, "translation");
        check(node.rotation, "rotation");
        check(node.scale, "scale");
    }

    void visit_node(int index, const tinygltf::Node &node, const Mat4f &world) {
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= m_model.meshes.size())
                fail("node " + std::to_string(index) + ": mesh " + std::to_string(node.mesh) +
                     " out of range (" + std::to_string(m_model.meshes.size()) + " meshes)");
            for (int sm : m_src.scene_mesh[size_t(node.mesh)]) {
                if (sm < 0) continue;
                Instance inst;
                inst.mesh = sm;
                inst.to_world = world;
                inst.node = index;
                m_scene.instances.push_back(inst);
            }
        }
        if (node.camera >= 0) {
            if (size_t(node.camera) >= m_model.cameras.size())
                fail("node " + std::to_string(index) + ": camera " + std::to_string(node.camera) +
                     " out of range");
            const tinygltf::Camera &cam = m_model.cameras[size_t(node.camera)];
            std::string name = !cam.name.empty()    ? cam.name
                               : !node.name.empty() ? node.name
                                                    : "camera" + std::to_string(node.camera);
            if (cam.type == "perspective") {
                Camera c = Camera::from_matrix(world, to_float(cam.perspective.yfov), name);
                c.validate(m_path + ": camera '" + name + "' (node " + std::to_string(index) + ")");
                m_scene.cameras.push_back(c);
            } else {
                warning(m_path + ": camera '" + name + "' is " +
                        (cam.type.empty() ? std::string("of no type") : cam.type) +
                        "; only perspective cameras are supported, skipped");
            }
        }
        const tinygltf::Value *lp = extension(node.extensions, "KHR_lights_punctual");
        if (lp && member(*lp, "light")) {
            int li = index_member(*lp, "light", -1,
                                  "node " + std::to_string(index) + " KHR_lights_punctual light");
            if (li < 0 || size_t(li) >= m_model.lights.size())
                fail("node " + std::to_string(index) + ": light " + std::to_string(li) +
                     " out of range (" + std::to_string(m_model.lights.size()) + " lights)");
            convert_light(m_model.lights[size_t(li)], world, li);
        }
    }

    void convert_light(const tinygltf::Light &gl, const Mat4f &world, int index) {
        constexpr double kMax = std::numeric_limits<float>::max();
        std::vector<double> numbers = gl.color;
        numbers.insert(numbers.end(),
                       {gl.intensity, gl.range, gl.spot.innerConeAngle, gl.spot.outerConeAngle});
        for (double v : numbers)
            if (!(std::fabs(v) <= kMax))
                fail("light " + std::to_string(index) + ": value " + format_number(v) +
                     " is not a finite float");
        if (gl.intensity < 0)
            fail("light " + std::to_string(index) + ": intensity " + format_number(gl.intensity) +
                 " is negative");
        Color3f colour(1.f);
        if (gl.color.size() == 3)
            colour = Color3f(to_float(gl.color[0]), to_float(gl.color[1]), to_float(gl.color[2]));
        Color3f intensity = colour * to_float(gl.intensity);
        Vec3f pos = Vec3f(world[3]);
        Mat3f lin(world);
        auto unit = [](const Vec3f &v, const Vec3f &fallback) {
            Float l = glm::length(v);
            return l > 0 && std::isfinite(l) ? v / l : fallback;
        };
        Light light;
        if (gl.type == "point") {
            light = Light::point(pos, intensity);
        } else if (gl.type == "spot") {
            Vec3f dir = unit(lin * Vec3f(0, 0, -1), Vec3f(0, 0, -1));
            light = Light::spot(pos, dir, to_float(gl.spot.innerConeAngle),
                                to_float(gl.spot.outerConeAngle), intensity);
        } else if (gl.type == "directional") {
            Vec3f toward = unit(lin * Vec3f(0, 0, 1), Vec3f(0, 0, 1));
            light = Light::directional(toward, intensity);
        } else {
            warning(m_path + ": light " + std::to_string(index) + " has unknown type '" + gl.type +
                    "'; skipped");
            return;
        }
        light.name = gl.name.empty() ? "light" + std::to_string(index) : gl.name;
        if (gl.range > 0) m_range_ignored = true;
        m_scene.lights.push_back(std::move(light));
    }

    const std::string &m_path;
    GltfSource &m_src;
    const tinygltf::Model &m_model;
    Scene &m_scene;
    AccessorReader m_reader;
    std::map<std::pair<int, bool>, int> m_textures;
    /// Per material index: the UDIM tiles of its anisotropy texture (extras), if any.
    std::map<int, UdimTiles> m_udim_tiles;
    std::map<std::pair<int, bool>, std::shared_ptr<const Image>> m_images;
    std::map<int, std::string> m_image_warnings;
    bool m_range_ignored = false;
};

/// Splits tinygltf's warning text: image-loading failures (the "File not found" line and
/// the "... image[N] ..." line after it) are kept per image, since they become errors;
/// the rest is forwarded to the warning sink.
void route_tinygltf_warnings(const std::string &path, const std::string &warn,
                             std::map<int, std::string> *image_warnings) {
    std::istringstream lines(warn);
    std::string line;
    std::vector<std::string> pending;
    while (std::getline(lines, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        size_t at = line.find("image[");
        if (at != std::string::npos) {
            std::string &w = (*image_warnings)[std::atoi(line.c_str() + at + 6)];
            for (const std::string &p : pending) w += (w.empty() ? "" : "; ") + p;
            w += (w.empty() ? "" : "; ") + one_line(line);
            pending.clear();
        } else if (line.compare(0, 5, "File ") == 0) {
            pending.push_back(line);
        } else {
            warning(path + ": " + one_line(line));
        }
    }
    for (const std::string &p : pending) warning(path + ": " + one_line(p));
}

/// The bytes of a document named `path` (a file, or a name for a document in memory) as a
/// Scene: checked, parsed by tinygltf (external buffers and images from `base_dir`, or
/// none when `external_files` is false), converted.
Scene load_document(const std::string &path, std::vector<unsigned char> bytes,
                    const std::string &base_dir, bool external_files) {
    auto src = std::make_shared<GltfSource>();
    src->base_dir = base_dir;
    src->binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (!src->binary && ends_with_ci(path, ".glb"))
        throw Error(path + ": not a GLB file (no 'glTF' magic)");
    check_gltf_bytes(path, bytes, src->binary);

    std::string err, warn;
    bool ok = false;
    std::vector<std::string> opened;
    try {
        tinygltf::TinyGLTF ctx;
        install_tinygltf_hooks(&ctx, external_files, &opened);
        if (src->binary)
            ok = ctx.LoadBinaryFromMemory(&src->model, &err, &warn, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), src->base_dir);
        else
            ok = ctx.LoadASCIIFromString(&src->model, &err, &warn,
                                         reinterpret_cast<const char *>(bytes.data()),
                                         static_cast<unsigned int>(bytes.size()), src->base_dir);
    } catch (const std::exception &e) {
        throw Error(path + ": " + one_line(e.what()));
    }
    if (!ok) {
        std::string why = one_line(err);
        throw Error(path + ": " + (why.empty() ? std::string("invalid glTF") : why) +
                    image_uri_note(err, bytes, src->binary));
    }
    bytes.clear();
    bytes.shrink_to_fit();
    check_asset_version(path, src->model.asset);

    Scene scene;
    scene.path = path;
    if (external_files) {
        scene.files.push_back(path);
        for (std::string &f : opened)
            if (std::find(scene.files.begin(), scene.files.end(), f) == scene.files.end())
                scene.files.push_back(std::move(f));
    }
    try {
        std::map<int, std::string> image_warnings;
        route_tinygltf_warnings(path, warn, &image_warnings);
        Loader(path, *src, scene, std::move(image_warnings)).run();
    } catch (const Error &) {
        throw;
    } catch (const std::exception &e) {
        throw Error(path + ": " + one_line(e.what()));
    }
    scene.source = std::move(src);
    return scene;
}

}  // namespace

Scene load_gltf(const std::string &path) {
    return load_document(path, read_file_bytes(path), directory_of(path), true);
}

Scene load_gltf_from_memory(const unsigned char *data, size_t size, const std::string &name) {
    return load_document(name, std::vector<unsigned char>(data, data + size), "", false);
}

}  // namespace microsculpt
