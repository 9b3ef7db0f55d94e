// gltf/gltf_export.h — writing a Scene back to glTF 2.0 with its direction field.
//
// save_gltf writes the input scene (Scene::source, the parsed document) with the edits
// (DESIGN §6): for every mesh whose field was edited (or came from _MICROSCULPT_DIRECTION)
// it adds TANGENT (the frame the field was baked against), _MICROSCULPT_DIRECTION (VEC3
// float, groove, local space) and _MICROSCULPT_STRENGTH (SCALAR float), and gives its
// material KHR_materials_anisotropy with a baked anisotropy texture (written beside the
// .gltf, or embedded in a .glb); a material shared by primitives with different fields is
// duplicated. A mesh whose field is a texture field (DESIGN §3) gets TANGENT and its texels
// re-encoded as the KHR texture (16-bit PNG, its own sampler, texcoord set and transform;
// untouched texels keep the exact values they were loaded with), no _MICROSCULPT_*
// attributes, so loading the export gives back the same texture field. A UDIM texture
// field writes one such PNG per tile (`<stem>_anisotropy_<mesh>.<UDIM>.png`), the KHR
// texture referencing tile 1001 and its textureInfo's extras listing every tile
// (field/texture_field.h kUdimExtrasKey; docs/conventions.md). Meshes whose field is unedited KHR
// data are written as they were, so the export renders exactly like the scene it came from.
// extensionsUsed lists what is used. A scene without a source (generated in memory) is written as a
// new document. .gltf writes a .gltf + .bin (+ textures); .glb one binary file. All files are
// written atomically, as one all-or-nothing set (util/atomic_file.h); errors throw
// microsculpt::Error naming the path. export_glb gives the .glb's bytes in memory instead.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "edit/tangent_map.h"
#include "scene/scene.h"

namespace microsculpt {

struct GltfExportOptions {
    int texture_size = BakeOptions{}.size;        ///< side of the baked anisotropy textures
    int supersample = BakeOptions{}.supersample;  ///< k×k samples per texel when baking
    int padding = BakeOptions{}.padding;          ///< chart dilation in texels
    /// Other files already written to temporaries, (target, temporary): committed in the
    /// same all-or-nothing step as the export's own files and removed when it fails
    /// (`bake --gltf` writes the tangent map and the glTF as one transaction).
    std::vector<std::pair<std::string, std::string>> with_files;
    /// Files the export must not write over (the command's inputs, e.g. Scene::files):
    /// save_gltf refuses (Error naming both, nothing written) when any file it would write,
    /// with_files included, is one of them under any spelling (util/overwrite_guard.h).
    std::vector<std::string> protect;
};

/// Writes `scene` to `path` (.gltf or .glb), see above.
void save_gltf(const Scene &scene, const std::string &path, const GltfExportOptions &opts = {});
/// The bytes save_gltf writes for a .glb, made in memory (no file is read beyond the
/// source's external images, none is written); `name` stands for the file in messages.
/// opts.with_files must be empty.
std::string export_glb(const Scene &scene, const GltfExportOptions &opts = {},
                       const std::string &name = "scene.glb");

}  // namespace microsculpt
