// core/scene/src/demo_scene.cpp — the built-in demo scene: it generates the procedural meshes
// (floor plane, sphere, disc, torus), lays them out in front of a glTF camera with one
// KHR_lights_punctual point light, writes them as demo.gltf (JSON through nlohmann::json)
// plus demo.bin (one tightly packed buffer, one bufferView per attribute or index list),
// and writes the procedural studio environment (soft-edged coloured softboxes in a dim
// room, DESIGN §2 lat-long mapping) as studio.exr. The three files are committed as one
// util/atomic_file.h AtomicFileSet: all of them or none.
#include "scene/demo_scene.h"

#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "scene/procedural.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

namespace {

using nlohmann::json;

constexpr double kPiD = 3.14159265358979323846;

// glTF enums.
constexpr int kComponentFloat = 5126;
constexpr int kComponentUint = 5125;
constexpr int kTargetArrayBuffer = 34962;
constexpr int kTargetElementArrayBuffer = 34963;
constexpr int kModeTriangles = 4;

/// Accumulates the binary buffer with its bufferViews and accessors. Every view starts
/// on a 4-byte boundary and holds one tightly packed array, so no byteStride is needed.
class BufferBuilder {
  public:
    /// A float accessor of `components` per element (VEC2/VEC3/VEC4); min/max when asked.
    template <typename V>
    int add_float_array(const std::vector<V> &data, const char *type, bool with_bounds) {
        constexpr int n = V::length();
        int view = add_view(data.data(), data.size() * sizeof(V), kTargetArrayBuffer);
        json acc = {{"bufferView", view},
                    {"componentType", kComponentFloat},
                    {"count", data.size()},
                    {"type", type}};
        if (with_bounds) {
            V lo = data.front(), hi = data.front();
            for (const V &v : data) {
                lo = glm::min(lo, v);
                hi = glm::max(hi, v);
            }
            json jmin = json::array(), jmax = json::array();
            for (int c = 0; c < n; ++c) {
                jmin.push_back(double(lo[c]));
                jmax.push_back(double(hi[c]));
            }
            acc["min"] = jmin;
            acc["max"] = jmax;
        }
        m_accessors.push_back(acc);
        return int(m_accessors.size()) - 1;
    }

    /// An unsigned-int index accessor (SCALAR).
    int add_indices(const std::vector<uint32_t> &indices) {
        int view =
            add_view(indices.data(), indices.size() * sizeof(uint32_t), kTargetElementArrayBuffer);
        m_accessors.push_back({{"bufferView", view},
                               {"componentType", kComponentUint},
                               {"count", indices.size()},
                               {"type", "SCALAR"}});
        return int(m_accessors.size()) - 1;
    }

    const std::vector<unsigned char> &bytes() const { return m_bytes; }
    const json &views() const { return m_views; }
    const json &accessors() const { return m_accessors; }

  private:
    int add_view(const void *data, size_t size, int target) {
        while (m_bytes.size() % 4 != 0) m_bytes.push_back(0);
        size_t offset = m_bytes.size();
        m_bytes.resize(offset + size);
        std::memcpy(m_bytes.data() + offset, data, size);
        m_views.push_back(
            {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}, {"target", target}});
        return int(m_views.size()) - 1;
    }

    std::vector<unsigned char> m_bytes;
    json m_views = json::array();
    json m_accessors = json::array();
};

/// The glTF mesh object of one procedural mesh (one triangle primitive).
json mesh_json(BufferBuilder &buffer, const Mesh &mesh, int material) {
    json attributes = {
        {"POSITION", buffer.add_float_array(mesh.positions, "VEC3", true)},
        {"NORMAL", buffer.add_float_array(mesh.normals, "VEC3", false)},
        {"TEXCOORD_0", buffer.add_float_array(mesh.uv0, "VEC2", false)},
        {"TANGENT", buffer.add_float_array(mesh.tangents, "VEC4", false)},
    };
    json primitive = {{"attributes", attributes},
                      {"indices", buffer.add_indices(mesh.indices)},
                      {"material", material},
                      {"mode", kModeTriangles}};
    return {{"name", mesh.name}, {"primitives", json::array({primitive})}};
}

/// A metallic-roughness material; anisotropy is written when strength > 0.
json material_json(const char *name, const Color3f &base, double metallic, double roughness,
                   double anisotropy_strength = 0, double anisotropy_rotation = 0) {
    json m = {{"name", name},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {base.x, base.y, base.z, 1.0}},
                {"metallicFactor", metallic},
                {"roughnessFactor", roughness}}},
              {"doubleSided", false}};
    if (anisotropy_strength > 0)
        m["extensions"]["KHR_materials_anisotropy"] = {{"anisotropyStrength", anisotropy_strength},
                                                       {"anisotropyRotation", anisotropy_rotation}};
    return m;
}

json vec_json(const Vec3f &v) { return {double(v.x), double(v.y), double(v.z)}; }

