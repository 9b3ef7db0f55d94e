// core/edit/src/brush.cpp — the brush engine over field samples: a mesh's samples are its welded
// vertices (vertex field) or its texel centres mapped to the surface (texture field,
// field/texel_samples.h). One stamping path serves both: per-view projection of the samples
// into a screen-space grid (through a ViewProjection, scene/camera.h), stamp selection
// (footprint, facing, cached batched visibility, falloff), the tool targets computed in world
// space, light choice for "auto"/"auto_each", the per-stroke reports (edit/stroke_report.h).
// Only the last step — reading and writing a sample's field — depends on where the field
// lives. Parallel loops touch disjoint samples and read only pre-stamp state, so results are
// the same for any thread count.
#include "edit/brush.h"

#include "brush_impl.h"

#include <chrono>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "field/line_field.h"
#include "field/tangent_codec.h"
#include "field/texel_samples.h"
#include "scene/mesh_topology.h"
#include "util/error.h"

namespace microsculpt {

namespace {

/// The texel samples of a texture-field mesh (field/texel_samples.h), in its local space with
/// its material's normal map.
TexelSamples texel_samples_of(const Scene &scene, const Mesh &mesh) {
    const TextureField &tf = mesh.texture_field;
    const std::vector<Vec2f> &raw = tf.mapping.texcoord == 1 ? mesh.uv1 : mesh.uv0;
    if (raw.size() != mesh.vertex_count())
        throw Error("brush: mesh '" + mesh.name + "' has a texture field but no TEXCOORD_" +
                    std::to_string(tf.mapping.texcoord));
    const NormalMapRef normal_map = normal_map_of(scene, scene.material_of(mesh));
    return map_texel_samples(local_surface(mesh), tf, &normal_map);
}

/// Whether `world` is the world geometry of `scene` as it is (one entry per instance, each of
/// its mesh's vertex count): then the engine reads it instead of building its own.
bool same_layout(const std::vector<InstanceGeometry> &world, const Scene &scene) {
    if (world.size() != scene.instances.size()) return false;
    for (size_t i = 0; i < world.size(); ++i) {
        const InstanceGeometry &g = world[i];
        const int mesh = scene.instances[i].mesh;
        if (g.instance != int(i) || g.mesh != mesh || mesh < 0 ||
            size_t(mesh) >= scene.meshes.size() ||
            g.positions.size() != scene.meshes[size_t(mesh)].vertex_count() ||
            g.normals.size() != g.positions.size())
            return false;
    }
    return true;
}

}  // namespace

BrushEngine::Impl::Impl(Scene &s, const SceneQueries &q, const BrushOptions &o)
    : scene(s), queries(q), opts(o) {
    if (opts.grid_cell < 1) throw Error("brush: grid_cell must be >= 1");
    for (const Mesh &m : scene.meshes) {
        if (m.direction.size() != m.vertex_count() || m.normals.size() != m.vertex_count())
            throw Error("brush: mesh '" + m.name + "' has no per-vertex field or normals");
    }
    world = queries.world_geometry();
    if (!world || !same_layout(*world, scene)) {
        own_world = build_world_geometry(scene);
        world = &own_world;
    }
    for (const Instance &inst : scene.instances) {
        Mat3f l(inst.to_world);
        lin.push_back(l);
        inv_lin.push_back(glm::inverse(l));
    }
    topo.reserve(scene.meshes.size());
    for (Mesh &m : scene.meshes) {
        topo.emplace_back(m, opts.weld_tolerance);
        if (m.strength.size() != m.vertex_count()) m.strength.assign(m.vertex_count(), 1.f);
        if (m.loaded_direction.size() != m.vertex_count()) m.loaded_direction = m.direction;
        if (m.loaded_strength.size() != m.vertex_count()) m.loaded_strength = m.strength;
        texels.push_back(m.field_kind() == FieldKind::Texture ? texel_samples_of(scene, m)
                                                              : TexelSamples());
        for (int k = 0; k < m.texture_field.tile_count(); ++k)
            if (m.texture_field.tile_loaded(k).size() != m.texture_field.texel_count())
                m.texture_field.tile_loaded(k) = m.texture_field.tile_texels(k);
        rotation.push_back(KhrRotation(scene.material_of(m).anisotropy_rotation));
        size_t samples = std::max(m.vertex_count(), texels.back().size());
        stamp_mark.emplace_back(samples, 0u);
        stamp_slot.emplace_back(samples, 0u);
        stroke_mark.emplace_back(samples, 0u);
    }
    texel_p.resize(scene.instances.size());
    texel_n.resize(scene.instances.size());
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const TexelSamples &ts = texels[size_t(scene.instances[i].mesh)];
        if (ts.size() == 0) continue;
        const Mat4f &to_world = scene.instances[i].to_world;
        Mat3f nrm = glm::transpose(inv_lin[i]);
        texel_p[i].resize(ts.size());
        texel_n[i].resize(ts.size());
        for (size_t k = 0; k < ts.size(); ++k) {
            texel_p[i][k] = Vec3f(to_world * Vec4f(ts.p[k], 1.f));
            Vec3f nw = nrm * ts.frame[k].n;
            Float len = glm::length(nw);
            texel_n[i][k] = len > 0 ? nw / len : Vec3f(0, 1, 0);
        }
    }
    Bounds3f b = scene.bounds();
    scene_diag = b.empty() ? 1.f : std::max(glm::length(b.diagonal()), 1e-6f);
    ray_eps = 1e-4f * scene_diag;
    candidates = light_candidates(scene, opts.light_select);
}

