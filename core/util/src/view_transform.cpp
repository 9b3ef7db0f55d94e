// util/view_transform.cpp — the built-in views and the lazy OpenColorIO plugin loader (see
// util/view_transform.h; formulas in docs/color.md).
#include "util/view_transform.h"

#include "plugin_loader.h"

#include <dlfcn.h>

#include <cmath>
#include <cstdlib>
#include <mutex>

#include "util/error.h"
#include "util/image.h"

#ifndef MICROSCULPT_OCIO_PLUGIN_BUILD_PATH
#define MICROSCULPT_OCIO_PLUGIN_BUILD_PATH ""
#endif

namespace microsculpt {

namespace {

/// h(u) = u / (1 + u^p)^(1/p): slope 1 at 0, tends to 1.
Float hyperbolic(Float u, Float p) { return u / std::pow(1.f + std::pow(u, p), 1.f / p); }

/// One side of the sigmoid: from the pivot (value y0, slope `slope`) over a run `run` of x
/// to a rise `rise`; `d` in [0, run] is the distance from the pivot.
Float sigmoid_side(Float d, Float run, Float rise, Float slope, Float power) {
    const Float a = slope * run;  // the rise of the tangent line; must exceed `rise`
    const Float k = a / std::pow(std::pow(a / rise, power) - 1.f, 1.f / power);
    return k * hyperbolic(slope * d / k, power);
}

/// (log2(v / 0.18) - lo) / (hi - lo), clamped to [0, 1]; v ≤ 0 (and NaN) gives 0.
Float log_encode(Float v, Float lo_ev, Float hi_ev) {
    if (!(v > 0.f)) return 0.f;
    const Float x = (std::log2(v / 0.18f) - lo_ev) / (hi_ev - lo_ev);
    return std::fmin(std::fmax(x, 0.f), 1.f);
}

// Filmic: Blender's Filmic range, -10 .. +6.5 EV around 0.18 (docs/color.md: the slope and
// powers are fitted to Blender 3.4's "Filmic" view on a grey ramp).
constexpr Float kFilmicLoEv = -10.f, kFilmicHiEv = 6.5f;
constexpr Float kFilmicSlope = 2.16f, kFilmicToe = 2.4f, kFilmicShoulder = 3.4f;

// AgX: Sobotka's log range and pivot (the sigmoid's output is a 2.4-power encoding, so
// 0.18 lands on 0.18^(1/2.4) there and on linear_to_srgb(0.18) on the display).
constexpr Float kAgxLoEv = -12.47393f, kAgxHiEv = 4.026069f;
constexpr Float kAgxSlope = 2.4f, kAgxToe = 1.5f, kAgxShoulder = 1.5f;
/// Inset: M = (1 - k)·I + (k/3)·J with k = 0.3 (J: all ones), i.e. each primary pulled 30%
/// toward the achromatic axis: diagonal 0.8, off-diagonal 0.1; rows sum to 1, so grey stays
/// grey. The outset is M's exact inverse.
constexpr Float kAgxInsetDiag = 0.8f, kAgxInsetOff = 0.1f;

Color3f agx_inset(Color3f c) {
    const Float sum = c.x + c.y + c.z;
    return (kAgxInsetDiag - kAgxInsetOff) * c + Color3f(kAgxInsetOff * sum);
}
/// Inverse of agx_inset: M = d·I + o·J with d = diag - off; M^-1 = I/d - o/(d(d + 3o))·J.
Color3f agx_outset(Color3f c) {
    const Float d = kAgxInsetDiag - kAgxInsetOff, o = kAgxInsetOff;
    const Float sum = c.x + c.y + c.z;
    return c / d - Color3f(o * sum / (d * (d + 3.f * o)));
}

// ---- the OpenColorIO plugin (libmicrosculpt_ocio.so, core/util/ocio/ocio_plugin.cpp) ----
using OcioApply = int (*)(const char *config, const char *view, float *rgb, long pixels,
                          char *error, int error_size);

OcioApply ocio_plugin() {
    static std::once_flag once;
    static OcioApply apply = nullptr;
    static std::string failure;
    std::call_once(once, [] {
        std::string path, why;
        void *h = load_plugin("libmicrosculpt_ocio.so", "MICROSCULPT_OCIO_PLUGIN",
                              MICROSCULPT_OCIO_PLUGIN_BUILD_PATH, &path, &why);
        if (h) apply = reinterpret_cast<OcioApply>(dlsym(h, "microsculpt_ocio_apply"));
        if (!h)
            failure = why;
        else if (!apply)
            failure = path + ": no microsculpt_ocio_apply";
        if (!apply) failure = "OpenColorIO support is not available (" + failure + ")";
    });
    if (!apply) throw Error("--ocio: " + failure);
    return apply;
}

void ocio_apply(const ViewTransform &view, float *rgb, long pixels) {
    char error[2048] = {0};
    if (ocio_plugin()(view.ocio_config.c_str(), view.ocio_view.c_str(), rgb, pixels, error,
                      int(sizeof error)) != 0)
        throw Error(error);
}

}  // namespace

Float view_sigmoid(Float x, Float x0, Float y0, Float slope, Float toe_power,
                   Float shoulder_power) {
    if (x >= x0) return y0 + sigmoid_side(x - x0, 1.f - x0, 1.f - y0, slope, shoulder_power);
    return y0 - sigmoid_side(x0 - x, x0, y0, slope, toe_power);
}

Color3f view_standard(Color3f c) {
    return Color3f(linear_to_srgb(c.x), linear_to_srgb(c.y), linear_to_srgb(c.z));
}

Color3f view_filmic(Color3f c) {
    constexpr Float x0 = -kFilmicLoEv / (kFilmicHiEv - kFilmicLoEv);
    auto one = [&](Float v) {
        if (std::isnan(v)) return v;
        return view_sigmoid(log_encode(v, kFilmicLoEv, kFilmicHiEv), x0, kFilmicGrey, kFilmicSlope,
                            kFilmicToe, kFilmicShoulder);
    };
    return Color3f(one(c.x), one(c.y), one(c.z));
}

Color3f view_agx(Color3f c) {
    if (std::isnan(c.x) || std::isnan(c.y) || std::isnan(c.z)) return Color3f(NAN);
    constexpr Float x0 = -kAgxLoEv / (kAgxHiEv - kAgxLoEv);
    const Float y0 = std::pow(0.18f, 1.f / 2.4f);
    const Color3f in = agx_inset(glm::max(c, Color3f(0.f)));
    Color3f s;
    for (int i = 0; i < 3; ++i)
        s[i] = view_sigmoid(log_encode(in[i], kAgxLoEv, kAgxHiEv), x0, y0, kAgxSlope, kAgxToe,
                            kAgxShoulder);
    const Color3f out = agx_outset(s);
    auto show = [](Float v) { return linear_to_srgb(std::pow(std::fmax(v, 0.f), 2.4f)); };
    return Color3f(show(out.x), show(out.y), show(out.z));
}

ViewTransform resolve_view(const std::string &view, const std::string &ocio_config,
                           const std::string &ocio_view) {
    ViewTransform out;
    std::string config = ocio_config;
    if (config.empty() && !ocio_view.empty()) {
        const char *env = std::getenv("OCIO");
        if (!env || !*env)
            throw Error("--ocio-view " + ocio_view + ": no --ocio CONFIG and $OCIO is not set");
        config = env;
    }
    if (!config.empty()) {
        if (!view.empty() && view != "standard")
            throw Error("--view " + view + " and --ocio CONFIG exclude each other");
        out.kind = ViewKind::Ocio;
        out.ocio_config = config;
        out.ocio_view = ocio_view;
        return out;
    }
    if (view.empty() || view == "standard")
        out.kind = ViewKind::Standard;
    else if (view == "filmic")
        out.kind = ViewKind::Filmic;
    else if (view == "agx")
        out.kind = ViewKind::Agx;
    else
        throw Error("--view: expected standard, filmic or agx, got '" + view + "'");
    return out;
}

std::string view_name(const ViewTransform &view) {
    switch (view.kind) {
    case ViewKind::Standard: return "standard";
    case ViewKind::Filmic: return "filmic";
    case ViewKind::Agx: return "agx";
    case ViewKind::Ocio: return "ocio:" + view.ocio_view;
    }
    return "standard";
}

void check_view(const ViewTransform &view) {
    if (view.kind == ViewKind::Ocio) ocio_apply(view, nullptr, 0);
}

std::vector<Float> to_display(const std::vector<Float> &data, int channels, Float scale, bool srgb,
                              const ViewTransform &view, const std::string &name) {
    if (!srgb && view.kind != ViewKind::Standard)
        throw Error(name + ": a view transform (" + view_name(view) +
                    ") needs display encoding; linear output takes the standard view only");
    const bool has_alpha = channels == 2 || channels == 4;
    const int colour = has_alpha ? channels - 1 : channels;
    const size_t pixels = channels > 0 ? data.size() / size_t(channels) : 0;
    std::vector<Float> out(data);
    // Standard (and linear) is per value, exactly the pre-view expression.
    if (view.kind == ViewKind::Standard) {
        for (size_t p = 0; p < pixels; ++p)
            for (int c = 0; c < colour; ++c) {
                Float &v = out[p * size_t(channels) + size_t(c)];
                v *= scale;
                if (srgb) v = linear_to_srgb(v);
            }
        return out;
    }
    auto rgb_of = [&](size_t p) {
        const Float *px = &data[p * size_t(channels)];
        return colour >= 3 ? Color3f(px[0], px[1], px[2]) * scale : Color3f(px[0] * scale);
    };
    auto store = [&](size_t p, Color3f c) {
        Float *px = &out[p * size_t(channels)];
        if (colour >= 3)
            px[0] = c.x, px[1] = c.y, px[2] = c.z;
        else
            px[0] = c.x;
    };
    if (view.kind == ViewKind::Ocio) {
        std::vector<float> rgb(pixels * 3);
        for (size_t p = 0; p < pixels; ++p) {
            const Color3f c = rgb_of(p);
            rgb[3 * p] = c.x, rgb[3 * p + 1] = c.y, rgb[3 * p + 2] = c.z;
        }
        ocio_apply(view, rgb.data(), long(pixels));
        for (size_t p = 0; p < pixels; ++p)
            store(p, Color3f(rgb[3 * p], rgb[3 * p + 1], rgb[3 * p + 2]));
        return out;
    }
    for (size_t p = 0; p < pixels; ++p)
        store(p, view.kind == ViewKind::Filmic ? view_filmic(rgb_of(p)) : view_agx(rgb_of(p)));
    return out;
}

}  // namespace microsculpt
