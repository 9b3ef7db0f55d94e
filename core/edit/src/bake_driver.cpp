// core/edit/src/bake_driver.cpp — the tangent-map bake driver (edit/tangent_map.h): option checks,
// the field source of the mesh (vertex field, unedited KHR data, or a texture field), the
// placement of its triangles on canvases (one wrapped texture, or UDIM tiles by uv centroid:
// field/uv_raster.h), then per canvas the coverage (bake_raster.cpp), the sign and padding
// passes and the encoding (bake_passes.cpp); a texture field is copied texel for texel when the
// bake is its own size and encoding (bake_copies_texels), else baked from its texels at the
// output texel centres. Also find_mesh.
#include "edit/tangent_map.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <map>

#include "bake_canvas.h"
#include "field/line_field.h"
#include "field/tangent.h"
#include "field/udim.h"
#include "render/interaction.h"
#include "util/error.h"
#include "util/limits.h"

namespace microsculpt {

namespace {

std::string mesh_label(const Mesh &m) { return "mesh '" + m.name + "'"; }

/// Runs f on `threads` TBB workers (0: all cores).
template <typename F>
void run_with_threads(int threads, F &&f) {
    if (threads > 0) {
        tbb::task_arena arena(threads);
        arena.execute(f);
    } else {
        f();
    }
}

/// The passes after coverage: signs, padding, encoding; appends the tile to *result.
void finish_canvas(Canvas &cv, const BakeOptions &opts, BakeResult *result) {
    for (uint8_t m : cv.mask) result->covered_texels += m == kTexelCovered;
    if (opts.consistent_signs) choose_signs(cv, opts.size);
    result->padded_texels += pad(cv, opts.size, opts.padding);
    BakedTile tile;
    tile.udim = cv.udim;
    tile.image = encode_canvas(cv, opts.size, opts.encoding);
    tile.mask = std::move(cv.mask);
    cv = Canvas();
    result->tiles.push_back(std::move(tile));
}

/// Whether texture field texel t holds no value: no direction and no strength (the texel a
/// field made from a vertex field has beyond its charts' padding: edit/field_setup.h).
bool texel_has_no_value(const Vec3f &t) { return t.x == 0.f && t.y == 0.f && t.z == 0.f; }

/// The re-encode of a texture field at its own size and encoding (bake_copies_texels): per
/// tile, the field's KHR texels as an export writes them (texture_field_to_khr_image: a texel
/// equal to its loaded value is its source RGB bit for bit) wherever the field has a value or
/// a triangle touches the texel (the UV islands, as field/uv_raster.h maps texel centres; a UDIM
/// tile in its tile-local uvs); the other texels — no value, outside every island — are left to
/// the padding (from the copied texels, as written, without the sign pass) and the neutral
/// texel beyond it.
void copy_texture_field(const Mesh &mesh, const BakeOptions &opts, BakeResult *result) {
    const TextureField &field = mesh.texture_field;
    const int S = opts.size;
    const Vec3f neutral(neutral_texel(TangentEncoding::Khr));
    for (int k = 0; k < field.tile_count(); ++k) {
        const std::vector<Vec2f> local =
            field.udim ? tile_local_uvs(mesh.uv0, field.tile_udim(k)) : std::vector<Vec2f>();
        std::vector<uint8_t> island(size_t(S) * size_t(S), 0);
        for (const TexelPoint &tp :
             map_texel_centres(field.udim ? local : mesh.uv0, mesh.indices, S, S, !field.udim))
            island[tp.texel] = 1;
        const std::vector<Vec3f> &texels = field.tile_texels(k);
        Image img = texture_field_to_khr_image(field, k);
        Canvas cv;
        cv.udim = field.tile_udim(k);
        cv.clear(S);
        uint64_t copied = 0;
        for (int y = 0; y < S; ++y)
            for (int x = 0; x < S; ++x) {
                const size_t i = field.index(x, y);
                if (!island[i] && texel_has_no_value(texels[i])) continue;
                const Vec3f rgb = img.rgb(x, y);
                const Vec2f v = khr_rg_vector(Vec2f(rgb));
                cv.dir[i] =
                    khr_vector_has_direction(v) ? Vec3f(glm::normalize(v), 0.f) : Vec3f(0.f);
                cv.strength[i] = rgb.z;
                cv.mask[i] = kTexelCovered;
                ++copied;
            }
        result->covered_texels += copied;
        result->samples += copied;
        result->padded_texels += pad(cv, S, opts.padding);
        for (int y = 0; y < S; ++y)
            for (int x = 0; x < S; ++x) {
                const size_t i = field.index(x, y);
                if (cv.mask[i] == kTexelEmpty)
                    img.set_rgb(x, y, neutral);
                else if (cv.mask[i] != kTexelCovered)
                    img.set_rgb(x, y, encode_khr(Vec2f(cv.dir[i]), cv.strength[i]));
            }
        BakedTile tile;
        tile.udim = cv.udim;
        tile.image = std::move(img);
        tile.mask = std::move(cv.mask);
        result->tiles.push_back(std::move(tile));
    }
}

/// Bakes a mesh whose field lives in a texture (DESIGN §6): the output texels are mapped
/// to the surface (field/uv_raster.h, TEXCOORD_0 at the output size; a UDIM tile in its own
/// tile-local uvs), the texture field is read at each texel's surface point
/// (field/surface_point.h) exactly as the renderer reads it — after a doubled-angle box filter
/// to the output size when that is smaller — and re-encoded through the frame at the point,
/// then the usual sign pass, padding and encoding.
void bake_texture_field(const Scene &scene, const Mesh &mesh, const BakeOptions &opts,
                        BakeResult *result) {
    const int S = opts.size;
    const TextureField &src = mesh.texture_field;
    const TextureField resampled =
        S < std::max(src.width, src.height)
            ? resample_texture_field(src, std::min(S, src.width), std::min(S, src.height))
            : TextureField();
    const TextureField &field = resampled.empty() ? src : resampled;
    std::vector<Vec4f> generated;
    const std::vector<Vec4f> *tangents = &mesh.tangents;
    if (mesh.tangents.size() != mesh.vertex_count()) {
        generated = generate_tangents(mesh.positions, mesh.normals, mesh.uv0, mesh.indices);
        tangents = &generated;
    }
    const Material &mat = scene.material_of(mesh);
    const KhrRotation mat_rot(mat.anisotropy_rotation);
    const KhrRotation out_rot(opts.relative_to_material_rotation ? mat.anisotropy_rotation
                                                                 : opts.rotation);
    const bool object = opts.encoding == TangentEncoding::Object;
    for (int k = 0; k < field.tile_count(); ++k) {
        // A UDIM tile's texel centres: the uvs moved to the tile's corner, no wrapping.
        const std::vector<Vec2f> local =
            field.udim ? tile_local_uvs(mesh.uv0, field.tile_udim(k)) : std::vector<Vec2f>();
        const std::vector<Vec2f> &uvs = field.udim ? local : mesh.uv0;
        const SurfaceMesh sm =
            surface_mesh(mesh.positions, mesh.normals, *tangents, uvs, mesh.uv1, mesh.indices);
        std::vector<TexelPoint> points = map_texel_centres(uvs, mesh.indices, S, S, !field.udim);
        Canvas cv;
        cv.udim = field.tile_udim(k);
        cv.clear(S);
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, points.size(), 1024),
            [&](const tbb::blocked_range<size_t> &range) {
                for (size_t q = range.begin(); q != range.end(); ++q) {
                    const TexelPoint &tp = points[q];
                    const SurfacePoint sp = surface_point(sm, tp.triangle, tp.bary);
                    const TangentFrame &f = sp.frame;
                    Vec2f d;
                    Float strength;
                    if (field.udim)
                        field.sample_tile(k, sp.uv0, &d, &strength);
                    else
                        field.sample(sp.uv0, sp.uv1, &d, &strength);
                    Vec3f groove;
                    if (!khr_direction_to_groove(d, mat_rot, f, &groove))
                        groove = sp.fallback_groove();
                    cv.dir[tp.texel] =
                        object ? (opts.grooves ? groove : groove_to_stretch(groove, f.n))
                               : Vec3f(groove_to_stored_direction(groove, f, opts.grooves, out_rot),
                                       0.f);
                    cv.strength[tp.texel] = std::clamp(strength, 0.f, 1.f);
                    cv.mask[tp.texel] = kTexelCovered;
                }
            });
        result->samples += points.size();
        finish_canvas(cv, opts, result);
    }
}

}  // namespace

