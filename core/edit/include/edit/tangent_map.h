// edit/tangent_map.h — baking a mesh's direction field into a tangent-map texture
// (DESIGN §6), and writing the baked tiles.
//
// Frame and encodings: at a surface point the frame is the one field/surface_point.h builds
// (the renderer's too, without a view and without the normal map: the frame a KHR texture is
// expressed in); a texel holds what field/tangent_codec.h encodes (khr, rotation or object;
// the neutral texel where no triangle reaches and padding does not fill), so the codec's
// decode_texel reads a baked map back. This header includes the codec, so bakers and their
// callers see one API.
//
// The baker: every triangle is rasterised in UV space by the one rasteriser
// (field/uv_raster.h) with k×k samples per texel at the sub-texel centres; a texel a triangle
// touches without any of its samples inside (slivers, chart borders) gets that triangle's
// value at the point nearest to the texel centre (conservative rasterisation) unless another
// triangle covers a sample of it. The field at a sample is the line-field interpolation of
// the vertex field (field/line_field.h interpolate_line_field), or — for a mesh whose field
// is unedited KHR_materials_anisotropy data — the material's anisotropy texture evaluated at
// the sample (what the renderer shades: render/interaction.h). Samples of a texel are
// averaged as a line field (doubled angle in tangent space; sign-aligned sum for object
// space). Then each texel's sign is chosen to agree with its already-signed neighbours —
// breadth-first inside each 64×64 tile, then whole tile pieces flipped breadth-first over
// the graph of their shared borders — so bilinear filtering does not cancel directions;
// charts are dilated by `padding` texels (each ring the average of its filled
// 8-neighbours). With `udim`, a triangle goes to the tile of its UV centroid
// (field/udim.h). Without it, UVs outside [0,1]² wrap (REPEAT). A mesh whose field is a
// texture field is baked from its texels (the texture field's tiles, one output tile each;
// a UDIM texture field needs `udim`), see bake_tangent_map:
//  - at its own size and encoding (bake_copies_texels: khr, stretch directions, size = the
//    field's width = height, the field addressed through TEXCOORD_0 without a
//    KHR_texture_transform, and the texture meant for the material's own anisotropyRotation —
//    `relative_to_material_rotation`, or `rotation` equal to it) the bake is a re-encode: every
//    tile's texels are copied as they are, inside and outside the UV islands, as the glTF export
//    writes them (field/texture_field.h texture_field_to_khr_image: an untouched texel of a KHR
//    texture is its source RGB bit for bit), with no sign pass; only texels that hold no value
//    (direction and strength zero, the texel a field made from a vertex field has outside its
//    charts) and that no triangle touches are padded (from the copied texels) or left neutral;
//  - otherwise each output texel centre is mapped to its surface point, the field is read
//    there as the renderer reads it (after a doubled-angle box filter to the output size when
//    that is smaller) and encoded, then the sign pass and padding as above.
// Results are deterministic: bins
// run in parallel (TBB) but every texel's sum is taken in triangle order, so the image does
// not depend on the thread count. The common case (tangent-space encodings of a per-vertex
// field, or KHR data without a texture) evaluates four samples at a time with the same
// formulas, skipping normalisations that do not change a direction; degenerate samples
// fall back to the surface point.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "field/tangent_codec.h"
#include "scene/scene.h"
#include "util/atomic_file.h"
#include "util/image.h"
#include "util/image_io.h"

