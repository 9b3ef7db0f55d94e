// core/gltf/src/gltf_hardening.h — PRIVATE to core's glTF code: what is checked on a glTF
// input's raw bytes and JSON before tinygltf parses it, and the hooks tinygltf reads
// through, so that a hostile file is one clear Error and never a crash, a stack overflow or
// an unbounded allocation (docs/conventions.md "Checked before tinygltf sees a file").
//  - Files: regular files only, at most kMaxGltfFileBytes (2 GiB), paths taken as written
//    (no `~` or `$VAR` expansion); documents of 4 GiB or more are refused.
//  - GLB container (glTF §4.4): version 2 (1 is glTF 1.0, refused), the header length and
//    every chunk length inside the file, a JSON chunk first.
//  - JSON nesting at most kMaxJsonDepth levels (the recursive parsers and destructors stay
//    off a stack overflow), images stored in bufferViews inside their buffer's declared
//    length (tinygltf decodes them unchecked), asset.version major 2.
//  - The schema's integer properties (indices, offsets, counts, enums) are integers in
//    range (gltf_schema_types.cpp): tinygltf reads one it cannot parse as absent.
//  - Image decoding: a PNG or JPEG whose header declares more texels than the memory
//    budget (util/budget.h, 24 bytes a texel) is refused before decoding, and its chunk or
//    marker structure is checked first (util/image_io.h check_image_bytes).
// Every message names the file (or the document's name) and is one line (one_line()).
#pragma once

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace microsculpt {

/// The largest file the glTF code reads (a .gltf, .glb, .bin or image): 2 GiB.
constexpr uint64_t kMaxGltfFileBytes = uint64_t(1) << 31;
/// Deepest JSON nesting accepted ({ and [ levels): real files stay below 20.
constexpr int kMaxJsonDepth = 128;

/// Why `path` cannot be read as a file ("" when it can): missing, not a regular file
/// (a directory, a device, a FIFO), or larger than kMaxGltfFileBytes.
std::string unreadable_file_reason(const std::string &path);
/// The whole file as bytes; throws Error naming the path when it cannot be read.
std::vector<unsigned char> read_file_bytes(const std::string &path);

/// A message made one printable line: newlines of tinygltf's multi-line messages become
/// "; ", bytes outside printable ASCII become '?', and a message that quotes a whole data
/// URI is cut to a readable length.
std::string one_line(const std::string &s);
/// A number for a message ("1e+308", "0.5").
std::string format_number(double v);

/// The checks on a document's raw bytes (above): size, GLB container or JSON depth, image
/// bufferViews. `binary`: the bytes are a GLB. Throws Error naming `path`.
void check_gltf_bytes(const std::string &path, const std::vector<unsigned char> &bytes,
                      bool binary);
/// The JSON types and ranges of the schema's integer properties (gltf_schema_types.cpp):
/// a string, fraction or out-of-range number there is an Error naming `path` and the
/// property's JSON path.
void check_schema_types(const std::string &path, const nlohmann::json &doc);
/// glTF 1.x documents (asset.version "1.0") are refused: their schema differs.
void check_asset_version(const std::string &path, const tinygltf::Asset &asset);

/// Installs the file and image hooks on `ctx`: external buffers and images through
/// read_file_bytes, or — `external_files` false, for a document read from memory — no
/// file at all (an external URI is an error naming `name`); images decoded by tinygltf
/// behind the budget and structure checks, keeping their channel count. `opened` (may be
/// null) receives the path of every external file read, in order.
void install_tinygltf_hooks(tinygltf::TinyGLTF *ctx, bool external_files,
                            std::vector<std::string> *opened = nullptr);

/// " (image URI 'x.png')" when tinygltf's error is about image[N] and the document gives
/// that image a file URI (tinygltf's messages name only the index), else "".
std::string image_uri_note(const std::string &err, const std::vector<unsigned char> &bytes,
                           bool binary);

}  // namespace microsculpt
