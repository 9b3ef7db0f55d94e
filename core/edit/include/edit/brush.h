// edit/brush.h — the brush engine: replays stroke files on a scene's direction field
// (DESIGN §3, §5; Raymond et al. 2012, "MicroSculpt").
//
// The engine works per view over FIELD SAMPLES (DESIGN §5): a vertex-field mesh's samples
// are its welded vertices (seam copies are edited as one point, see field/line_field.h), a
// texture-field mesh's are its texel centres mapped once to surface points
// (field/texel_samples.h, each with its own point, normal — normal map included — and frame).
// A ViewProjection (scene/camera.h) maps world points to the view's pixels (origin top-left,
// y down) and gives the eye each point is seen from; a stroke view's is the CameraProjection
// of its camera, tests may pass an orthographic one. What each stroke did is a StrokeReport
// (edit/stroke_report.h). When a view starts, every sample of
// every instance is projected once; those that land inside the image and FACE the eye
// (normal · (eye − p) > 0) are bucketed into a screen-space grid. A stamp then visits only
// the grid cells under its footprint, so its cost follows the samples under the
// footprint, not the mesh or texture size. A sample is touched when it lies inside the
// footprint, faces the eye and is VISIBLE: nothing lies on the segment from the eye to it,
// answered by SceneQueries::occluded (Embree in the tracer; computed once per sample and
// view, on first use, in batches). Its weight is strength × pressure × falloff(r/radius,
// hardness) (a mask stroke: strength × mask value at the sample's pixel; align_all:
// strength). One stamping path serves both kinds; only reading and writing a sample's
// field differs.
// Tools (target line in world space, then the sample's direction is turned toward it by
// the weight on the doubled angle — field/line_field.h blend_direction for vertices, the
// same rule on the texel's texture-space doubled angle for texels):
//   highlight  u* = normalize(n × h), h = normalize(wi + wo), wi toward the stroke's light
//   align_all  the same for every visible sample of the view (one stamp)
//   suppress   u* turned 90° about n (hides that light's highlight)
//   comb       the stroke's own direction carried onto the surface: the tangent whose
//              screen image runs along the stroke segment (via the projection's Jacobian)
//   smooth     the line-field average of the vertex 1-ring, or of the texel's mapped 3×3
//              neighbours in its chart (Gauss–Seidel in the stamp's sample order)
//   erase      the field as loaded (direction and strength; weight ≥ 1 restores them
//              exactly)
//   strength   the strength multiplier is painted toward `value` (linear blend)
// Targets are computed in world space and carried to the mesh's local space by the inverse
// of the instance's linear transform; blends happen in local space, where the field lives.
// Lights: an index, a direction, "auto" / "brightest" (the dominant light of the first
// stamp with a non-empty region, edit/light_select.h, kept for the stroke) or "auto_each"
// (chosen again at every stamp). Every edited mesh gets field_edited = true.
// Determinism: stamps are applied in order; within a stamp every sample's update reads
// only that sample and the stamp (parallel over samples with TBB), except smooth, which
// sweeps the stamp's samples serially in a fixed order. Visibility and light scores are
// pure functions of their inputs. So a replay gives the same field bits for any thread
// count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "edit/light_select.h"
#include "edit/stroke.h"
#include "edit/stroke_report.h"
#include "render/interaction.h"
#include "scene/camera.h"
#include "scene/scene.h"
#include "scene/scene_queries.h"

namespace microsculpt {

struct BrushOptions {
    int threads = 0;  ///< 0: all cores
    LightSelectOptions light_select;
    /// Seam welding tolerance, relative to each mesh's bounding-box diagonal.
    Float weld_tolerance = 1e-5f;
    /// Side of the screen-space grid cells, pixels.
    int grid_cell = 8;
    /// Larger regions are scored for a light choice on an evenly strided subset of this
    /// size.
    int max_score_vertices = 16384;
};

class BrushEngine {
  public:
    /// The engine edits `scene` in place; both must outlive it.
    BrushEngine(Scene &scene, const SceneQueries &queries, const BrushOptions &opts = {});
    ~BrushEngine();
    BrushEngine(const BrushEngine &) = delete;
    BrushEngine &operator=(const BrushEngine &) = delete;

    /// Replays every view of the file in order through its camera (the file is resolved
    /// against the scene first: nothing is edited when that fails).
    std::vector<StrokeReport> apply(const StrokeFile &file);
    /// Replays one view's strokes through `projection` (its size must be the view's).
    std::vector<StrokeReport> apply_view(const StrokeView &view, const ViewProjection &projection,
                                         int view_index = 0);

    /// The light candidates "auto", "auto_each" and "brightest" choose from (punctual
    /// lights, environment clusters).
    const std::vector<LightCandidate> &candidates() const;
    /// The world-space vertex data the engine projects (one entry per instance).
    const std::vector<InstanceGeometry> &world() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace microsculpt