void BrushEngine::Impl::begin_view(const ViewProjection &projection) {
    proj = &projection;
    const auto *camera = dynamic_cast<const CameraProjection *>(&projection);
    if (camera && grid_camera && *camera == *grid_camera && cell == opts.grid_cell) return;
    grid_camera.reset();
    if (camera) grid_camera = *camera;
    width = projection.width();
    height = projection.height();
    cell = opts.grid_cell;
    grid_w = (width + cell - 1) / cell;
    grid_h = (height + cell - 1) / cell;
    const size_t cells = size_t(grid_w) * size_t(grid_h);
    std::vector<std::vector<int32_t>> cell_of(scene.instances.size());
    std::vector<std::vector<Vec2f>> film_of(scene.instances.size());
    std::vector<uint32_t> count(cells + 1, 0);
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const size_t n_samples = sample_count(i);
        cell_of[i].assign(n_samples, -1);
        film_of[i].resize(n_samples);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n_samples, 4096),
                          [&](const tbb::blocked_range<size_t> &range) {
                              for (size_t k = range.begin(); k != range.end(); ++k) {
                                  uint32_t v = sample_id(i, k);
                                  const Vec3f &p = sample_p(i, v);
                                  Vec2f film;
                                  Float depth;
                                  if (!projection.project(p, &film, &depth)) continue;
                                  if (!(film.x >= 0 && film.x < Float(width) && film.y >= 0 &&
                                        film.y < Float(height)))
                                      continue;
                                  if (!(glm::dot(sample_n(i, v), projection.eye_point(p) - p) > 0))
                                      continue;
                                  int cx = std::min(int(film.x) / cell, grid_w - 1);
                                  int cy = std::min(int(film.y) / cell, grid_h - 1);
                                  cell_of[i][k] = cy * grid_w + cx;
                                  film_of[i][k] = film;
                              }
                          });
        for (int32_t c : cell_of[i])
            if (c >= 0) ++count[size_t(c) + 1];
    }
    for (size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
    cell_start = count;
    entries.resize(cell_start[cells]);
    std::vector<uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        for (size_t k = 0; k < cell_of[i].size(); ++k) {
            int32_t c = cell_of[i][k];
            if (c < 0) continue;
            entries[fill[size_t(c)]++] = GridEntry{film_of[i][k], uint32_t(i), sample_id(i, k)};
        }
    }
    vis.assign(entries.size(), kVisUnknown);
}

void BrushEngine::Impl::resolve_visibility() {
    std::vector<uint32_t> unknown;
    for (const auto &f : footprint)
        if (vis[f.first] == kVisUnknown) unknown.push_back(f.first);
    if (unknown.empty()) return;
    std::vector<ShadowRay> rays(unknown.size());
    std::vector<uint8_t> blocked(unknown.size(), 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, unknown.size(), 1024),
                      [&](const tbb::blocked_range<size_t> &range) {
                          for (size_t j = range.begin(); j != range.end(); ++j) {
                              const GridEntry &e = entries[unknown[j]];
                              const Vec3f &p = sample_p(e.instance, e.sample);
                              Vec3f eye = proj->eye_point(p);
                              Vec3f d = p - eye;
                              Float dist = glm::length(d);
                              ShadowRay &r = rays[j];
                              r.o = eye;
                              r.d = dist > 0 ? d / dist : Vec3f(0, 0, 1);
                              r.tmin = 0;
                              r.tmax =
                                  std::max(0.f, dist - std::max(2e-5f * dist, 1e-5f * scene_diag));
                          }
                      });
    queries.occluded(rays.data(), rays.size(), blocked.data());
    for (size_t j = 0; j < unknown.size(); ++j) vis[unknown[j]] = blocked[j] ? kHidden : kVisible;
}

