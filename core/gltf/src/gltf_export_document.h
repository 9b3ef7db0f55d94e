// core/gltf/src/gltf_export_document.h — PRIVATE to core's glTF export: the document an export
// builds and the pieces that build and write it.
//  - gltf_export.cpp: the driver (gltf/gltf_export.h): which meshes carry their field, their
//    TANGENT and _MICROSCULPT_* accessors, the materials with KHR_materials_anisotropy and
//    the textures baked or re-encoded for them;
//  - gltf_source_copy.cpp: the copy of the loaded document (buffers merged into one, sparse
//    accessors made dense, its images carried over);
//  - gltf_new_document.cpp: a document made from a Scene that has no source;
//  - gltf_document_writer.cpp: the images' storage (embedded in a GLB, or files beside a
//    .gltf) and the serialisation (tinygltf's JSON with microsculpt's fix-ups, the .bin, the
//    GLB container).
// Binary data lives in ONE buffer (buffer 0, `bin`), written through gltf_accessors.h.
#pragma once

#include <tiny_gltf.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "gltf_accessors.h"
#include "scene/scene.h"
#include "util/atomic_file.h"
#include "util/image.h"

namespace microsculpt {

class AtomicFileSet;
struct GltfSource;

/// An image the export encodes itself (baked, re-encoded or converted), as a PNG.
struct NewImage {
    std::string name;  ///< file name beside a .gltf (made unique when written)
    std::shared_ptr<const Image> image;
    bool srgb = false;
    int bits = 8;
};

/// The document being written.
struct ExportDocument {
    tinygltf::Model model;
    std::vector<unsigned char> bin;  ///< buffer 0
    /// (glTF mesh, primitive) of each Scene::meshes entry.
    std::vector<std::pair<int, int>> primitives;
    /// Images the export encodes, and their indices in model.images (ascending).
    std::vector<NewImage> new_images;
    std::vector<int> new_image_index;

    AccessorWriter accessors() { return AccessorWriter(&model, &bin); }
    /// Registers `image` as a new entry of model.images named `image_name`; returns its
    /// index.
    int add_new_image(NewImage image, const std::string &image_name);
    /// Adds `extension` to extensionsUsed unless it is there.
    void add_used(const std::string &extension);
};

/// Where an export goes: a .gltf with files beside it or a .glb, committed together
/// through `files`; or, `files` null, a GLB in memory.
struct ExportTarget {
    std::string path;  ///< the .gltf / .glb ("" in memory)
    std::string dir;   ///< its directory
    std::string stem;  ///< its file name without extension (names of the files beside it)
    bool binary = true;
    AtomicFileSet *files = nullptr;
};

/// glTF's sampler wrap code of a wrap mode.
int gltf_wrap_mode(WrapMode w);
/// The KHR_texture_transform object of `ref` (offset, scale, rotation).
tinygltf::Value texture_transform_value(const TextureRef &ref);

// ---- gltf_source_copy.cpp ----

/// The loaded document as the start of the export: its model, every buffer merged into
/// `doc->bin` (each at a 16-byte aligned offset, views rebased) and every sparse accessor
/// rewritten dense after it (indices and byte ranges checked first: the loader checks only
/// the accessors primitives use). Errors name `path`.
void copy_source_document(const GltfSource &src, const std::string &path, ExportDocument *doc);

// ---- gltf_new_document.cpp ----

/// A document for a scene without a source: materials (their textures as new PNG
/// images), one mesh of one primitive per Scene mesh (POSITION with min/max, TEXCOORD_0/1,
/// u32 indices), a node per instance, camera and light (KHR_lights_punctual).
void build_new_document(const Scene &scene, const std::string &stem, ExportDocument *doc);

// ---- gltf_document_writer.cpp ----

/// How the export stores an image: embedded in the GLB's buffer, or as a file beside the
/// .gltf (committed with the rest); file names are made unique among the export's files.
class ImageStore {
  public:
    ImageStore(ExportDocument *doc, const ExportTarget &target);
    /// `bytes` as a bufferView: the image JSON {bufferView, mimeType[, name]}.
    nlohmann::json embed(const std::vector<unsigned char> &bytes, const std::string &mime,
                         const std::string &name);
    /// A PNG of `img` (linear codes, or sRGB-encoded; 8 or 16 bit): embedded (GLB), or
    /// written as the file `file_name` (made unique) beside the .gltf; the image JSON
    /// without a name.
    nlohmann::json png(const Image &img, bool srgb, int bits, const std::string &file_name);
    /// `bytes` written beside the .gltf as `file_name` (made unique); the name used.
    std::string copy_file(const std::string &file_name, const std::vector<unsigned char> &bytes);
    bool binary() const { return m_target.binary; }
    const ExportTarget &target() const { return m_target; }

  private:
    std::string unique_name(std::string name);
    ExportDocument &m_doc;
    const ExportTarget &m_target;
    std::set<std::string> m_used_names;
};

/// The JSON of a source image that the export did not make (a bufferView, an external file
/// copied or embedded, a data URI re-encoded losslessly); gltf_source_copy.cpp.
nlohmann::json carry_source_image(const tinygltf::Image &image, size_t index, const GltfSource *src,
                                  ImageStore *store);

/// Serialises `doc`: its images (new ones encoded, source ones carried) and tinygltf's JSON
/// with microsculpt's fix-ups (empty objects written as {}, no "zfar": 0), buffer 0 as the
/// .bin beside a .gltf (added to target.files) or the GLB's BIN chunk. Returns the .gltf
/// text or the GLB bytes. `doc.model.images` is consumed.
std::string serialise_document(ExportDocument *doc, const GltfSource *src,
                               const ExportTarget &target);

}  // namespace microsculpt
