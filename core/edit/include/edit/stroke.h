// edit/stroke.h — stroke files, format `microsculpt_strokes` version 1 (DESIGN §5): read,
// checked against a scene, written back, and the stamps laid along a stroke.
//
// A stroke file is JSON: {"microsculpt_strokes": 1, "views": [...]}. Each view has a
// camera (a look-at object {"eye", "target", "up", "yfov_deg"} or the name of a glTF
// camera), a resolution ("width", "height") and a list of strokes drawn in that view's
// pixel coordinates (origin top-left, y down, like the renderer's images).
// Stroke keys, with defaults:
//   tool      highlight | align_all | suppress | comb | smooth | erase | strength | curve
//             (required)
//   light     index (glTF punctual lights first, then --light lights) | {"direction":
//             [x, y, z]} (world, toward the light) | "auto" (default: the light that
//             contributes most to the first stamp's region now, kept for the stroke) |
//             "auto_each" (the same, chosen again at every stamp) | "brightest" (the light
//             whose highlight would be brightest there once aligned, chosen at the first
//             stamp; edit/light_select.h); only for highlight, suppress, align_all and curve
//   radius    footprint radius in pixels (> 0, default 20); curve: the band in which the
//             field may change (> width, default 8 × width)
//   width     curve: the highlight's half width at half maximum across the curve, pixels
//             (> 0, default 3)
//   hardness  falloff(r/radius): 1 inside hardness·radius, smooth to 0 at radius ([0, 1],
//             default 0.5)
//   strength  blend weight multiplier ([0, 1], default 1)
//   spacing   stamp distance as a fraction of the radius ([0.01, 10], default 0.25)
//   points    [[x, y], [x, y, pressure], ...] (pressure in [0, 1], default 1; curve: the
//             weight of the curve's constraint there)
//   mask      a grey image of the view's size whose value is the weight per pixel; it
//             replaces points (and radius, hardness, spacing); relative paths are relative
//             to the stroke file's folder
//   value     the strength tool's target anisotropy strength multiplier (>= 0, required)
// align_all takes no points or mask (it edits every visible vertex of the view); comb and
// curve need points with at least two distinct positions (comb's target is the stroke's
// own direction, curve's points are where the highlight runs); curve takes light, width,
// radius and points only (edit/curve_solve.h); the other tools need points or a mask.
// tool_keys() lists the keys each tool accepts (the editor reads it through /api/state). Points
// outside the image are allowed (what falls outside is clipped). Unknown keys, keys that do not
// apply to the tool, wrong types, NaN/Inf and out-of-range values are errors. Every error throws
// microsculpt::Error naming the file and the JSON path of the bad value:
//   "strokes.json: views[0].strokes[3].radius: must be > 0".
// resolve_strokes() checks what needs the scene (camera names, light indices, whether
// "auto", "auto_each" or "brightest" has anything to choose from) so a replay never fails
// half-way.
// Writing: every view's camera and every stroke keep the JSON they were read from (compact,
// keys sorted, numbers in their shortest round-trip form), and format_strokes() writes them
// back as they were read — one line per stroke, the layout `serve` saves — so a written file
// parses back to the same strokes bit for bit and keeps what its author wrote (integers,
// omitted defaults, directions not normalised). Mask paths are written as given: relative
// to the folder of the file they were read from.
#pragma once

#include <string>
#include <vector>

#include "scene/camera.h"
#include "util/image.h"
#include "util/math.h"

