// core/brush.cpp — the brush engine: per-view projection of the welded vertices into a
// screen-space grid, stamp selection (footprint, facing, cached batched visibility,
// falloff), the tool kernels (highlight, align_all, suppress, comb, smooth, erase,
// strength) applied in local space, light choice for "auto"/"auto_each", the per-stroke
// reports and their one-line summaries. Parallel loops touch disjoint vertices and read
// only pre-stamp state, so results are the same for any thread count.
#include "core/brush.h"

#include <chrono>
#include <cstdio>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/error.h"
#include "core/field.h"
#include "core/line_field.h"

namespace microsculpt {

CameraProjection::CameraProjection(const Camera &camera, int width, int height)
    : m_eye(camera.eye), m_width(width), m_height(height) {
    camera.basis(&m_right, &m_up, &m_forward);
    m_tan_half = std::tan(0.5f * camera.yfov);
    m_aspect = Float(width) / Float(height);
}

bool CameraProjection::project(const Vec3f &p, Vec2f *film, Float *depth) const {
    // The arithmetic of Camera::project, with the basis computed once.
    Vec3f d = p - m_eye;
    Float z = glm::dot(d, m_forward);
    if (!(z > 0)) return false;
    Float sx = glm::dot(d, m_right) / (z * m_tan_half * m_aspect);
    Float sy = glm::dot(d, m_up) / (z * m_tan_half);
    *film = Vec2f((sx + 1.f) * 0.5f * Float(m_width), (1.f - sy) * 0.5f * Float(m_height));
    if (depth) *depth = z;
    return true;
}

namespace {

/// A welded vertex of one instance that faces the eye and lands inside the image.
struct GridEntry {
    Vec2f film;
    uint32_t instance;
    uint32_t vertex;  ///< the weld group's representative
};

enum : uint8_t { kVisUnknown = 0, kVisible = 1, kHidden = 2 };

struct Selected {
    uint32_t entry;
    Float weight;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct BrushEngine::Impl {
    Scene &scene;
    const SceneQueries &queries;
    BrushOptions opts;
    std::vector<InstanceGeometry> world;
    std::vector<Mat3f> lin, inv_lin;  // per instance
    std::vector<MeshTopology> topo;   // per mesh
    std::vector<std::vector<uint32_t>> stamp_mark, stamp_slot, stroke_mark;  // per mesh
    std::vector<LightCandidate> candidates;
    Float scene_diag = 1.f, ray_eps = 1e-4f;
    uint32_t stamp_serial = 0, stroke_serial = 0;

    // The current view.
    const ViewProjection *proj = nullptr;
    int width = 0, height = 0, cell = 8, grid_w = 0, grid_h = 0;
    std::vector<uint32_t> cell_start;
    std::vector<GridEntry> entries;
    std::vector<uint8_t> vis;

    // Scratch of the current stamp.
    std::vector<Selected> selection;
    std::vector<std::pair<uint32_t, Float>> footprint;  // (entry, d² or weight)

    Impl(Scene &s, const SceneQueries &q, const BrushOptions &o)
        : scene(s), queries(q), opts(o) {
        if (opts.grid_cell < 1) throw Error("brush: grid_cell must be >= 1");
        for (const Mesh &m : scene.meshes) {
            if (m.direction.size() != m.vertex_count() || m.normals.size() != m.vertex_count())
                throw Error("brush: mesh '" + m.name + "' has no per-vertex field or normals");
        }
        world = build_world_geometry(scene);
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
            stamp_mark.emplace_back(m.vertex_count(), 0u);
            stamp_slot.emplace_back(m.vertex_count(), 0u);
            stroke_mark.emplace_back(m.vertex_count(), 0u);
        }
        Bounds3f b = scene.bounds();
        scene_diag = b.empty() ? 1.f : std::max(glm::length(b.diagonal()), 1e-6f);
        ray_eps = 1e-4f * scene_diag;
        candidates = light_candidates(scene, opts.light_select);
    }

