// tests/tracer/test_curve.cpp — the curve tool end to end (issue 21, DESIGN §5 `curve`): on the
// anisotropic sphere (65k triangles, one point light, 256²) a curve stroke puts the rendered
// highlight's ridge on the curve with the asked width and changes nothing outside its band;
// two views solved jointly beat the views applied one after the other; the edit holds under a
// moved light; the result does not depend on the thread count; bad curves are refused before
// anything changes. The ridge is measured on the specular AOV with the path tracer, by
// profiles across the curve — nothing here reuses the solver's code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "edit/brush.h"
#include "edit/curve_solve.h"
#include "edit/field_setup.h"
#include "scene/field_state.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "tracer_support.h"
#include "util/error.h"

namespace microsculpt {
namespace {

constexpr int kRes = 256;

Scene sphere_scene() {
    Scene s;
    s.meshes.push_back(make_uv_sphere(1.f, 128, 256));
    s.meshes[0].material = 0;
    s.materials.push_back(test::brushed_metal());
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.lights.push_back(Light::point(Vec3f(2.5f, 2.f, 4.f), Color3f(25.f)));
    return s;
}

Camera front_camera() {
    return Camera::look_at(Vec3f(0, 0, 4), Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
}

/// Points every `step` pixels along a quadratic Bézier a → b bending toward c.
std::vector<Vec2f> bezier(Vec2f a, Vec2f c, Vec2f b, int n) {
    std::vector<Vec2f> pts;
    for (int i = 0; i <= n; ++i) {
        Float t = Float(i) / Float(n);
        pts.push_back((1 - t) * (1 - t) * a + 2 * t * (1 - t) * c + t * t * b);
    }
    return pts;
}

Stroke curve_stroke(std::vector<Vec2f> pts, Float width, int light = 0) {
    Stroke s;
    s.tool = Tool::Curve;
    s.width = width;
    s.radius = kCurveDefaultRadiusPerWidth * width;
    s.light.kind = StrokeLight::Kind::Index;
    s.light.index = light;
    for (Vec2f p : pts) s.points.push_back({p, 1.f});
    return s;
}

Float lum_at(const Image &img, Vec2f p) {
    // Bilinear on pixel centres.
    const Float x = p.x - 0.5f, y = p.y - 0.5f;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const Float fx = x - Float(x0), fy = y - Float(y0);
    auto at = [&](int xi, int yi) {
        xi = std::clamp(xi, 0, img.width() - 1);
        yi = std::clamp(yi, 0, img.height() - 1);
        return luminance(img.rgb(xi, yi));
    };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
           fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

/// The ridge across a curve, measured at stations every 2 px along it (its first and last
/// 10% left out): the profile of the image along the curve's normal within ±reach pixels,
/// its peak offset and its half width at half maximum above the profile's floor.
struct Ridge {
    std::vector<Float> offset;      ///< signed peak offset per station found (pixels)
    std::vector<Float> half_width;  ///< HWHM per station found
    size_t stations = 0;
    double found() const { return stations ? double(offset.size()) / double(stations) : 0; }
    Float percentile_abs(double q) const {
        std::vector<Float> a;
        for (Float o : offset) a.push_back(std::abs(o));
        if (a.empty()) return kInfinity;
        std::sort(a.begin(), a.end());
        return a[std::min(a.size() - 1, size_t(q * double(a.size())))];
    }
    Float median_width() const {
        std::vector<Float> a = half_width;
        if (a.empty()) return 0;
        std::sort(a.begin(), a.end());
        return a[a.size() / 2];
    }
    /// Largest jump between consecutive stations' offsets.
    Float max_step() const {
        Float m = 0;
        for (size_t i = 1; i < offset.size(); ++i)
            m = std::max(m, std::abs(offset[i] - offset[i - 1]));
        return m;
    }
};

/// With `track`, a station's ridge is the local maximum (clear of the floor) nearest the
/// previous station's (the first: nearest the curve) instead of the profile's maximum: it
/// follows one highlight along the curve even where another one enters the band.
Ridge measure_ridge(const Image &img, const std::vector<Vec2f> &pts, Float reach,
                    bool track = false) {
    std::vector<Float> arc{0};
    for (size_t i = 1; i < pts.size(); ++i)
        arc.push_back(arc.back() + glm::length(pts[i] - pts[i - 1]));
    const Float total = arc.back();
    Ridge r;
    for (Float s = 0.1f * total; s <= 0.9f * total; s += 2.f) {
        size_t k = 1;
        while (k + 1 < pts.size() && arc[k] < s) ++k;
        const Float t = (s - arc[k - 1]) / (arc[k] - arc[k - 1]);
        const Vec2f p = pts[k - 1] + t * (pts[k] - pts[k - 1]);
        const Vec2f dir = glm::normalize(pts[k] - pts[k - 1]);
        const Vec2f nrm(-dir.y, dir.x);
        ++r.stations;
        const Float step = 0.25f;
        std::vector<Float> prof;
        for (Float o = -reach; o <= reach + 1e-4f; o += step)
            prof.push_back(lum_at(img, p + o * nrm));
        size_t peak = size_t(std::max_element(prof.begin(), prof.end()) - prof.begin());
        const Float floor_v = *std::min_element(prof.begin(), prof.end());
        if (track) {
            const Float prev = r.offset.empty() ? 0.f : r.offset.back();
            Float best = kInfinity;
            for (size_t i = 1; i + 1 < prof.size(); ++i) {
                if (!(prof[i] >= prof[i - 1] && prof[i] > prof[i + 1])) continue;
                if (!(prof[i] > 1.5f * floor_v + 1e-4f)) continue;
                const Float d = std::abs(-reach + step * Float(i) - prev);
                if (d < best) {
                    best = d;
                    peak = i;
                }
            }
        }
        const Float top = prof[peak];
        // Found: a peak clear of the floor and not at the profile's ends.
        if (!(top > 1.5f * floor_v + 1e-4f) || peak == 0 || peak + 1 == prof.size()) continue;
        const Float half = floor_v + 0.5f * (top - floor_v);
        size_t lo = peak, hi = peak;
        while (lo > 0 && prof[lo] > half) --lo;
        while (hi + 1 < prof.size() && prof[hi] > half) ++hi;
        r.offset.push_back(-reach + step * Float(peak));
        r.half_width.push_back(0.5f * step * Float(hi - lo));
    }
    return r;
}

void print(const char *what, const Ridge &r) {
    std::printf(
        "[ curve ] %s: ridge found at %.1f%% of %zu stations, |offset| median %.2f px, "
        "p90 %.2f px, HWHM median %.2f px, largest step %.2f px\n",
        what, 100 * r.found(), r.stations, r.percentile_abs(0.5), r.percentile_abs(0.9),
        r.median_width(), r.max_step());
    if (std::getenv("MICROSCULPT_CURVE_OFFSETS")) {
        for (Float o : r.offset) std::printf(" %.2f", o);
        std::printf("\n");
    }
}

TEST(Curve, HalfAngleHalvesTheRenderedLobe) {
    // The half-maximum angle, checked against the BSDF's own specular evaluation (not the
    // formula): turning the groove by φ_½ from u* halves f_spec for a fixed wo, wi.
    const Float rough = 0.3f, strength = 0.9f;
    GltfBxDF bxdf(Color3f(0.9f), 1.f, rough, strength);
    const Vec3f wo = glm::normalize(Vec3f(0.3f, 0.1f, 1.f)),
                wi = glm::normalize(Vec3f(-0.5f, 0.2f, 1.f));
    const Vec3f h = glm::normalize(wo + wi);
    const Float half =
        curve_half_angle(bxdf.distribution().alpha_x(), bxdf.distribution().alpha_y(), h.z);
    // u* = z × h in the local frame; rotating the frame by φ turns the groove.
    const Float base = std::atan2(h.x, -h.y);  // angle of z × h = (−h.y, h.x)
    auto f_at = [&](Float phi) {
        const Float a = base + phi, c = std::cos(a), s = std::sin(a);
        // The local frame whose x is the groove at angle a: rotate wo, wi by −a about z.
        auto rot = [&](const Vec3f &v) {
            return Vec3f(c * v.x + s * v.y, -s * v.x + c * v.y, v.z);
        };
        return luminance(bxdf.eval_specular(rot(wo), rot(wi)));
    };
    const Float peak = f_at(0), at_half = f_at(half);
    std::printf("[ curve ] phi_half %.2f deg: f(0) %.4f, f(phi_half) %.4f (ratio %.3f)\n",
                degrees(half), peak, at_half, at_half / peak);
    EXPECT_GT(f_at(0), f_at(0.05f));
    EXPECT_NEAR(at_half / peak, 0.5f, 0.08f);
    EXPECT_GT(f_at(-0.01f), at_half);
    // The profile: odd, linear to ±1, 90° from the saturation on.
    EXPECT_FLOAT_EQ(curve_target_angle(1.f, half), half);
    EXPECT_FLOAT_EQ(curve_target_angle(-0.5f, half), -0.5f * half);
    EXPECT_FLOAT_EQ(curve_target_angle(kCurveSaturation, half), kPiOver2);
    EXPECT_FLOAT_EQ(curve_target_angle(-7.f, half), -kPiOver2);
}

TEST(Curve, RidgeRunsOnTheCurveOnTheSphere) {
    Scene s = sphere_scene();
    const Camera cam = front_camera();
    const std::vector<Vec2f> pts = bezier(Vec2f(118, 176), Vec2f(170, 150), Vec2f(190, 88), 60);
    Stroke st = curve_stroke(pts, 3.f);
    Image before = test::specular_aov(s, cam, kRes, kRes, 16);
    std::vector<StrokeReport> rep = test::sculpt(s, test::one_view(cam, kRes, kRes, {st}));
    ASSERT_EQ(rep.size(), 1u);
    std::printf(
        "[ curve ] band %zu samples, %zu with a target, residual %.2f deg, %d iterations, "
        "%.3f s\n",
        rep[0].curve_samples, rep[0].curve_constrained, rep[0].residual_deg,
        rep[0].solve_iterations, rep[0].solve_seconds);
    Image after = test::specular_aov(s, cam, kRes, kRes, 16);
    // Before the stroke the sphere's own highlight is elsewhere: no ridge on the curve.
    Ridge r0 = measure_ridge(before, pts, st.radius);
    print("before the stroke", r0);
    EXPECT_FALSE(r0.found() >= 0.9 && r0.percentile_abs(0.9) <= 2.f);
    Ridge r = measure_ridge(after, pts, st.radius);
    print("width 3", r);
    EXPECT_GE(r.found(), 0.9);
    EXPECT_LE(r.percentile_abs(0.5), 1.f);
    EXPECT_LE(r.percentile_abs(0.9), 2.f);
    EXPECT_GE(r.median_width(), 1.5f);
    EXPECT_LE(r.median_width(), 6.f);
    // Locality: the image change lies within radius + 2 px of the curve.
    double inside = 0, all = 0;
    for (int y = 0; y < kRes; ++y)
        for (int x = 0; x < kRes; ++x) {
            double d = std::abs(double(luminance(after.rgb(x, y))) - luminance(before.rgb(x, y)));
            all += d;
            if (test::distance_to(pts, x, y) <= st.radius + 2) inside += d;
        }
    std::printf("[ curve ] %.1f%% of the image change within radius + 2 px\n", 100 * inside / all);
    EXPECT_GE(inside / all, 0.9);
}

/// A straight curve through the projection of surface point p in `cam`, along image
/// direction `dir`, `half` pixels each way, points every 2 px.
std::vector<Vec2f> line_through(const Camera &cam, const Vec3f &p, Vec2f dir, Float half) {
    CameraProjection proj(cam, kRes, kRes);
    Vec2f c;
    Float depth;
    EXPECT_TRUE(proj.project(p, &c, &depth));
    dir = glm::normalize(dir);
    std::vector<Vec2f> pts;
    for (Float t = -half; t <= half + 1e-3f; t += 2.f) pts.push_back(c + t * dir);
    return pts;
}

StrokeFile two_views(const Camera &a, const Stroke &sa, const Camera &b, const Stroke &sb) {
    StrokeFile f = test::one_view(a, kRes, kRes, {sa});
    StrokeFile g = test::one_view(b, kRes, kRes, {sb});
    g.views[0].name = "second";
    g.views[0].where = "test.json: views[1]";
    g.views[0].strokes[0].where = "test.json: views[1].strokes[0]";
    f.views.push_back(g.views[0]);
    return f;
}

TEST(Curve, TwoViewsSolvedJointlyHoldBothRidgesBetterThanOneAfterTheOther) {
    const Camera a = front_camera();
    const Vec3f eye_b(4.f * std::sin(radians(30.f)), 0.f, 4.f * std::cos(radians(30.f)));
    const Camera b = Camera::look_at(eye_b, Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
    const Vec3f p = glm::normalize(Vec3f(0.45f, 0.3f, 0.84f));
    Stroke sa = curve_stroke(line_through(a, p, Vec2f(1, -0.5f), 60), 3.f);
    Stroke sb = curve_stroke(line_through(b, p, Vec2f(0.4f, 1), 60), 3.f);
    const Float reach = sa.radius;

    Scene joint = sphere_scene();
    std::vector<StrokeReport> rep = test::sculpt(joint, two_views(a, sa, b, sb));
    ASSERT_EQ(rep.size(), 2u);
    EXPECT_EQ(rep[0].run_strokes, 2);
    EXPECT_EQ(rep[1].run_strokes, 2);
    std::printf("[ curve ] joint: residuals %.2f / %.2f deg, %zu unknowns, %d iterations\n",
                rep[0].residual_deg, rep[1].residual_deg, rep[0].run_unknowns,
                rep[0].solve_iterations);
    std::vector<Vec2f> pa, pb;
    for (const StrokePoint &q : sa.points) pa.push_back(q.position);
    for (const StrokePoint &q : sb.points) pb.push_back(q.position);
    Ridge ja = measure_ridge(test::specular_aov(joint, a, kRes, kRes, 16), pa, reach);
    Ridge jb = measure_ridge(test::specular_aov(joint, b, kRes, kRes, 16), pb, reach);
    print("joint, view A", ja);
    print("joint, view B", jb);
    for (const Ridge *r : {&ja, &jb}) {
        EXPECT_GE(r->found(), 0.85);
        EXPECT_LE(r->percentile_abs(0.5), 1.5f);
        EXPECT_LE(r->percentile_abs(0.9), 4.f);
    }

    // The same two strokes applied one view after the other: the second solve overrides the
    // first where the bands cross.
    Scene seq = sphere_scene();
    test::sculpt(seq, test::one_view(a, kRes, kRes, {sa}));
    test::sculpt(seq, test::one_view(b, kRes, kRes, {sb}));
    Ridge qa = measure_ridge(test::specular_aov(seq, a, kRes, kRes, 16), pa, reach);
    Ridge qb = measure_ridge(test::specular_aov(seq, b, kRes, kRes, 16), pb, reach);
    print("one after the other, view A", qa);
    print("one after the other, view B", qb);
    // Each view's ridge as well as both can hold: the worse view's 90th percentile offset.
    const Float worst_joint = std::max(ja.percentile_abs(0.9), jb.percentile_abs(0.9));
    const Float worst_seq = std::max(qa.percentile_abs(0.9), qb.percentile_abs(0.9));
    std::printf("[ curve ] worse view's p90 offset: joint %.2f px, one after the other %.2f px\n",
                worst_joint, worst_seq);
    EXPECT_LT(worst_joint, 0.5f * worst_seq);
}

TEST(Curve, TheEditedHighlightHoldsUnderALightMovedBy13Degrees) {
    Scene s = sphere_scene();
    const Camera cam = front_camera();
    const std::vector<Vec2f> pts = bezier(Vec2f(118, 176), Vec2f(170, 150), Vec2f(190, 88), 60);
    Stroke st = curve_stroke(pts, 3.f);
    test::sculpt(s, test::one_view(cam, kRes, kRes, {st}));
    // Turn the light by 13° about the vertical axis through the sphere's centre.
    const Float a = radians(13.f);
    const Vec3f l = s.lights[0].position;
    s.lights[0].position =
        Vec3f(std::cos(a) * l.x + std::sin(a) * l.z, l.y, -std::sin(a) * l.x + std::cos(a) * l.z);
    const Image img = test::specular_aov(s, cam, kRes, kRes, 16);
    print("light moved by 13 deg, the band's brightest peak", measure_ridge(img, pts, st.radius));
    // One ridge followed along the curve (the sphere's own highlight enters the band's far
    // edge near its middle; the edited one is tracked, not that one).
    Ridge r = measure_ridge(img, pts, st.radius, true);
    print("light moved by 13 deg, the ridge followed along the curve", r);
    EXPECT_GE(r.found(), 0.8);
    EXPECT_LE(r.percentile_abs(0.9), 10.f);
    EXPECT_LE(r.max_step(), 1.f);
}

TEST(Curve, SameFieldBitsWithOneAndTwoThreadsOnVertexAndTextureFields) {
    const Camera cam = front_camera();
    const Vec3f p = glm::normalize(Vec3f(0.45f, 0.3f, 0.84f));
    const Vec3f eye_b(4.f * std::sin(radians(30.f)), 0.f, 4.f * std::cos(radians(30.f)));
    const Camera b = Camera::look_at(eye_b, Vec3f(0.f), Vec3f(0, 1, 0), radians(35.f));
    StrokeFile file = two_views(cam, curve_stroke(line_through(cam, p, Vec2f(1, -0.5f), 60), 3.f),
                                b, curve_stroke(line_through(b, p, Vec2f(0.4f, 1), 60), 3.f));
    for (const char *kind : {"vertex", "texture:512"}) {
        std::string hash[2];
        for (int threads : {1, 2}) {
            Scene s = sphere_scene();
            FieldChoice choice = parse_field_choice(kind);
            apply_field_choice(s, choice);
            std::vector<StrokeReport> rep = test::sculpt(s, file, threads);
            EXPECT_GT(rep[0].vertices_touched + rep[0].texels_touched, 100u) << kind;
            hash[threads - 1] = field_hash(s);
        }
        std::printf("[ curve ] %s field: hash %s with 1 thread, %s with 2\n", kind, hash[0].c_str(),
                    hash[1].c_str());
        EXPECT_EQ(hash[0], hash[1]) << kind;
    }
}

TEST(Curve, RidgeRunsOnTheCurveOnATextureField) {
    Scene s = sphere_scene();
    apply_field_choice(s, parse_field_choice("texture:1024"));
    ASSERT_EQ(s.meshes[0].field_kind(), FieldKind::Texture);
    const Camera cam = front_camera();
    const std::vector<Vec2f> pts = bezier(Vec2f(118, 176), Vec2f(170, 150), Vec2f(190, 88), 60);
    Stroke st = curve_stroke(pts, 3.f);
    std::vector<StrokeReport> rep = test::sculpt(s, test::one_view(cam, kRes, kRes, {st}));
    EXPECT_GT(rep[0].texels_touched, 1000u);
    EXPECT_EQ(rep[0].vertices_touched, 0u);
    Ridge r = measure_ridge(test::specular_aov(s, cam, kRes, kRes, 16), pts, st.radius);
    print("texture field 1024", r);
    EXPECT_GE(r.found(), 0.9);
    EXPECT_LE(r.percentile_abs(0.5), 1.f);
    EXPECT_LE(r.percentile_abs(0.9), 2.f);
    EXPECT_GE(r.median_width(), 1.5f);
    EXPECT_LE(r.median_width(), 6.f);
}

TEST(Curve, PlaneUnderAPointLightMatchesTheExactField) {
    // A known answer, computed without the engine (test::PlaneAlignOracle: film positions and
    // u* = n × h in double precision) and checked with the BSDF itself: on the plane y = 0
    // seen by plane_camera(), a straight curve must leave u = u* on the curve, turn the
    // groove by opposite angles on its two sides so that the specular lobe is at half its
    // peak at ±width, and change no vertex farther than the radius.
    constexpr int kW = 128, kH = 128;
    Scene s;
    s.meshes.push_back(make_plane(2.f, 200));
    s.meshes[0].material = 0;
    const Material mat = test::brushed_metal(0.3f, 0.9f);
    s.materials.push_back(mat);
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    const glm::dvec3 light(0.3, 1.5, 0.8);
    s.lights.push_back(Light::point(Vec3f(light), Color3f(10.f)));
    const Mesh before = s.meshes[0];
    const Vec2f a(30, 70), b(100, 64);
    std::vector<Vec2f> pts;
    for (int i = 0; i <= 35; ++i) pts.push_back(a + (Float(i) / 35.f) * (b - a));
    Stroke st = curve_stroke(pts, 3.f);
    test::sculpt(s, test::one_view(test::plane_camera(), kW, kH, {st}));

    const test::PlaneAlignOracle oracle{light, kW, kH};
    const GltfBxDF bxdf(Color3f(0.9f), 1.f, 0.3f, 0.9f);
    const glm::dvec2 fa(a), fb(b), dir = glm::normalize(fb - fa);
    double worst_on = 0;
    int on = 0, changed_far = 0, far = 0;
    std::vector<double> ratio[2];
    std::vector<double> turn[2];
    const Mesh &m = s.meshes[0];
    for (size_t v = 0; v < m.vertex_count(); ++v) {
        const glm::dvec3 p(m.positions[v]);
        const glm::dvec2 f = oracle.film(p);
        const double t = glm::dot(f - fa, dir);
        const double d = dir.x * (f.y - fa.y) - dir.y * (f.x - fa.x);  // signed, image y down
        const double dist = t < 0                      ? glm::length(f - fa)
                            : t > glm::length(fb - fa) ? glm::length(f - fb)
                                                       : std::abs(d);
        if (dist > st.radius + 1) {
            ++far;
            changed_far += m.direction[v] != before.direction[v];
            continue;
        }
        if (t < 10 || t > glm::length(fb - fa) - 10) continue;  // away from the ends
        const glm::dvec3 u(m.direction[v]), ideal = oracle.ideal(p);
        if (std::abs(d) <= 0.5) {
            worst_on = std::max(worst_on, test::PlaneAlignOracle::line_angle(u, ideal));
            ++on;
        }
        if (std::abs(std::abs(d) - st.width) <= 0.4) {
            // The lobe at p with the solved groove against the one with u*.
            auto spec = [&](const glm::dvec3 &groove) {
                const Vec3f x = glm::normalize(Vec3f(groove)), z(0, 1, 0), y = glm::cross(z, x);
                const Vec3f wo = glm::normalize(Vec3f(oracle.eye - p)),
                            wi = glm::normalize(Vec3f(light - p));
                auto local = [&](const Vec3f &w) {
                    return Vec3f(glm::dot(w, x), glm::dot(w, y), glm::dot(w, z));
                };
                return double(luminance(bxdf.eval_specular(local(wo), local(wi))));
            };
            const int side = d > 0 ? 0 : 1;
            ratio[side].push_back(spec(u) / spec(ideal));
            // Signed turn from u* about n (lines: folded into (−90°, 90°]).
            double ang = std::atan2(glm::dot(oracle.n, glm::cross(ideal, u)), glm::dot(ideal, u));
            if (ang > kPi / 2) ang -= kPi;
            if (ang <= -kPi / 2) ang += kPi;
            turn[side].push_back(ang);
        }
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v.empty() ? 0.0 : v[v.size() / 2];
    };
    std::printf(
        "[ curve ] plane: %d vertices on the curve, worst angle to u* %.2f deg; at +-width "
        "the lobe is at %.3f / %.3f of its peak (turns %.1f / %.1f deg); %d of %d far "
        "vertices changed\n",
        on, worst_on, median(ratio[0]), median(ratio[1]), degrees(Float(median(turn[0]))),
        degrees(Float(median(turn[1]))), changed_far, far);
    EXPECT_GT(on, 20);
    EXPECT_LE(worst_on, 2.0);
    for (int side = 0; side < 2; ++side) {
        ASSERT_GT(ratio[side].size(), 20u);
        EXPECT_NEAR(median(ratio[side]), 0.5, 0.12) << "side " << side;
    }
    EXPECT_LT(median(turn[0]) * median(turn[1]), 0.0);  // opposite on the two sides
    EXPECT_EQ(changed_far, 0);
    EXPECT_GT(far, 1000);
}

TEST(Curve, CurveAcrossTwoUdimTilesEditsBothAndPutsTheRidgeOnIt) {
    // The plane's uvs span [0, 2] × [0, 1]: tiles 1001 (x < 0) and 1002 (x > 0). A curve
    // across x = 0 is solved on the texels of both tiles (each tile's texels are coupled
    // within the tile) and the rendered ridge follows it across the seam.
    constexpr int kW = 160, kH = 160;
    Scene s;
    Mesh m = make_plane(2.f, 16);
    for (Vec2f &uv : m.uv0) uv.x *= 2.f;
    m.tangents.clear();
    m.material = 0;
    s.meshes.push_back(std::move(m));
    s.materials.push_back(test::brushed_metal(0.25f));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.lights.push_back(Light::point(Vec3f(1.2f, 1.5f, 1.0f), Color3f(6.f)));
    FieldChoice tex;
    tex.mode = FieldChoice::Mode::Texture;
    tex.size = 256;
    apply_field_choice(s, tex);
    ASSERT_EQ(s.meshes[0].texture_field.tile_count(), 2);
    const TextureField before = s.meshes[0].texture_field;
    const Camera cam = test::plane_camera();
    CameraProjection proj(cam, kW, kH);
    Vec2f a, b;
    Float depth;
    ASSERT_TRUE(proj.project(Vec3f(-0.45f, 0.f, 0.15f), &a, &depth));
    ASSERT_TRUE(proj.project(Vec3f(0.45f, 0.f, 0.05f), &b, &depth));
    std::vector<Vec2f> pts;
    for (int i = 0; i <= 30; ++i) pts.push_back(a + (Float(i) / 30.f) * (b - a));
    Stroke st = curve_stroke(pts, 2.f);
    std::vector<StrokeReport> rep = test::sculpt(s, test::one_view(cam, kW, kH, {st}));
    size_t changed[2] = {0, 0};
    for (int t = 0; t < 2; ++t) {
        const std::vector<Vec3f> &x = s.meshes[0].texture_field.tile_texels(t),
                                 &y = before.tile_texels(t);
        for (size_t i = 0; i < x.size(); ++i) changed[t] += x[i] != y[i];
    }
    Ridge r = measure_ridge(test::specular_aov(s, cam, kW, kH, 16), pts, st.radius);
    std::printf("[ curve ] UDIM: texels changed in 1001 / 1002: %zu / %zu; ", changed[0],
                changed[1]);
    print("across the tiles", r);
    EXPECT_GT(changed[0], 200u);
    EXPECT_GT(changed[1], 200u);
    EXPECT_EQ(changed[0] + changed[1], rep[0].texels_touched);
    EXPECT_GE(r.found(), 0.9);
    EXPECT_LE(r.percentile_abs(0.5), 1.f);
    EXPECT_LE(r.percentile_abs(0.9), 2.f);
}

TEST(Curve, BadCurvesAreRefusedBeforeAnythingChanges) {
    const Camera cam = front_camera();
    struct Case {
        const char *what;
        Stroke stroke;
        const char *needle;
    };
    std::vector<Case> cases;
    // Off the mesh: a curve in the empty corner of the view.
    cases.push_back({"off the mesh", curve_stroke({Vec2f(5, 5), Vec2f(30, 8)}, 3.f),
                     "crosses no visible field sample"});
    // A light that does not light the curve: a distant light from behind the sphere.
    Stroke unlit = curve_stroke(bezier(Vec2f(118, 176), Vec2f(170, 150), Vec2f(190, 88), 60), 3.f);
    unlit.light.kind = StrokeLight::Kind::Direction;
    unlit.light.direction = Vec3f(0, 0, -1);
    cases.push_back({"unlit", unlit, "does not light the curve"});
    for (const Case &c : cases) {
        Scene s = sphere_scene();
        const std::string before = field_hash(s);
        // A good curve first in the same run: it must not be applied either.
        Stroke good =
            curve_stroke(bezier(Vec2f(118, 176), Vec2f(170, 150), Vec2f(190, 88), 60), 3.f);
        StrokeFile f = test::one_view(cam, kRes, kRes, {good, c.stroke});
        try {
            test::sculpt(s, f);
            ADD_FAILURE() << c.what << ": no error";
        } catch (const Error &e) {
            std::printf("[ curve ] %s: %s\n", c.what, e.what());
            EXPECT_NE(std::string(e.what()).find(c.needle), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("test.json: views[0].strokes[1]"),
                      std::string::npos)
                << e.what();
        }
        EXPECT_EQ(field_hash(s), before) << c.what;
        EXPECT_FALSE(s.meshes[0].field_edited) << c.what;
    }
}

}  // namespace
}  // namespace microsculpt