namespace microsculpt {

struct Scene;

enum class Tool { Highlight, AlignAll, Suppress, Comb, Smooth, Erase, Strength, Curve };
const char *to_string(Tool t);
/// Every tool, in enum order.
const std::vector<Tool> &all_tools();
/// True for the tools that take a `light` (highlight, suppress, align_all, curve).
bool tool_uses_light(Tool t);
/// The stroke keys a tool accepts besides "tool" (the one table parse_strokes checks with).
const std::vector<std::string> &tool_keys(Tool t);
/// The curve tool's defaults: width 3 px, radius 8 × width.
constexpr Float kCurveDefaultWidth = 3.f;
constexpr Float kCurveDefaultRadiusPerWidth = 8.f;

struct StrokeLight {
    enum class Kind { Index, Direction, Auto, AutoEach, Brightest };
    Kind kind = Kind::Auto;
    int index = -1;                  ///< Kind::Index
    Vec3f direction{0.f, 1.f, 0.f};  ///< Kind::Direction: unit, world, toward the light
};

/// The stroke-file name of a light kind: "index", "direction", "auto", "auto_each",
/// "brightest".
const char *to_string(StrokeLight::Kind k);
/// True for the kinds the engine chooses by scoring the candidates (auto, auto_each,
/// brightest).
bool is_chosen(StrokeLight::Kind k);

struct StrokePoint {
    Vec2f position{0.f};  ///< pixels
    Float pressure = 1.f;
};

struct Stroke {
    Tool tool = Tool::Highlight;
    StrokeLight light;
    Float radius = 20.f;
    Float hardness = 0.5f;
    Float strength = 1.f;
    Float spacing = 0.25f;
    Float value = 1.f;                 ///< the strength tool's target
    Float width = kCurveDefaultWidth;  ///< curve: half width at half maximum, pixels
    std::vector<StrokePoint> points;
    Image mask;  ///< one channel, the view's size; empty when the stroke has points
    std::string mask_path;
    std::string where;   ///< "<file>: views[i].strokes[j]", the prefix of replay errors
    std::string source;  ///< the stroke's JSON object as read (what format_strokes writes)
};

struct StrokeView {
    std::string name;
    std::string camera_name;  ///< a glTF camera, resolved by resolve_strokes()
    Camera camera;            ///< the look-at camera, or the resolved glTF camera
    int width = 0, height = 0;
    std::vector<Stroke> strokes;
    std::string where;          ///< "<file>: views[i]"
    std::string camera_source;  ///< the camera's JSON as read: a name string or a look-at object
};

struct StrokeFile {
    std::string path;  ///< the name errors use
    std::vector<StrokeView> views;
    bool resolved = false;
};

/// Reads and validates a stroke file (masks are loaded and checked too).
StrokeFile load_strokes(const std::string &path);
/// Parses stroke-file text. `name` is the file name errors use; relative mask paths are
/// resolved against `base_dir` ("" = the current directory).
StrokeFile parse_strokes(const std::string &text, const std::string &name,
                         const std::string &base_dir = "");
/// Resolves glTF camera names and checks light indices (and that "auto" has a punctual
/// light or an environment to choose from) against the scene. Throws Error naming the
/// file and JSON path.
void resolve_strokes(StrokeFile *file, const Scene &scene);
/// The light checks of resolve_strokes for one view.
void check_view_lights(const StrokeView &view, const Scene &scene);

/// The file as stroke-file text (see the top of this file): views in order, each with its
/// name, camera, width, height and strokes, one stroke per line. Throws Error for a view or
/// stroke that parse_strokes did not make (it has no JSON source to write).
std::string format_strokes(const StrokeFile &file);
/// format_strokes(file) written to `path` (write_stroke_text).
void write_strokes(const std::string &path, const StrokeFile &file);
/// Stroke-file text written to `path` as it is, atomically (a temporary file renamed into
/// place: a failure leaves no file). Throws Error naming the path.
void write_stroke_text(const std::string &path, const std::string &text);

/// Brush falloff: 1 for x ≤ hardness, 1 − smoothstep from hardness to 1, 0 for x ≥ 1
/// (x = distance / radius). hardness = 1 gives a hard disc.
Float brush_falloff(Float x, Float hardness);

/// A stamp laid along a stroke: its centre, pressure and the stroke's direction there.
struct Stamp {
    Vec2f center{0.f};
    Float pressure = 1.f;
    Vec2f direction{1.f, 0.f};  ///< unit, pixels (y down); (1, 0) for a single point
};
/// Stamps every spacing × radius pixels of arc length along the polyline, starting at its
/// first point (k·Δ for k = 0 … ⌊L/Δ⌋); pressure is interpolated linearly along each
/// segment, the direction is the segment's. Zero-length segments are skipped.
std::vector<Stamp> lay_stamps(const Stroke &stroke);

}  // namespace microsculpt