void BrushEngine::Impl::add_selected(uint32_t entry, Float weight) {
    const GridEntry &e = entries[entry];
    size_t mesh = size_t(scene.instances[e.instance].mesh);
    uint32_t &mark = stamp_mark[mesh][e.sample];
    uint32_t &slot = stamp_slot[mesh][e.sample];
    if (mark == stamp_serial) {
        if (weight > selection[slot].weight) selection[slot] = Selected{entry, weight};
        return;
    }
    mark = stamp_serial;
    slot = uint32_t(selection.size());
    selection.push_back(Selected{entry, weight});
}

BrushEngine::Impl::CellBox BrushEngine::Impl::box_cells(Vec2f lo, Vec2f hi) const {
    return {std::max(int(std::floor(lo.x / Float(cell))), 0),
            std::min(int(std::floor(hi.x / Float(cell))), grid_w - 1),
            std::max(int(std::floor(lo.y / Float(cell))), 0),
            std::min(int(std::floor(hi.y / Float(cell))), grid_h - 1)};
}

BrushEngine::Impl::CellBox BrushEngine::Impl::disc_cells(Vec2f centre, Float radius) const {
    return box_cells(centre - Vec2f(radius), centre + Vec2f(radius));
}

uint64_t BrushEngine::Impl::stroke_work(const Stroke &s) const {
    if (s.tool == Tool::AlignAll || !s.mask.empty()) return entries.size();
    if (s.tool == Tool::Curve) return curve_work(s);
    uint64_t work = 0;
    for (const Stamp &st : lay_stamps(s)) {
        const CellBox b = disc_cells(st.center, s.radius);
        if (b.x0 > b.x1) continue;
        for (int cy = b.y0; cy <= b.y1; ++cy) {
            const size_t row = size_t(cy) * size_t(grid_w);
            work += cell_start[row + size_t(b.x1) + 1] - cell_start[row + size_t(b.x0)];
        }
    }
    return work;
}

void BrushEngine::Impl::select_disc(Vec2f centre, Float radius, Float hardness, Float amplitude) {
    selection.clear();
    footprint.clear();
    ++stamp_serial;
    if (!(amplitude > 0) || entries.empty()) return;
    const CellBox b = disc_cells(centre, radius);
    const Float r2 = radius * radius;
    for (int cy = b.y0; cy <= b.y1; ++cy)
        for (int cx = b.x0; cx <= b.x1; ++cx) {
            size_t c = size_t(cy) * size_t(grid_w) + size_t(cx);
            for (uint32_t e = cell_start[c]; e < cell_start[c + 1]; ++e) {
                Vec2f d = entries[e].film - centre;
                Float d2 = glm::dot(d, d);
                if (d2 < r2) footprint.emplace_back(e, d2);
            }
        }
    resolve_visibility();
    for (const auto &f : footprint) {
        if (vis[f.first] != kVisible) continue;
        Float w = amplitude * brush_falloff(std::sqrt(f.second) / radius, hardness);
        if (w > 0) add_selected(f.first, w);
    }
}

void BrushEngine::Impl::select_all(Float amplitude, const Image *mask) {
    selection.clear();
    footprint.clear();
    ++stamp_serial;
    if (!(amplitude > 0)) return;
    for (uint32_t e = 0; e < entries.size(); ++e) {
        Float w = amplitude;
        if (mask) {
            int x = std::min(int(entries[e].film.x), width - 1);
            int y = std::min(int(entries[e].film.y), height - 1);
            w *= mask->at(x, y, 0);
        }
        if (w > 0) footprint.emplace_back(e, w);
    }
    resolve_visibility();
    for (const auto &f : footprint)
        if (vis[f.first] == kVisible) add_selected(f.first, f.second);
}

