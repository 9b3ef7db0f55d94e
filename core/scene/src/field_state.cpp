// core/scene/src/field_state.cpp — capturing, restoring and hashing a scene's field
// (field_state.h).
#include "scene/field_state.h"

#include <cstdio>
#include <cstring>

#include "util/error.h"

namespace microsculpt {

FieldState FieldState::capture(const Scene &scene) {
    FieldState s;
    s.m_meshes.reserve(scene.meshes.size());
    for (const Mesh &m : scene.meshes) {
        MeshFieldState f{m.direction, m.strength, {}, m.field_edited};
        for (int k = 0; k < m.texture_field.tile_count(); ++k)
            f.tiles.push_back(m.texture_field.tile_texels(k));
        s.m_meshes.push_back(std::move(f));
    }
    return s;
}

void FieldState::restore(Scene &scene) const {
    MICROSCULPT_CHECK(scene.meshes.size() == m_meshes.size());
    for (size_t i = 0; i < m_meshes.size(); ++i) {
        Mesh &m = scene.meshes[i];
        const MeshFieldState &f = m_meshes[i];
        MICROSCULPT_CHECK(m.direction.size() == f.direction.size() &&
                          size_t(m.texture_field.tile_count()) == f.tiles.size());
        m.direction = f.direction;
        m.strength = f.strength;
        for (int k = 0; k < m.texture_field.tile_count(); ++k)
            m.texture_field.tile_texels(k) = f.tiles[size_t(k)];
        m.field_edited = f.edited;
    }
}

size_t FieldState::bytes() const {
    size_t n = 0;
    for (const MeshFieldState &m : m_meshes) {
        n += m.direction.size() * sizeof(Vec3f) + m.strength.size() * sizeof(Float);
        for (const std::vector<Vec3f> &t : m.tiles) n += t.size() * sizeof(Vec3f);
    }
    return n;
}

namespace {

/// FNV-1a over 8-byte words (then the last 0–7 bytes one by one): a field of three 1024²
/// texture tiles hashes in a few milliseconds, where byte-wise FNV took ~65 ms of each of
/// serve's strokes. The hash tells fields apart; it is not a checksum format.
void fnv(uint64_t *h, const void *data, size_t n) {
    const auto *p = static_cast<const unsigned char *>(data);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t w;
        std::memcpy(&w, p + i, 8);
        *h = (*h ^ w) * 1099511628211ull;
    }
    for (; i < n; ++i) *h = (*h ^ p[i]) * 1099511628211ull;
}

}  // namespace

std::string field_hash(const Scene &scene) {
    uint64_t h = 1469598103934665603ull;
    for (const Mesh &m : scene.meshes) {
        fnv(&h, m.direction.data(), m.direction.size() * sizeof(Vec3f));
        fnv(&h, m.strength.data(), m.strength.size() * sizeof(Float));
        for (int k = 0; k < m.texture_field.tile_count(); ++k) {
            const std::vector<Vec3f> &t = m.texture_field.tile_texels(k);
            fnv(&h, t.data(), t.size() * sizeof(Vec3f));
        }
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
    return buf;
}

}  // namespace microsculpt
