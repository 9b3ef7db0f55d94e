// core/field_setup.cpp — field kinds per mesh (field_setup.h): parsing the choice, the
// DESIGN §3 default with uv-overlap detection, and the conversions vertex → texture (the
// baker), texture → texture (resampling) and texture → vertex.
#include "core/field_setup.h"

#include <cstdio>

#include "core/error.h"
#include "core/tangent.h"
#include "core/tangent_frame.h"
#include "core/tangent_map.h"

namespace microsculpt {

namespace {

constexpr double kOverlapTolerance = 1e-3;

std::string mesh_label(const Mesh &m) { return "mesh '" + m.name + "'"; }

bool has_uvs(const Mesh &m) {
    return m.uv0.size() == m.vertex_count() && m.vertex_count() > 0;
}

/// True when some triangle's uv centroid lies outside the 0–1 square (UDIM layouts).
bool spans_udim_tiles(const Mesh &m) {
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        Vec2f c = (m.uv0[m.indices[t]] + m.uv0[m.indices[t + 1]] + m.uv0[m.indices[t + 2]]) / 3.f;
        if (!(c.x >= 0 && c.x <= 1 && c.y >= 0 && c.y <= 1)) return true;
    }
    return false;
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
        bool digits = !n.empty() && n.size() <= 9 &&
                      n.find_first_not_of("0123456789") == std::string::npos;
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
    if (has_uvs(m)) p.overlap = measure_uv_overlap(m.uv0, m.indices);
    switch (choice.mode) {
    case FieldChoice::Mode::Vertex:
        p.reason = "asked for";
        return p;
    case FieldChoice::Mode::Texture:
        p.kind = FieldKind::Texture;
        p.size = size;
        p.reason = has_uvs(m) ? "asked for" : "no TEXCOORD_0";
        return p;
    case FieldChoice::Mode::Default: break;
    }
    if (!has_uvs(m)) {
        p.reason = "no TEXCOORD_0";
        return p;
    }
    if (khr == 0 && spans_udim_tiles(m)) {
        // A texture field is one tile addressed like a KHR texture (REPEAT): charts in
        // other UDIM tiles would share its texels.
        p.reason = "uvs span several UDIM tiles";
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
    p.reason = khr > 0 ? "KHR anisotropy texture" : "non-overlapping uvs";
    return p;
}

void apply_field_choice(Scene &scene, const FieldChoice &choice) {
    std::vector<FieldPlan> plans;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        plans.push_back(plan_field(scene, int(i), choice));
        const Mesh &m = scene.meshes[i];
        if (plans.back().kind == FieldKind::Texture && !has_uvs(m) &&
            m.texture_field.empty())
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
        if (m.texture_field.empty())
            m.texture_field = make_texture_field(scene, int(i), p.size);
        else if (m.texture_field.width != p.size || m.texture_field.height != p.size)
            m.texture_field = resample_texture_field(m.texture_field, p.size, p.size);
    }
}

TextureField make_texture_field(const Scene &scene, int mi, int size) {
    BakeOptions o;
    o.size = size;
    o.encoding = TangentEncoding::Khr;
    o.relative_to_material_rotation = true;
    o.supersample = 2;
    o.padding = 4;
    BakeResult r = bake_tangent_map(scene, mi, o);
    const BakedTile &tile = r.tiles.front();
    TextureField f;
    f.width = f.height = size;
    f.texels.resize(size_t(size) * size_t(size));
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            size_t i = f.index(x, y);
            f.texels[i] = tile.mask[i] == kTexelEmpty ? Vec3f(0.f)
                                                      : khr_texel_to_field(tile.image.rgb(x, y));
        }
    f.loaded = f.texels;
    return f;
}

TextureField resample_texture_field(const TextureField &f, int w, int h) {
    MICROSCULPT_CHECK(!f.empty() && w > 0 && h > 0);
    TextureField out;
    out.width = w;
    out.height = h;
    out.mapping = f.mapping;
    out.wrap_s = f.wrap_s;
    out.wrap_t = f.wrap_t;
    out.nearest = f.nearest;
    out.texels.resize(size_t(w) * size_t(h));
    const double sx = double(f.width) / w, sy = double(f.height) / h;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Vec3f v(0.f);
            if (sx > 1 || sy > 1) {
                // Box filter over the old texels whose centres fall in this texel.
                int x0 = int(std::floor(x * sx)), x1 = std::max(x0 + 1, int(std::floor((x + 1) * sx)));
                int y0 = int(std::floor(y * sy)), y1 = std::max(y0 + 1, int(std::floor((y + 1) * sy)));
                x1 = std::min(x1, f.width);
                y1 = std::min(y1, f.height);
                for (int j = y0; j < y1; ++j)
                    for (int i = x0; i < x1; ++i) v += f.texels[f.index(i, j)];
                v /= Float((x1 - x0) * (y1 - y0));
            } else {
                Vec2f uv((x + 0.5f) / Float(w), (y + 0.5f) / Float(h));
                TexelLookup l = texel_lookup(uv, f.width, f.height, f.wrap_s, f.wrap_t, f.nearest);
                Vec3f top = (1.f - l.fx) * f.texels[f.index(l.x0, l.y0)] +
                            l.fx * f.texels[f.index(l.x1, l.y0)];
                Vec3f bottom = (1.f - l.fx) * f.texels[f.index(l.x0, l.y1)] +
                               l.fx * f.texels[f.index(l.x1, l.y1)];
                v = (1.f - l.fy) * top + l.fy * bottom;
            }
            Vec2f d;
            Vec2f dv(v.x, v.y);
            out.texels[out.index(x, y)] =
                half_angle(dv, &d) ? Vec3f(doubled_angle(d), v.z) : Vec3f(0.f, 0.f, v.z);
        }
    out.loaded = out.texels;
    return out;
}

}  // namespace microsculpt