LightChoice BrushEngine::Impl::choose_for_selection(LightScore mode) const {
    std::vector<RegionVertex> region;
    size_t cap = size_t(std::max(1, opts.max_score_vertices));
    size_t stride = (selection.size() + cap - 1) / cap;
    stride = std::max<size_t>(stride, 1);
    for (size_t i = 0; i < selection.size(); i += stride) {
        const GridEntry &e = entries[selection[i].entry];
        const size_t mi = size_t(scene.instances[e.instance].mesh);
        const Mesh &mesh = scene.meshes[mi];
        RegionVertex rv;
        rv.p = sample_p(e.instance, e.sample);
        rv.n = sample_n(e.instance, e.sample);
        rv.wo = glm::normalize(proj->eye_point(rv.p) - rv.p);
        Vec3f u;
        if (is_texel(e.instance)) {
            const TexelSamples &ts = texels[mi];
            const Vec3f &t = field_texel(mi, e.sample);
            if (!khr_direction_to_groove(field_texel_direction(t), rotation[mi], ts.frame[e.sample],
                                         &u))
                u = ts.frame[e.sample].t;
            rv.uv0 = ts.uv0[e.sample];
            rv.uv1 = ts.uv1[e.sample];
            rv.strength = t.z;
        } else {
            u = mesh.direction[e.sample];
            if (!mesh.uv0.empty()) rv.uv0 = mesh.uv0[e.sample];
            if (!mesh.uv1.empty()) rv.uv1 = mesh.uv1[e.sample];
            rv.strength = mesh.strength[e.sample];
        }
        if (!project_to_tangent_plane(lin[e.instance] * u, rv.n, &rv.u))
            rv.u = Frame::from_z(rv.n).x;
        rv.weight = selection[i].weight * Float(stride);
        rv.mesh = int(mi);
        rv.vertex = e.sample;
        region.push_back(rv);
    }
    return choose_light(scene, candidates, region, queries, ray_eps, mode);
}

bool BrushEngine::Impl::comb_target(const Vec3f &p, const Vec3f &n, Vec2f dir, Vec3f *out) const {
    Vec2f f0;
    Float depth;
    if (!proj->project(p, &f0, &depth)) return false;
    Vec3f a, b;
    coordinate_system(n, &a, &b);
    Float eps = 1e-3f * std::min(depth, scene_diag);
    Vec2f fa, fb;
    if (!proj->project(p + eps * a, &fa, nullptr) || !proj->project(p + eps * b, &fb, nullptr))
        return false;
    Vec2f ja = (fa - f0) / eps, jb = (fb - f0) / eps;  // columns of the Jacobian
    Float det = ja.x * jb.y - jb.x * ja.y;
    Float scale = glm::dot(ja, ja) + glm::dot(jb, jb);
    if (!(std::abs(det) > 1e-6f * scale)) return false;
    Float x = (dir.x * jb.y - jb.x * dir.y) / det;
    Float y = (ja.x * dir.y - dir.x * ja.y) / det;
    Vec3f t = x * a + y * b;
    Float len = glm::length(t);
    if (!(len > 0)) return false;
    *out = t / len;
    return true;
}

void BrushEngine::Impl::write_group(Mesh &mesh, const MeshTopology &t, uint32_t r, const Vec3f &u) {
    for (const uint32_t *c = t.copies_begin(r); c != t.copies_end(r); ++c)
        mesh.direction[*c] = mesh.normals[*c] == mesh.normals[r]
                                 ? u
                                 : blend_direction(mesh.direction[*c], u, mesh.normals[*c], 1.f);
}

void BrushEngine::Impl::blend_toward(size_t instance, uint32_t s, const Vec3f &target_world,
                                     Float w) {
    const size_t mi = size_t(scene.instances[instance].mesh);
    Mesh &mesh = scene.meshes[mi];
    Vec3f local = inv_lin[instance] * target_world;
    if (!is_texel(instance)) {
        Vec3f u = blend_direction(mesh.direction[s], local, mesh.normals[s], w);
        write_group(mesh, topo[mi], s, u);
        return;
    }
    const TexelSamples &ts = texels[mi];
    const TangentFrame &f = ts.frame[s];
    Vec3f groove;
    if (!project_to_tangent_plane(local, f.n, &groove)) return;
    Vec2f target = doubled_angle(groove_to_khr_direction(groove, rotation[mi], f));
    Vec3f &t = field_texel(mi, s);
    Vec2f c = blend_doubled(Vec2f(t.x, t.y), target, w);
    t.x = c.x;
    t.y = c.y;
}