bool bake_copies_texels(const Scene &scene, int mesh_index, const BakeOptions &opts) {
    if (mesh_index < 0 || size_t(mesh_index) >= scene.meshes.size()) return false;
    const Mesh &mesh = scene.meshes[size_t(mesh_index)];
    if (mesh.field_kind() != FieldKind::Texture || opts.field_source != BakeFieldSource::AsRendered)
        return false;
    const TextureField &f = mesh.texture_field;
    const Float mat_rotation = scene.material_of(mesh).anisotropy_rotation;
    return opts.encoding == TangentEncoding::Khr && !opts.grooves && opts.size == f.width &&
           opts.size == f.height && f.mapping.texcoord == 0 && !f.mapping.has_transform() &&
           (opts.relative_to_material_rotation || opts.rotation == mat_rotation) &&
           (!f.udim || opts.udim);
}

BakeResult bake_tangent_map(const Scene &scene, int mesh_index, const BakeOptions &opts) {
    auto t0 = std::chrono::steady_clock::now();
    if (mesh_index < 0 || size_t(mesh_index) >= scene.meshes.size())
        throw Error("bake: mesh index " + std::to_string(mesh_index) + " out of range (" +
                    std::to_string(scene.meshes.size()) + " meshes)");
    const Mesh &mesh = scene.meshes[size_t(mesh_index)];
    if (opts.size < 1 || opts.size > kMaxImageSide)
        throw Error("bake: size " + std::to_string(opts.size) + " must be in 1.." +
                    std::to_string(kMaxImageSide));
    if (opts.supersample < 1 || opts.supersample > kMaxBakeSupersample)
        throw Error("bake: supersample " + std::to_string(opts.supersample) + " must be in 1.." +
                    std::to_string(kMaxBakeSupersample));
    if (opts.padding < 0 || opts.padding > kMaxBakePadding)
        throw Error("bake: padding " + std::to_string(opts.padding) + " must be in 0.." +
                    std::to_string(kMaxBakePadding));
    if (mesh.uv0.empty() || mesh.uv0.size() != mesh.vertex_count())
        throw Error(mesh_label(mesh) + " has no TEXCOORD_0 (UVs); baking needs them");
    MICROSCULPT_CHECK(mesh.normals.size() == mesh.vertex_count());
    MICROSCULPT_CHECK(mesh.direction.size() == mesh.vertex_count());

    if (mesh.field_kind() == FieldKind::Texture &&
        opts.field_source == BakeFieldSource::AsRendered) {
        if (mesh.texture_field.udim && !opts.udim)
            throw Error(mesh_label(mesh) + ": its texture field has " +
                        std::to_string(mesh.texture_field.tile_count()) + " UDIM tiles (" +
                        mesh.texture_field.tile_list() +
                        "); one wrapped texture cannot hold them (bake with --udim)");
        BakeResult result;
        if (bake_copies_texels(scene, mesh_index, opts))
            run_with_threads(opts.threads, [&] { copy_texture_field(mesh, opts, &result); });
        else
            run_with_threads(opts.threads, [&] { bake_texture_field(scene, mesh, opts, &result); });
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return result;
    }

    const std::vector<Vec4f> generated =
        mesh.tangents.size() == mesh.vertex_count()
            ? std::vector<Vec4f>()
            : generate_tangents(mesh.positions, mesh.normals, mesh.uv0, mesh.indices);
    Evaluator ev;
    ev.mesh = &mesh;
    ev.surface = local_surface(mesh, generated.empty() ? nullptr : &generated);
    ev.object = opts.encoding == TangentEncoding::Object;
    ev.grooves = opts.grooves;
    const Material &mat = scene.material_of(mesh);
    ev.out_rot =
        KhrRotation(opts.relative_to_material_rotation ? mat.anisotropy_rotation : opts.rotation);
    if (opts.field_source == BakeFieldSource::AsRendered && mat.has_anisotropy &&
        mesh.field_source == FieldSource::KhrAnisotropy && !mesh.field_edited) {
        ev.khr = true;
        ev.mat_rot = KhrRotation(mat.anisotropy_rotation);
        const TextureRef &ref = mat.anisotropy_texture;
        if (ref.valid() && size_t(ref.index) < scene.textures.size() &&
            (ref.texcoord == 1 ? ev.surface.uv1 : ev.surface.uv0)) {
            ev.texture = &scene.textures[size_t(ref.index)];
            ev.ref = ref;
        }
    }

    // Place every triangle on its canvas (UDIM tile) or on the wrapped texture.
    std::map<int, Canvas> canvases;
    bool skipped_wide = false;
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
        const Vec2f uv[3] = {mesh.uv0[mesh.indices[3 * t]], mesh.uv0[mesh.indices[3 * t + 1]],
                             mesh.uv0[mesh.indices[3 * t + 2]]};
        if (opts.udim) {
            UvPlacement pl;
            const int udim = place_udim(uv, uint32_t(t), &pl);
            if (udim == 0) {
                const Vec2f cen = uv_centroid(uv[0], uv[1], uv[2]);
                throw Error(mesh_label(mesh) + ": triangle " + std::to_string(t) +
                            " has UVs (centroid " + std::to_string(cen.x) + ", " +
                            std::to_string(cen.y) + ") outside the UDIM range " +
                            std::to_string(kUdimFirst) + "-" + std::to_string(kUdimLast) +
                            " (u in [0,10), 1-v in [0,100))");
            }
            Canvas &cv = canvases[udim];
            cv.udim = udim;
            cv.placements.push_back(pl);
        } else {
            Canvas &cv = canvases[kUdimFirst];
            const UvPlaceResult placed = place_repeat(uv, [&](int32_t sx, int32_t sy) {
                cv.placements.push_back(UvPlacement{uint32_t(t), sx, sy});
            });
            skipped_wide |= placed == UvPlaceResult::TooWide;
        }
    }
    if (skipped_wide)
        warning(mesh_label(mesh) +
                ": triangles spanning more than 16 texture repeats were not baked");
    if (opts.udim)
        if (const size_t n = count_udim_straddling(mesh.uv0, mesh.indices))
            warning(mesh_label(mesh) + ": " + std::to_string(n) +
                    " triangle(s) cross a UDIM tile border; each belongs to the tile of its "
                    "uv centroid only (baked and painted there), so the next tile misses its "
                    "part beyond the border");
    if (canvases.empty()) canvases[kUdimFirst].udim = kUdimFirst;

    BakeResult result;
    run_with_threads(opts.threads, [&] {
        for (auto &[udim, cv] : canvases) {
            result.samples += rasterize_canvas(ev, opts, cv);
            finish_canvas(cv, opts, &result);
        }
    });
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

Image bake_mesh_to_image(const Scene &scene, int mesh_index, const BakeOptions &opts) {
    BakeOptions o = opts;
    o.udim = false;
    BakeResult r = bake_tangent_map(scene, mesh_index, o);
    return std::move(r.tiles.front().image);
}

int find_mesh(const Scene &scene, const std::string &name) {
    for (size_t i = 0; i < scene.meshes.size(); ++i)
        if (scene.meshes[i].name == name) return int(i);
    int match = -1, count = 0;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const std::string &n = scene.meshes[i].name;
        size_t slash = n.rfind('/');
        if (slash != std::string::npos && n.compare(0, slash, name) == 0 && slash == name.size()) {
            match = int(i);
            ++count;
        }
    }
    if (count == 1) return match;
    std::string names;
    for (const Mesh &m : scene.meshes) names += (names.empty() ? "" : ", ") + m.name;
    throw Error((scene.path.empty() ? std::string("scene") : scene.path) + ": no mesh named '" +
                name + "'" + (count > 1 ? " (ambiguous: give the primitive, NAME/INDEX)" : "") +
                (names.empty() ? " (the scene has no meshes)" : " (meshes: " + names + ")"));
}

}  // namespace microsculpt
