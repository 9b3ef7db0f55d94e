// core/gltf/src/gltf_source.h — PRIVATE to core's glTF code (gltf_io.cpp, gltf_export.cpp): the
// parsed document behind a loaded Scene, with the maps between glTF and Scene indices.
// Nothing outside core includes this header (it pulls in tinygltf).
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "util/error.h"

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

/// The largest file the glTF code reads (a .gltf, .glb, .bin or image): 2 GiB.
constexpr uint64_t kMaxGltfFileBytes = uint64_t(1) << 31;

/// Why `path` cannot be read as a file ("" when it can): missing, not a regular file
/// (a directory, a device, a FIFO), or larger than kMaxGltfFileBytes.
inline std::string unreadable_file_reason(const std::string &path) {
    std::error_code ec;
    std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st)) return "no such file";
    if (std::filesystem::is_directory(st)) return "is a directory, not a file";
    if (!std::filesystem::is_regular_file(st)) return "is not a regular file";
    uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) return "cannot read its size";
    if (size > kMaxGltfFileBytes)
        return "file of " + std::to_string(size) + " bytes is larger than the 2 GiB limit";
    return "";
}

/// The whole file as bytes; throws Error naming the path when it cannot be read.
inline std::vector<unsigned char> read_file_bytes(const std::string &path) {
    std::string why = unreadable_file_reason(path);
    if (!why.empty()) throw Error(path + ": " + why);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open file");
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    if (in.bad()) throw Error(path + ": read error");
    return bytes;
}

}  // namespace microsculpt
