// core/edit/src/curve_run.cpp — the brush engine's curve tool (DESIGN §5 `curve`,
// edit/curve_solve.h): a curve stroke is collected in its view — its band, its light, a
// target per sample along it — and a run of consecutive curve strokes (within a view and
// across consecutive views) is solved as one least-squares problem before the next stroke of
// another tool, then written to the field.
//
// Collection, in the curve's view (the field does not change while a run is collected, so
// every target is relative to the same field):
//   - the band: the view-grid entries within `radius` pixels of the polyline that are visible
//     from the eye (the stamping tools' rule); for each, the signed distance d to the
//     polyline (positive on the left of its direction in the image, y down), whether its
//     nearest point lies inside the polyline (not past an end) and the pressure there;
//   - the light: an index or a direction as given; "auto", "auto_each" (one choice for a
//     curve) and "brightest" choose from the samples on the curve (|d| ≤ width) as the
//     highlight tool's first stamp does. The curve must cross the mesh (a sample within
//     `width` of it) and the light must light at least half of the samples on it;
//   - targets, for the samples whose nearest point is inside the polyline and |d| ≤
//     min((saturation + ½) · width, radius / 2): u* = n × h turned about n by
//     σ · curve_target_angle(d / width, φ_½) with φ_½ from the sample's own material (its
//     GGX alphas at its uvs and strength, and n · h); weight λ = 100 × pressure. The twist's
//     sign σ (which side turns which way) is the one whose targets are nearer the field as
//     it is (Σ λ |t − 1|² smaller; + on ties). The other samples inside the polyline's
//     reach start the solve from the strip edge's target blended toward the field as it is
//     (smoothstep over the rest of the band), an approximation of the answer that saves
//     iterations; they carry no target.
// The solve builds one unknown per distinct field sample (mesh, sample) of the run's bands,
// ordered by (mesh, sample); vertex unknowns are coupled along welded 1-ring edges, texel
// unknowns with their 4-neighbours in the same tile and chart; a neighbour outside every
// band is held where it is. Each sample then turns by half the solved doubled angle (a
// vertex group about its normal in the mesh's local space, with its seam copies; a texel on
// its doubled angle in texture space). A stroke's residual is the λ-weighted RMS of the
// angle between the solved line and its targets.
#include <algorithm>
#include <chrono>
#include <cmath>

#include <tbb/parallel_for.h>

#include "brush_impl.h"
#include "edit/curve_solve.h"
#include "field/line_field.h"
#include "field/tangent_codec.h"
#include "util/error.h"

