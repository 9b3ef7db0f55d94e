// scene/mesh.h — triangle meshes with their anisotropy direction field.
//
// A Mesh is one glTF primitive in its own LOCAL space (like glTF's NORMAL): positions,
// normals, uvs, tangents and the field. Instances place meshes in the world.
// The field (DESIGN §3–4): `direction[i]` is the GROOVE direction u at vertex i (unit,
// orthogonal to normals[i], a line field: u ≡ −u); `strength[i]` multiplies the
// material's anisotropy strength. `tangents[i]` is xyz = T, w = ±1 handedness with
// B = cross(N, T) · w (glTF / MikkTSpace convention); empty when the file had none and
// none was generated (no UVs).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "field/texture_field.h"
#include "util/math.h"
#include "util/ray.h"

namespace microsculpt {

/// Where a mesh's field came from (DESIGN §4, in order of preference).
enum class FieldSource {
    MicrosculptAttribute,  ///< _MICROSCULPT_DIRECTION written by microsculpt
    KhrAnisotropy,         ///< TANGENT frame + KHR rotation + anisotropy texture
    UvTangent,             ///< ∂p/∂u from TEXCOORD_0
    Arbitrary,             ///< a stable arbitrary tangent
};
const char *to_string(FieldSource s);

struct Mesh {
    std::string name;    ///< "<gltf mesh name>/<primitive index>"
    int gltf_mesh = -1;  ///< index in the source glTF, −1 for generated meshes
    int gltf_primitive = -1;
    int material = -1;  ///< index in Scene::materials, −1 → default material

    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;
    std::vector<Vec2f> uv0;         ///< TEXCOORD_0, empty when absent
    std::vector<Vec2f> uv1;         ///< TEXCOORD_1, empty when absent
    std::vector<Vec4f> tangents;    ///< see above
    std::vector<uint32_t> indices;  ///< 3 per triangle, always present (generated if the
                                    ///< primitive was not indexed)

    std::vector<Vec3f> direction;  ///< groove direction per vertex
    std::vector<Float> strength;   ///< anisotropy strength multiplier per vertex
    FieldSource field_source = FieldSource::Arbitrary;
    /// The field as loaded, for the erase tool.
    std::vector<Vec3f> loaded_direction;
    std::vector<Float> loaded_strength;
    /// True once a tool has changed the field: the renderer then uses the per-vertex
    /// field instead of the material's anisotropy texture (DESIGN §4).
    bool field_edited = false;
    /// The field in UV space (DESIGN §3): when non-empty it is the mesh's field — the
    /// renderer, the brush and the exporter use it, not `direction` / `strength`.
    TextureField texture_field;
    FieldKind field_kind() const {
        return texture_field.empty() ? FieldKind::Vertex : FieldKind::Texture;
    }

    bool had_normals = true;   ///< false: normals were computed at load
    bool had_tangents = true;  ///< false: tangents were generated at load (or none)

    size_t vertex_count() const { return positions.size(); }
    size_t triangle_count() const { return indices.size() / 3; }
    Bounds3f bounds() const;
};

struct Instance {
    int mesh = -1;
    Mat4f to_world{1.f};
    int node = -1;  ///< glTF node, −1 for generated instances
};

/// Area-weighted vertex normals (used when NORMAL is absent).
std::vector<Vec3f> compute_vertex_normals(const std::vector<Vec3f> &positions,
                                          const std::vector<uint32_t> &indices);

}  // namespace microsculpt
