// scene/field_state.h — the direction field of a whole scene as one value: what its field
// hash covers and what a pickled scene carries of the field (the editor's undo history,
// cli/serve/history.h, keeps the same content in shared chunks).
//
// A FieldState holds, per mesh in scene order, the per-vertex groove directions and
// strength multipliers (mesh local space, as Mesh stores them), the texels of every tile
// of its texture field (TextureField's (cos 2θ, sin 2θ, strength) texels, tile order) and
// the field_edited flag. restore() writes them back into a scene of the same structure
// (the one it was captured from, or a copy of it: same meshes, vertex counts and tiles),
// so a restore followed by a capture gives the same state bit for bit.
// field_hash() is FNV-1a 64 (on 8-byte words) over the directions, strengths and texels of
// every mesh in order (not the flags), as 16 hex digits: equal hashes ⇔ (practically) equal
// field bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "util/math.h"

namespace microsculpt {

struct MeshFieldState {
    std::vector<Vec3f> direction;
    std::vector<Float> strength;
    std::vector<std::vector<Vec3f>> tiles;  ///< texture-field texels per tile
    bool edited = false;
};

class FieldState {
  public:
    FieldState() = default;
    /// The field of every mesh of `scene`.
    static FieldState capture(const Scene &scene);
    /// Writes the state back into `scene`, which must have the structure it was captured
    /// from (MICROSCULPT_CHECK).
    void restore(Scene &scene) const;
    /// Bytes of field data held (directions, strengths, texels).
    size_t bytes() const;
    const std::vector<MeshFieldState> &meshes() const { return m_meshes; }

  private:
    std::vector<MeshFieldState> m_meshes;
};

/// FNV-1a 64 of the scene's field (see above), as 16 hex digits; the same value for a
/// scene and for any scene a FieldState of it was restored into.
std::string field_hash(const Scene &scene);

}  // namespace microsculpt
