// gltf/gltf_import.h — reading glTF 2.0 scenes (tinygltf), from a file or from memory.
//
// load_gltf reads .gltf (+ .bin, images) or .glb: meshes (POSITION, NORMAL, TEXCOORD_0/1,
// TANGENT, indexed or not, triangles only), node hierarchy transforms, metallic-roughness
// materials and textures, KHR_materials_anisotropy, KHR_materials_emissive_strength,
// KHR_texture_transform, KHR_lights_punctual, cameras (perspective). Missing normals are
// computed (area-weighted) with a warning; missing tangents are generated from UVs.
// The per-vertex field is initialised as DESIGN §4 says (see Mesh::field_source). A KHR
// anisotropy texture becomes the mesh's texture field; when its textureInfo's extras list
// UDIM tiles (field/texture_field.h kUdimExtrasKey, written by gltf/gltf_export.h), all
// tiles are restored as one UDIM texture field.
// Extensions that are not rendered produce ONE warning naming them all.
// Errors throw microsculpt::Error with the file name and the problem, e.g.
//   "scene.gltf: mesh 'Body' primitive 0: index 812 out of range (412 vertices)".
// Rejected: malformed JSON/GLB, missing buffers or images, NaN/Inf in vertex data,
// indices out of range, zero-area triangles (repeated indices or exactly collinear
// vertices), non-triangle primitives are skipped with a warning.
// What is checked on the raw bytes before tinygltf parses them (sizes, GLB container,
// JSON depth, image sizes) is listed in docs/conventions.md ("Checked before tinygltf
// sees a file").
#pragma once

#include <cstddef>
#include <string>

#include "scene/scene.h"

namespace microsculpt {

/// Loads a .gltf (+ .bin, images) or .glb file; Scene::path is `path`.
Scene load_gltf(const std::string &path);
/// Loads a document held in memory — GLB bytes (by their "glTF" magic) or glTF JSON text —
/// exactly as load_gltf loads the same bytes from a file, except that it reads no file: a
/// buffer or image with an external URI is an error (embed them: a .glb, or data URIs).
/// `name` stands for the file in messages and is Scene::path.
Scene load_gltf_from_memory(const unsigned char *data, size_t size, const std::string &name);

}  // namespace microsculpt