namespace microsculpt {

/// Where the baker reads the field of a mesh whose field is unedited
/// KHR_materials_anisotropy data.
enum class BakeFieldSource {
    AsRendered,  ///< the anisotropy texture at each sample, as the renderer shades it
    Vertices,    ///< always the per-vertex field (line-field interpolation)
};

/// The bake's limits (checked by bake_tangent_map and by the CLI and Python front ends with
/// their own option names): padding 0..kMaxBakePadding texels, supersample
/// 1..kMaxBakeSupersample.
constexpr int kMaxBakePadding = 250;
constexpr int kMaxBakeSupersample = 16;

/// The defaults here are the CLI's (`bake --help`) and Python's (`bake()`, `Scene.save`).
struct BakeOptions {
    int size = 1024;  ///< width = height of each tile, 1..kMaxImageSide (util/limits.h)
    TangentEncoding encoding = TangentEncoding::Khr;
    bool grooves = false;  ///< store groove directions instead of stretch directions
    int padding = 16;      ///< chart dilation in texels, 0..kMaxBakePadding
    int supersample = 2;   ///< k: k×k samples per texel, 1..kMaxBakeSupersample
    bool udim = false;     ///< UDIM tiles instead of wrapping
    /// anisotropyRotation the texture will be used with (radians; see encode_texel).
    Float rotation = 0;
    /// Use the mesh material's anisotropyRotation instead of `rotation` (export does).
    bool relative_to_material_rotation = false;
    BakeFieldSource field_source = BakeFieldSource::AsRendered;
    bool consistent_signs = true;  ///< the neighbour sign pass (off only for tests)
    int threads = 0;               ///< 0: all cores
};

/// Texel states in BakedTile::mask.
constexpr uint8_t kTexelEmpty = 0, kTexelCovered = 1;
/// Padding ring r (1..padding) is stored as kTexelCovered + r.

struct BakedTile {
    int udim = 1001;
    Image image;                ///< size × size, encoding_channels() channels, linear
    std::vector<uint8_t> mask;  ///< per texel, row-major: empty, covered, or ring
};

struct BakeResult {
    std::vector<BakedTile> tiles;  ///< one (udim 1001) without UDIM; sorted by udim
    uint64_t covered_texels = 0, padded_texels = 0, samples = 0;
    double seconds = 0;
};

/// Bakes mesh `mesh_index` of `scene`. Throws Error (naming the mesh) when the mesh has
/// no TEXCOORD_0, an option is out of range, (UDIM) a triangle lies in no valid tile, or
/// the mesh has a UDIM texture field and `udim` is off.
BakeResult bake_tangent_map(const Scene &scene, int mesh_index, const BakeOptions &opts);

/// Whether bake_tangent_map(scene, mesh_index, opts) copies the texels of the mesh's texture
/// field (a re-encode, see above) instead of resampling it: a texture field baked as rendered
/// at its own size and encoding.
bool bake_copies_texels(const Scene &scene, int mesh_index, const BakeOptions &opts);

/// The demo's entry point: bakes one mesh (no UDIM) and returns the image.
Image bake_mesh_to_image(const Scene &scene, int mesh_index, const BakeOptions &opts = {});

/// Index of the mesh named `name` ("<gltf mesh>/<primitive>", or the glTF mesh name alone
/// when that mesh has one baked primitive); throws Error listing the mesh names.
int find_mesh(const Scene &scene, const std::string &name);

struct TangentMapWriteOptions {
    ExrPixelType exr_type = ExrPixelType::Half;
    int png_bits = 16;  ///< 8 or 16
};
/// `path` with the UDIM number before the extension: "a/b.png" → "a/b.1001.png".
std::string udim_path(const std::string &path, int udim);
/// Writes the tiles (.exr or .png, always linear): `path` itself without UDIM, else one
/// udim_path() per tile. All files are written to temporaries first and renamed only when
/// every one succeeded, so a failure leaves none. Returns the paths written.
std::vector<std::string> write_tangent_map(const std::string &path, const BakeResult &r, bool udim,
                                           const TangentMapWriteOptions &opts = {});
/// write_tangent_map's files written to temporaries of `files` (util/atomic_file.h) and not
/// committed, for a caller that commits them together with other files (`bake --gltf`:
/// GltfExportOptions::with_files). Returns the target paths. On an error the set holds
/// nothing of this call.
std::vector<std::string> write_tangent_map_into(AtomicFileSet *files, const std::string &path,
                                                const BakeResult &r, bool udim,
                                                const TangentMapWriteOptions &opts = {});

}  // namespace microsculpt
