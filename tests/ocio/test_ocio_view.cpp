// tests/ocio/test_ocio_view.cpp — the --ocio view (util/view_transform.h, through the
// dlopened plugin core/util/ocio/ocio_plugin.cpp) against OpenColorIO's own processor,
// built here directly from the same config: a config the test writes (a display with an
// ExponentTransform view, also checked against the closed form v^(1/2.2), and a
// FileTransform view of a 1D LUT the test writes); the errors for a missing config and an
// unknown view (the config's views listed); and, when Debian's Blender is installed, the
// built-in filmic against Blender 3.4's own "Filmic" view on a grey ramp (docs/color.md).
#include <gtest/gtest.h>

#include <OpenColorIO/OpenColorIO.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/view_transform.h"

namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;
using namespace microsculpt;

namespace {

const char *kConfig = R"(ocio_profile_version: 1
search_path: .
roles:
  scene_linear: linear
  default: linear
displays:
  sRGB:
    - !<View> {name: Gamma, colorspace: gamma}
    - !<View> {name: Lut, colorspace: lut}
active_displays: [sRGB]
active_views: [Gamma, Lut]
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: gamma
    from_reference: !<ExponentTransform> {value: [2.2, 2.2, 2.2, 1], direction: inverse}
  - !<ColorSpace>
    name: lut
    from_reference: !<FileTransform> {src: ramp.spi1d, interpolation: linear}
)";

fs::path write_config() {
    const fs::path dir = fs::temp_directory_path() / ("ms_ocio_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "config.ocio") << kConfig;
    std::ofstream lut(dir / "ramp.spi1d");
    lut << "Version 1\nFrom 0.0 1.0\nLength 5\nComponents 1\n{\n";
    for (double v : {0.0, 0.4, 0.6, 0.9, 1.0}) lut << "  " << v << "\n";
    lut << "}\n";
    return dir / "config.ocio";
}

std::vector<Float> ramp() {
    std::vector<Float> rgb;
    for (int i = 0; i < 200; ++i) {
        const Float v = Float(i) / 50.f;  // 0 .. 4
        rgb.insert(rgb.end(), {v, 0.5f * v, 0.25f * v});
    }
    return rgb;
}

std::vector<float> ocio_reference(const std::string &config, const char *view,
                                  std::vector<float> rgb) {
    auto cfg = OCIO::Config::CreateFromFile(config.c_str());
    auto cpu = cfg->getProcessor(OCIO::ROLE_SCENE_LINEAR, cfg->getDefaultDisplay(), view,
                                 OCIO::TRANSFORM_DIR_FORWARD)
                   ->getDefaultCPUProcessor();
    OCIO::PackedImageDesc desc(rgb.data(), long(rgb.size() / 3), 1, 3);
    cpu->apply(desc);
    return rgb;
}

ViewTransform ocio_view(const std::string &config, const std::string &view) {
    return resolve_view("standard", config, view);
}

}  // namespace

TEST(OcioView, MatchesOpenColorIOsProcessorOnARamp) {
    const std::string config = write_config().string();
    const std::vector<Float> in = ramp();
    for (const char *view : {"Gamma", "Lut"}) {
        const std::vector<Float> got =
            to_display(in, 3, 1.f, true, ocio_view(config, view), "ramp");
        const std::vector<float> want = ocio_reference(config, view, in);
        ASSERT_EQ(got.size(), want.size());
        double worst = 0;
        for (size_t i = 0; i < got.size(); ++i)
            worst = std::fmax(worst, std::fabs(got[i] - want[i]));
        EXPECT_LE(worst, 1e-6) << view;
    }
    // The exponent view in closed form, with the exposure applied first (x2).
    const std::vector<Float> got = to_display(in, 3, 2.f, true, ocio_view(config, "Gamma"), "r");
    for (size_t i = 0; i < got.size(); ++i)
        EXPECT_NEAR(got[i], std::pow(2.0 * in[i], 1.0 / 2.2), 2e-4) << i;
    // The LUT's knots: 0.5 lies halfway between 0.4 and 0.6 → 0.6; 0.125 → 0.2.
    const std::vector<Float> knots =
        to_display({0.5f, 0.125f, 1.f}, 3, 1.f, true, ocio_view(config, "Lut"), "k");
    EXPECT_NEAR(knots[0], 0.6f, 1e-5f);
    EXPECT_NEAR(knots[1], 0.2f, 1e-5f);
    EXPECT_NEAR(knots[2], 1.f, 1e-5f);
}

TEST(OcioView, DefaultViewAndErrors) {
    const std::string config = write_config().string();
    // No --ocio-view: the display's default (first) view, Gamma.
    const std::vector<Float> def =
        to_display({0.5f, 0.5f, 0.5f}, 3, 1.f, true, ocio_view(config, ""), "d");
    EXPECT_NEAR(def[0], std::pow(0.5, 1 / 2.2), 2e-4);
    try {
        check_view(ocio_view(config, "Filmic"));
        FAIL() << "an unknown view must be refused";
    } catch (const Error &e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(config), std::string::npos) << m;
        EXPECT_NE(m.find("\"Filmic\""), std::string::npos) << m;
        EXPECT_NE(m.find("views: Gamma, Lut"), std::string::npos) << m;
    }
    try {
        check_view(ocio_view("/no/such/config.ocio", "Gamma"));
        FAIL() << "a missing config must be refused";
    } catch (const Error &e) {
        EXPECT_EQ(std::string(e.what()).rfind("/no/such/config.ocio: ", 0), 0u) << e.what();
    }
}

TEST(OcioView, BuiltInFilmicAgainstBlendersFilmic) {
    const char *blender = "/usr/share/blender/datafiles/colormanagement/config.ocio";
    if (!fs::exists(blender)) GTEST_SKIP() << "Debian's blender is not installed";
    std::vector<Float> grey;
    for (int i = 0; i <= 330; ++i) {
        const Float v = 0.18f * std::exp2(-10.f + 16.5f * Float(i) / 330.f);
        grey.insert(grey.end(), {v, v, v});
    }
    ViewTransform filmic;
    filmic.kind = ViewKind::Filmic;
    const std::vector<Float> ours = to_display(grey, 3, 1.f, true, filmic, "grey");
    const std::vector<float> theirs = ocio_reference(blender, "Filmic", grey);
    double worst = 0, sum = 0;
    for (size_t i = 0; i < ours.size(); ++i) {
        worst = std::fmax(worst, std::fabs(ours[i] - theirs[i]));
        sum += std::fabs(ours[i] - theirs[i]);
    }
    std::printf("filmic vs Blender Filmic, grey -10..+6.5 EV: max %.4f, mean %.4f\n", worst,
                sum / double(ours.size()));
    EXPECT_LE(worst, 0.005);
}
