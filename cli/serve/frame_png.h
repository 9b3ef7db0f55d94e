// cli/serve/frame_png.h — the editor's frames as PNG bytes in memory (no file written).
//
// to_display_png: the linear RGB render scaled by 2^exposure, through the display view
// (util/view_transform.h to_display; default the sRGB curve), clamped to [0, 1] and
// rounded to the nearest 8-bit code — the rule of util/image_io.h write_ldr, so a frame's
// pixels are the pixels `microsculpt render -o x.png --exposure E --view V` writes.
// overlay_png: the premultiplied RGBA field-lines overlay (tracer/render.h) as a
// straight-alpha 8-bit RGBA PNG for the page to draw over the canvas.
// The PNG is written by util/png.h (untagged, one IDAT, filter type 0 on every row).
#pragma once

#include <string>

#include "util/image.h"
#include "util/view_transform.h"

namespace microsculpt::serve {

std::string to_display_png(const Image &rgb, Float exposure, const ViewTransform &view = {});
std::string overlay_png(const Image &rgba_premultiplied);

}  // namespace microsculpt::serve
