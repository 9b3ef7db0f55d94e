// core/edit/src/brush_impl.h — the brush engine's state (private to core/edit): the scene's
// field samples (welded vertices or mapped texels, world positions and normals), the current
// view's screen-space grid and visibility cache, the current stamp's selection, and the
// methods over them. brush.cpp defines the stamping tools and the replay loop, curve_run.cpp
// the curve tool's band collection and the joint solve's write-back (edit/brush.h, DESIGN §5).
#pragma once

#include <chrono>
#include <complex>
#include <optional>

#include <tbb/task_arena.h>

#include "edit/brush.h"
#include "field/texel_samples.h"
#include "scene/camera.h"
#include "scene/mesh_topology.h"

namespace microsculpt {

struct BrushEngine::Impl {
    /// A field sample of one instance that faces the eye and lands inside the image.
    struct GridEntry {
        Vec2f film;
        uint32_t instance;
        uint32_t sample;  ///< vertex field: the weld group's representative; texture: texel
    };
    struct Selected {
        uint32_t entry;
        Float weight;
    };
    enum : uint8_t { kVisUnknown = 0, kVisible = 1, kHidden = 2 };
    /// The most samples one stroke may visit (stamps × samples under the brush; about half
    /// a minute of brush work on this project's benchmark machine, 7.5 M samples/s). A
    /// normal stroke visits 10^4 to 10^6.
    static constexpr uint64_t kMaxStrokeWork = 200'000'000;
    static double seconds_since(std::chrono::steady_clock::time_point t0) {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    Scene &scene;
    const SceneQueries &queries;
    BrushOptions opts;
    /// The queries' world geometry when they lend one for this scene (a PreparedScene), else
    /// own_world: the world-space vertex data the engine projects (one entry per instance).
    const std::vector<InstanceGeometry> *world = nullptr;
    std::vector<InstanceGeometry> own_world;
    std::vector<Mat3f> lin, inv_lin;    // per instance
    std::vector<MeshTopology> topo;     // per mesh
    std::vector<TexelSamples> texels;   // per mesh (empty for vertex fields)
    std::vector<KhrRotation> rotation;  // per mesh: its material's anisotropyRotation
    /// World position and normal of every texel sample, per instance (texture fields).
    std::vector<std::vector<Vec3f>> texel_p, texel_n;
    std::vector<std::vector<uint32_t>> stamp_mark, stamp_slot, stroke_mark;  // per mesh sample
    std::vector<LightCandidate> candidates;
    Float scene_diag = 1.f, ray_eps = 1e-4f;
    uint32_t stamp_serial = 0, stroke_serial = 0;

    // The current view.
    const ViewProjection *proj = nullptr;
    int width = 0, height = 0, cell = 8, grid_w = 0, grid_h = 0;
    std::vector<uint32_t> cell_start;
    std::vector<GridEntry> entries;
    std::vector<uint8_t> vis;
    /// The camera the grid (and the visibility found so far) was built for: a view with the
    /// same camera reuses both, as samples never move in the engine's life (serve replays
    /// every stroke as its own file, in the same view).
    std::optional<CameraProjection> grid_camera;

    // Scratch of the current stamp.
    std::vector<Selected> selection;
    std::vector<std::pair<uint32_t, Float>> footprint;  // (entry, d² or weight)

    Impl(Scene &s, const SceneQueries &q, const BrushOptions &o);

    // ---- samples -------------------------------------------------------------------

    /// The field texel of texel sample s of mesh mi (in its UDIM tile).
    Vec3f &field_texel(size_t mi, uint32_t s) {
        const TexelSamples &ts = texels[mi];
        return scene.meshes[mi].texture_field.tile_texels(ts.tile[s])[ts.texel[s]];
    }
    const Vec3f &field_texel(size_t mi, uint32_t s) const {
        const TexelSamples &ts = texels[mi];
        return scene.meshes[mi].texture_field.tile_texels(ts.tile[s])[ts.texel[s]];
    }

    bool is_texel(size_t instance) const {
        return texels[size_t(scene.instances[instance].mesh)].size() > 0;
    }
    /// World position and unit normal of a sample of an instance.
    const Vec3f &sample_p(size_t instance, uint32_t s) const {
        return is_texel(instance) ? texel_p[instance][s] : (*world)[instance].positions[s];
    }
    const Vec3f &sample_n(size_t instance, uint32_t s) const {
        return is_texel(instance) ? texel_n[instance][s] : (*world)[instance].normals[s];
    }
    /// The samples an instance projects: welded vertices, or every texel sample.
    size_t sample_count(size_t instance) const {
        size_t mi = size_t(scene.instances[instance].mesh);
        return is_texel(instance) ? texels[mi].size() : topo[mi].representatives().size();
    }
    uint32_t sample_id(size_t instance, size_t k) const {
        size_t mi = size_t(scene.instances[instance].mesh);
        return is_texel(instance) ? uint32_t(k) : topo[mi].representatives()[k];
    }

    // ---- views ---------------------------------------------------------------------

    /// Projects every welded vertex once and buckets the visible-side ones into the grid.
    void begin_view(const ViewProjection &projection);

    /// Fills the visibility of the listed entries that are still unknown (one batch).
    void resolve_visibility();

    /// Adds (entry, weight) to the stamp's selection, one slot per mesh vertex: when
    /// another instance of the same mesh already selected that vertex, the larger weight
    /// wins (the earlier one on ties).
    void add_selected(uint32_t entry, Float weight);

    /// The view-grid cells a disc overlaps, clamped to the grid (empty when x0 > x1 or
    /// y0 > y1).
    struct CellBox {
        int x0, x1, y0, y1;
    };
    CellBox disc_cells(Vec2f centre, Float radius) const;
    /// The cells a pixel rectangle [lo, hi] overlaps, clamped to the grid.
    CellBox box_cells(Vec2f lo, Vec2f hi) const;

    /// An upper bound of the samples a stroke visits: for each stamp, the view-grid entries
    /// of the cells its disc overlaps (select_disc's cells), or every entry for a stroke
    /// over the whole view. Counted from the cell prefix sums, row by row, before any work.
    uint64_t stroke_work(const Stroke &s) const;

    void select_disc(Vec2f centre, Float radius, Float hardness, Float amplitude);

    /// Every entry with its weight (mask: amplitude × mask value at its pixel).
    void select_all(Float amplitude, const Image *mask);

    // ---- lights --------------------------------------------------------------------

    LightChoice choose_for_selection(LightScore mode) const;

    // ---- tools ---------------------------------------------------------------------

    /// The surface tangent at p whose screen image runs along `dir` (pixels).
    bool comb_target(const Vec3f &p, const Vec3f &n, Vec2f dir, Vec3f *out) const;

    /// Gives every copy of representative r the direction u (projected onto the copy's
    /// tangent plane when its normal differs), so an edit never opens a seam.
    void write_group(Mesh &mesh, const MeshTopology &t, uint32_t r, const Vec3f &u);

    /// Blends sample s of an instance toward the world-space target line by w: a vertex
    /// group in local space (blend_direction), or a texel in texture space (the target
    /// carried to local space, then to the texel's frame; blend on the doubled angle).
    void blend_toward(size_t instance, uint32_t s, const Vec3f &target_world, Float w);

    void erase_sample(size_t instance, uint32_t s, Float w);

    void paint_strength(size_t instance, uint32_t s, Float w, Float value);

    /// The line-field average around a sample: the welded 1-ring of a vertex, or the
    /// texel's mapped 3×3 neighbours of its own chart (doubled-angle mean in texture space).
    /// Returns false when undefined.
    bool smooth_target(size_t instance, uint32_t s, Vec3f *vertex_avg, Vec2f *texel_avg);

    void apply_sample(const Stroke &s, const Stamp *stamp, const LightCandidate *light,
                      const Selected &sel);

    /// Gauss–Seidel sweep toward the neighbourhood average, in selection order.
    void smooth_selection();

    /// Applies the current selection with one stamp's data; adds the samples newly
    /// touched in this stroke to *vertices / *texels.
    void apply_selection(const Stroke &s, const Stamp *stamp, const LightCandidate *light,
                         size_t *vertices, size_t *texels_touched);

    StrokeReport run_stroke(const Stroke &s, const StrokeView &view, int view_index,
                            int stroke_index);

    /// Replays a view's strokes into *reports. Curve strokes are collected (their bands and
    /// targets, in this view) and solved together before the next stroke of another tool,
    /// or at the end of the view when `finish` (else the run goes on into the next view).
    void run_view(const StrokeView &view, const ViewProjection &projection, int view_index,
                  std::vector<StrokeReport> *reports, bool finish);
    /// Runs f in a task arena of opts.threads threads (all cores when 0).
    template <typename F>
    void in_arena(F &&f) {
        if (opts.threads > 0) {
            tbb::task_arena arena(opts.threads);
            arena.execute(f);
        } else {
            f();
        }
    }

    // ---- curves (curve_run.cpp) ------------------------------------------------------

    /// A field sample in a curve's band, seen from the curve's view.
    struct CurveSample {
        uint64_t key;  ///< mesh << 32 | sample: the unknown it belongs to
        bool constrained = false;
        double weight = 0;                  ///< λ of its target
        std::complex<double> target{1, 0};  ///< doubled rotation from the field as it is
        std::complex<double> start{1, 0};   ///< the solve's start (the target where there is one)
    };
    /// A collected curve stroke of the run being built.
    struct PendingCurve {
        size_t report;  ///< index into the replay's reports
        std::vector<CurveSample> band;
    };
    std::vector<PendingCurve> pending_curves;
    std::vector<uint32_t> curve_slot;  ///< per view-grid entry: scratch of collect_curve

    /// The samples a curve's band collection visits (the entries of the cells around each
    /// segment), for the work budget.
    uint64_t curve_work(const Stroke &s) const;
    /// Collects a curve stroke in the current view: its band, the light, its targets; adds
    /// its report (completed by solve_curves). Throws Error before anything is kept.
    void collect_curve(const Stroke &s, const StrokeView &view, int view_index, int stroke_index,
                       std::vector<StrokeReport> *reports);
    /// Solves the collected curves as one problem, writes the field and their reports.
    void solve_curves(std::vector<StrokeReport> *reports);
};

}  // namespace microsculpt