void BrushEngine::Impl::erase_sample(size_t instance, uint32_t s, Float w) {
    const size_t mi = size_t(scene.instances[instance].mesh);
    Mesh &mesh = scene.meshes[mi];
    if (is_texel(instance)) {
        TextureField &tf = mesh.texture_field;
        const int tile = texels[mi].tile[s];
        const uint32_t i = texels[mi].texel[s];
        Vec3f &t = tf.tile_texels(tile)[i];
        const Vec3f &l = tf.tile_loaded(tile)[i];
        if (w >= 1) {
            t = l;
            return;
        }
        Vec2f c = glm::dot(Vec2f(l.x, l.y), Vec2f(l.x, l.y)) > 0
                      ? blend_doubled(Vec2f(t.x, t.y), Vec2f(l.x, l.y), w)
                      : lerp(w, Vec2f(t.x, t.y), Vec2f(l.x, l.y));
        t = Vec3f(c, lerp(w, t.z, l.z));
        return;
    }
    const MeshTopology &t = topo[mi];
    for (const uint32_t *c = t.copies_begin(s); c != t.copies_end(s); ++c) {
        if (w >= 1) {
            mesh.direction[*c] = mesh.loaded_direction[*c];
            mesh.strength[*c] = mesh.loaded_strength[*c];
        } else {
            mesh.direction[*c] =
                blend_direction(mesh.direction[*c], mesh.loaded_direction[*c], mesh.normals[*c], w);
            mesh.strength[*c] = lerp(w, mesh.strength[*c], mesh.loaded_strength[*c]);
        }
    }
}

void BrushEngine::Impl::paint_strength(size_t instance, uint32_t s, Float w, Float value) {
    const size_t mi = size_t(scene.instances[instance].mesh);
    Mesh &mesh = scene.meshes[mi];
    if (is_texel(instance)) {
        Float &z = field_texel(mi, s).z;
        z = w >= 1 ? value : lerp(w, z, value);
        return;
    }
    const MeshTopology &t = topo[mi];
    for (const uint32_t *c = t.copies_begin(s); c != t.copies_end(s); ++c)
        mesh.strength[*c] = w >= 1 ? value : lerp(w, mesh.strength[*c], value);
}

bool BrushEngine::Impl::smooth_target(size_t instance, uint32_t s, Vec3f *vertex_avg,
                                      Vec2f *texel_avg) {
    const size_t mi = size_t(scene.instances[instance].mesh);
    Mesh &mesh = scene.meshes[mi];
    if (!is_texel(instance)) {
        MeshTopology &t = topo[mi];
        t.build_rings(mesh);
        return ring_average(mesh, t, s, vertex_avg);
    }
    const TexelSamples &ts = texels[mi];
    const TextureField &tf = mesh.texture_field;
    const int x = int(ts.texel[s] % uint32_t(tf.width)), y = int(ts.texel[s] / uint32_t(tf.width));
    // Neighbours within the sample's own UDIM tile (and chart).
    const std::vector<Vec3f> &tile = tf.tile_texels(ts.tile[s]);
    const size_t tile_base = size_t(ts.tile[s]) * tf.texel_count();
    Vec2f sum(0.f);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            if (!dx && !dy) continue;
            int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= tf.width || ny >= tf.height) continue;
            int32_t j = ts.of_texel[tile_base + tf.index(nx, ny)];
            if (j < 0 || ts.chart[size_t(j)] != ts.chart[s]) continue;
            const Vec3f &t = tile[tf.index(nx, ny)];
            sum += Vec2f(t.x, t.y);
        }
    Float len = glm::length(sum);
    if (!(len > 1e-6f)) return false;
    *texel_avg = sum / len;
    return true;
}