    // ---- views ---------------------------------------------------------------------

    /// Projects every welded vertex once and buckets the visible-side ones into the grid.
    void begin_view(const ViewProjection &projection) {
        proj = &projection;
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
            const InstanceGeometry &g = world[i];
            const std::vector<uint32_t> &reps = topo[size_t(g.mesh)].representatives();
            cell_of[i].assign(reps.size(), -1);
            film_of[i].resize(reps.size());
            tbb::parallel_for(tbb::blocked_range<size_t>(0, reps.size(), 4096),
                              [&](const tbb::blocked_range<size_t> &range) {
                for (size_t k = range.begin(); k != range.end(); ++k) {
                    uint32_t v = reps[k];
                    const Vec3f &p = g.positions[v];
                    Vec2f film;
                    Float depth;
                    if (!projection.project(p, &film, &depth)) continue;
                    if (!(film.x >= 0 && film.x < Float(width) && film.y >= 0 &&
                          film.y < Float(height)))
                        continue;
                    if (!(glm::dot(g.normals[v], projection.eye_point(p) - p) > 0)) continue;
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
            const std::vector<uint32_t> &reps = topo[size_t(world[i].mesh)].representatives();
            for (size_t k = 0; k < reps.size(); ++k) {
                int32_t c = cell_of[i][k];
                if (c < 0) continue;
                entries[fill[size_t(c)]++] = GridEntry{film_of[i][k], uint32_t(i), reps[k]};
            }
        }
        vis.assign(entries.size(), kVisUnknown);
    }

    /// Fills the visibility of the listed entries that are still unknown (one batch).
    void resolve_visibility() {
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
                const Vec3f &p = world[e.instance].positions[e.vertex];
                Vec3f eye = proj->eye_point(p);
                Vec3f d = p - eye;
                Float dist = glm::length(d);
                ShadowRay &r = rays[j];
                r.o = eye;
                r.d = dist > 0 ? d / dist : Vec3f(0, 0, 1);
                r.tmin = 0;
                r.tmax = std::max(0.f, dist - std::max(2e-5f * dist, 1e-5f * scene_diag));
            }
        });
        queries.occluded(rays.data(), rays.size(), blocked.data());
        for (size_t j = 0; j < unknown.size(); ++j)
            vis[unknown[j]] = blocked[j] ? kHidden : kVisible;
    }

    /// Adds (entry, weight) to the stamp's selection, one slot per mesh vertex: when
    /// another instance of the same mesh already selected that vertex, the larger weight
    /// wins (the earlier one on ties).
    void add_selected(uint32_t entry, Float weight) {
        const GridEntry &e = entries[entry];
        size_t mesh = size_t(scene.instances[e.instance].mesh);
        uint32_t &mark = stamp_mark[mesh][e.vertex];
        uint32_t &slot = stamp_slot[mesh][e.vertex];
        if (mark == stamp_serial) {
            if (weight > selection[slot].weight) selection[slot] = Selected{entry, weight};
            return;
        }
        mark = stamp_serial;
        slot = uint32_t(selection.size());
        selection.push_back(Selected{entry, weight});
    }

