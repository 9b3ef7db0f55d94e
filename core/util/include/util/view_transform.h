// util/view_transform.h — the display view transform: scene-linear RGB (after exposure) to
// display-encoded values in [0, 1], applied to PNG/JPEG outputs and the editor's frames
// just before quantisation (DESIGN §8 "Display"). EXR outputs never go through it.
//
// Views (formulas in docs/color.md, which also gives their measured distance to Blender's):
//  - standard: the sRGB curve per channel (util/image.h linear_to_srgb), values above 1
//    clipped by the quantiser: bit for bit what write_ldr did before views existed.
//  - filmic: per channel, a log2 shaper over Blender Filmic's 16.5-stop range around
//    0.18 (-10 .. +6.5 EV) followed by the contrast sigmoid below; 0.18 → kFilmicGrey.
//  - agx: after Troy Sobotka's AgX: an inset matrix (each primary pulled toward the
//    achromatic axis), a log2 encoding over -12.47393 .. +4.026069 EV around 0.18, the
//    contrast sigmoid, and the outset matrix (the inset's inverse); 0.18 → kAgxGrey.
//  - ocio: OpenColorIO's processor for (config, view of the config's default display),
//    from a plugin library (libmicrosculpt_ocio.so) loaded with dlopen on first use, so
//    nothing of OpenColorIO is mapped unless --ocio is used. Its config defaults to $OCIO.
// The contrast sigmoid maps x in [0, 1] to [0, 1]: through the pivot (x0, y0) with slope s,
// a hyperbolic toe below and shoulder above, h(u) = u / (1 + u^p)^(1/p), each scaled so the
// curve ends exactly at (0, 0) and (1, 1) — monotone and C1, no lookup table.
// Errors are microsculpt::Error naming the config file or the view.
#pragma once

#include <string>
#include <vector>

#include "util/math.h"

namespace microsculpt {

enum class ViewKind { Standard, Filmic, Agx, Ocio };

struct ViewTransform {
    ViewKind kind = ViewKind::Standard;
    std::string ocio_config;  ///< Ocio: the config file (resolved; see resolve_view)
    std::string ocio_view;    ///< Ocio: a view of the config's default display
};

/// Display value of scene-linear 0.18 under filmic and agx.
constexpr Float kFilmicGrey = 0.5f;
constexpr Float kAgxGrey = 0.5f;

/// The view of the CLI options: `view` is standard|filmic|agx; a non-empty `ocio_config`
/// (or, when `ocio_view` is given without one, $OCIO) selects OpenColorIO. Throws Error on
/// an unknown view name, an --ocio-view without a config, or a --view other than standard
/// beside --ocio. The config is not opened here (see check_view).
ViewTransform resolve_view(const std::string &view, const std::string &ocio_config,
                           const std::string &ocio_view);
/// "standard", "filmic", "agx" or "ocio:<view>".
std::string view_name(const ViewTransform &view);
/// Loads what `view` needs (for ocio: the plugin, the config and its view) so that a bad
/// config fails before any work; Error("<config>: ...") otherwise.
void check_view(const ViewTransform &view);

/// One pixel, scene-linear RGB → display-encoded (not clamped; NaN stays NaN).
Color3f view_standard(Color3f rgb);
Color3f view_filmic(Color3f rgb);
Color3f view_agx(Color3f rgb);
/// The contrast sigmoid (see above), exposed for tests.
Float view_sigmoid(Float x, Float x0, Float y0, Float slope, Float toe_power, Float shoulder_power);

/// The display values of an interleaved image of `channels` (1..4; alpha — the last of 2
/// and 4 — is copied untouched): colour multiplied by `scale`, then the view when `srgb`
/// is true, else left linear (then only the standard view is allowed). A grey channel goes
/// through the view as (v, v, v). `name` names the image in errors.
std::vector<Float> to_display(const std::vector<Float> &data, int channels, Float scale, bool srgb,
                              const ViewTransform &view, const std::string &name);

}  // namespace microsculpt