void BrushEngine::Impl::apply_sample(const Stroke &s, const Stamp *stamp,
                                     const LightCandidate *light, const Selected &sel) {
    const GridEntry &e = entries[sel.entry];
    const uint32_t r = e.sample;
    const Float w = sel.weight;
    const Vec3f &p = sample_p(e.instance, r);
    const Vec3f &n = sample_n(e.instance, r);
    switch (s.tool) {
    case Tool::Highlight:
    case Tool::AlignAll:
    case Tool::Suppress: {
        Vec3f wi;
        if (!light || !candidate_direction(scene, *light, p, &wi)) return;
        Vec3f h = wi + glm::normalize(proj->eye_point(p) - p);
        if (!(glm::dot(h, h) > 1e-12f)) return;
        Vec3f target;
        if (!ideal_direction(n, glm::normalize(h), &target)) return;
        if (s.tool == Tool::Suppress) target = rotate_90(target, n);
        blend_toward(e.instance, r, target, w);
        return;
    }
    case Tool::Comb: {
        Vec3f target;
        if (!stamp || !comb_target(p, n, stamp->direction, &target)) return;
        blend_toward(e.instance, r, target, w);
        return;
    }
    case Tool::Erase: erase_sample(e.instance, r, w); return;
    case Tool::Strength: paint_strength(e.instance, r, w, s.value); return;
    case Tool::Smooth: return;  // serial, see smooth_selection()
    case Tool::Curve: return;   // solved, not stamped (curve_run.cpp)
    }
}

void BrushEngine::Impl::smooth_selection() {
    for (const Selected &sel : selection) {
        const GridEntry &e = entries[sel.entry];
        const size_t mi = size_t(scene.instances[e.instance].mesh);
        Mesh &mesh = scene.meshes[mi];
        const uint32_t r = e.sample;
        Vec3f avg;
        Vec2f tavg;
        if (!smooth_target(e.instance, r, &avg, &tavg)) continue;
        if (is_texel(e.instance)) {
            Vec3f &t = field_texel(mi, r);
            Vec2f c = blend_doubled(Vec2f(t.x, t.y), tavg, sel.weight);
            t.x = c.x;
            t.y = c.y;
        } else {
            write_group(mesh, topo[mi], r,
                        blend_direction(mesh.direction[r], avg, mesh.normals[r], sel.weight));
        }
    }
}

void BrushEngine::Impl::apply_selection(const Stroke &s, const Stamp *stamp,
                                        const LightCandidate *light, size_t *vertices,
                                        size_t *texels_touched) {
    if (selection.empty()) return;
    if (s.tool == Tool::Smooth) {
        smooth_selection();
    } else {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, selection.size(), 64),
                          [&](const tbb::blocked_range<size_t> &range) {
                              for (size_t i = range.begin(); i != range.end(); ++i)
                                  apply_sample(s, stamp, light, selection[i]);
                          });
    }
    for (const Selected &sel : selection) {
        const GridEntry &e = entries[sel.entry];
        const size_t mi = size_t(scene.instances[e.instance].mesh);
        scene.meshes[mi].field_edited = true;
        if (is_texel(e.instance)) {
            if (stroke_mark[mi][e.sample] != stroke_serial) {
                stroke_mark[mi][e.sample] = stroke_serial;
                ++*texels_touched;
            }
            continue;
        }
        const MeshTopology &t = topo[mi];
        for (const uint32_t *c = t.copies_begin(e.sample); c != t.copies_end(e.sample); ++c)
            if (stroke_mark[mi][*c] != stroke_serial) {
                stroke_mark[mi][*c] = stroke_serial;
                ++*vertices;
            }
    }
}

StrokeReport BrushEngine::Impl::run_stroke(const Stroke &s, const StrokeView &view, int view_index,
                                           int stroke_index) {
    auto t0 = std::chrono::steady_clock::now();
    ++stroke_serial;
    StrokeReport rep;
    rep.view = view_index;
    rep.stroke = stroke_index;
    rep.view_name = view.name;
    rep.tool = s.tool;
    rep.uses_light = tool_uses_light(s.tool);
    rep.light_kind = s.light.kind;

    LightCandidate fixed;
    const LightCandidate *light = nullptr;
    const bool is_auto = rep.uses_light && is_chosen(s.light.kind);
    const LightScore mode =
        s.light.kind == StrokeLight::Kind::Brightest ? LightScore::Aligned : LightScore::Current;
    const bool each = rep.uses_light && s.light.kind == StrokeLight::Kind::AutoEach;
    if (rep.uses_light && s.light.kind == StrokeLight::Kind::Index) {
        fixed = candidates[size_t(s.light.index)];
        light = &fixed;
        rep.light = s.light.index;
        rep.light_used = fixed;
    } else if (rep.uses_light && s.light.kind == StrokeLight::Kind::Direction) {
        fixed = direction_candidate(s.light.direction);
        light = &fixed;
        rep.light_used = fixed;
    }
    // "auto", "brightest": chosen at the first stamp with a region; "auto_each": at
    // every stamp.
    auto pick = [&]() {
        if (!is_auto || selection.empty()) return;
        if (light && !each) return;
        LightChoice c = choose_for_selection(mode);
        if (c.best < 0) return;
        if (rep.light < 0) {
            rep.choice = c;
            rep.light = c.best;
            rep.light_used = candidates[size_t(c.best)];
        } else if (c.best != rep.light) {
            ++rep.light_switches;
        }
        fixed = candidates[size_t(c.best)];
        light = &fixed;
    };

    if (s.tool == Tool::AlignAll || !s.mask.empty()) {
        select_all(s.strength, s.mask.empty() ? nullptr : &s.mask);
        rep.footprint_samples += selection.size();
        pick();
        apply_selection(s, nullptr, light, &rep.vertices_touched, &rep.texels_touched);
        rep.stamps = 1;
    } else {
        std::vector<Stamp> stamps = lay_stamps(s);
        for (const Stamp &st : stamps) {
            select_disc(st.center, s.radius, s.hardness, s.strength * st.pressure);
            rep.footprint_samples += selection.size();
            pick();
            apply_selection(s, &st, light, &rep.vertices_touched, &rep.texels_touched);
        }
        rep.stamps = stamps.size();
    }
    rep.seconds = seconds_since(t0);
    return rep;
}

