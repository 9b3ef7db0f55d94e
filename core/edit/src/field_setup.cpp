// core/edit/src/field_setup.cpp — field kinds per mesh (field_setup.h): parsing the choice, the
// DESIGN §3 default with uv-overlap detection, and the conversions vertex → texture (the
// baker), texture → texture (resampling) and texture → vertex.
#include "edit/field_setup.h"

#include <cstdio>

#include "edit/tangent_map.h"
#include "field/tangent.h"
#include "field/tangent_codec.h"
#include "field/udim.h"
#include "util/error.h"

namespace microsculpt {

namespace {

constexpr double kOverlapTolerance = 1e-3;

std::string mesh_label(const Mesh &m) { return "mesh '" + m.name + "'"; }

bool has_uvs(const Mesh &m) { return m.uv0.size() == m.vertex_count() && m.vertex_count() > 0; }

/// The UDIM tiles of a mesh's triangles (tile of each uv centroid, field/texture_field.h),
/// ascending; *outside is set when some centroid lies in no UDIM tile.
std::vector<int> centroid_tiles(const Mesh &m, bool *outside) {
    std::vector<bool> seen(size_t(kUdimLast + 1), false);
    *outside = false;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        int u =
            udim_of_triangle(m.uv0[m.indices[t]], m.uv0[m.indices[t + 1]], m.uv0[m.indices[t + 2]]);
        if (u == 0)
            *outside = true;
        else
            seen[size_t(u)] = true;
    }
    std::vector<int> tiles;
    for (int u = kUdimFirst; u <= kUdimLast; ++u)
        if (seen[size_t(u)]) tiles.push_back(u);
    return tiles;
}

/// UV overlap measured tile by tile (each tile's triangles by centroid, in the tile's own
/// square: a UDIM tile does not wrap, so the part of a triangle that crosses its border is
/// outside it, not stacked on the tile's other side).
UvOverlap measure_tiled_overlap(const Mesh &m, const std::vector<int> &tiles) {
    UvOverlap sum;
    for (int udim : tiles) {
        std::vector<uint32_t> idx;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            if (udim_of_triangle(m.uv0[m.indices[t]], m.uv0[m.indices[t + 1]],
                                 m.uv0[m.indices[t + 2]]) == udim)
                idx.insert(idx.end(), &m.indices[t], &m.indices[t] + 3);
        }
        UvOverlap o = measure_uv_overlap(tile_local_uvs(m.uv0, udim), idx, 256, false);
        sum.covered += o.covered;
        sum.overlapping += o.overlapping;
    }
    return sum;
}

/// The size of a KHR anisotropy texture the mesh was loaded with (0: none).
int khr_texture_size(const Mesh &m) {
    return m.texture_field.empty() ? 0 : std::max(m.texture_field.width, m.texture_field.height);
}

/// The vertex field read back from the texture field at the vertices (frames as the
/// renderer builds them at a vertex).
void texture_field_to_vertices(const Scene &scene, Mesh &m) {
    const KhrRotation rot(scene.material_of(m).anisotropy_rotation);
    const bool has_tangents = m.tangents.size() == m.vertex_count();
    for (size_t v = 0; v < m.vertex_count(); ++v) {
        TangentFrame f;
        if (!has_tangents ||
            !make_tangent_frame(m.normals[v], Vec3f(m.tangents[v]), m.tangents[v].w, &f))
            continue;
        Vec2f d;
        Float s;
        m.texture_field.sample(m.uv0.empty() ? Vec2f(0.f) : m.uv0[v],
                               m.uv1.empty() ? Vec2f(0.f) : m.uv1[v], &d, &s);
        Vec3f u;
        if (khr_direction_to_groove(d, rot, f, &u)) m.direction[v] = u;
        m.strength[v] = s;
    }
}

}  // namespace

FieldChoice parse_field_choice(const std::string &text, const std::string &option) {
    FieldChoice c;
    if (text == "vertex") {
        c.mode = FieldChoice::Mode::Vertex;
        return c;
    }
    if (text == "texture") {
        c.mode = FieldChoice::Mode::Texture;
        return c;
    }
    const std::string prefix = "texture:";
    if (text.compare(0, prefix.size(), prefix) == 0) {
        std::string n = text.substr(prefix.size());
        bool digits =
            !n.empty() && n.size() <= 9 && n.find_first_not_of("0123456789") == std::string::npos;
        long size = digits ? std::stol(n) : -1;
        if (size < 1 || size > kMaxFieldSize)
            throw Error(option + ": texture size '" + n + "' must be an integer in 1.." +
                        std::to_string(kMaxFieldSize));
        c.mode = FieldChoice::Mode::Texture;
        c.size = int(size);
        return c;
    }
    throw Error(option + ": unknown field kind '" + text +
                "' (expected vertex, texture or texture:SIZE)");
}

