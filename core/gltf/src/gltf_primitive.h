// core/gltf/src/gltf_primitive.h — PRIVATE to core's glTF code: one glTF mesh primitive as
// a Mesh's geometry (docs/conventions.md "Degenerate geometry is skipped, not fatal").
// Attributes are read through gltf_accessors.h (counts equal to POSITION's, every value
// finite); indices are checked against the vertex count or generated; strips and fans are
// unrolled into triangle lists (glTF §3.7.2.1, repeated-index stitching dropped);
// zero-area triangles and the trailing indices of a list are dropped with ONE warning per
// primitive; points and lines, and primitives left without triangles, are skipped with a
// warning. Normals are normalised (zero ones replaced by computed ones) or computed
// (area-weighted) when absent; TANGENT is made unit and orthogonal to N with w = ±1, or
// tangents are generated from TEXCOORD_0. The field is not set here (gltf_field_source.h).
#pragma once

#include <tiny_gltf.h>

#include <string>
#include <vector>

#include "gltf_accessors.h"
#include "scene/mesh.h"

namespace microsculpt {

/// microsculpt's field attributes of a primitive, for gltf_field_source.h.
struct PrimitiveFieldAttributes {
    bool has_direction = false, has_strength = false;
    std::vector<Vec3f> direction;     ///< _MICROSCULPT_DIRECTION
    std::vector<glm::vec1> strength;  ///< _MICROSCULPT_STRENGTH
};

/// Primitive `prim_index` of glTF mesh `mesh_index` as `out` (geometry, material index,
/// names; field unset) and its field attributes; false (after a warning naming `path`)
/// when it is skipped. Errors throw microsculpt::Error naming `path`.
bool convert_primitive(const std::string &path, const tinygltf::Model &model,
                       const AccessorReader &reader, int mesh_index, int prim_index, Mesh *out,
                       PrimitiveFieldAttributes *field);

}  // namespace microsculpt