    void select_disc(Vec2f centre, Float radius, Float hardness, Float amplitude) {
        selection.clear();
        footprint.clear();
        ++stamp_serial;
        if (!(amplitude > 0) || entries.empty()) return;
        int x0 = int(std::floor((centre.x - radius) / Float(cell)));
        int x1 = int(std::floor((centre.x + radius) / Float(cell)));
        int y0 = int(std::floor((centre.y - radius) / Float(cell)));
        int y1 = int(std::floor((centre.y + radius) / Float(cell)));
        x0 = std::max(x0, 0);
        y0 = std::max(y0, 0);
        x1 = std::min(x1, grid_w - 1);
        y1 = std::min(y1, grid_h - 1);
        const Float r2 = radius * radius;
        for (int cy = y0; cy <= y1; ++cy)
            for (int cx = x0; cx <= x1; ++cx) {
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

    /// Every entry with its weight (mask: amplitude × mask value at its pixel).
    void select_all(Float amplitude, const Image *mask) {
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

    // ---- lights --------------------------------------------------------------------

    LightChoice choose_for_selection(LightScore mode) const {
        std::vector<RegionVertex> region;
        size_t cap = size_t(std::max(1, opts.max_score_vertices));
        size_t stride = (selection.size() + cap - 1) / cap;
        stride = std::max<size_t>(stride, 1);
        for (size_t i = 0; i < selection.size(); i += stride) {
            const GridEntry &e = entries[selection[i].entry];
            const InstanceGeometry &g = world[e.instance];
            const Mesh &mesh = scene.meshes[size_t(g.mesh)];
            RegionVertex rv;
            rv.p = g.positions[e.vertex];
            rv.n = g.normals[e.vertex];
            rv.wo = glm::normalize(proj->eye_point(rv.p) - rv.p);
            Vec3f u = lin[e.instance] * mesh.direction[e.vertex];
            if (!project_to_tangent_plane(u, rv.n, &rv.u)) rv.u = Frame::from_z(rv.n).x;
            rv.weight = selection[i].weight * Float(stride);
            rv.mesh = g.mesh;
            rv.vertex = e.vertex;
            region.push_back(rv);
        }
        return choose_light(scene, candidates, region, queries, ray_eps, mode);
    }

    // ---- tools ---------------------------------------------------------------------

    /// The surface tangent at p whose screen image runs along `dir` (pixels).
    bool comb_target(const Vec3f &p, const Vec3f &n, Vec2f dir, Vec3f *out) const {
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

    /// Gives every copy of representative r the direction u (projected onto the copy's
    /// tangent plane when its normal differs), so an edit never opens a seam.
    void write_group(Mesh &mesh, const MeshTopology &t, uint32_t r, const Vec3f &u) {
        for (const uint32_t *c = t.copies_begin(r); c != t.copies_end(r); ++c)
            mesh.direction[*c] = mesh.normals[*c] == mesh.normals[r]
                                     ? u
                                     : blend_direction(mesh.direction[*c], u, mesh.normals[*c],
                                                       1.f);
    }

    /// Blends representative r toward the world-space target line and writes its group.
    void blend_group(size_t mesh_index, size_t instance, uint32_t r, const Vec3f &target_world,
                     Float w) {
        Mesh &mesh = scene.meshes[mesh_index];
        Vec3f local = inv_lin[instance] * target_world;
        Vec3f u = blend_direction(mesh.direction[r], local, mesh.normals[r], w);
        write_group(mesh, topo[mesh_index], r, u);
    }

    void apply_vertex(const Stroke &s, const Stamp *stamp, const LightCandidate *light,
                      const Selected &sel) {
        const GridEntry &e = entries[sel.entry];
        const size_t mi = size_t(scene.instances[e.instance].mesh);
        Mesh &mesh = scene.meshes[mi];
        const MeshTopology &t = topo[mi];
        const uint32_t r = e.vertex;
        const Float w = sel.weight;
        const InstanceGeometry &g = world[e.instance];
        const Vec3f &p = g.positions[r];
        const Vec3f &n = g.normals[r];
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
            blend_group(mi, e.instance, r, target, w);
            return;
        }
        case Tool::Comb: {
            Vec3f target;
            if (!stamp || !comb_target(p, n, stamp->direction, &target)) return;
            blend_group(mi, e.instance, r, target, w);
            return;
        }
        case Tool::Erase:
            for (const uint32_t *c = t.copies_begin(r); c != t.copies_end(r); ++c) {
                if (w >= 1) {
                    mesh.direction[*c] = mesh.loaded_direction[*c];
                    mesh.strength[*c] = mesh.loaded_strength[*c];
                } else {
                    mesh.direction[*c] = blend_direction(mesh.direction[*c],
                                                         mesh.loaded_direction[*c],
                                                         mesh.normals[*c], w);
                    mesh.strength[*c] = lerp(w, mesh.strength[*c], mesh.loaded_strength[*c]);
                }
            }
            return;
        case Tool::Strength:
            for (const uint32_t *c = t.copies_begin(r); c != t.copies_end(r); ++c)
                mesh.strength[*c] = w >= 1 ? s.value : lerp(w, mesh.strength[*c], s.value);
            return;
        case Tool::Smooth: return;  // serial, see smooth_selection()
        }
    }

    /// Gauss–Seidel sweep toward the 1-ring average, in selection order.
    void smooth_selection() {
        for (const Selected &sel : selection) {
            const GridEntry &e = entries[sel.entry];
            const size_t mi = size_t(scene.instances[e.instance].mesh);
            Mesh &mesh = scene.meshes[mi];
            MeshTopology &t = topo[mi];
            t.build_rings(mesh);
            const uint32_t r = e.vertex;
            Vec3f avg;
            if (!ring_average(mesh, t, r, &avg)) continue;
            write_group(mesh, t, r,
                        blend_direction(mesh.direction[r], avg, mesh.normals[r], sel.weight));
        }
    }

    /// Applies the current selection with one stamp's data; returns vertices newly
    /// touched in this stroke.
    size_t apply_selection(const Stroke &s, const Stamp *stamp, const LightCandidate *light) {
        if (selection.empty()) return 0;
        if (s.tool == Tool::Smooth) {
            smooth_selection();
        } else {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, selection.size(), 64),
                              [&](const tbb::blocked_range<size_t> &range) {
                for (size_t i = range.begin(); i != range.end(); ++i)
                    apply_vertex(s, stamp, light, selection[i]);
            });
        }
        size_t touched = 0;
        for (const Selected &sel : selection) {
            const GridEntry &e = entries[sel.entry];
            const size_t mi = size_t(scene.instances[e.instance].mesh);
            scene.meshes[mi].field_edited = true;
            const MeshTopology &t = topo[mi];
            for (const uint32_t *c = t.copies_begin(e.vertex); c != t.copies_end(e.vertex); ++c)
                if (stroke_mark[mi][*c] != stroke_serial) {
                    stroke_mark[mi][*c] = stroke_serial;
                    ++touched;
                }
        }
        return touched;
    }

