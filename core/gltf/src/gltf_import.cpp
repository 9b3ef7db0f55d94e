// core/gltf/src/gltf_import.cpp — glTF 2.0 import through tinygltf (gltf_io.h). It owns GltfSource
// (the parsed document kept for export), every check on untrusted glTF data (indices,
// buffer bounds, strides, non-finite values, degenerate triangles), the conversion of
// glTF accessors, materials, textures, lights, cameras and the node hierarchy into Scene,
// and the initialisation of each mesh's direction field in DESIGN §4's order.
#include "gltf/gltf_import.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "field/line_field.h"
#include "field/tangent.h"
#include "field/tangent_frame.h"
#include "gltf_source.h"
#include "util/budget.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

namespace {

constexpr int kModeTriangles = 4, kModeStrip = 5, kModeFan = 6;
/// Largest element count accepted for an accessor without a bufferView (all zeros or
/// sparse): keeps a hostile count from allocating without bound.
constexpr size_t kMaxUnbackedCount = size_t(1) << 26;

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

/// One line: newlines of tinygltf's multi-line messages become "; ", and a message that
/// quotes a whole data URI is cut to a readable length.
std::string one_line(const std::string &s) {
    constexpr size_t kMaxLength = 400;
    std::string out;
    for (char c : s) {
        if (c == '\r') continue;
        // Bytes of a malformed file quoted by tinygltf: printable ASCII only, so the
        // message stays one valid UTF-8 line.
        if (c != '\n' &&
            (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f)) {
            out += '?';
            continue;
        }
        if (c == '\n') {
            if (!out.empty() && out.back() != ' ') out += "; ";
            continue;
        }
        out += c;
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
    if (out.size() > kMaxLength) out = out.substr(0, kMaxLength) + "...";
    return out;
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

int component_size(int component_type) {
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return -1;
    }
}

int component_count(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return -1;
    }
}

const char *type_name(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    default: return "non-vector";
    }
}

/// One component as float: floats as they are, integers normalised (glTF §3.11) or not
/// (KHR_mesh_quantization).
float component_to_float(const unsigned char *p, int component_type, bool normalized) {
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(float(v) / 127.f, -1.f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        uint8_t v = *p;
        return normalized ? float(v) / 255.f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(float(v) / 32767.f, -1.f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? float(v) / 65535.f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return normalized ? float(double(v) / 4294967295.0) : float(v);
    }
    default: return 0.f;
    }
}

/// One unsigned index component (u8/u16/u32).
uint32_t component_to_index(const unsigned char *p, int component_type) {
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    default: return 0;
    }
}