namespace microsculpt {

namespace {

using C = std::complex<double>;

constexpr uint32_t kNoSlot = ~0u;
constexpr double kCurveWeight = 100.0;

/// The nearest point of a polyline to a pixel.
struct Nearest {
    Float d2 = kInfinity;  ///< squared distance
    Float side = 1;        ///< +1 left of the polyline's direction (image, y down), −1 right
    bool interior = false;
    Float pressure = 1;
};

/// The polyline's segments of non-zero length.
struct Segment {
    Vec2f a, b;
    Float pa, pb;  ///< pressures at a and b
    bool first, last;
};

std::vector<Segment> curve_segments(const Stroke &s) {
    std::vector<Segment> segs;
    for (size_t i = 1; i < s.points.size(); ++i) {
        const StrokePoint &p = s.points[i - 1], &q = s.points[i];
        if (!(glm::length(q.position - p.position) > 0)) continue;
        segs.push_back(Segment{p.position, q.position, p.pressure, q.pressure, false, false});
    }
    if (!segs.empty()) {
        segs.front().first = true;
        segs.back().last = true;
    }
    return segs;
}

void nearest_on_segment(const Segment &g, Vec2f x, Nearest *best) {
    const Vec2f ab = g.b - g.a;
    const Float t = std::clamp(glm::dot(x - g.a, ab) / glm::dot(ab, ab), 0.f, 1.f);
    const Vec2f q = g.a + t * ab, dq = x - q;
    const Float d2 = glm::dot(dq, dq);
    if (!(d2 < best->d2)) return;
    best->d2 = d2;
    // Left of the direction in an image whose y points down: cross(ab, x − a) < 0.
    const Float cross = ab.x * (x.y - g.a.y) - ab.y * (x.x - g.a.x);
    best->side = cross < 0 ? 1.f : -1.f;
    best->interior = !((g.first && t <= 0) || (g.last && t >= 1));
    best->pressure = lerp(t, g.pa, g.pb);
}

/// The ridge first: a target's weight is 1 out to 1.5 widths from the curve, then falls
/// linearly to 0.1 at the end of the constrained strip, so where two bands cross, each curve's
/// ridge outweighs the other's saturated flank.
double curve_target_weight(Float x) {
    const double ax = std::abs(double(x)), end = kCurveSaturation + 0.5;
    if (ax <= 1.5) return 1.0;
    return std::max(0.1, 1.0 - 0.9 * (ax - 1.5) / (end - 1.5));
}

uint64_t sample_key(size_t mesh, uint32_t sample) { return (uint64_t(mesh) << 32) | sample; }

/// The signed angle from a to b about n (all unit, a and b ⟂ n).
double signed_angle(const Vec3f &a, const Vec3f &b, const Vec3f &n) {
    return std::atan2(double(glm::dot(n, glm::cross(a, b))), double(glm::dot(a, b)));
}

/// Texel field doubled angle as a complex number (unit; 1 when it has no direction).
C texel_doubled(const Vec3f &t) {
    const double len = std::hypot(double(t.x), double(t.y));
    return len > 0 ? C(t.x / len, t.y / len) : C(1, 0);
}

}  // namespace

uint64_t BrushEngine::Impl::curve_work(const Stroke &s) const {
    uint64_t work = 0;
    for (const Segment &g : curve_segments(s)) {
        const CellBox b =
            box_cells(glm::min(g.a, g.b) - Vec2f(s.radius), glm::max(g.a, g.b) + Vec2f(s.radius));
        for (int cy = b.y0; cy <= b.y1 && b.x0 <= b.x1; ++cy) {
            const size_t row = size_t(cy) * size_t(grid_w);
            work += cell_start[row + size_t(b.x1) + 1] - cell_start[row + size_t(b.x0)];
        }
    }
    return work;
}

void BrushEngine::Impl::collect_curve(const Stroke &s, const StrokeView &view, int view_index,
                                      int stroke_index, std::vector<StrokeReport> *reports) {
    const auto t0 = std::chrono::steady_clock::now();
    StrokeReport rep;
    rep.view = view_index;
    rep.stroke = stroke_index;
    rep.view_name = view.name;
    rep.tool = s.tool;
    rep.uses_light = true;
    rep.light_kind = s.light.kind;
    rep.stamps = s.points.size();

    // The band: entries near a segment, each with its nearest point on the polyline.
    if (curve_slot.size() != entries.size()) curve_slot.assign(entries.size(), kNoSlot);
    std::vector<uint32_t> band_entries;
    std::vector<Nearest> nearest;
    const Float r2 = s.radius * s.radius;
    for (const Segment &g : curve_segments(s)) {
        const CellBox box =
            box_cells(glm::min(g.a, g.b) - Vec2f(s.radius), glm::max(g.a, g.b) + Vec2f(s.radius));
        for (int cy = box.y0; cy <= box.y1; ++cy)
            for (int cx = box.x0; cx <= box.x1; ++cx) {
                const size_t c = size_t(cy) * size_t(grid_w) + size_t(cx);
                for (uint32_t e = cell_start[c]; e < cell_start[c + 1]; ++e) {
                    uint32_t &slot = curve_slot[e];
                    if (slot == kNoSlot) {
                        slot = uint32_t(band_entries.size());
                        band_entries.push_back(e);
                        nearest.emplace_back();
                    }
                    nearest_on_segment(g, entries[e].film, &nearest[slot]);
                }
            }
    }
    footprint.clear();
    for (size_t k = 0; k < band_entries.size(); ++k) {
        curve_slot[band_entries[k]] = kNoSlot;
        if (nearest[k].d2 < r2) footprint.emplace_back(band_entries[k], nearest[k].d2);
    }
    resolve_visibility();
    struct BandEntry {
        uint32_t entry;
        Nearest near;
    };
    std::vector<BandEntry> band;
    for (size_t k = 0; k < band_entries.size(); ++k)
        if (nearest[k].d2 < r2 && vis[band_entries[k]] == kVisible)
            band.push_back(BandEntry{band_entries[k], nearest[k]});
    // Grid order (cell, then projection order) is fixed; keep it.
    std::sort(band.begin(), band.end(),
              [](const BandEntry &a, const BandEntry &b) { return a.entry < b.entry; });

    // The samples on the curve: the light is chosen there and must reach them.
    selection.clear();
    ++stamp_serial;
    const Float width2 = s.width * s.width;
    for (const BandEntry &b : band)
        if (b.near.interior && b.near.d2 <= width2) add_selected(b.entry, b.near.pressure);
    if (selection.empty())
        throw Error(s.where +
                    ": the curve crosses no visible field sample of the scene in this view "
                    "(is it off the mesh?)");
    LightCandidate light;
    if (s.light.kind == StrokeLight::Kind::Index) {
        light = candidates[size_t(s.light.index)];
        rep.light = s.light.index;
    } else if (s.light.kind == StrokeLight::Kind::Direction) {
        light = direction_candidate(s.light.direction);
    } else {
        const LightScore mode = s.light.kind == StrokeLight::Kind::Brightest ? LightScore::Aligned
                                                                             : LightScore::Current;
        LightChoice c = choose_for_selection(mode);
        if (c.best < 0 || !(c.score > 0))
            throw Error(s.where + ": light \"" + to_string(s.light.kind) +
                        "\": no light reaches the samples on the curve");
        rep.choice = c;
        rep.light = c.best;
        light = candidates[size_t(c.best)];
    }
    rep.light_used = light;

    // At least half of the samples on the curve must be lit (facing the light, unshadowed).
    std::vector<ShadowRay> rays;
    for (const Selected &sel : selection) {
        const GridEntry &e = entries[sel.entry];
        const Vec3f &p = sample_p(e.instance, e.sample), &n = sample_n(e.instance, e.sample);
        std::optional<LightSample> ls = candidate_incident(scene, light, p);
        if (!ls || !(glm::dot(n, ls->wi) > 0) || !(luminance(ls->Li) > 0)) continue;
        ShadowRay r;
        r.o = p + ray_eps * n;
        r.d = ls->wi;
        r.tmax = std::isfinite(ls->dist) ? ls->dist * (1 - 1e-4f) : kInfinity;
        rays.push_back(r);
    }
    std::vector<uint8_t> blocked(rays.size(), 0);
    if (!rays.empty()) queries.occluded(rays.data(), rays.size(), blocked.data());
    const size_t lit = size_t(std::count(blocked.begin(), blocked.end(), uint8_t(0)));
    if (2 * lit < selection.size())
        throw Error(s.where + ": " + describe_candidate(scene, light) +
                    " does not light the curve (" + std::to_string(lit) + " of the " +
                    std::to_string(selection.size()) + " samples on it are lit)");

    // Targets for both twist signs, then the sign nearer the field as it is.
    const Float core = std::min((kCurveSaturation + 0.5f) * s.width, 0.5f * s.radius);
    PendingCurve pending;
    pending.report = reports->size();
    pending.band.resize(band.size());
    std::vector<C> other(band.size(), C(1, 0)), other_start(band.size(), C(1, 0));
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, band.size(), 256),
        [&](const tbb::blocked_range<size_t> &range) {
            for (size_t k = range.begin(); k != range.end(); ++k) {
                const BandEntry &b = band[k];
                const GridEntry &e = entries[b.entry];
                const size_t mi = size_t(scene.instances[e.instance].mesh);
                CurveSample &cs = pending.band[k];
                cs.key = sample_key(mi, e.sample);
                const Float d = b.near.side * std::sqrt(b.near.d2);
                if (!b.near.interior) continue;
                // Inside the strip: a target. Beyond it: a start for the solve, the strip's
                // edge target blended toward the field as it is across the rest of the band.
                const bool in_strip = std::abs(d) <= core;
                const Float at = in_strip ? d : std::copysign(core, d);
                const Vec3f &p = sample_p(e.instance, e.sample),
                            &n = sample_n(e.instance, e.sample);
                Vec3f wi;
                if (!candidate_direction(scene, light, p, &wi)) continue;
                Vec3f h = wi + glm::normalize(proj->eye_point(p) - p);
                if (!(glm::dot(h, h) > 1e-12f)) continue;
                h = glm::normalize(h);
                Vec3f ideal;
                if (!ideal_direction(n, h, &ideal)) continue;
                // The sample's material: the lobe's alphas give the half-maximum angle.
                const Mesh &mesh = scene.meshes[mi];
                Vec2f uv0(0.f), uv1(0.f);
                Float strength;
                if (is_texel(e.instance)) {
                    uv0 = texels[mi].uv0[e.sample];
                    uv1 = texels[mi].uv1[e.sample];
                    strength = field_texel(mi, e.sample).z;
                } else {
                    if (!mesh.uv0.empty()) uv0 = mesh.uv0[e.sample];
                    if (!mesh.uv1.empty()) uv1 = mesh.uv1[e.sample];
                    strength = mesh.strength[e.sample];
                }
                const GGX ggx = surface_bxdf(scene, mesh, uv0, uv1, strength).distribution();
                const Float half = curve_half_angle(ggx.alpha_x(), ggx.alpha_y(), glm::dot(n, h));
                const Float phi = curve_target_angle(at / s.width, half);
                C rel[2];
                bool defined = true;
                for (int sign = 0; sign < 2 && defined; ++sign) {
                    const Float a = sign == 0 ? phi : -phi;
                    const Vec3f target = std::cos(a) * ideal + std::sin(a) * glm::cross(n, ideal);
                    const Vec3f local = inv_lin[e.instance] * target;
                    if (is_texel(e.instance)) {
                        const TexelSamples &ts = texels[mi];
                        Vec3f groove;
                        if (!project_to_tangent_plane(local, ts.frame[e.sample].n, &groove)) {
                            defined = false;
                            continue;
                        }
                        const Vec2f t = doubled_angle(
                            groove_to_khr_direction(groove, rotation[mi], ts.frame[e.sample]));
                        rel[sign] = texel_doubled(Vec3f(t, 0.f)) *
                                    std::conj(texel_doubled(field_texel(mi, e.sample)));
                    } else {
                        const Vec3f &nl = mesh.normals[e.sample];
                        Vec3f tl, ul;
                        if (!project_to_tangent_plane(local, nl, &tl) ||
                            !project_to_tangent_plane(mesh.direction[e.sample], nl, &ul)) {
                            defined = false;
                            continue;
                        }
                        rel[sign] = std::polar(1.0, 2.0 * signed_angle(ul, tl, nl));
                    }
                }
                if (!defined) continue;
                if (!in_strip) {
                    const double x = std::clamp(
                        (std::abs(double(d)) - core) / std::max(double(s.radius) - core, 1e-6), 0.0,
                        1.0);
                    const double blend = x * x * (3 - 2 * x);
                    cs.start = (1 - blend) * rel[0] + blend;
                    other_start[k] = (1 - blend) * rel[1] + blend;
                    continue;
                }
                cs.constrained = true;
                cs.weight = kCurveWeight * b.near.pressure * curve_target_weight(d / s.width);
                cs.target = cs.start = rel[0];
                other[k] = other_start[k] = rel[1];
            }
        });
    double cost[2] = {0, 0};
    for (size_t k = 0; k < band.size(); ++k) {
        const CurveSample &cs = pending.band[k];
        if (!cs.constrained) continue;
        cost[0] += cs.weight * std::norm(cs.target - 1.0);
        cost[1] += cs.weight * std::norm(other[k] - 1.0);
    }
    if (cost[1] < cost[0])
        for (size_t k = 0; k < band.size(); ++k) {
            if (pending.band[k].constrained) pending.band[k].target = other[k];
            pending.band[k].start = other_start[k];
        }
    for (const CurveSample &cs : pending.band) rep.curve_constrained += cs.constrained ? 1 : 0;
    if (rep.curve_constrained == 0)
        throw Error(s.where + ": no sample along the curve has a defined highlight direction");
    rep.curve_samples = band.size();
    rep.seconds = seconds_since(t0);
    reports->push_back(rep);
    pending_curves.push_back(std::move(pending));
}

