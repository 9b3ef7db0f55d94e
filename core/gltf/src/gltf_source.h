// core/gltf/src/gltf_source.h — PRIVATE to core's glTF code (the loader fills it, the exporter
// copies it): the parsed document behind a loaded Scene, with the maps between glTF and
// Scene indices. Nothing outside core/gltf includes this header (it pulls in tinygltf).
#pragma once

#include <tiny_gltf.h>

#include <string>
#include <vector>

namespace microsculpt {

/// The parsed glTF document behind a Scene, kept whole so that export can write the input
/// back with the edits.
struct GltfSource {
    tinygltf::Model model;
    std::string base_dir;  ///< directory of the file (external buffers and images)
    bool binary = false;   ///< loaded from a .glb
    /// (glTF mesh, primitive) of each Scene::meshes entry.
    struct PrimitiveRef {
        int mesh = -1;
        int primitive = -1;
    };
    std::vector<PrimitiveRef> primitives;
    /// Scene mesh index of every [glTF mesh][primitive], −1 when the primitive was
    /// skipped.
    std::vector<std::vector<int>> scene_mesh;
    /// (glTF texture, sRGB-decoded) of each Scene::textures entry.
    struct TextureKey {
        int texture = -1;
        bool srgb = false;
    };
    std::vector<TextureKey> textures;
};

}  // namespace microsculpt