/// A number for a message ("1e+308", "0.5").
std::string format_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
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
                if (!convert_primitive(int(m), int(p), &out)) continue;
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
    std::vector<std::pair<int, int>> udim_tiles(const tinygltf::Value &list) {
        const std::string what = std::string("anisotropyTexture extras.") + kUdimExtrasKey;
        if (!list.IsArray() || list.ArrayLen() == 0 || list.ArrayLen() > 999)
            fail(what + " must be an array of 1 to 999 tiles");
        std::vector<std::pair<int, int>> out;
        for (size_t k = 0; k < list.ArrayLen(); ++k) {
            const tinygltf::Value &t = list.Get(int(k));
            if (!t.IsObject()) fail(what + "[" + std::to_string(k) + "] is not an object");
            int udim = index_member(t, "udim", -1, what + " udim");
            int ti = index_member(t, "index", -1, what + " index");
            if (udim < kUdimFirst || udim > kUdimLast || (!out.empty() && udim <= out.back().first))
                fail(what + ": tile " + std::to_string(udim) +
                     " is not a UDIM number in 1001-2000 after the previous tile");
            if (ti < 0) fail(what + ": tile " + std::to_string(udim) + " has no texture index");
            out.push_back({udim, texture(ti, false)});
        }
        return out;
    }

    /// The UDIM texture field of a material's tiles: each tile's texture value for value
    /// (all of one size), clamped at tile borders. False (with a warning) when a tile has
    /// no image or the sizes differ.
    bool udim_texture_field(const Mesh &m, const std::vector<std::pair<int, int>> &tiles,
                            const TextureRef &ref, TextureField *out) {
        TextureField f;
        for (const auto &[udim, ti] : tiles) {
            const Texture *tex = ti >= 0 ? &m_scene.textures[size_t(ti)] : nullptr;
            if (!tex || !tex->image || tex->image->empty() ||
                (!f.empty() &&
                 (tex->image->width() != f.width || tex->image->height() != f.height))) {
                warning(m_path + ": mesh '" + m.name + "': UDIM tile " + std::to_string(udim) +
                        " has no image or another size than the first; the anisotropy "
                        "texture is read as a single tile");
                return false;
            }
            TextureField t = texture_field_from_khr(*tex, ref);
            if (f.empty()) {
                f = std::move(t);
                f.udim = true;
                f.tiles.front().udim = udim;
                f.wrap_s = f.wrap_t = WrapMode::ClampToEdge;
            } else {
                f.add_tile(udim, std::move(t.tiles.front().texels),
                           std::move(t.tiles.front().source));
            }
        }
        *out = std::move(f);
        return true;
    }

    // ---- materials ----
    Material convert_material(int index) {
        const tinygltf::Material &gm = m_model.materials[size_t(index)];
        const tinygltf::PbrMetallicRoughness &pbr = gm.pbrMetallicRoughness;
        Material m;
        m.name = gm.name;
        if (pbr.baseColorFactor.size() == 4)
            m.base_color_factor =
                Vec4f(to_float(pbr.baseColorFactor[0]), to_float(pbr.baseColorFactor[1]),
                      to_float(pbr.baseColorFactor[2]), to_float(pbr.baseColorFactor[3]));
        m.base_color_texture = texture_ref(pbr.baseColorTexture, true);
        m.metallic_factor = to_float(pbr.metallicFactor);
        m.roughness_factor = to_float(pbr.roughnessFactor);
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
            m.anisotropy_strength = to_float(number_or(*an, "anisotropyStrength", 0.0));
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

    // ---- accessors ----
    /// Start and stride of `count` elements of `elem_size` bytes at `offset` in buffer
    /// view `view`; every byte read later lies inside the view and its buffer.
    void element_span(int view, size_t offset, size_t count, size_t elem_size, bool allow_stride,
                      const std::string &what, const unsigned char **base, size_t *stride) const {
        if (view < 0 || size_t(view) >= m_model.bufferViews.size())
            fail(what + ": bufferView " + std::to_string(view) + " out of range (" +
                 std::to_string(m_model.bufferViews.size()) + " bufferViews)");
        const tinygltf::BufferView &bv = m_model.bufferViews[size_t(view)];
        if (bv.buffer < 0 || size_t(bv.buffer) >= m_model.buffers.size())
            fail(what + ": bufferView " + std::to_string(view) + ": buffer " +
                 std::to_string(bv.buffer) + " out of range");
        const std::vector<unsigned char> &data = m_model.buffers[size_t(bv.buffer)].data;
        if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
            fail(what + ": bufferView " + std::to_string(view) + " (offset " +
                 std::to_string(bv.byteOffset) + ", length " + std::to_string(bv.byteLength) +
                 ") lies past the end of buffer " + std::to_string(bv.buffer) + " (" +
                 std::to_string(data.size()) + " bytes)");
        size_t s = elem_size;
        if (allow_stride && bv.byteStride != 0) {
            if (bv.byteStride < elem_size)
                fail(what + ": bufferView " + std::to_string(view) + " byteStride " +
                     std::to_string(bv.byteStride) + " is smaller than the element size " +
                     std::to_string(elem_size));
            s = bv.byteStride;
        }
        if (count > 0) {
            // offset + (count − 1)·stride + elem_size ≤ byteLength, without overflow.
            bool ok = offset <= bv.byteLength && elem_size <= bv.byteLength - offset;
            if (ok) {
                size_t room = bv.byteLength - offset - elem_size;
                ok = (count - 1) <= room / s;
            }
            if (!ok)
                fail(what + ": " + std::to_string(count) + " elements of " +
                     std::to_string(elem_size) + " bytes (stride " + std::to_string(s) +
                     ") at offset " + std::to_string(offset) + " read past the end of bufferView " +
                     std::to_string(view) + " (" + std::to_string(bv.byteLength) + " bytes)");
        }
        *base = data.data() + bv.byteOffset + offset;
        *stride = s;
    }

    const tinygltf::Accessor &accessor(int index, const std::string &what) const {
        if (index < 0 || size_t(index) >= m_model.accessors.size())
            fail(what + ": accessor " + std::to_string(index) + " out of range (" +
                 std::to_string(m_model.accessors.size()) + " accessors)");
        return m_model.accessors[size_t(index)];
    }

    /// The sparse substitutions of an accessor: element index and source pointer.
    void read_sparse(const tinygltf::Accessor &acc, size_t elem_size, const std::string &what,
                     std::vector<std::pair<size_t, const unsigned char *>> *out) const {
        const auto &sp = acc.sparse;
        if (sp.count <= 0) return;
        if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
            fail(what + ": sparse accessor with a negative byteOffset");
        int ict = sp.indices.componentType;
        if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(what + ": sparse indices have component type " + std::to_string(ict));
        const unsigned char *ib, *vb;
        size_t is, vs;
        size_t n = size_t(sp.count);
        element_span(sp.indices.bufferView, size_t(sp.indices.byteOffset), n,
                     size_t(component_size(ict)), false, what + " (sparse indices)", &ib, &is);
        element_span(sp.values.bufferView, size_t(sp.values.byteOffset), n, elem_size, false,
                     what + " (sparse values)", &vb, &vs);
        for (size_t k = 0; k < n; ++k) {
            uint32_t i = component_to_index(ib + k * is, ict);
            if (i >= acc.count)
                fail(what + ": sparse index " + std::to_string(i) + " out of range (" +
                     std::to_string(acc.count) + " elements)");
            out->push_back({size_t(i), vb + k * vs});
        }
    }

    /// Reads an accessor of glTF `type` as floats (count × components), with strides,
    /// normalised integers and sparse substitution.
    std::vector<float> read_floats(int index, int type, const std::string &what) const {
        const tinygltf::Accessor &acc = accessor(index, what);
        if (acc.type != type)
            fail(what + ": accessor " + std::to_string(index) + " is " + type_name(acc.type) +
                 ", expected " + type_name(type));
        int csize = component_size(acc.componentType);
        if (csize < 0)
            fail(what + ": accessor " + std::to_string(index) + " has unsupported component type " +
                 std::to_string(acc.componentType));
        size_t nc = size_t(component_count(type));
        size_t elem = nc * size_t(csize);
        std::vector<float> out;
        auto decode = [&](const unsigned char *src, size_t i) {
            for (size_t c = 0; c < nc; ++c)
                out[i * nc + c] =
                    component_to_float(src + c * size_t(csize), acc.componentType, acc.normalized);
        };
        if (acc.bufferView >= 0) {
            const unsigned char *base;
            size_t stride;
            element_span(acc.bufferView, acc.byteOffset, acc.count, elem, true, what, &base,
                         &stride);
            out.resize(acc.count * nc);
            for (size_t i = 0; i < acc.count; ++i) decode(base + i * stride, i);
        } else {
            if (acc.count > kMaxUnbackedCount)
                fail(what + ": accessor " + std::to_string(index) +
                     " without bufferView has too many elements (" + std::to_string(acc.count) +
                     ")");
            out.assign(acc.count * nc, 0.f);
        }
        if (acc.sparse.isSparse) {
            std::vector<std::pair<size_t, const unsigned char *>> subs;
            read_sparse(acc, elem, what, &subs);
            for (const auto &s : subs) decode(s.second, s.first);
        }
        return out;
    }

    /// Reads a SCALAR u8/u16/u32 index accessor.
    std::vector<uint32_t> read_indices(int index, const std::string &what) const {
        const tinygltf::Accessor &acc = accessor(index, what);
        int ct = acc.componentType;
        if (acc.type != TINYGLTF_TYPE_SCALAR || (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                                 ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                                                 ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
            fail(what + ": accessor " + std::to_string(index) +
                 " must be SCALAR unsigned byte/short/int");
        size_t csize = size_t(component_size(ct));
        std::vector<uint32_t> out;
        if (acc.bufferView >= 0) {
            const unsigned char *base;
            size_t stride;
            element_span(acc.bufferView, acc.byteOffset, acc.count, csize, true, what, &base,
                         &stride);
            out.resize(acc.count);
            for (size_t i = 0; i < acc.count; ++i)
                out[i] = component_to_index(base + i * stride, ct);
        } else {
            if (acc.count > kMaxUnbackedCount)
                fail(what + ": accessor " + std::to_string(index) +
                     " without bufferView has too many elements (" + std::to_string(acc.count) +
                     ")");
            out.assign(acc.count, 0u);
        }
        if (acc.sparse.isSparse) {
            std::vector<std::pair<size_t, const unsigned char *>> subs;
            read_sparse(acc, csize, what, &subs);
            for (const auto &s : subs) out[s.first] = component_to_index(s.second, ct);
        }
        return out;
    }

    /// Reads attribute `name` of a primitive as `nc`-vectors, checking its count against
    /// the vertex count (0: this is POSITION) and that every value is finite.
    template <typename V>
    bool read_attribute(const tinygltf::Primitive &prim, const std::string &name, int type,
                        const std::string &label, size_t vertex_count, std::vector<V> *out) const {
        auto it = prim.attributes.find(name);
        if (it == prim.attributes.end()) return false;
        std::string what = label + ": attribute " + name;
        std::vector<float> raw = read_floats(it->second, type, what);
        const size_t nc = sizeof(V) / sizeof(float);
        size_t count = raw.size() / nc;
        if (vertex_count > 0 && count != vertex_count)
            fail(what + " has " + std::to_string(count) + " elements but POSITION has " +
                 std::to_string(vertex_count));
        out->resize(count);
        for (size_t i = 0; i < count; ++i) {
            V v;
            for (size_t c = 0; c < nc; ++c) {
                float f = raw[i * nc + c];
                if (!std::isfinite(f))
                    fail(what + ": non-finite value (" +
                         std::string(std::isnan(f) ? "NaN" : "Inf") + ") at vertex " +
                         std::to_string(i));
                v[int(c)] = f;
            }
            (*out)[i] = v;
        }
        return true;
    }

    // ---- primitives ----
    /// Converts one primitive; false (after a warning) when it is skipped.
    bool convert_primitive(int mesh_index, int prim_index, Mesh *out) {
        const tinygltf::Mesh &gmesh = m_model.meshes[size_t(mesh_index)];
        const tinygltf::Primitive &prim = gmesh.primitives[size_t(prim_index)];
        std::string mesh_name =
            gmesh.name.empty() ? "mesh" + std::to_string(mesh_index) : gmesh.name;
        std::string label = "mesh '" + mesh_name + "' primitive " + std::to_string(prim_index);
        int mode = prim.mode < 0 ? kModeTriangles : prim.mode;
        if (mode != kModeTriangles && mode != kModeStrip && mode != kModeFan) {
            warning(m_path + ": " + label + ": mode " + std::to_string(mode) +
                    " (points or lines) is not supported; skipped");
            return false;
        }
        Mesh &m = *out;
        m.name = mesh_name + "/" + std::to_string(prim_index);
        m.gltf_mesh = mesh_index;
        m.gltf_primitive = prim_index;
        if (prim.material >= 0 && size_t(prim.material) >= m_model.materials.size())
            fail(label + ": material " + std::to_string(prim.material) + " out of range (" +
                 std::to_string(m_model.materials.size()) + " materials)");
        m.material = prim.material;

        // Attributes.
        if (!read_attribute(prim, "POSITION", TINYGLTF_TYPE_VEC3, label, 0, &m.positions)) {
            warning(m_path + ": " + label + " has no POSITION; skipped");
            return false;
        }
        size_t nv = m.positions.size();
        if (nv == 0) {
            warning(m_path + ": " + label + " has no vertices; skipped");
            return false;
        }
        m.had_normals = read_attribute(prim, "NORMAL", TINYGLTF_TYPE_VEC3, label, nv, &m.normals);
        read_attribute(prim, "TEXCOORD_0", TINYGLTF_TYPE_VEC2, label, nv, &m.uv0);
        read_attribute(prim, "TEXCOORD_1", TINYGLTF_TYPE_VEC2, label, nv, &m.uv1);
        std::vector<Vec4f> file_tangents;
        bool has_tangents =
            read_attribute(prim, "TANGENT", TINYGLTF_TYPE_VEC4, label, nv, &file_tangents);
        std::vector<Vec3f> ms_direction;
        bool has_ms_direction = read_attribute(prim, "_MICROSCULPT_DIRECTION", TINYGLTF_TYPE_VEC3,
                                               label, nv, &ms_direction);
        std::vector<glm::vec1> ms_strength;
        bool has_ms_strength = read_attribute(prim, "_MICROSCULPT_STRENGTH", TINYGLTF_TYPE_SCALAR,
                                              label, nv, &ms_strength);

        // Indices: read or generated, then strips and fans become triangle lists.
        std::vector<uint32_t> idx;
        if (prim.indices >= 0) {
            idx = read_indices(prim.indices, label + ": indices");
            for (uint32_t i : idx)
                if (i >= nv)
                    fail(label + ": index " + std::to_string(i) + " out of range (" +
                         std::to_string(nv) + " vertices)");
        } else {
            idx.resize(nv);
            for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
        }
        // What real exports carry is skipped and counted: one warning per primitive
        // (DESIGN §4).
        size_t trailing = 0, degenerate = 0;
        if (mode == kModeTriangles) {
            trailing = idx.size() % 3;
            idx.resize(idx.size() - trailing);
            m.indices = std::move(idx);
        } else {
            // glTF §3.7.2.1: strip triangle i = (i, i+1+i%2, i+2−i%2); fan = (i+1, i+2,
            // 0). Triangles with repeated indices are the usual strip stitching: dropped.
            for (size_t i = 0; i + 2 < idx.size(); ++i) {
                uint32_t a, b, c;
                if (mode == kModeStrip) {
                    a = idx[i];
                    b = idx[i + 1 + i % 2];
                    c = idx[i + 2 - i % 2];
                } else {
                    a = idx[i + 1];
                    b = idx[i + 2];
                    c = idx[0];
                }
                if (a == b || b == c || a == c) continue;
                m.indices.insert(m.indices.end(), {a, b, c});
            }
        }
        // Zero-area triangles (repeated indices or an exactly zero cross product).
        size_t kept = 0;
        for (size_t t = 0; t < m.indices.size() / 3; ++t) {
            uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
            Vec3f n = glm::cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
            if (a == b || b == c || a == c || (n.x == 0 && n.y == 0 && n.z == 0)) {
                ++degenerate;
                continue;
            }
            std::copy_n(&m.indices[3 * t], 3, &m.indices[3 * kept++]);
        }
        m.indices.resize(3 * kept);
        if (trailing || degenerate) {
            std::string what;
            if (degenerate)
                what = std::to_string(degenerate) + " degenerate (zero-area) triangle" +
                       (degenerate == 1 ? "" : "s");
            if (trailing)
                what += (what.empty() ? "" : " and ") + std::to_string(trailing) +
                        " trailing index" + (trailing == 1 ? "" : "es") +
                        " (the index count is not a multiple of 3)";
            warning(m_path + ": " + label + ": skipped " + what);
        }
        if (m.indices.empty()) {
            warning(m_path + ": " + label + " has no triangles; skipped");
            return false;
        }

        // Normals: normalised; computed when absent; zero ones take the face normal.
        if (!m.had_normals) {
            warning(m_path + ": " + label + " has no normals; computed from geometry");
            m.normals = compute_vertex_normals(m.positions, m.indices);
        } else {
            std::vector<Vec3f> computed;
            for (size_t i = 0; i < nv; ++i) {
                Vec3f &n = m.normals[i];
                Float len2 = glm::dot(n, n);
                if (len2 > 1e-24f && std::isfinite(len2)) {
                    n *= 1.f / std::sqrt(len2);
                    continue;
                }
                if (computed.empty()) computed = compute_vertex_normals(m.positions, m.indices);
                n = computed[i];
            }
        }

        // Tangents: the file's (unit, Gram–Schmidt against N, w = ±1), else from UVs.
        if (has_tangents) {
            m.tangents.resize(nv);
            for (size_t i = 0; i < nv; ++i) {
                Vec3f t;
                Float w = file_tangents[i].w < 0 ? -1.f : 1.f;
                if (!project_to_tangent_plane(Vec3f(file_tangents[i]), m.normals[i], &t)) {
                    t = arbitrary_tangent(m.normals[i]);
                    w = 1.f;
                }
                m.tangents[i] = Vec4f(t, w);
            }
            m.had_tangents = true;
        } else {
            m.had_tangents = false;
            if (!m.uv0.empty())
                m.tangents = generate_tangents(m.positions, m.normals, m.uv0, m.indices);
        }

        init_field(&m, has_ms_direction ? &ms_direction : nullptr,
                   has_ms_strength ? &ms_strength : nullptr);
        return true;
    }

    /// The direction field per vertex, DESIGN §4 order.
    void init_field(Mesh *mp, const std::vector<Vec3f> *ms_direction,
                    const std::vector<glm::vec1> *ms_strength) {
        Mesh &m = *mp;
        size_t nv = m.vertex_count();
        m.direction.assign(nv, Vec3f(0.f));
        m.strength.assign(nv, 1.f);
        const Material *mat = m.material >= 0 ? &m_scene.materials[size_t(m.material)] : nullptr;
        if (ms_direction) {
            // (1) microsculpt's own attribute: groove directions as written.
            m.field_source = FieldSource::MicrosculptAttribute;
            for (size_t i = 0; i < nv; ++i)
                if (!project_to_tangent_plane((*ms_direction)[i], m.normals[i], &m.direction[i]))
                    m.direction[i] = arbitrary_tangent(m.normals[i]);
        } else if (mat && mat->has_anisotropy && !m.tangents.empty()) {
            // (2) KHR_materials_anisotropy: the stretch direction in (T, B), converted to
            // grooves.
            m.field_source = FieldSource::KhrAnisotropy;
            const TextureRef &ref = mat->anisotropy_texture;
            const std::vector<Vec2f> &uvs = ref.texcoord == 1 ? m.uv1 : m.uv0;
            const Texture *tex =
                ref.valid() && (ref.texcoord == 0 || ref.texcoord == 1) && !uvs.empty()
                    ? &m_scene.textures[size_t(ref.index)]
                    : nullptr;
            const KhrRotation rot(mat->anisotropy_rotation);
            for (size_t i = 0; i < nv; ++i) {
                Vec2f d(1.f, 0.f);
                if (tex) {
                    Vec4f s = tex->sample(ref.transform(uvs[i]));
                    d = decode_khr_direction(Vec2f(s.x, s.y));
                    m.strength[i] = s.z;
                }
                TangentFrame f;
                make_tangent_frame(m.normals[i], Vec3f(m.tangents[i]), m.tangents[i].w, &f);
                if (!khr_direction_to_groove(d, rot, f, &m.direction[i]))
                    m.direction[i] = arbitrary_tangent(m.normals[i]);
            }
            // The texture is the field (DESIGN §3): it starts as a texture field of the
            // texture's own size and values.
            auto udim = m_udim_tiles.find(m.material);
            if (tex && udim != m_udim_tiles.end() && ref.texcoord == 0 &&
                ref.offset == Vec2f(0.f) && ref.scale == Vec2f(1.f) && ref.rotation == 0 &&
                udim_texture_field(m, udim->second, ref, &m.texture_field)) {
                // The vertex field read from the tile of each vertex's uv.
                for (size_t i = 0; i < nv; ++i) {
                    Vec2f d;
                    m.texture_field.sample(m.uv0[i], Vec2f(0.f), &d, &m.strength[i]);
                    TangentFrame f;
                    make_tangent_frame(m.normals[i], Vec3f(m.tangents[i]), m.tangents[i].w, &f);
                    if (!khr_direction_to_groove(d, rot, f, &m.direction[i]))
                        m.direction[i] = arbitrary_tangent(m.normals[i]);
                }
            } else if (tex && tex->image && !tex->image->empty()) {
                m.texture_field = texture_field_from_khr(*tex, ref);
            }
        } else if (!m.uv0.empty()) {
            // (3) ∂p/∂u from TEXCOORD_0.
            m.field_source = FieldSource::UvTangent;
            m.direction = uv_tangent_directions(m.positions, m.normals, m.uv0, m.indices);
        } else {
            // (4) a stable arbitrary tangent.
            m.field_source = FieldSource::Arbitrary;
            for (size_t i = 0; i < nv; ++i) m.direction[i] = arbitrary_tangent(m.normals[i]);
        }
        if (ms_strength)
            for (size_t i = 0; i < nv; ++i) m.strength[i] = (*ms_strength)[i].x;
        m.loaded_direction = m.direction;
        m.loaded_strength = m.strength;
        m.field_edited = false;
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
    std::map<std::pair<int, bool>, int> m_textures;
    /// Per material index: the UDIM tiles of its anisotropy texture (extras), if any.
    std::map<int, std::vector<std::pair<int, int>>> m_udim_tiles;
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

/// Deepest JSON nesting accepted ({ and [ levels): real files stay below 20; the cap keeps
/// the recursive JSON parsers and value destructors off a stack overflow.
constexpr int kMaxJsonDepth = 128;

uint32_t le32(const unsigned char *p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

/// Fails when the JSON text nests deeper than kMaxJsonDepth (brackets inside strings do
/// not count).
void check_json_depth(const std::string &path, const unsigned char *p, size_t n) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (size_t i = 0; i < n; ++i) {
        unsigned char c = p[i];
        if (in_string) {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '{' || c == '[') {
            if (++depth > kMaxJsonDepth)
                throw Error(path + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                            " levels (at byte " + std::to_string(i) + ")");
        } else if (c == '}' || c == ']') {
            --depth;
        }
    }
}

/// The GLB container (glTF §4.4): version 2, total length and chunk lengths inside the
/// file, a JSON chunk first; then the JSON's depth. Fails naming `path`.
void check_image_buffer_views(const std::string &path, const unsigned char *text, size_t n);

void check_glb_container(const std::string &path, const std::vector<unsigned char> &b) {
    if (b.size() < 20) throw Error(path + ": GLB file too short for its header");
    uint32_t version = le32(&b[4]), length = le32(&b[8]);
    if (version == 1)
        throw Error(path + ": GLB version 1 (glTF 1.0) is not supported; only glTF 2.0");
    if (version != 2) throw Error(path + ": unsupported GLB version " + std::to_string(version));
    if (length > b.size())
        throw Error(path + ": GLB header declares " + std::to_string(length) +
                    " bytes but the file has " + std::to_string(b.size()));
    if (length < 20)
        throw Error(path + ": GLB header length " + std::to_string(length) + " is too small");
    uint64_t json_length = le32(&b[12]);
    if (le32(&b[16]) != 0x4E4F534Au) throw Error(path + ": GLB first chunk is not JSON");
    if (20 + json_length > length)
        throw Error(path + ": GLB JSON chunk length " + std::to_string(json_length) +
                    " runs past the end of the file (" + std::to_string(length) + " bytes)");
    uint64_t at = 20 + json_length;
    while (at < length) {
        if (at + 8 > length)
            throw Error(path + ": GLB chunk header at byte " + std::to_string(at) +
                        " runs past the end of the file");
        uint64_t chunk_length = le32(&b[at]);
        if (at + 8 + chunk_length > length)
            throw Error(path + ": GLB chunk at byte " + std::to_string(at) + " (length " +
                        std::to_string(chunk_length) + ") runs past the end of the file (" +
                        std::to_string(length) + " bytes)");
        at += 8 + chunk_length;
    }
    check_json_depth(path, &b[20], size_t(json_length));
    check_image_buffer_views(path, &b[20], size_t(json_length));
}

/// Images stored in bufferViews: the view must lie inside its buffer's declared length.
/// tinygltf hands such an image's bytes to the decoder without that check (a heap
/// overflow found by fuzz_export), so it is made on the JSON before tinygltf parses it.
void check_image_buffer_views(const std::string &path, const unsigned char *text, size_t n) {
    static const char kImages[] = "\"images\"";
    if (std::search(text, text + n, kImages, kImages + 8) == text + n) return;
    nlohmann::json doc = nlohmann::json::parse(text, text + n, nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("images") ||
        !doc["images"].is_array())
        return;  // tinygltf reports malformed documents
    auto count = [&](const char *key) {
        return doc.contains(key) && doc[key].is_array() ? doc[key].size() : size_t(0);
    };
    auto number = [](const nlohmann::json &o, const char *key, double fallback) {
        return o.is_object() && o.contains(key) && o[key].is_number() ? o[key].get<double>()
                                                                      : fallback;
    };
    const nlohmann::json &images = doc["images"];
    for (size_t i = 0; i < images.size(); ++i) {
        double v = number(images[i], "bufferView", -1);
        if (v < 0) continue;
        std::string what =
            path + ": image " + std::to_string(i) + ": bufferView " + format_number(v);
        if (!(v < double(count("bufferViews")) && v == std::floor(v)))
            throw Error(what + " out of range");
        const nlohmann::json &view = doc["bufferViews"][size_t(v)];
        double b = number(view, "buffer", -1);
        if (!(b >= 0 && b < double(count("buffers")) && b == std::floor(b)))
            throw Error(what + ": buffer " + format_number(b) + " out of range");
        double offset = number(view, "byteOffset", 0), length = number(view, "byteLength", -1);
        double size = number(doc["buffers"][size_t(b)], "byteLength", -1);
        if (!(offset >= 0 && length >= 0 && offset + length <= size))
            throw Error(what + " (offset " + format_number(offset) + ", length " +
                        format_number(length) + ") lies past the end of buffer " +
                        format_number(b) + " (" + format_number(size) + " bytes)");
    }
}

/// glTF 1.x documents (asset.version "1.0") are refused: their schema differs.
void check_asset_version(const std::string &path, const tinygltf::Asset &asset) {
    const std::string &v = asset.version;
    size_t dot = v.find('.');
    std::string major = v.substr(0, dot);
    if (major == "2") return;
    throw Error(path + ": glTF asset.version '" + v + "' is not supported; only glTF 2.0" +
                (major == "1" ? " (convert glTF 1.0 files with a glTF 1.0 → 2.0 converter)" : ""));
}

// File access for tinygltf (external buffers and images): regular files only, at most
// kMaxGltfFileBytes, paths taken as written (no shell-style expansion).
bool fs_file_exists(const std::string &path, void *) {
    std::error_code ec;
    return std::filesystem::exists(path, ec);  // the reader says why a path is unusable
}
std::string fs_expand_path(const std::string &path, void *) { return path; }
bool fs_read_whole_file(std::vector<unsigned char> *out, std::string *err, const std::string &path,
                        void *) {
    try {
        *out = read_file_bytes(path);
        return true;
    } catch (const std::exception &e) {
        if (err) *err += std::string(e.what()) + "\n";
        return false;
    }
}
bool fs_write_whole_file(std::string *err, const std::string &path,
                         const std::vector<unsigned char> &, void *) {
    if (err) *err += path + ": the glTF loader does not write files\n";
    return false;
}

/// Width and height declared by a PNG or JPEG header; false for other formats or a
/// header too short to tell.
bool declared_image_size(const unsigned char *p, size_t n, uint64_t *w, uint64_t *h) {
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    auto be32 = [](const unsigned char *q) {
        return uint32_t(q[0]) << 24 | uint32_t(q[1]) << 16 | uint32_t(q[2]) << 8 | q[3];
    };
    if (n >= 24 && std::memcmp(p, png, 8) == 0 && std::memcmp(p + 12, "IHDR", 4) == 0) {
        *w = be32(p + 16);
        *h = be32(p + 20);
        return true;
    }
    if (n >= 4 && p[0] == 0xFF && p[1] == 0xD8) {
        // Walk the JPEG markers to the first start-of-frame (SOF0..SOF15 but DHT, JPG,
        // DAC), which holds height then width.
        size_t i = 2;
        while (i + 9 <= n) {
            if (p[i] != 0xFF) return false;
            unsigned char m = p[i + 1];
            if (m == 0xFF) {
                ++i;
                continue;
            }
            size_t len = size_t(p[i + 2]) << 8 | p[i + 3];
            if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
                *h = size_t(p[i + 5]) << 8 | p[i + 6];
                *w = size_t(p[i + 7]) << 8 | p[i + 8];
                return true;
            }
            if (len < 2) return false;
            i += 2 + len;
        }
    }
    return false;
}

/// tinygltf's image decoder behind a check of the declared size against the memory
/// budget: the 8/16-bit decode plus the float RGBA texture made from it (24 bytes a
/// texel at most).
bool load_image_checked(tinygltf::Image *image, const int index, std::string *err,
                        std::string *warn, int req_width, int req_height,
                        const unsigned char *bytes, int size, void *user) {
    uint64_t w = 0, h = 0;
    if (size > 0 && declared_image_size(bytes, size_t(size), &w, &h)) {
        try {
            check_memory_budget(w * h, 24,
                                "image[" + std::to_string(index) + "] of " + std::to_string(w) +
                                    "x" + std::to_string(h) + " texels");
        } catch (const Error &e) {
            if (err) *err += std::string(e.what()) + "\n";
            return false;
        }
    }
    try {
        // stb_image decodes a cut JPEG as grey without a word: check the structure first.
        check_image_bytes(bytes, size_t(std::max(size, 0)), "image[" + std::to_string(index) + "]");
    } catch (const Error &e) {
        if (err) *err += std::string(e.what()) + "\n";
        return false;
    }
    return tinygltf::LoadImageData(image, index, err, warn, req_width, req_height, bytes, size,
                                   user);
}

/// " (image URI 'x.png')" when tinygltf's error is about image[N] and the document
/// gives that image a file URI (tinygltf's messages name only the index), else "".
std::string image_uri_note(const std::string &err, const std::vector<unsigned char> &bytes,
                           bool binary) {
    size_t at = err.find("image[");
    if (at == std::string::npos) return "";
    int index = std::atoi(err.c_str() + at + 6);
    try {
        const char *text = reinterpret_cast<const char *>(bytes.data());
        size_t n = bytes.size();
        if (binary) {
            text += 20;
            n = le32(&bytes[12]);
        }
        nlohmann::json doc = nlohmann::json::parse(text, text + n);
        const nlohmann::json &uri = doc.at("images").at(size_t(index)).at("uri");
        std::string u = uri.get<std::string>();
        if (u.compare(0, 5, "data:") == 0) return "";
        return " (image URI '" + one_line(u) + "')";
    } catch (const std::exception &) {
        return "";
    }
}

}  // namespace

Scene load_gltf(const std::string &path) {
    std::vector<unsigned char> bytes = read_file_bytes(path);
    auto src = std::make_shared<GltfSource>();
    src->base_dir = directory_of(path);
    src->binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (!src->binary && ends_with_ci(path, ".glb"))
        throw Error(path + ": not a GLB file (no 'glTF' magic)");
    if (bytes.size() > std::numeric_limits<unsigned int>::max())
        throw Error(path + ": file too large for glTF (4 GiB or more)");

    if (src->binary)
        check_glb_container(path, bytes);
    else {
        check_json_depth(path, bytes.data(), bytes.size());
        check_image_buffer_views(path, bytes.data(), bytes.size());
    }

    std::string err, warn;
    bool ok = false;
    try {
        tinygltf::TinyGLTF ctx;
        tinygltf::FsCallbacks fs{&fs_file_exists, &fs_expand_path, &fs_read_whole_file,
                                 &fs_write_whole_file, nullptr};
        ctx.SetFsCallbacks(fs);
        // The default decoder reads its user data as tinygltf's private
        // LoadImageDataOption { bool preserve_channels; } (not in the public header).
        static const struct { bool preserve_channels; } keep_channels{true};
        ctx.SetImageLoader(&load_image_checked,
                           const_cast<void *>(static_cast<const void *>(&keep_channels)));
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

}  // namespace microsculpt