/// glTF quaternion [x, y, z, w] of the rotation that makes a node's −Z look along
/// `forward` with its +Y as close to `up` as possible.
json look_rotation_json(const Vec3f &forward, const Vec3f &up) {
    Vec3f f = glm::normalize(forward);
    Vec3f right = glm::normalize(glm::cross(f, up));
    Vec3f true_up = glm::cross(right, f);
    glm::quat q = glm::normalize(glm::quat_cast(Mat3f(right, true_up, -f)));
    return {double(q.x), double(q.y), double(q.z), double(q.w)};
}

// ---- studio environment ------------------------------------------------------------

Float smoothstep(Float e0, Float e1, Float x) {
    Float t = std::clamp((x - e0) / (e1 - e0), 0.f, 1.f);
    return t * t * (3.f - 2.f * t);
}

/// A soft-edged emitter defined in direction space around `centre`. A rectangle is
/// measured in the gnomonic projection onto the plane tangent at `centre` (so it is a
/// true planar softbox: |x| ≤ half_a along axis_a, |y| ≤ half_b along axis_b); a disc is
/// measured by the angle to `centre` (half_a = angular radius). `edge` is the half-width
/// of the smoothstep transition in the same units.
struct Softbox {
    enum Shape { Rectangle, Disc } shape;
    Vec3f centre, axis_a, axis_b;
    Float half_a, half_b, edge;
    Color3f radiance;

    Float weight(const Vec3f &d) const {
        Float c = glm::dot(d, centre);
        if (shape == Disc) {
            Float angle = safe_acos(c);
            return 1.f - smoothstep(half_a - edge, half_a + edge, angle);
        }
        if (c <= 1e-3f) return 0.f;
        Float x = std::abs(glm::dot(d, axis_a) / c), y = std::abs(glm::dot(d, axis_b) / c);
        return (1.f - smoothstep(half_a - edge, half_a + edge, x)) *
               (1.f - smoothstep(half_b - edge, half_b + edge, y));
    }
};

/// A softbox facing the scene from direction `toward` (axis_a horizontal, axis_b "up").
Softbox make_softbox(Softbox::Shape shape, const Vec3f &toward, Float half_a, Float half_b,
                     Float edge, const Color3f &radiance) {
    Softbox s;
    s.shape = shape;
    s.centre = glm::normalize(toward);
    Vec3f a = glm::cross(Vec3f(0, 1, 0), s.centre);
    s.axis_a = glm::length(a) > 1e-4f ? glm::normalize(a) : Vec3f(1, 0, 0);
    s.axis_b = glm::cross(s.centre, s.axis_a);
    s.half_a = half_a;
    s.half_b = half_b;
    s.edge = edge;
    s.radiance = radiance;
    return s;
}

/// The dim room: a lighter ceiling, grey walls, a darker warm floor, blended softly
/// across the horizon; no direction is black.
Color3f room_radiance(const Vec3f &d) {
    const Color3f ceiling(0.11f, 0.11f, 0.12f), wall(0.06f, 0.06f, 0.065f),
        floor(0.03f, 0.027f, 0.024f);
    Color3f upper = lerp(smoothstep(0.f, 1.f, d.y), wall, ceiling);
    return lerp(smoothstep(-0.12f, 0.06f, d.y), floor, upper);
}

}  // namespace

Image make_studio_environment(int width) {
    MICROSCULPT_CHECK(width >= 4 && width % 2 == 0);
    const int height = width / 2;
    // Directions point from the scene toward the emitter. The demo camera looks down −Z
    // from +Z, so "front" is +Z and "left" is −X.
    const Softbox boxes[] = {
        // Large warm key, front-left and above.
        make_softbox(Softbox::Rectangle, Vec3f(-0.55f, 0.55f, 0.65f), 0.45f, 0.32f, 0.08f,
                     40.f * Color3f(1.f, 0.86f, 0.68f)),
        // Cool rim strip, behind-right: narrow and tall.
        make_softbox(Softbox::Rectangle, Vec3f(0.75f, 0.25f, -0.6f), 0.08f, 0.6f, 0.03f,
                     30.f * Color3f(0.62f, 0.78f, 1.f)),
        // Magenta-ish round fill, front-right and low.
        make_softbox(Softbox::Disc, Vec3f(0.8f, 0.1f, 0.55f), 0.3f, 0.3f, 0.1f,
                     6.f * Color3f(0.85f, 0.35f, 0.75f)),
        // Neutral ceiling panel straight above.
        make_softbox(Softbox::Rectangle, Vec3f(0.f, 1.f, 0.f), 0.25f, 0.25f, 0.05f,
                     10.f * Color3f(1.f, 1.f, 1.f)),
    };
    Image img(width, height, 3);
    for (int y = 0; y < height; ++y) {
        // v = acos(d.y)/π, u = atan2(d.x, −d.z)/(2π) (DESIGN §2), at texel centres.
        double theta = kPiD * (y + 0.5) / height;
        Float st = Float(std::sin(theta)), ct = Float(std::cos(theta));
        for (int x = 0; x < width; ++x) {
            double phi = 2 * kPiD * (x + 0.5) / width;
            Vec3f d(st * Float(std::sin(phi)), ct, -st * Float(std::cos(phi)));
            Color3f c = room_radiance(d);
            for (const Softbox &box : boxes) {
                Float w = box.weight(d);
                if (w > 0) c = lerp(w, c, box.radiance);
            }
            img.set_rgb(x, y, c);
        }
    }
    return img;
}

