// cli/serve/history.cpp — the copy-on-write field states of serve's undo (history.h).
#include "serve/history.h"

#include <algorithm>
#include <cstring>

#include "util/error.h"

namespace microsculpt::serve {

namespace {

using Bytes = std::vector<unsigned char>;
using Chunk = std::shared_ptr<const Bytes>;

/// Where one chunk lies in an array's bytes: `rows` rows of `row_bytes`, `stride` apart.
struct Span {
    size_t offset = 0, row_bytes = 0, rows = 1, stride = 0;
    size_t bytes() const { return row_bytes * rows; }
};

/// The chunks of a vertex array of `count` elements of `elem` bytes.
std::vector<Span> vertex_spans(size_t count, size_t elem) {
    std::vector<Span> spans;
    for (size_t first = 0; first < count; first += FieldHistory::kVertexChunk)
        spans.push_back({first * elem, std::min(FieldHistory::kVertexChunk, count - first) * elem});
    return spans;
}

/// The kTileSide² blocks of a row-major w × h tile of texels, row by row of blocks.
std::vector<Span> tile_spans(int w, int h) {
    const size_t side = FieldHistory::kTileSide, elem = sizeof(Vec3f);
    std::vector<Span> spans;
    for (size_t y = 0; y < size_t(h); y += side)
        for (size_t x = 0; x < size_t(w); x += side)
            spans.push_back({(y * size_t(w) + x) * elem, std::min(side, size_t(w) - x) * elem,
                             std::min(side, size_t(h) - y), size_t(w) * elem});
    return spans;
}

bool same(const unsigned char *base, const Span &s, const Bytes &chunk) {
    if (chunk.size() != s.bytes()) return false;
    for (size_t r = 0; r < s.rows; ++r)
        if (std::memcmp(base + s.offset + r * s.stride, chunk.data() + r * s.row_bytes,
                        s.row_bytes) != 0)
            return false;
    return true;
}

Chunk copy_out(const unsigned char *base, const Span &s) {
    auto chunk = std::make_shared<Bytes>(s.bytes());
    for (size_t r = 0; r < s.rows; ++r)
        std::memcpy(chunk->data() + r * s.row_bytes, base + s.offset + r * s.stride, s.row_bytes);
    return chunk;
}

void copy_in(unsigned char *base, const Span &s, const Bytes &chunk) {
    MICROSCULPT_CHECK(chunk.size() == s.bytes());
    for (size_t r = 0; r < s.rows; ++r)
        std::memcpy(base + s.offset + r * s.stride, chunk.data() + r * s.row_bytes, s.row_bytes);
}

/// The chunks of one array, sharing those equal to `ref`'s (null: none to share); adds
/// the bytes of the copied ones to *added.
std::vector<Chunk> capture_spans(const void *data, const std::vector<Span> &spans,
                                 const std::vector<Chunk> *ref, size_t *added) {
    const auto *base = static_cast<const unsigned char *>(data);
    std::vector<Chunk> out;
    out.reserve(spans.size());
    for (size_t i = 0; i < spans.size(); ++i) {
        if (ref && i < ref->size() && same(base, spans[i], *(*ref)[i])) {
            out.push_back((*ref)[i]);
        } else {
            out.push_back(copy_out(base, spans[i]));
            *added += spans[i].bytes();
        }
    }
    return out;
}

void restore_spans(void *data, const std::vector<Span> &spans, const std::vector<Chunk> &chunks) {
    MICROSCULPT_CHECK(spans.size() == chunks.size());
    auto *base = static_cast<unsigned char *>(data);
    for (size_t i = 0; i < spans.size(); ++i) copy_in(base, spans[i], *chunks[i]);
}

}  // namespace

/// One vertex array's element count and chunks.
struct VertexArrayState {
    size_t count = 0;
    std::vector<Chunk> chunks;
};

struct MeshHistoryState {
    VertexArrayState direction, strength;
    std::vector<std::vector<Chunk>> tiles;  ///< per texture-field tile, tile_spans order
    int width = 0, height = 0;              ///< of the texture field's tiles
    bool edited = false;
};

struct FieldHistory::State {
    std::vector<MeshHistoryState> meshes;

