// cli/serve/history.h — serve's undo history: the scene's field after every applied stroke,
// stored as copy-on-write chunks (DESIGN §10, docs/conventions.md "Undo").
//
// It owns what the editor keeps to go back and forth between fields; what a field is (the
// arrays a scene's field consists of) stays scene/field_state.h's: a state holds exactly
// what a FieldState holds — per mesh, in scene order, the per-vertex directions and
// strengths, the texels of every texture-field tile and the field_edited flag — and
// restore() writes them back bit for bit.
// Storage: every array is cut into fixed chunks — vertex arrays into runs of
// kVertexChunk vertices, each texture-field tile into kTileSide × kTileSide texel blocks
// (smaller at the right and bottom edges). A state is one shared pointer per chunk. When
// a state is captured, each chunk of the scene's field is compared (memcmp, row by row)
// with the same chunk of the nearest kept state before it: an equal chunk is shared, only
// a changed one is copied. So a stroke costs what it changed, whatever tool ran, and every
// state is whole (restoring one never replays a chain of differences).
// Budget: the distinct chunk bytes held are kept within `budget_bytes`; beyond it the
// oldest states (never state 0, never the one just captured) are dropped — the session
// rebuilds a dropped state by solving its strokes again.
// Not thread-safe: the session calls it with its mutex held.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "scene/scene.h"

namespace microsculpt::serve {

class FieldHistory {
  public:
    static constexpr size_t kVertexChunk = 1024;  ///< vertices per chunk of a vertex array
    static constexpr int kTileSide = 32;          ///< texels per side of a texture chunk

    /// State 0 is the field of `scene` (as loaded); `budget_bytes` bounds the chunk bytes.
    FieldHistory(const Scene &scene, size_t budget_bytes);
    ~FieldHistory();

    /// Stores the field of `scene` as state k (replacing one kept there), sharing the
    /// chunks it has in common with the nearest kept state before k, then drops the
    /// oldest states while over the budget. `scene` has the structure of state 0's
    /// (same meshes and tiles; MICROSCULPT_CHECK).
    void capture(size_t k, const Scene &scene);
    /// True when state k is kept.
    bool has(size_t k) const;
    /// Writes state k (kept: MICROSCULPT_CHECK) into `scene`, which has its structure.
    void restore(size_t k, Scene &scene) const;
    /// Drops the states after k.
    void drop_after(size_t k);
    /// The distinct chunk bytes held (each shared chunk counted once).
    size_t bytes() const;

  private:
    struct State;
    /// Drops state i, subtracting the bytes only it held from m_bytes.
    void drop(size_t i);

    std::vector<std::unique_ptr<State>> m_states;  ///< [k]: after k strokes, or null
    size_t m_budget;
    size_t m_bytes = 0;
};

}  // namespace microsculpt::serve