DemoScenePaths write_demo_scene(const std::string &dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw Error(dir + ": cannot create directory");
    DemoScenePaths paths;
    paths.gltf = (fs::path(dir) / "demo.gltf").string();
    paths.environment = (fs::path(dir) / "studio.exr").string();
    const std::string bin_name = "demo.bin";
    const std::string bin_path = (fs::path(dir) / bin_name).string();

    // Meshes, materials and their placement, left to right in the camera's view.
    BufferBuilder buffer;
    json meshes = json::array();
    meshes.push_back(mesh_json(buffer, make_plane(8.f, 16), 0));
    meshes.push_back(mesh_json(buffer, make_uv_sphere(0.5f, 32, 64), 1));
    meshes.push_back(mesh_json(buffer, make_disc(0.55f, 8, 64), 2));
    meshes.push_back(mesh_json(buffer, make_torus(0.4f, 0.15f, 64, 32), 3));

    // KHR anisotropy gives the STRETCH direction, rotated from the TANGENT (= ∂p/∂u).
    // The disc's tangent runs in circles, so a quarter turn makes the stretch radial and
    // the grooves concentric (a spun disc); sphere and torus stretch along u.
    json materials = json::array({
        material_json("floor", Color3f(0.35f), 0.0, 0.6),
        material_json("brushed_silver", Color3f(0.95f, 0.93f, 0.88f), 1.0, 0.35, 0.8, 0.0),
        material_json("spun_copper", Color3f(0.95f, 0.64f, 0.54f), 1.0, 0.3, 0.9, kPiD / 2),
        material_json("brushed_gold", Color3f(1.0f, 0.78f, 0.34f), 1.0, 0.3, 0.7, 0.0),
    });

    const Vec3f eye(0.f, 1.9f, 7.2f), target(0.f, 0.45f, 0.f);
    const double half_turn = std::sqrt(0.5);
    json nodes = json::array({
        {{"name", "floor"}, {"mesh", 0}},
        {{"name", "sphere"}, {"mesh", 1}, {"translation", {-1.25, 0.5, 0.0}}},
        // The disc is made in the XZ plane facing +Y: +90° about X turns it to face +Z,
        // standing on its rim just above the floor.
        {{"name", "disc"},
         {"mesh", 2},
         {"translation", {0.0, 0.57, 0.0}},
         {"rotation", {half_turn, 0.0, 0.0, half_turn}}},
        {{"name", "torus"}, {"mesh", 3}, {"translation", {1.25, 0.15, 0.0}}},
        {{"name", "front"},
         {"camera", 0},
         {"translation", vec_json(eye)},
         {"rotation", look_rotation_json(target - eye, Vec3f(0, 1, 0))}},
        {{"name", "key_light"},
         {"translation", {-2.0, 3.0, 2.5}},
         {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
    });
    json cameras = json::array(
        {{{"name", "front"},
          {"type", "perspective"},
          {"perspective", {{"yfov", 35.0 * kPiD / 180.0}, {"znear", 0.05}, {"zfar", 100.0}}}}});
    json lights = json::array({{{"name", "key_light"},
                                {"type", "point"},
                                {"color", {1.0, 0.9, 0.78}},
                                {"intensity", 30.0}}});

    json doc;
    doc["asset"] = {{"version", "2.0"}, {"generator", "microsculpt"}};
    doc["extensionsUsed"] = {"KHR_materials_anisotropy", "KHR_lights_punctual"};
    doc["scene"] = 0;
    doc["scenes"] = json::array({{{"name", "demo"}, {"nodes", {0, 1, 2, 3, 4, 5}}}});
    doc["nodes"] = nodes;
    doc["meshes"] = meshes;
    doc["materials"] = materials;
    doc["cameras"] = cameras;
    doc["extensions"]["KHR_lights_punctual"]["lights"] = lights;
    doc["accessors"] = buffer.accessors();
    doc["bufferViews"] = buffer.views();
    doc["buffers"] = json::array({{{"uri", bin_name}, {"byteLength", buffer.bytes().size()}}});

    // The three files as one transaction (util/atomic_file.h): all of them or none.
    AtomicFileSet files;
    files.add_bytes(bin_path, buffer.bytes().data(), buffer.bytes().size());
    const std::string text = doc.dump(2) + "\n";
    files.add_bytes(paths.gltf, text.data(), text.size());
    Image env = make_studio_environment(512);
    write_exr(files.add(paths.environment), {ExrLayer{"", &env}}, ExrPixelType::Half);
    files.commit();
    return paths;
}

}  // namespace microsculpt