    template <class F>
    void for_each_chunk(F &&f) const {
        for (const MeshHistoryState &m : meshes) {
            for (const Chunk &c : m.direction.chunks) f(c);
            for (const Chunk &c : m.strength.chunks) f(c);
            for (const std::vector<Chunk> &t : m.tiles)
                for (const Chunk &c : t) f(c);
        }
    }
};

namespace {

template <class T>
VertexArrayState capture_array(const std::vector<T> &v, const VertexArrayState *ref,
                               size_t *added) {
    VertexArrayState s;
    s.count = v.size();
    // A chunk is shared only between arrays of one length (a stroke may give a mesh
    // without strengths its per-vertex ones).
    const std::vector<Chunk> *share = ref && ref->count == v.size() ? &ref->chunks : nullptr;
    s.chunks = capture_spans(v.data(), vertex_spans(v.size(), sizeof(T)), share, added);
    return s;
}

template <class T>
void restore_array(const VertexArrayState &s, std::vector<T> *v) {
    v->resize(s.count);
    restore_spans(v->data(), vertex_spans(s.count, sizeof(T)), s.chunks);
}

}  // namespace

FieldHistory::FieldHistory(const Scene &scene, size_t budget_bytes) : m_budget(budget_bytes) {
    capture(0, scene);
}

FieldHistory::~FieldHistory() = default;

bool FieldHistory::has(size_t k) const { return k < m_states.size() && m_states[k]; }

void FieldHistory::capture(size_t k, const Scene &scene) {
    const State *ref = nullptr;
    for (size_t j = std::min(k, m_states.size()); j-- > 0;)
        if (m_states[j]) {
            ref = m_states[j].get();
            break;
        }
    if (ref) MICROSCULPT_CHECK(ref->meshes.size() == scene.meshes.size());
    auto state = std::make_unique<State>();
    size_t added = 0;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh &m = scene.meshes[i];
        const MeshHistoryState *r = ref ? &ref->meshes[i] : nullptr;
        MeshHistoryState s;
        s.direction = capture_array(m.direction, r ? &r->direction : nullptr, &added);
        s.strength = capture_array(m.strength, r ? &r->strength : nullptr, &added);
        const TextureField &tf = m.texture_field;
        s.width = tf.width;
        s.height = tf.height;
        if (r)
            MICROSCULPT_CHECK(r->tiles.size() == size_t(tf.tile_count()) && r->width == s.width &&
                              r->height == s.height);
        const std::vector<Span> spans = tile_spans(tf.width, tf.height);
        for (int t = 0; t < tf.tile_count(); ++t) {
            const std::vector<Vec3f> &texels = tf.tile_texels(t);
            MICROSCULPT_CHECK(texels.size() == size_t(tf.width) * size_t(tf.height));
            s.tiles.push_back(
                capture_spans(texels.data(), spans, r ? &r->tiles[size_t(t)] : nullptr, &added));
        }
        s.edited = m.field_edited;
        state->meshes.push_back(std::move(s));
    }
    if (m_states.size() <= k) m_states.resize(k + 1);
    if (m_states[k]) drop(k);
    m_states[k] = std::move(state);
    m_bytes += added;
    // Keep within the budget: drop the oldest (never the loaded field, never k).
    for (size_t i = 1; i < m_states.size() && m_bytes > m_budget; ++i)
        if (m_states[i] && i != k) drop(i);
}

void FieldHistory::restore(size_t k, Scene &scene) const {
    MICROSCULPT_CHECK(has(k));
    const State &state = *m_states[k];
    MICROSCULPT_CHECK(scene.meshes.size() == state.meshes.size());
    for (size_t i = 0; i < state.meshes.size(); ++i) {
        Mesh &m = scene.meshes[i];
        const MeshHistoryState &s = state.meshes[i];
        TextureField &tf = m.texture_field;
        MICROSCULPT_CHECK(s.direction.count == m.direction.size() &&
                          size_t(tf.tile_count()) == s.tiles.size() && tf.width == s.width &&
                          tf.height == s.height);
        restore_array(s.direction, &m.direction);
        restore_array(s.strength, &m.strength);
        const std::vector<Span> spans = tile_spans(tf.width, tf.height);
        for (int t = 0; t < tf.tile_count(); ++t)
            restore_spans(tf.tile_texels(t).data(), spans, s.tiles[size_t(t)]);
        m.field_edited = s.edited;
    }
}

void FieldHistory::drop(size_t i) {
    // A chunk no other state holds is freed with this one (the history alone holds them).
    m_states[i]->for_each_chunk([&](const Chunk &c) {
        if (c.use_count() == 1) m_bytes -= c->size();
    });
    m_states[i].reset();
}

void FieldHistory::drop_after(size_t k) {
    for (size_t i = k + 1; i < m_states.size(); ++i)
        if (m_states[i]) drop(i);
    m_states.resize(std::min(m_states.size(), k + 1));
}

size_t FieldHistory::bytes() const { return m_bytes; }

}  // namespace microsculpt::serve
