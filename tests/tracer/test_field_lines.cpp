// tests/tracer/test_field_lines.cpp — the field_lines overlay (tracer/render.h render_field_lines;
// issue 8 deliverable 7): on a plane with a known uniform field, the drawn pixels of every grid
// cell lie along the expected screen direction (the angle of their principal axis, fitted
// per cell, against a pinhole projection written out here), one segment per grid cell
// whose centre sees the anisotropic surface, none on isotropic ones; crops give the
// full frame's pixels; the PNG composite.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "scene/procedural.h"
#include "tracer/render.h"
#include "util/error.h"

namespace microsculpt {
namespace {

constexpr int kW = 160, kH = 128, kSpacing = 16;

Material brushed(Float strength = 0.9f) {
    Material m;
    m.metallic_factor = 1.f;
    m.roughness_factor = 0.3f;
    m.has_anisotropy = true;
    m.anisotropy_strength = strength;
    return m;
}

/// make_plane(2, 8): the square |x|, |z| < 1 of y = 0, with the uniform groove u.
Scene plane_with_field(const Vec3f &u, Float strength = 0.9f) {
    Scene s;
    s.meshes.push_back(make_plane(2.f, 8));
    Mesh &m = s.meshes[0];
    m.material = 0;
    for (Vec3f &d : m.direction) d = u;
    m.loaded_direction = m.direction;
    m.field_source = FieldSource::MicrosculptAttribute;
    s.materials.push_back(brushed(strength));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    return s;
}

Image overlay(const Scene &s, const Camera &cam, CropWindow crop = {}) {
    RenderOptions o;
    o.width = kW;
    o.height = kH;
    o.spp = 1;
    o.max_depth = 1;
    o.aovs = {Aov::FieldLines};
    o.field_line_spacing = kSpacing;
    o.crop = crop;
    RenderResult r = render(s, cam, o);
    EXPECT_EQ(r.aovs.count("field_lines"), 1u);
    return r.aovs.at("field_lines");
}

/// A pinhole written out from the look-at parameters (not Camera::project).
struct Pinhole {
    Vec3f eye, right, up, forward;
    Float focal;  // pixels per unit of tangent, vertically
    Pinhole(Vec3f e, Vec3f target, Vec3f up_hint, Float yfov) : eye(e) {
        forward = glm::normalize(target - e);
        right = glm::normalize(glm::cross(forward, up_hint));
        up = glm::cross(right, forward);
        focal = 0.5f * Float(kH) / std::tan(0.5f * yfov);
    }
    Vec2f film(Vec3f p) const {
        Vec3f d = p - eye;
        Float z = glm::dot(d, forward);
        return Vec2f(0.5f * kW + focal * glm::dot(d, right) / z,
                     0.5f * kH - focal * glm::dot(d, up) / z);
    }
    /// The point of y = 0 seen through film position f (false: a miss of the square).
    bool plane_point(Vec2f f, Vec3f *p) const {
        Vec3f d = forward + ((f.x - 0.5f * kW) / focal) * right - ((f.y - 0.5f * kH) / focal) * up;
        if (!(d.y < 0)) return false;
        *p = eye + (-eye.y / d.y) * d;
        return std::abs(p->x) < 1.f && std::abs(p->z) < 1.f;
    }
};

struct CellFit {
    int cell_x, cell_y;
    double weight;     ///< Σ core coverage
    double angle_deg;  ///< principal axis, screen (y down), in [0, 180)
    Vec2f centroid;
    double half_extent;  ///< largest |projection| of a core pixel (> 0.25) on the axis
};

/// Principal axis of the core-coverage (channel 0: the line colour is white) pixels of
/// each cell; the core never leaves its cell (0.4·16 + 1 < 8 px).
std::vector<CellFit> fit_cells(const Image &img, int x_offset = 0, int y_offset = 0) {
    std::vector<CellFit> out;
    for (int cy = 0; cy * kSpacing < kH; ++cy)
        for (int cx = 0; cx * kSpacing < kW; ++cx) {
            double w = 0, mx = 0, my = 0;
            for (int y = cy * kSpacing; y < (cy + 1) * kSpacing; ++y)
                for (int x = cx * kSpacing; x < (cx + 1) * kSpacing; ++x) {
                    int ix = x - x_offset, iy = y - y_offset;
                    if (ix < 0 || iy < 0 || ix >= img.width() || iy >= img.height()) continue;
                    double c = img.at(ix, iy, 0);
                    w += c;
                    mx += c * (x + 0.5);
                    my += c * (y + 0.5);
                }
            if (!(w > 0)) continue;
            mx /= w;
            my /= w;
            double sxx = 0, syy = 0, sxy = 0;
            for (int y = cy * kSpacing; y < (cy + 1) * kSpacing; ++y)
                for (int x = cx * kSpacing; x < (cx + 1) * kSpacing; ++x) {
                    int ix = x - x_offset, iy = y - y_offset;
                    if (ix < 0 || iy < 0 || ix >= img.width() || iy >= img.height()) continue;
                    double c = img.at(ix, iy, 0), dx = x + 0.5 - mx, dy = y + 0.5 - my;
                    sxx += c * dx * dx;
                    syy += c * dy * dy;
                    sxy += c * dx * dy;
                }
            double a = 0.5 * std::atan2(2 * sxy, sxx - syy);
            double ext = 0;
            for (int y = cy * kSpacing; y < (cy + 1) * kSpacing; ++y)
                for (int x = cx * kSpacing; x < (cx + 1) * kSpacing; ++x) {
                    int ix = x - x_offset, iy = y - y_offset;
                    if (ix < 0 || iy < 0 || ix >= img.width() || iy >= img.height()) continue;
                    if (img.at(ix, iy, 0) <= 0.25f) continue;
                    ext = std::max(
                        ext, std::abs((x + 0.5 - mx) * std::cos(a) + (y + 0.5 - my) * std::sin(a)));
                }
            double deg = a * 180.0 / kPi;
            if (deg < 0) deg += 180.0;
            out.push_back({cx, cy, w, deg, Vec2f(Float(mx), Float(my)), ext});
        }
    return out;
}

/// Difference of two line angles in degrees, in [0, 90].
double line_angle_diff(double a, double b) {
    double d = std::fmod(std::abs(a - b), 180.0);
    return std::min(d, 180.0 - d);
}

/// Cell centres (film) whose ray meets the plane's square.
int covered_cells(const Pinhole &ph) {
    int n = 0;
    for (int cy = 0; (cy + 0.5) * kSpacing < kH; ++cy)
        for (int cx = 0; (cx + 0.5) * kSpacing < kW; ++cx) {
            Vec3f p;
            n += ph.plane_point(Vec2f((cx + 0.5f) * kSpacing, (cy + 0.5f) * kSpacing), &p);
        }
    return n;
}

TEST(FieldLines, SegmentsFollowAUniformFieldSeenFromAbove) {
    // Straight down: screen right = +X, screen down = +Z, so the groove (cos a, 0, sin a)
    // appears at angle a (y down) in every cell.
    const Vec3f eye(0, 3.2f, 0), up(0, 0, -1);
    const Float yfov = radians(40.f);
    Camera cam = Camera::look_at(eye, Vec3f(0.f), up, yfov);
    Pinhole ph(eye, Vec3f(0.f), up, yfov);
    const int expected = covered_cells(ph);
    EXPECT_EQ(expected, 36);  // 6 × 6 cell centres see the square
    for (double a_deg : {0.0, 30.0, 75.0, 120.0, 163.0}) {
        Float a = radians(Float(a_deg));
        Image img = overlay(plane_with_field(Vec3f(std::cos(a), 0, std::sin(a))), cam);
        ASSERT_EQ(img.channels(), 4);
        std::vector<CellFit> cells = fit_cells(img);
        double worst = 0, worst_centre = 0, min_ext = 1e9, max_ext = 0;
        for (const CellFit &c : cells) {
            worst = std::max(worst, line_angle_diff(c.angle_deg, a_deg));
            Vec2f centre((c.cell_x + 0.5f) * kSpacing, (c.cell_y + 0.5f) * kSpacing);
            worst_centre = std::max(worst_centre, double(glm::length(c.centroid - centre)));
            min_ext = std::min(min_ext, c.half_extent);
            max_ext = std::max(max_ext, c.half_extent);
            Vec3f p;
            EXPECT_TRUE(ph.plane_point(centre, &p)) << c.cell_x << "," << c.cell_y;
        }
        std::printf(
            "[ field lines, top view ] groove at %5.1f deg: %zu segments (expected "
            "%d), worst angle error %.3f deg, centroid off by <= %.3f px, half "
            "extent %.2f..%.2f px\n",
            a_deg, cells.size(), expected, worst, worst_centre, min_ext, max_ext);
        EXPECT_EQ(int(cells.size()), expected);
        EXPECT_LT(worst, 1.0);
        EXPECT_LT(worst_centre, 0.05);
        // Length 0.8 · 16 = 12.8 px: the core's (> 0.25) pixels reach about 6.4 px.
        EXPECT_GT(min_ext, 5.4);
        EXPECT_LT(max_ext, 7.5);
    }
}

TEST(FieldLines, SegmentsFollowThePerspectiveProjectionOfAnObliqueView) {
    // Looking down at 35° with a wide lens: the plane's lines converge, so the expected
    // screen direction changes from cell to cell.
    const Vec3f eye(0.25f, 1.f, 1.4f), target(0.f, 0.f, -0.1f), up(0, 1, 0);
    const Float yfov = radians(70.f);
    Camera cam = Camera::look_at(eye, target, up, yfov);
    Pinhole ph(eye, target, up, yfov);
    const Vec3f u = glm::normalize(Vec3f(1.f, 0.f, 0.6f));
    Image img = overlay(plane_with_field(u), cam);
    std::vector<CellFit> cells = fit_cells(img);
    double worst = 0, spread_lo = 180, spread_hi = 0;
    for (const CellFit &c : cells) {
        Vec2f centre((c.cell_x + 0.5f) * kSpacing, (c.cell_y + 0.5f) * kSpacing);
        Vec3f p;
        ASSERT_TRUE(ph.plane_point(centre, &p)) << c.cell_x << "," << c.cell_y;
        Vec2f d = ph.film(p + 1e-3f * u) - ph.film(p - 1e-3f * u);
        double expect = std::atan2(double(d.y), double(d.x)) * 180.0 / kPi;
        if (expect < 0) expect += 180.0;
        worst = std::max(worst, line_angle_diff(c.angle_deg, expect));
        spread_lo = std::min(spread_lo, expect);
        spread_hi = std::max(spread_hi, expect);
    }
    const int expected = covered_cells(ph);
    std::printf(
        "[ field lines, oblique view ] %zu segments (expected %d), expected angles "
        "%.1f..%.1f deg, worst angle error %.3f deg\n",
        cells.size(), expected, spread_lo, spread_hi, worst);
    EXPECT_EQ(int(cells.size()), expected);
    EXPECT_GT(expected, 30);
    EXPECT_GT(spread_hi - spread_lo, 10.0);  // the test is not a uniform case in disguise
    EXPECT_LT(worst, 1.5);
}

TEST(FieldLines, NoSegmentsOnIsotropicSurfacesAndCropsMatchTheFullFrame) {
    Camera cam =
        Camera::look_at(Vec3f(0.3f, 2.5f, 1.5f), Vec3f(0.f), Vec3f(0, 1, 0), radians(45.f));
    Image iso = overlay(plane_with_field(Vec3f(1, 0, 0), 0.f), cam);
    double sum = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) sum += iso.at(x, y, 3);
    EXPECT_EQ(sum, 0.0);