void BrushEngine::Impl::solve_curves(std::vector<StrokeReport> *reports) {
    if (pending_curves.empty()) return;
    const auto t0 = std::chrono::steady_clock::now();
    // The unknowns: distinct (mesh, sample) keys of every band, ascending.
    std::vector<uint64_t> keys;
    for (const PendingCurve &pc : pending_curves)
        for (const CurveSample &cs : pc.band) keys.push_back(cs.key);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    const size_t n = keys.size();
    // Node of each (mesh, sample): a dense table per mesh that has band samples (-1: none).
    std::vector<std::vector<int32_t>> node_table(scene.meshes.size());
    for (size_t i = 0; i < n; ++i) {
        const size_t mi = size_t(keys[i] >> 32);
        std::vector<int32_t> &table = node_table[mi];
        if (table.empty())
            table.assign(
                texels[mi].size() > 0 ? texels[mi].size() : scene.meshes[mi].positions.size(), -1);
        table[uint32_t(keys[i])] = int32_t(i);
    }
    auto node_of = [&](uint64_t key) -> int64_t {
        const std::vector<int32_t> &table = node_table[size_t(key >> 32)];
        const uint32_t s = uint32_t(key);
        return s < table.size() ? table[s] : -1;
    };
    CurveSystem sys;
    sys.lambda.assign(n, 0.0);
    sys.boundary.assign(n, 0.0);
    sys.target.assign(n, C(0, 0));
    for (const PendingCurve &pc : pending_curves)
        for (const CurveSample &cs : pc.band) {
            if (!cs.constrained) continue;
            const size_t i = size_t(node_of(cs.key));
            sys.lambda[i] += cs.weight;
            sys.target[i] += cs.weight * cs.target;
        }
    for (size_t i = 0; i < n; ++i)
        sys.target[i] = sys.lambda[i] > 0 ? sys.target[i] / sys.lambda[i] : C(1, 0);
    // The start of the unconstrained unknowns: the mean of their bands' starts.
    sys.start.assign(n, C(0, 0));
    for (const PendingCurve &pc : pending_curves)
        for (const CurveSample &cs : pc.band) sys.start[size_t(node_of(cs.key))] += cs.start;
    for (size_t i = 0; i < n; ++i) {
        const double len = std::abs(sys.start[i]);
        sys.start[i] = len > 1e-9 ? sys.start[i] / len : C(1, 0);
    }
    // The band graph.
    for (uint64_t key : keys) {
        const size_t mi = size_t(key >> 32);
        if (texels[mi].size() == 0) topo[mi].build_rings(scene.meshes[mi]);
    }
    sys.adj_start.assign(1, 0);
    for (size_t i = 0; i < n; ++i) {
        const size_t mi = size_t(keys[i] >> 32);
        const uint32_t s = uint32_t(keys[i]);
        auto link = [&](uint32_t other) {
            const int64_t j = node_of(sample_key(mi, other));
            if (j >= 0)
                sys.adj.push_back(uint32_t(j));
            else
                sys.boundary[i] += 1;
        };
        const TexelSamples &ts = texels[mi];
        if (ts.size() == 0) {
            for (const uint32_t *r = topo[mi].ring_begin(s); r != topo[mi].ring_end(s); ++r)
                link(*r);
        } else {
            const TextureField &tf = scene.meshes[mi].texture_field;
            const int x = int(ts.texel[s] % uint32_t(tf.width)),
                      y = int(ts.texel[s] / uint32_t(tf.width));
            const size_t tile_base = size_t(ts.tile[s]) * tf.texel_count();
            const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
            for (int k = 0; k < 4; ++k) {
                const int nx = x + dx[k], ny = y + dy[k];
                if (nx < 0 || ny < 0 || nx >= tf.width || ny >= tf.height) continue;
                const int32_t j = ts.of_texel[tile_base + tf.index(nx, ny)];
                if (j < 0 || ts.chart[size_t(j)] != ts.chart[s]) continue;
                link(uint32_t(j));
            }
        }
        sys.adj_start.push_back(uint32_t(sys.adj.size()));
    }
    std::vector<C> z;
    const CurveSolveStats stats = solve_curve_system(sys, &z);

    // Write the field: each sample turns by half the solved doubled angle.
    std::vector<uint8_t> changed(n, 0);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t> &r) {
            for (size_t i = r.begin(); i != r.end(); ++i) {
                const double len = std::abs(z[i]);
                if (!(len > 1e-9)) continue;
                const C rot = z[i] / len;
                if (rot == C(1, 0)) continue;
                const size_t mi = size_t(keys[i] >> 32);
                const uint32_t s = uint32_t(keys[i]);
                Mesh &mesh = scene.meshes[mi];
                if (texels[mi].size() > 0) {
                    Vec3f &t = field_texel(mi, s);
                    const double m = std::hypot(double(t.x), double(t.y));
                    if (!(m > 0)) continue;
                    const C c = C(t.x, t.y) * rot;
                    t.x = Float(c.real());
                    t.y = Float(c.imag());
                } else {
                    const double a = 0.5 * std::arg(rot);
                    const Vec3f &nl = mesh.normals[s];
                    Vec3f u;
                    if (!project_to_tangent_plane(mesh.direction[s], nl, &u)) continue;
                    u = Float(std::cos(a)) * u + Float(std::sin(a)) * glm::cross(nl, u);
                    write_group(mesh, topo[mi], s, glm::normalize(u));
                }
                changed[i] = 1;
            }
        });
    const double solve_seconds = seconds_since(t0);

    // The reports: band counts, the residual against each stroke's own targets.
    for (const PendingCurve &pc : pending_curves) {
        StrokeReport &rep = (*reports)[pc.report];
        ++stroke_serial;
        double sum = 0, weight = 0;
        for (const CurveSample &cs : pc.band) {
            const size_t i = size_t(node_of(cs.key));
            const size_t mi = size_t(cs.key >> 32);
            const uint32_t s = uint32_t(cs.key);
            if (cs.constrained) {
                const double len = std::abs(z[i]);
                const C solved = len > 1e-9 ? z[i] / len : C(1, 0);
                const double delta = 0.5 * std::abs(std::arg(solved * std::conj(cs.target)));
                sum += cs.weight * delta * delta;
                weight += cs.weight;
            }
            if (!changed[i]) continue;
            scene.meshes[mi].field_edited = true;
            if (stroke_mark[mi][s] == stroke_serial) continue;
            stroke_mark[mi][s] = stroke_serial;
            if (texels[mi].size() > 0) {
                ++rep.texels_touched;
            } else {
                const MeshTopology &t = topo[mi];
                rep.vertices_touched += t.copy_count(s);
            }
        }
        rep.residual_deg = weight > 0 ? std::sqrt(sum / weight) * 180.0 / kPi : 0;
        rep.solve_seconds = solve_seconds;
        rep.solve_iterations = stats.iterations;
        rep.run_strokes = int(pending_curves.size());
        rep.run_unknowns = n;
        rep.seconds += solve_seconds;
    }
    pending_curves.clear();
}

}  // namespace microsculpt
