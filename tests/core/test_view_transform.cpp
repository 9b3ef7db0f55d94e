// tests/core/test_view_transform.cpp — the built-in display views (util/view_transform.h):
// the sigmoid's ends, pivot and slope; filmic and agx monotone over a ramp of stops, black
// at 0, mid-grey 0.18 at the documented display value, the white clip point where each
// view's log range ends; the standard view equal to the sRGB formula (written out here,
// in double, not the product's linear_to_srgb); alpha untouched; the option errors.
// (OpenColorIO's path is checked against OCIO's own processor in tests/ocio/.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/view_transform.h"

using namespace microsculpt;

namespace {

double srgb_oetf(double v) {
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

Float grey(Color3f (*view)(Color3f), double v) { return view(Color3f(Float(v))).x; }

}  // namespace

TEST(ViewTransform, SigmoidEndsPivotAndSlope) {
    const Float x0 = 0.6f, y0 = 0.5f, s = 2.2f;
    EXPECT_NEAR(view_sigmoid(0.f, x0, y0, s, 2.f, 3.f), 0.f, 1e-6f);
    EXPECT_NEAR(view_sigmoid(1.f, x0, y0, s, 2.f, 3.f), 1.f, 1e-6f);
    EXPECT_FLOAT_EQ(view_sigmoid(x0, x0, y0, s, 2.f, 3.f), y0);
    const Float h = 1e-3f;
    for (Float side : {-1.f, 1.f}) {
        const Float d = view_sigmoid(x0 + side * h, x0, y0, s, 2.f, 3.f) - y0;
        EXPECT_NEAR(d / (side * h), s, 0.01f) << "slope on side " << side;
    }
    Float prev = -1.f;
    for (int i = 0; i <= 1000; ++i) {
        const Float y = view_sigmoid(i / 1000.f, x0, y0, s, 2.f, 3.f);
        EXPECT_GT(y, prev) << "x = " << i / 1000.f;
        prev = y;
    }
}

TEST(ViewTransform, FilmicAndAgxAreMonotoneOnAStopRamp) {
    for (auto view : {&view_filmic, &view_agx}) {
        Float prev = -1.f;
        for (int i = 0; i <= 400; ++i) {
            const double ev = -14.0 + 22.0 * i / 400.0;  // -14 .. +8 stops around 0.18
            const Float y = grey(view, 0.18 * std::exp2(ev));
            EXPECT_GE(y, prev) << "ev " << ev;
            EXPECT_GE(y, 0.f);
            EXPECT_LE(y, 1.f + 1e-5f);
            prev = y;
        }
    }
}

TEST(ViewTransform, BlackGreyAndWhiteClip) {
    // Black: 0 and negatives give 0.
    for (auto view : {&view_filmic, &view_agx}) {
        EXPECT_NEAR(grey(view, 0.0), 0.f, 1e-6f);
        EXPECT_NEAR(grey(view, -1.0), 0.f, 1e-6f);
    }
    // Mid-grey: filmic 0.5 (Blender Filmic's 0.500), agx the sRGB code of 0.18 (0.4614).
    EXPECT_NEAR(grey(view_filmic, 0.18), 0.5f, 1e-5f);
    EXPECT_NEAR(kFilmicGrey, 0.5f, 0.f);
    EXPECT_NEAR(grey(view_agx, 0.18), srgb_oetf(0.18), 2e-5);
    // Filmic's range is -10 .. +6.5 stops: white at 0.18·2^6.5, still below just under it.
    EXPECT_NEAR(grey(view_filmic, 0.18 * std::exp2(6.5)), 1.f, 1e-5f);
    EXPECT_NEAR(grey(view_filmic, 0.18 * std::exp2(7.5)), 1.f, 1e-5f);
    EXPECT_LT(grey(view_filmic, 0.18 * std::exp2(6.0)), 0.999f);
    EXPECT_NEAR(grey(view_filmic, 0.18 * std::exp2(-10.0)), 0.f, 1e-5f);
    // AgX's range ends at +4.026069 stops (0.18 · 2^4.026069 = 2.93).
    EXPECT_NEAR(grey(view_agx, 0.18 * std::exp2(4.026069)), 1.f, 1e-4f);
    EXPECT_NEAR(grey(view_agx, 10.0), 1.f, 1e-4f);
    EXPECT_LT(grey(view_agx, 0.18 * std::exp2(3.5)), 0.99f);
    // NaN stays NaN (the quantiser makes it 0, as for the standard view).
    EXPECT_TRUE(std::isnan(view_filmic(Color3f(NAN)).x));
    EXPECT_TRUE(std::isnan(view_agx(Color3f(NAN, 0.f, 0.f)).y));
}

TEST(ViewTransform, AgxKeepsGreyGreyAndPrimariesInOrder) {
    const Color3f g = view_agx(Color3f(0.3f));
    EXPECT_NEAR(g.x, g.y, 1e-5f);
    EXPECT_NEAR(g.y, g.z, 1e-5f);
    const Color3f r = view_agx(Color3f(1.f, 0.05f, 0.05f));
    EXPECT_GT(r.x, r.y);
    EXPECT_NEAR(r.y, r.z, 1e-5f);
}

TEST(ViewTransform, StandardIsTheSrgbCurveAfterExposure) {
    std::vector<Float> data;
    for (int i = 0; i < 64; ++i) {
        data.push_back(Float(i) / 40.f);
        data.push_back(Float(i) / 400.f);
        data.push_back(Float(i) / 4.f);
        data.push_back(Float(i) / 63.f);  // alpha
    }
    const std::vector<Float> out = to_display(data, 4, 2.f, true, ViewTransform{}, "ramp");
    ASSERT_EQ(out.size(), data.size());
    for (size_t i = 0; i < data.size(); ++i) {
        if (i % 4 == 3)
            EXPECT_EQ(out[i], data[i]) << "alpha " << i;
        else
            EXPECT_NEAR(out[i], srgb_oetf(2.0 * data[i]), 2e-6) << i;
    }
    const std::vector<Float> linear = to_display(data, 4, 2.f, false, ViewTransform{}, "ramp");
    for (size_t i = 0; i < data.size(); ++i)
        EXPECT_EQ(linear[i], i % 4 == 3 ? data[i] : 2.f * data[i]);
}

TEST(ViewTransform, OtherViewsLeaveAlphaAndGreyChannelsRight) {
    ViewTransform filmic;
    filmic.kind = ViewKind::Filmic;
    const std::vector<Float> ya{0.18f, 0.25f, 1.f, 0.75f};
    const std::vector<Float> out = to_display(ya, 2, 1.f, true, filmic, "ya");
    EXPECT_NEAR(out[0], 0.5f, 1e-5f);
    EXPECT_EQ(out[1], 0.25f);
    EXPECT_EQ(out[3], 0.75f);
    try {
        to_display(ya, 2, 1.f, false, filmic, "ya.png");
        FAIL() << "a view with linear output must be refused";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("ya.png"), std::string::npos) << e.what();
    }
}

TEST(ViewTransform, ResolveOptions) {
    EXPECT_EQ(resolve_view("standard", "", "").kind, ViewKind::Standard);
    EXPECT_EQ(resolve_view("filmic", "", "").kind, ViewKind::Filmic);
    EXPECT_EQ(resolve_view("agx", "", "").kind, ViewKind::Agx);
    const ViewTransform o = resolve_view("standard", "c.ocio", "Film");
    EXPECT_EQ(o.kind, ViewKind::Ocio);
    EXPECT_EQ(o.ocio_config, "c.ocio");
    EXPECT_EQ(view_name(o), "ocio:Film");
    EXPECT_THROW(resolve_view("aces", "", ""), Error);
    EXPECT_THROW(resolve_view("filmic", "c.ocio", ""), Error);
    // --ocio-view alone takes $OCIO, and is an error without it.
    setenv("OCIO", "/env/config.ocio", 1);
    EXPECT_EQ(resolve_view("standard", "", "V").ocio_config, "/env/config.ocio");
    EXPECT_EQ(resolve_view("standard", "", "").kind, ViewKind::Standard);
    unsetenv("OCIO");
    EXPECT_THROW(resolve_view("standard", "", "V"), Error);
}