    Scene s = plane_with_field(glm::normalize(Vec3f(1, 0, 2)));
    Image full = overlay(s, cam);
    const CropWindow crop{37, 21, 121, 90};  // not on cell boundaries
    Image part = overlay(s, cam, crop);
    ASSERT_EQ(part.width(), crop.x1 - crop.x0);
    ASSERT_EQ(part.height(), crop.y1 - crop.y0);
    size_t differ = 0, drawn = 0;
    for (int y = crop.y0; y < crop.y1; ++y)
        for (int x = crop.x0; x < crop.x1; ++x) {
            differ += std::memcmp(&full.at(x, y, 0), &part.at(x - crop.x0, y - crop.y0, 0),
                                  4 * sizeof(Float)) != 0;
            drawn += full.at(x, y, 3) > 0;
        }
    std::printf("[ field lines ] crop: %zu drawn pixels, %zu differ from the full frame\n", drawn,
                differ);
    EXPECT_EQ(differ, 0u);
    EXPECT_GT(drawn, 200u);
    // Premultiplied: colour ≤ alpha everywhere, alpha in [0, 1].
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            EXPECT_LE(full.at(x, y, 0), full.at(x, y, 3) + 1e-6f);
            EXPECT_LE(full.at(x, y, 3), 1.f);
        }
}

