// tests/core/test_camera_projection.cpp — the pinhole projection (scene/camera.h
// CameraProjection, behind Camera::project and the brush's views): film positions and depths
// worked out by hand for a 90° camera on a 2:1 image, points behind the eye, the eye point.
#include <gtest/gtest.h>

#include "scene/camera.h"

namespace microsculpt {
namespace {

TEST(CameraProjection, PinholeMapping) {
    // Eye at +3Z looking at the origin, yfov 90° (tan = 1), 200 × 100 pixels (aspect 2).
    const Camera cam = Camera::look_at(Vec3f(0, 0, 3), Vec3f(0, 0, 0), Vec3f(0, 1, 0), kPiOver2);
    const CameraProjection proj(cam, 200, 100);
    EXPECT_EQ(proj.width(), 200);
    EXPECT_EQ(proj.height(), 100);
    Vec2f film;
    Float depth = 0;
    ASSERT_TRUE(proj.project(Vec3f(0, 0, 0), &film, &depth));
    EXPECT_NEAR(film.x, 100.f, 1e-4f);  // the image centre
    EXPECT_NEAR(film.y, 50.f, 1e-4f);
    EXPECT_NEAR(depth, 3.f, 1e-6f);
    // x = 1 at depth 3: sx = 1 / (3 · 1 · 2) → (1/6 + 1) · 100 px.
    ASSERT_TRUE(proj.project(Vec3f(1, 0, 0), &film, nullptr));
    EXPECT_NEAR(film.x, 100.f * (1.f + 1.f / 6.f), 1e-3f);
    EXPECT_NEAR(film.y, 50.f, 1e-4f);
    // y = 1 (up): sy = 1/3, above the centre (y runs down): (1 − 1/3) · 50 px.
    ASSERT_TRUE(proj.project(Vec3f(0, 1, 0), &film, &depth));
    EXPECT_NEAR(film.y, 50.f * (1.f - 1.f / 3.f), 1e-3f);
    // Behind the eye, and on its plane.
    EXPECT_FALSE(proj.project(Vec3f(0, 0, 5), &film, &depth));
    EXPECT_FALSE(proj.project(Vec3f(1, 0, 3), &film, &depth));
    EXPECT_EQ(proj.eye_point(Vec3f(4, 5, 6)), Vec3f(0, 0, 3));
    // Camera::project is the same mapping.
    Vec2f f2;
    ASSERT_TRUE(cam.project(Vec3f(0.3f, -0.2f, 0.5f), 200, 100, &f2, nullptr));
    ASSERT_TRUE(proj.project(Vec3f(0.3f, -0.2f, 0.5f), &film, nullptr));
    EXPECT_EQ(film, f2);
}

TEST(CameraProjection, InvertsThePrimaryRays) {
    const Camera cam =
        Camera::look_at(Vec3f(1, 2, 5), Vec3f(0, 0.5f, 0), Vec3f(0, 1, 0), radians(35.f));
    const CameraProjection proj(cam, 320, 240);
    for (Vec2f px : {Vec2f(0.5f, 0.5f), Vec2f(160, 120), Vec2f(300.25f, 17.75f)}) {
        Ray r = cam.generate_ray(px, 320, 240);
        Vec2f film;
        ASSERT_TRUE(proj.project(r.o + 4.f * r.d, &film, nullptr));
        EXPECT_NEAR(film.x, px.x, 2e-3f);
        EXPECT_NEAR(film.y, px.y, 2e-3f);
    }
}

}  // namespace
}  // namespace microsculpt
