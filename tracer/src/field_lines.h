// tracer/src/field_lines.h — the field overlay's two steps (private to tracer/; the public
// entry points and the overlay's contract are render_field_lines() and
// composite_field_lines() in tracer/render.h): the segments of the grid cells, found by one
// primary ray per cell centre, and their rasterisation into a premultiplied RGBA image.
//
// The full frame is divided into square cells of `spacing` pixels, cell (i, j) covering
// [i·s, (i+1)·s) × [j·s, (j+1)·s), pixel (0,0) top-left (DESIGN §2). Through each cell
// centre whose position lies inside the frame one primary ray is traced (the renderer's
// camera ray through that film position); where it hits a surface whose anisotropy
// strength is > 0, the groove direction at the hit (exactly as the renderer shades it:
// compute_interaction) is carried to the screen by the camera projection (central
// difference of Camera::project along the groove), and a segment of 0.8·spacing pixels
// along that screen direction is centred on the cell centre. Isotropic surfaces (strength
// 0), misses and grooves seen end-on get no segment.
// Drawing: each segment is a 1-px antialiased line (pixel coverage 1 − d for a pixel
// centre at distance d < 1 from the segment, round caps) in kFieldLineColour over a black
// halo about 3 px wide (coverage min(1, 2 − d) for d < 2, opacity kFieldLineHaloOpacity)
// so that it reads on highlights as well as on shadows.
#pragma once

#include <vector>

#include "scene/camera.h"
#include "tracer/prepared_scene.h"
#include "tracer/render_options.h"
#include "util/image.h"

namespace microsculpt {

const Color3f kFieldLineColour(1.f, 1.f, 1.f);
constexpr Float kFieldLineHaloOpacity = 0.7f;
constexpr Float kFieldLineLength = 0.8f;  ///< segment length, in cell spacings

/// One drawn segment: centre and unit direction in film pixels (y down; a line, so the
/// sign is arbitrary), and its grid cell.
struct FieldLineSegment {
    Vec2f centre{0.f};
    Vec2f direction{1.f, 0.f};
    int cell_x = 0, cell_y = 0;
};

/// The segments of the cells of a width × height frame that overlap `crop` (x1 < 0: the
/// whole frame), in row-major cell order. Throws Error when spacing < 2.
std::vector<FieldLineSegment> field_line_segments(const PreparedScene &scene, const Camera &camera,
                                                  int width, int height, int spacing,
                                                  const CropWindow &crop = {});

/// Rasterises segments of length kFieldLineLength·spacing into the crop (the image is
/// the crop's size): RGBA, premultiplied.
Image draw_field_lines(const std::vector<FieldLineSegment> &segments, int spacing,
                       const CropWindow &crop);

}  // namespace microsculpt