TEST(FieldLines, CompositeDrawsTheOverlayOverTheExposedImage) {
    Image img(4, 1, 3), ov(4, 1, 4);
    for (int x = 0; x < 4; ++x) img.set_rgb(x, 0, Color3f(0.2f, 0.4f, 3.f));
    // Pixel 0: nothing; 1: full core (white, opaque); 2: halo only (black, 0.6); 3: half.
    ov.at(1, 0, 0) = ov.at(1, 0, 1) = ov.at(1, 0, 2) = 1.f;
    ov.at(1, 0, 3) = 1.f;
    ov.at(2, 0, 3) = 0.6f;
    ov.at(3, 0, 0) = ov.at(3, 0, 1) = ov.at(3, 0, 2) = 0.5f;
    ov.at(3, 0, 3) = 0.8f;
    Image out = composite_field_lines(img, ov, 1.f);  // ×2, then clamped to 1
    EXPECT_EQ(out.rgb(0, 0), Color3f(0.4f, 0.8f, 1.f));
    EXPECT_EQ(out.rgb(1, 0), Color3f(1.f));
    EXPECT_NEAR(out.at(2, 0, 0), 0.4f * 0.4f, 1e-6f);
    EXPECT_NEAR(out.at(2, 0, 2), 0.4f, 1e-6f);
    EXPECT_NEAR(out.at(3, 0, 1), 0.5f + 0.2f * 0.8f, 1e-6f);
}

TEST(FieldLines, BadSpacingIsAnError) {
    Scene s = plane_with_field(Vec3f(1, 0, 0));
    RenderOptions o;
    o.width = 16;
    o.height = 16;
    o.spp = 1;
    o.aovs = {Aov::FieldLines};
    for (int bad : {0, 1, -3, 5000}) {
        o.field_line_spacing = bad;
        EXPECT_THROW(render(s, Camera(), o), Error) << bad;
    }
    EXPECT_EQ(parse_aov_list("field_lines"), std::vector<Aov>{Aov::FieldLines});
    std::vector<Aov> all = parse_aov_list("all");
    EXPECT_NE(std::find(all.begin(), all.end(), Aov::FieldLines), all.end());
}

}  // namespace
}  // namespace microsculpt
