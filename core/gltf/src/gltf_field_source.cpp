// core/gltf/src/gltf_field_source.cpp — a loaded mesh's field in DESIGN §4's order: microsculpt's
// attribute, KHR anisotropy (and its texture field, UDIM tiles included), the uv tangent,
// an arbitrary tangent (gltf_field_source.h).
#include "gltf_field_source.h"

#include "field/line_field.h"
#include "field/tangent.h"
#include "field/tangent_frame.h"
#include "util/error.h"

namespace microsculpt {

namespace {

/// The UDIM texture field of a material's tiles: each tile's texture value for value
/// (all of one size), clamped at tile borders. False (with a warning) when a tile has
/// no image or the sizes differ.
bool udim_texture_field(const std::string &path, const Scene &scene, const Mesh &m,
                        const UdimTiles &tiles, const TextureRef &ref, TextureField *out) {
    TextureField f;
    for (const auto &[udim, ti] : tiles) {
        const Texture *tex = ti >= 0 ? &scene.textures[size_t(ti)] : nullptr;
        if (!tex || !tex->image || tex->image->empty() ||
            (!f.empty() && (tex->image->width() != f.width || tex->image->height() != f.height))) {
            warning(path + ": mesh '" + m.name + "': UDIM tile " + std::to_string(udim) +
                    " has no image or another size than the first; the anisotropy "
                    "texture is read as a single tile");
            return false;
        }
        TextureField t = texture_field_from_khr(*tex, ref);
        if (f.empty()) {
            f = std::move(t);
            f.udim = true;
            f.tiles.front().udim = udim;
            f.wrap_s = f.wrap_t = WrapMode::ClampToEdge;
        } else {
            f.add_tile(udim, std::move(t.tiles.front().texels), std::move(t.tiles.front().source));
        }
    }
    *out = std::move(f);
    return true;
}

}  // namespace

void init_field(const std::string &path, const Scene &scene, const UdimTiles *udim,
                const std::vector<Vec3f> *ms_direction, const std::vector<glm::vec1> *ms_strength,
                Mesh *mp) {
    Mesh &m = *mp;
    size_t nv = m.vertex_count();
    m.direction.assign(nv, Vec3f(0.f));
    m.strength.assign(nv, 1.f);
    const Material *mat = m.material >= 0 ? &scene.materials[size_t(m.material)] : nullptr;
    if (ms_direction) {
        // (1) microsculpt's own attribute: groove directions as written.
        m.field_source = FieldSource::MicrosculptAttribute;
        for (size_t i = 0; i < nv; ++i)
            if (!project_to_tangent_plane((*ms_direction)[i], m.normals[i], &m.direction[i]))
                m.direction[i] = arbitrary_tangent(m.normals[i]);
    } else if (mat && mat->has_anisotropy && !m.tangents.empty()) {
        // (2) KHR_materials_anisotropy: the stretch direction in (T, B), converted to
        // grooves.
        m.field_source = FieldSource::KhrAnisotropy;
        const TextureRef &ref = mat->anisotropy_texture;
        const std::vector<Vec2f> &uvs = ref.texcoord == 1 ? m.uv1 : m.uv0;
        const Texture *tex = ref.valid() && (ref.texcoord == 0 || ref.texcoord == 1) && !uvs.empty()
                                 ? &scene.textures[size_t(ref.index)]
                                 : nullptr;
        const KhrRotation rot(mat->anisotropy_rotation);
        for (size_t i = 0; i < nv; ++i) {
            Vec2f d(1.f, 0.f);
            if (tex) {
                Vec4f s = tex->sample(ref.transform(uvs[i]));
                d = decode_khr_direction(Vec2f(s.x, s.y));
                m.strength[i] = s.z;
            }
            TangentFrame f;
            make_tangent_frame(m.normals[i], Vec3f(m.tangents[i]), m.tangents[i].w, &f);
            if (!khr_direction_to_groove(d, rot, f, &m.direction[i]))
                m.direction[i] = arbitrary_tangent(m.normals[i]);
        }
        // The texture is the field (DESIGN §3): it starts as a texture field of the
        // texture's own size and values.
        if (tex && udim && ref.texcoord == 0 && ref.offset == Vec2f(0.f) &&
            ref.scale == Vec2f(1.f) && ref.rotation == 0 &&
            udim_texture_field(path, scene, m, *udim, ref, &m.texture_field)) {
            // The vertex field read from the tile of each vertex's uv.
            for (size_t i = 0; i < nv; ++i) {
                Vec2f d;
                m.texture_field.sample(m.uv0[i], Vec2f(0.f), &d, &m.strength[i]);
                TangentFrame f;
                make_tangent_frame(m.normals[i], Vec3f(m.tangents[i]), m.tangents[i].w, &f);
                if (!khr_direction_to_groove(d, rot, f, &m.direction[i]))
                    m.direction[i] = arbitrary_tangent(m.normals[i]);
            }
        } else if (tex && tex->image && !tex->image->empty()) {
            m.texture_field = texture_field_from_khr(*tex, ref);
        }
    } else if (!m.uv0.empty()) {
        // (3) ∂p/∂u from TEXCOORD_0.
        m.field_source = FieldSource::UvTangent;
        m.direction = uv_tangent_directions(m.positions, m.normals, m.uv0, m.indices);
    } else {
        // (4) a stable arbitrary tangent.
        m.field_source = FieldSource::Arbitrary;
        for (size_t i = 0; i < nv; ++i) m.direction[i] = arbitrary_tangent(m.normals[i]);
    }
    if (ms_strength)
        for (size_t i = 0; i < nv; ++i) m.strength[i] = (*ms_strength)[i].x;
    m.loaded_direction = m.direction;
    m.loaded_strength = m.strength;
    m.field_edited = false;
}

}  // namespace microsculpt
