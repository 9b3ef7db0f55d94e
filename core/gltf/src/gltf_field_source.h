// core/gltf/src/gltf_field_source.h — PRIVATE to core's glTF code: where a loaded mesh's
// direction field comes from, in DESIGN §4's order of precedence (Mesh::field_source):
//  1. _MICROSCULPT_DIRECTION (+ _MICROSCULPT_STRENGTH): the groove directions microsculpt
//     wrote, projected onto each vertex's tangent plane;
//  2. KHR_materials_anisotropy with a TANGENT frame: the stretch direction (the anisotropy
//     texture's RG at the vertex uv, else the extension's default (1, 0)) rotated by
//     anisotropyRotation and turned into the groove (field/tangent_frame.h); the texture
//     itself becomes the mesh's texture field, value for value — all of its UDIM tiles when
//     its textureInfo's extras list them (field/texture_field.h kUdimExtrasKey);
//  3. ∂p/∂u from TEXCOORD_0;
//  4. a stable arbitrary tangent.
// _MICROSCULPT_STRENGTH, when present, gives the strength multiplier in every case (else
// the KHR texture's B, else 1). The field as loaded is kept for the erase tool.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace microsculpt {

/// The UDIM tiles of a KHR anisotropy texture: (UDIM number, Scene::textures index),
/// ascending.
using UdimTiles = std::vector<std::pair<int, int>>;

/// Initialises mesh.direction, strength, field_source, texture_field and the loaded copies
/// (field_edited false). `mesh` has its normals, tangents (possibly none), uvs and
/// material; `scene` supplies materials and textures. `ms_direction` / `ms_strength` are
/// the _MICROSCULPT_* attributes (null when absent), `udim` the tiles of the mesh's
/// material (null when none). Warnings name `path`.
void init_field(const std::string &path, const Scene &scene, const UdimTiles *udim,
                const std::vector<Vec3f> *ms_direction, const std::vector<glm::vec1> *ms_strength,
                Mesh *mesh);

}  // namespace microsculpt
