// edit/field_setup.h — choosing where each mesh's field lives and moving it there
// (DESIGN §3 "Where the field lives"; `sculpt --field`, Python `field=`).
//
// Choices: `vertex` (one direction and strength per vertex), `texture[:SIZE]` (a
// SIZE × SIZE TextureField), or the default: a texture field for a mesh with TEXCOORD_0
// whose uv charts do not overlap — of its KHR anisotropy texture's size when it has one,
// else 1024 — and a vertex field otherwise, with one warning when overlapping uvs forced
// it. UVs overlap when more than 0.1 % of the uv area the mesh covers (modulo 1, measured
// at the centres of a 256² grid) is covered twice (mirrored or stacked charts).
// UDIM: when the triangles' uv centroids lie in two or more UDIM tiles (1001–2000), the
// texture field has one SIZE × SIZE image per such tile (field/texture_field.h) and the
// overlap is measured per tile (each tile's triangles, in its own square); centroids
// spread over several tiles with some outside the UDIM range keep a vertex field (with a
// warning; an explicit `texture` is an error). Centroids all in one tile (whichever) give
// the single-tile field addressed like a KHR texture, as before UDIM. Triangles whose uvs
// cross a tile border belong wholly to their centroid's tile: the plan counts them
// (FieldPlan::udim_straddling), the overlap measure leaves out their part beyond the
// border, and making the UDIM field (the baker) warns once with their number.
// Moving a field keeps what it holds:
//  - vertex → texture: the vertex field baked into the texture by the baker
//    (edit/tangent_map.h, KHR encoding relative to the material's rotation, full float
//    precision, 2×2 samples per texel, 4 texels of padding); a mesh loaded with a KHR
//    texture of the same size keeps that texture's texels as they are;
//  - texture of another size: the texture field resampled (field/texture_field.h
//    resample_texture_field);
//  - texture → vertex: the texture field is dropped; the vertex field is what the loader
//    made from the texture at the vertices (or the current vertex field).
// A texture field needs TEXCOORD_0 and a tangent frame (TANGENT or generated from the
// uvs); asking for one on a mesh without UVs is an error naming the mesh.
#pragma once

#include <string>

#include "field/uv_raster.h"
#include "scene/scene.h"

namespace microsculpt {

struct FieldChoice {
    enum class Mode { Default, Vertex, Texture };
    Mode mode = Mode::Default;
    int size = 0;  ///< texture side in texels; 0: the KHR texture's size, else 1024
};

constexpr int kDefaultFieldSize = 1024;
constexpr int kMaxFieldSize = 16384;

/// "vertex" | "texture" | "texture:SIZE" (1 ≤ SIZE ≤ kMaxFieldSize); throws Error naming
/// `option` otherwise.
FieldChoice parse_field_choice(const std::string &text, const std::string &option = "--field");

/// Where mesh `mi` would live under `choice` and why (for `info` and warnings).
struct FieldPlan {
    FieldKind kind = FieldKind::Vertex;
    int size = 0;                 ///< texture side (Texture only)
    std::vector<int> udim_tiles;  ///< Texture: its UDIM tiles; empty for a single tile
    UvOverlap overlap;            ///< measured on TEXCOORD_0 (per UDIM tile; empty without uvs)
    bool overlap_forced_vertex = false;
    size_t udim_straddling = 0;  ///< UDIM: triangles crossing their centroid tile's border
    std::string reason;          ///< "no TEXCOORD_0", "overlapping uvs (3.2 %)", "KHR texture", ...
};
FieldPlan plan_field(const Scene &scene, int mi, const FieldChoice &choice);

/// Applies `choice` to every mesh: afterwards mesh.texture_field is non-empty exactly
/// where the field lives in a texture. Throws Error (nothing changed) when a texture
/// field is asked of a mesh that cannot have one.
void apply_field_choice(Scene &scene, const FieldChoice &choice);

/// A size × size texture field holding mesh mi's current field (see above); with `udim`
/// one tile per UDIM tile the baker finds (triangles by uv centroid).
TextureField make_texture_field(const Scene &scene, int mi, int size, bool udim = false);

}  // namespace microsculpt