    StrokeReport run_stroke(const Stroke &s, const StrokeView &view, int view_index,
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
        const LightScore mode = s.light.kind == StrokeLight::Kind::Brightest
                                    ? LightScore::Aligned
                                    : LightScore::Current;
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
            rep.footprint_vertices += selection.size();
            pick();
            rep.vertices_touched += apply_selection(s, nullptr, light);
            rep.stamps = 1;
        } else {
            std::vector<Stamp> stamps = lay_stamps(s);
            for (const Stamp &st : stamps) {
                select_disc(st.center, s.radius, s.hardness, s.strength * st.pressure);
                rep.footprint_vertices += selection.size();
                pick();
                rep.vertices_touched += apply_selection(s, &st, light);
            }
            rep.stamps = stamps.size();
        }
        rep.seconds = seconds_since(t0);
        return rep;
    }

    std::vector<StrokeReport> run_view(const StrokeView &view, const ViewProjection &projection,
                                       int view_index) {
        check_view_lights(view, scene);
        if (projection.width() != view.width || projection.height() != view.height)
            throw Error(view.where + ": the projection is " + std::to_string(projection.width()) +
                        "x" + std::to_string(projection.height()) + " but the view is " +
                        std::to_string(view.width) + "x" + std::to_string(view.height));
        std::vector<StrokeReport> reports;
        auto body = [&] {
            begin_view(projection);
            for (size_t i = 0; i < view.strokes.size(); ++i)
                reports.push_back(run_stroke(view.strokes[i], view, view_index, int(i)));
        };
        if (opts.threads > 0) {
            tbb::task_arena arena(opts.threads);
            arena.execute(body);
        } else {
            body();
        }
        proj = nullptr;
        return reports;
    }
};

