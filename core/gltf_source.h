// core/gltf_source.h — PRIVATE to core's glTF code (gltf_io.cpp, gltf_export.cpp): the
// parsed document behind a loaded Scene, with the maps between glTF and Scene indices.
// Nothing outside core includes this header (it pulls in tinygltf).
#pragma once

#include <tiny_gltf.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"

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

/// The whole file as bytes; throws Error naming the path when it cannot be read.
inline std::vector<unsigned char> read_file_bytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open file");
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    if (in.bad()) throw Error(path + ": read error");
    return bytes;
}

}  // namespace microsculpt