void BrushEngine::Impl::run_view(const StrokeView &view, const ViewProjection &projection,
                                 int view_index, std::vector<StrokeReport> *reports, bool finish) {
    check_view_lights(view, scene);
    if (projection.width() != view.width || projection.height() != view.height)
        throw Error(view.where + ": the projection is " + std::to_string(projection.width()) + "x" +
                    std::to_string(projection.height()) + " but the view is " +
                    std::to_string(view.width) + "x" + std::to_string(view.height));
    in_arena([&] {
        begin_view(projection);
        // The work budget, for every stroke of the view before any of them edits.
        for (const Stroke &s : view.strokes) {
            const uint64_t work = stroke_work(s);
            if (work > kMaxStrokeWork)
                throw Error(s.where + ": the stroke would visit about " + std::to_string(work) +
                            " samples (its stamps times the samples "
                            "under the brush), more than the budget of " +
                            std::to_string(kMaxStrokeWork) +
                            "; use a smaller radius or a larger spacing");
        }
        for (size_t i = 0; i < view.strokes.size(); ++i) {
            const Stroke &s = view.strokes[i];
            if (s.tool == Tool::Curve) {
                collect_curve(s, view, view_index, int(i), reports);
                continue;
            }
            solve_curves(reports);
            reports->push_back(run_stroke(s, view, view_index, int(i)));
        }
        if (finish) solve_curves(reports);
    });
    proj = nullptr;
}

BrushEngine::BrushEngine(Scene &scene, const SceneQueries &queries, const BrushOptions &opts)
    : m_impl(std::make_unique<Impl>(scene, queries, opts)) {}

BrushEngine::~BrushEngine() = default;

std::vector<StrokeReport> BrushEngine::apply(const StrokeFile &file) {
    // A file resolve_strokes() has seen is used as it is (the CLI and Python resolve once,
    // before anything is edited); an unresolved one is resolved here, on a copy.
    StrokeFile copy;
    if (!file.resolved) {
        copy = file;
        resolve_strokes(&copy, m_impl->scene);
    }
    const StrokeFile &resolved = file.resolved ? file : copy;
    std::vector<StrokeReport> all;
    try {
        for (size_t v = 0; v < resolved.views.size(); ++v) {
            const StrokeView &view = resolved.views[v];
            CameraProjection projection(view.camera, view.width, view.height);
            m_impl->run_view(view, projection, int(v), &all, v + 1 == resolved.views.size());
        }
    } catch (...) {
        m_impl->pending_curves.clear();  // a run of curves that failed changes nothing
        throw;
    }
    return all;
}

std::vector<StrokeReport> BrushEngine::apply_view(const StrokeView &view,
                                                  const ViewProjection &projection,
                                                  int view_index) {
    std::vector<StrokeReport> reports;
    try {
        m_impl->run_view(view, projection, view_index, &reports, true);
    } catch (...) {
        m_impl->pending_curves.clear();
        throw;
    }
    return reports;
}

const std::vector<LightCandidate> &BrushEngine::candidates() const { return m_impl->candidates; }

const std::vector<InstanceGeometry> &BrushEngine::world() const { return *m_impl->world; }

}  // namespace microsculpt