BrushEngine::BrushEngine(Scene &scene, const SceneQueries &queries, const BrushOptions &opts)
    : m_impl(std::make_unique<Impl>(scene, queries, opts)) {}

BrushEngine::~BrushEngine() = default;

std::vector<StrokeReport> BrushEngine::apply(const StrokeFile &file) {
    StrokeFile resolved = file;
    resolve_strokes(&resolved, m_impl->scene);
    std::vector<StrokeReport> all;
    for (size_t v = 0; v < resolved.views.size(); ++v) {
        const StrokeView &view = resolved.views[v];
        CameraProjection projection(view.camera, view.width, view.height);
        std::vector<StrokeReport> r = m_impl->run_view(view, projection, int(v));
        all.insert(all.end(), r.begin(), r.end());
    }
    return all;
}

std::vector<StrokeReport> BrushEngine::apply_view(const StrokeView &view,
                                                  const ViewProjection &projection,
                                                  int view_index) {
    return m_impl->run_view(view, projection, view_index);
}

const std::vector<LightCandidate> &BrushEngine::candidates() const {
    return m_impl->candidates;
}

const std::vector<InstanceGeometry> &BrushEngine::world() const { return m_impl->world; }

std::vector<StrokeReport> apply_strokes(Scene &scene, const StrokeFile &file,
                                        const SceneQueries &queries, const BrushOptions &opts) {
    BrushEngine engine(scene, queries, opts);
    return engine.apply(file);
}

std::string format_report(const Scene &scene, const std::vector<LightCandidate> &candidates,
                          const StrokeReport &r, bool verbose) {
    char buf[512];
    std::snprintf(buf, sizeof buf, "view %d '%s' stroke %d %s: %zu stamp%s, %zu vertices touched",
                  r.view, r.view_name.c_str(), r.stroke, to_string(r.tool), r.stamps,
                  r.stamps == 1 ? "" : "s", r.vertices_touched);
    std::string out = buf;
    if (r.uses_light) {
        const bool is_auto = is_chosen(r.light_kind);
        const char *mode = to_string(r.light_kind);
        if (!is_auto) {
            out += ", " + describe_candidate(scene, r.light_used);
        } else if (r.light < 0) {
            out += std::string(", light ") + mode + ": nothing chosen (no vertex touched)";
        } else {
            std::snprintf(buf, sizeof buf, ", light %s -> %s score %.4g", mode,
                          describe_candidate(scene, r.light_used).c_str(), r.choice.score);
            out += buf;
            if (r.choice.runner_up >= 0) {
                std::snprintf(
                    buf, sizeof buf, ", runner-up %s score %.4g",
                    describe_candidate(scene, candidates[size_t(r.choice.runner_up)]).c_str(),
                    r.choice.runner_up_score);
                out += buf;
            } else {
                out += ", no runner-up";
            }
            if (r.light_kind == StrokeLight::Kind::AutoEach) {
                std::snprintf(buf, sizeof buf, ", another light at %zu stamp%s",
                              r.light_switches, r.light_switches == 1 ? "" : "s");
                out += buf;
            }
        }
    }
    std::snprintf(buf, sizeof buf, " (%.3f s)", r.seconds);
    out += buf;
    if (verbose && r.uses_light && !r.choice.scores.empty()) {
        out += r.light_kind == StrokeLight::Kind::Brightest
                   ? "\n    scores: the highlight of each candidate with the region aligned "
                     "to it"
                   : "\n    scores: what each candidate contributes to the region with the "
                     "field as it is now";
        for (size_t k = 0; k < r.choice.scores.size() && k < candidates.size(); ++k) {
            std::snprintf(buf, sizeof buf, "\n    candidate %zu: %s score %.6g", k,
                          describe_candidate(scene, candidates[k]).c_str(), r.choice.scores[k]);
            out += buf;
        }
    }
    return out;
}

}  // namespace microsculpt
