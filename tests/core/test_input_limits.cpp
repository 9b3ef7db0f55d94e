// tests/core/test_input_limits.cpp — limits on values and sizes that come from input
// (issue 10): extreme environment texels, sampling weights, camera validation and the
// memory budget checked before allocation.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/envmap.h"
#include "stats/test_support.h"
#include "util/budget.h"
#include "util/error.h"
#include "util/image.h"
#include "util/image_io.h"
#include "util/sampling.h"

using namespace microsculpt;
using microsculpt::test::TempDir;

namespace {

std::string error_of(const std::function<void()> &f) {
    try {
        f();
    } catch (const Error &e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(InputLimits, EnvironmentTexelOfFltMaxIsAClearError) {
    // Was an internal check failure (abort) in Distribution1D: the filter sum overflowed.
    Image img(8, 4, 3);
    img.set_rgb(3, 1, Color3f(FLT_MAX));
    std::string msg = error_of([&] { EnvironmentMap(img, 0, 1, false, "sky.exr"); });
    EXPECT_NE(msg.find("sky.exr: texel (3, 1) exceeds 1e20"), std::string::npos) << msg;
    // 1e20 itself is accepted, and so are sun-like values.
    img.set_rgb(3, 1, Color3f(1e20f));
    EXPECT_NO_THROW(EnvironmentMap(img, 0, 1, false, "sky.exr"));
}

TEST(InputLimits, NonFiniteDistributionWeightsThrowInsteadOfAborting) {
    // The mean of finite floats is finite: FLT_MAX weights are fine, an infinite one is not.
    EXPECT_NO_THROW(Distribution1D({FLT_MAX, FLT_MAX, FLT_MAX}));
    std::string msg = error_of([] {
        Distribution1D d({1.f, std::numeric_limits<float>::infinity()});
    });
    EXPECT_NE(msg.find("weight 1 is not finite"), std::string::npos) << msg;
    msg = error_of([] { Distribution1D d({1.f, std::nanf("")}); });
    EXPECT_NE(msg.find("weight 1"), std::string::npos) << msg;
    Distribution1D ok({1.f, 3.f});
    EXPECT_FLOAT_EQ(ok.integral(), 2.f);
}

TEST(InputLimits, CameraValidation) {
    Camera ok = Camera::look_at(Vec3f(0, 0, 3), Vec3f(0), Vec3f(0, 1, 0), radians(40.f));
    EXPECT_EQ(ok.problem(), "");
    auto problem = [](Vec3f eye, Vec3f target, Vec3f up, Float fov) {
        return Camera::look_at(eye, target, up, fov).problem();
    };
    float inf = std::numeric_limits<float>::infinity();
    EXPECT_NE(problem(Vec3f(inf, 0, 0), Vec3f(0), Vec3f(0, 1, 0), 0.7f), "");
    EXPECT_NE(problem(Vec3f(3e38f, 0, 0), Vec3f(-3e38f, 0, 0), Vec3f(0, 1, 0), 0.7f), "");
    EXPECT_NE(problem(Vec3f(1), Vec3f(1), Vec3f(0, 1, 0), 0.7f), "");
    EXPECT_NE(problem(Vec3f(0, 0, 3), Vec3f(0), Vec3f(0), 0.7f), "");
    EXPECT_NE(problem(Vec3f(0, 0, 3), Vec3f(0), Vec3f(0, 1, 0), 0.f), "");
    EXPECT_NE(problem(Vec3f(0, 0, 3), Vec3f(0), Vec3f(0, 1, 0), kPi), "");
    // up parallel to the view direction still has a basis.
    EXPECT_EQ(problem(Vec3f(0, 3, 0), Vec3f(0), Vec3f(0, 1, 0), 0.7f), "");
    // A scale-0 or singular node matrix makes a camera without a view direction.
    Mat4f zero(1.f);
    zero[0] = zero[1] = zero[2] = Vec4f(0.f);
    EXPECT_NE(Camera::from_matrix(zero, 0.7f).problem(), "");
    std::string msg = error_of([&] { Camera::from_matrix(zero, 0.7f).validate("cam"); });
    EXPECT_EQ(msg.rfind("cam: ", 0), 0u) << msg;
    // Every ray of a valid camera is finite, also at the image corners.
    CameraFrame f = ok.frame(64, 48);
    for (Vec2f p : {Vec2f(0, 0), Vec2f(64, 48), Vec2f(32, 24)})
        EXPECT_TRUE(is_finite(f.generate_ray(p).d));
}

TEST(InputLimits, MemoryBudgetIsCheckedWithoutOverflow) {
    EXPECT_NO_THROW(check_memory_budget(uint64_t(1) << 20, 16, "small"));
    std::string msg = error_of([] { check_memory_budget(uint64_t(1) << 40, 16, "big"); });
    EXPECT_NE(msg.find("big needs 16777216 MiB, more than the 4096 MiB memory budget"),
              std::string::npos)
        << msg;
    msg = error_of([] { check_memory_budget(~uint64_t(0), ~uint64_t(0), "wrap"); });
    EXPECT_NE(msg.find("memory budget"), std::string::npos) << msg;
}

TEST(InputLimits, ImageDeclaringMoreTexelsThanTheBudgetIsRefusedBeforeReading) {
    TempDir dir("limits");
    // A Radiance .hdr header declaring 32768 x 65536 texels (24 GiB as float) and no data.
    std::string path = dir.file("huge.hdr");
    std::ofstream(path, std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n"
                                          << "-Y 32768 +X 65536\n";
    std::string msg = error_of([&] { read_image(path); });
    EXPECT_NE(msg.find("huge.hdr"), std::string::npos) << msg;
    EXPECT_NE(msg.find("memory budget"), std::string::npos) << msg;
}

TEST(InputLimits, ImageFarTooSmallForTheSizeItDeclaresIsRefusedBeforeDecoding) {
    TempDir dir("limits");
    // A Radiance header declaring 8192 x 8192 texels (within the memory budget) and no
    // data: over 32768 pixels a byte, so it is refused before the decoder allocates.
    const std::string header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8192 +X 8192\n";
    std::string path = dir.file("tiny.hdr");
    std::ofstream(path, std::ios::binary) << header;
    std::string msg = error_of([&] { read_image(path); });
    EXPECT_NE(msg.find("tiny.hdr: declares 8192x8192 pixels but holds only " +
                       std::to_string(header.size()) + " bytes (truncated or corrupt)"),
              std::string::npos)
        << msg;
    // A small declared size passes this check; its missing data is then found by the
    // structure check, with a message of its own.
    std::string small = dir.file("small.hdr");
    std::ofstream(small, std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n"
                                           << "-Y 64 +X 64\n";
    msg = error_of([&] { read_image(small); });
    EXPECT_NE(msg.find("small.hdr"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("holds only"), std::string::npos) << msg;
}