FieldPlan plan_field(const Scene &scene, int mi, const FieldChoice &choice) {
    const Mesh &m = scene.meshes[size_t(mi)];
    FieldPlan p;
    const int khr = khr_texture_size(m);
    const int size = choice.size > 0 ? choice.size : khr > 0 ? khr : kDefaultFieldSize;
    bool outside = false;
    std::vector<int> tiles;
    if (!m.texture_field.empty()) {
        // An existing texture field keeps its layout (KHR texture or UDIM tiles).
        if (m.texture_field.udim)
            for (int k = 0; k < m.texture_field.tile_count(); ++k)
                tiles.push_back(m.texture_field.tile_udim(k));
    } else if (has_uvs(m)) {
        tiles = centroid_tiles(m, &outside);
        if (tiles.size() + (outside ? 1 : 0) <= 1) tiles.clear();  // one tile: wraps as today
    }
    const bool spread_outside = outside && !tiles.empty();
    if (spread_outside) tiles.clear();
    if (!tiles.empty() && m.texture_field.empty())
        p.udim_straddling = count_udim_straddling(m.uv0, m.indices);
    if (has_uvs(m))
        p.overlap =
            tiles.empty() ? measure_uv_overlap(m.uv0, m.indices) : measure_tiled_overlap(m, tiles);
    switch (choice.mode) {
    case FieldChoice::Mode::Vertex: p.reason = "asked for"; return p;
    case FieldChoice::Mode::Texture:
        if (spread_outside)
            throw Error(mesh_label(m) + ": uvs span several tiles, some outside the UDIM range " +
                        std::to_string(kUdimFirst) + "-" + std::to_string(kUdimLast) +
                        " (u in [0,10), 1-v in [0,100)); a texture field cannot hold them "
                        "(use --field vertex)");
        p.kind = FieldKind::Texture;
        p.size = size;
        p.udim_tiles = tiles;
        p.reason = has_uvs(m) ? "asked for" : "no TEXCOORD_0";
        return p;
    case FieldChoice::Mode::Default: break;
    }
    if (!has_uvs(m)) {
        p.reason = "no TEXCOORD_0";
        return p;
    }
    if (spread_outside) {
        // UDIM tiles cannot hold charts left of u = 0 or below 1 − v = 0, and a single
        // REPEAT tile would stack the charts of several tiles.
        p.reason = "uvs span several tiles, some outside the UDIM range";
        p.overlap_forced_vertex = true;
        return p;
    }
    if (khr == 0 && p.overlap.fraction() > kOverlapTolerance) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "overlapping uvs (%.2f %% of the uv area)",
                      100.0 * p.overlap.fraction());
        p.reason = buf;
        p.overlap_forced_vertex = true;
        return p;
    }
    p.kind = FieldKind::Texture;
    p.size = size;
    p.udim_tiles = tiles;
    p.reason = khr > 0         ? "KHR anisotropy texture"
               : tiles.empty() ? "non-overlapping uvs"
                               : "non-overlapping uvs in each UDIM tile";
    return p;
}

void apply_field_choice(Scene &scene, const FieldChoice &choice) {
    std::vector<FieldPlan> plans;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        plans.push_back(plan_field(scene, int(i), choice));
        const Mesh &m = scene.meshes[i];
        if (plans.back().kind == FieldKind::Texture && !has_uvs(m) && m.texture_field.empty())
            throw Error(mesh_label(m) +
                        " has no TEXCOORD_0 (UVs); a texture field needs them (use --field "
                        "vertex)");
    }
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        Mesh &m = scene.meshes[i];
        const FieldPlan &p = plans[i];
        if (p.overlap_forced_vertex)
            warning(mesh_label(m) + ": " + p.reason + "; its field stays on the vertices");
        if (p.kind == FieldKind::Vertex) {
            if (!m.texture_field.empty()) {
                if (m.field_edited) texture_field_to_vertices(scene, m);
                m.texture_field = TextureField();
            }
            continue;
        }
        if (m.tangents.size() != m.vertex_count()) {
            // The frame the texture field is expressed in (the export writes it).
            m.tangents = generate_tangents(m.positions, m.normals, m.uv0, m.indices);
            m.had_tangents = false;
        }
        // (Making a UDIM field bakes the vertex field into the tiles: the baker warns
        // about triangles that cross a tile border.)
        if (m.texture_field.empty())
            m.texture_field = make_texture_field(scene, int(i), p.size, !p.udim_tiles.empty());
        else if (m.texture_field.width != p.size || m.texture_field.height != p.size)
            m.texture_field = resample_texture_field(m.texture_field, p.size, p.size);
    }
}

TextureField make_texture_field(const Scene &scene, int mi, int size, bool udim) {
    BakeOptions o;
    o.size = size;
    o.encoding = TangentEncoding::Khr;
    o.relative_to_material_rotation = true;
    o.supersample = 2;
    o.padding = 4;
    o.udim = udim;
    BakeResult r = bake_tangent_map(scene, mi, o);
    TextureField f;
    f.width = f.height = size;
    f.udim = udim;
    if (udim) f.wrap_s = f.wrap_t = WrapMode::ClampToEdge;
    for (size_t k = 0; k < r.tiles.size(); ++k) {
        const BakedTile &tile = r.tiles[k];
        std::vector<Vec3f> texels(size_t(size) * size_t(size));
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                size_t i = f.index(x, y);
                texels[i] = tile.mask[i] == kTexelEmpty ? Vec3f(0.f)
                                                        : khr_texel_to_field(tile.image.rgb(x, y));
            }
        f.add_tile(tile.udim, std::move(texels));
    }
    return f;
}

}  // namespace microsculpt
