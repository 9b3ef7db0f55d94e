// tests/core/test_brush.cpp — the brush engine against an orthographic fake view and fake
// ray queries (analytic occluding spheres): footprint selection equals a brute-force
// selection, facing and occlusion tests, falloff/pressure/mask weights, each tool's target,
// seam welding, instance transforms, lazy visibility (work follows the footprint), the
// light choice and thread-count independence.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "edit/brush.h"
#include "field/line_field.h"
#include "scene/mesh_topology.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "util/error.h"
#include "util/rng.h"

namespace microsculpt {
namespace {

/// Orthographic view down −Z: x right, y up, `scale` pixels per unit, centred.
class OrthoView final : public ViewProjection {
  public:
    OrthoView(int w, int h, Float scale) : m_w(w), m_h(h), m_scale(scale) {}
    int width() const override { return m_w; }
    int height() const override { return m_h; }
    bool project(const Vec3f &p, Vec2f *film, Float *depth) const override {
        *film = Vec2f(0.5f * m_w + m_scale * p.x, 0.5f * m_h - m_scale * p.y);
        if (depth) *depth = kEyeZ - p.z;
        return p.z < kEyeZ;
    }
    Vec3f eye_point(const Vec3f &p) const override { return Vec3f(p.x, p.y, kEyeZ); }
    Vec2f to_film(const Vec3f &p) const {
        Vec2f f;
        project(p, &f, nullptr);
        return f;
    }
    static constexpr Float kEyeZ = 50.f;

  private:
    int m_w, m_h;
    Float m_scale;
};

/// Ray queries against analytic spheres (none: everything is visible). Counts rays.
class SphereOccluders final : public SceneQueries {
  public:
    struct Sphere {
        Vec3f c;
        Float r;
    };
    std::vector<Sphere> spheres;
    mutable std::atomic<size_t> rays{0};

    void occluded(const ShadowRay *q, size_t n, uint8_t *out) const override {
        rays += n;
        for (size_t i = 0; i < n; ++i) {
            out[i] = 0;
            for (const Sphere &s : spheres) {
                Vec3f oc = q[i].o - s.c;
                Float b = glm::dot(oc, q[i].d), c = glm::dot(oc, oc) - s.r * s.r;
                Float disc = b * b - c;
                if (disc < 0) continue;
                Float sq = std::sqrt(disc);
                for (Float t : {-b - sq, -b + sq})
                    if (t > q[i].tmin && t < q[i].tmax) out[i] = 1;
            }
        }
    }
};

/// A plane facing +Z (the ortho eye), side 2, n × n quads, field along +X.
Scene plane_scene(int n = 64) {
    Scene s;
    s.meshes.push_back(make_plane(2.f, n));
    Material m;
    m.metallic_factor = 1.f;
    m.roughness_factor = 0.3f;
    m.has_anisotropy = true;
    m.anisotropy_strength = 0.8f;
    s.materials.push_back(m);
    s.meshes[0].material = 0;
    Mat4f rot = glm::rotate(Mat4f(1.f), radians(90.f), Vec3f(1, 0, 0));  // +Y → +Z
    s.instances.push_back(Instance{0, rot, -1});
    return s;
}

StrokeView view_with(const std::vector<Stroke> &strokes, int w = 128, int h = 128) {
    StrokeView v;
    v.name = "ortho";
    v.width = w;
    v.height = h;
    v.strokes = strokes;
    v.where = "test: views[0]";
    return v;
}

Stroke dab(Tool tool, Vec2f at, Float radius, Float hardness = 0.5f, Float strength = 1.f) {
    Stroke s;
    s.tool = tool;
    s.radius = radius;
    s.hardness = hardness;
    s.strength = strength;
    s.points = {{at, 1.f}};
    s.where = "test: views[0].strokes[0]";
    return s;
}

Vec3f world_dir(const Scene &s, int inst, uint32_t v) {
    const Instance &in = s.instances[size_t(inst)];
    return glm::normalize(Mat3f(in.to_world) * s.meshes[size_t(in.mesh)].direction[v]);
}
Vec3f world_pos(const Scene &s, int inst, uint32_t v) {
    const Instance &in = s.instances[size_t(inst)];
    return Vec3f(in.to_world * Vec4f(s.meshes[size_t(in.mesh)].positions[v], 1.f));
}

TEST(Brush, FootprintSelectionEqualsBruteForce) {
    Scene s = plane_scene();
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    Stroke st = dab(Tool::Strength, Vec2f(70.3f, 52.9f), 13.f, 0.4f, 0.6f);
    st.value = 0.f;
    BrushEngine engine(s, none);
    std::vector<StrokeReport> rep = engine.apply_view(view_with({st}), view);
    ASSERT_EQ(rep.size(), 1u);
    EXPECT_EQ(rep[0].stamps, 1u);
    const Mesh &m = s.meshes[0];
    size_t inside = 0;
    for (uint32_t v = 0; v < m.vertex_count(); ++v) {
        Float d = glm::length(view.to_film(world_pos(s, 0, v)) - st.points[0].position);
        Float w = 0.6f * brush_falloff(d / 13.f, 0.4f);
        // strength ← lerp(w, 1, 0) = 1 − w exactly where touched, 1 elsewhere.
        EXPECT_NEAR(m.strength[v], 1.f - w, 2e-6f) << v;
        if (w > 0) ++inside;
    }
    EXPECT_EQ(rep[0].vertices_touched, inside);
    EXPECT_GT(inside, 100u);
    EXPECT_TRUE(m.field_edited);
}

TEST(Brush, PressureSpacingAndMask) {
    Scene s = plane_scene(32);
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    // Two far-apart points at spacing 10: stamps every 40 px along a 120 px line with a
    // pressure ramp; hard stamps (hardness 1) with non-overlapping footprints.
    Stroke st = dab(Tool::Strength, Vec2f(4, 64), 4.f, 1.f, 1.f);
    st.spacing = 10.f;
    st.points = {{Vec2f(4, 64), 0.f}, {Vec2f(124, 64), 0.75f}};
    st.value = 0.f;
    BrushEngine engine(s, none);
    std::vector<StrokeReport> rep = engine.apply_view(view_with({st}), view);
    EXPECT_EQ(rep[0].stamps, 4u);
    const Mesh &m = s.meshes[0];
    for (uint32_t v = 0; v < m.vertex_count(); ++v) {
        Vec2f f = view.to_film(world_pos(s, 0, v));
        Float expect = 1.f;
        for (int k = 0; k < 4; ++k)
            if (glm::length(f - Vec2f(4 + 40 * k, 64)) < 4.f) expect = 1.f - 0.25f * Float(k);
        EXPECT_NEAR(m.strength[v], expect, 1e-6f) << v;
    }
    // A mask replaces points: weight = strength × mask at the vertex's pixel.
    Scene s2 = plane_scene(32);
    Stroke ms;
    ms.tool = Tool::Strength;
    ms.value = 0.f;
    ms.strength = 0.5f;
    ms.mask = Image(128, 128, 1);
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x) ms.mask.at(x, y, 0) = Float(x) / 127.f;
    BrushEngine e2(s2, none);
    e2.apply_view(view_with({ms}), view);
    for (uint32_t v = 0; v < s2.meshes[0].vertex_count(); ++v) {
        Vec2f f = view.to_film(world_pos(s2, 0, v));
        int x = std::min(int(f.x), 127);
        if (!(f.x >= 0 && f.x < 128 && f.y >= 0 && f.y < 128)) continue;
        EXPECT_NEAR(s2.meshes[0].strength[v], 1.f - 0.5f * Float(x) / 127.f, 1e-6f) << v;
    }
}

TEST(Brush, FacingAndOcclusion) {
    // A sphere seen from +Z: back-facing vertices project into the footprint too but must
    // stay untouched; an occluding sphere in front hides part of a plane.
    Scene s;
    s.meshes.push_back(make_uv_sphere(0.8f, 32, 64));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    s.lights.push_back(Light::directional(Vec3f(1, 1, 1), Color3f(1.f)));
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    Stroke st = dab(Tool::Highlight, Vec2f(64, 64), 30.f, 1.f);
    st.light.kind = StrokeLight::Kind::Index;
    st.light.index = 0;
    BrushEngine engine(s, none);
    engine.apply_view(view_with({st}), view);
    const Mesh &m = s.meshes[0];
    size_t back_in_footprint = 0, front_changed = 0;
    for (uint32_t v = 0; v < m.vertex_count(); ++v) {
        bool in = glm::length(view.to_film(m.positions[v]) - Vec2f(64, 64)) < 30.f;
        bool changed = m.direction[v] != m.loaded_direction[v];
        if (m.normals[v].z <= 0) {
            EXPECT_FALSE(changed) << v;
            back_in_footprint += in;
        } else if (in && m.normals[v].z > 0.05f) {
            front_changed += changed;
        }
        if (!in) EXPECT_FALSE(changed) << v;
    }
    EXPECT_GT(back_in_footprint, 150u);
    EXPECT_GT(front_changed, 150u);

    Scene p = plane_scene();
    SphereOccluders occ;
    occ.spheres.push_back({Vec3f(0.2f, 0.1f, 1.f), 0.3f});
    Stroke st2 = dab(Tool::Strength, Vec2f(64, 64), 40.f, 1.f);
    st2.value = 0.f;
    BrushEngine e2(p, occ);
    e2.apply_view(view_with({st2}), view);
    size_t hidden = 0, shown = 0;
    for (uint32_t v = 0; v < p.meshes[0].vertex_count(); ++v) {
        Vec3f q = world_pos(p, 0, v);
        bool in = glm::length(view.to_film(q) - Vec2f(64, 64)) < 40.f;
        bool behind = glm::length(Vec2f(q.x - 0.2f, q.y - 0.1f)) < 0.3f;
        Float expect = in && !behind ? 0.f : 1.f;
        if (glm::abs(glm::length(Vec2f(q.x - 0.2f, q.y - 0.1f)) - 0.3f) < 1e-3f) continue;
        EXPECT_EQ(p.meshes[0].strength[v], expect) << v;
        hidden += in && behind;
        shown += in && !behind;
    }
    EXPECT_GT(hidden, 200u);
    EXPECT_GT(shown, 200u);
}

TEST(Brush, VisibilityWorkFollowsTheFootprint) {
    // A 200-stamp stroke on a large mesh issues about one visibility ray per vertex it
    // passes over (cached per view), not per mesh vertex or per stamp.
    Scene s = plane_scene(400);  // 160k vertices, 240 px across
    OrthoView view(256, 256, 120.f);
    SphereOccluders none;
    Stroke st = dab(Tool::Erase, Vec2f(40, 128), 5.f);
    st.spacing = 0.2f;
    st.points = {{Vec2f(40, 128), 1.f}, {Vec2f(239, 128), 1.f}};  // 199 px / 1 px = 200 stamps
    BrushEngine engine(s, none);
    std::vector<StrokeReport> rep = engine.apply_view(view_with({st}, 256, 256), view);
    EXPECT_EQ(rep[0].stamps, 200u);
    // Vertices within the swept band: every one is queried once, nothing else is.
    size_t band = 0, inner = 0;
    for (uint32_t v = 0; v < s.meshes[0].vertex_count(); ++v) {
        Vec2f f = view.to_film(world_pos(s, 0, v));
        Float t = std::clamp((f.x - 40.f) / 199.f, 0.f, 1.f);
        Float d = glm::length(f - Vec2f(40.f + 199.f * t, 128.f));
        band += d < 5.f;
        inner += d < 4.97f;
    }
    EXPECT_LE(none.rays.load(), band);
    EXPECT_GE(none.rays.load(), inner);
    EXPECT_GT(inner, 4000u);
    EXPECT_LT(none.rays.load(), s.meshes[0].vertex_count() / 20);
}

TEST(Brush, HighlightTargetsAreIdealInWorldSpaceUnderTransforms) {
    // A rotated, non-uniformly scaled instance: after a full-weight highlight every touched
    // vertex's WORLD groove is orthogonal to h and to n (u = u*).
    Scene s = plane_scene(48);
    s.instances[0].to_world = glm::rotate(Mat4f(1.f), radians(20.f), Vec3f(0, 1, 0)) *
                              glm::scale(Mat4f(1.f), Vec3f(1.3f, 1.f, 0.7f)) *
                              s.instances[0].to_world;
    s.lights.push_back(Light::point(Vec3f(-1.f, 2.f, 3.f), Color3f(1.f)));
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    Stroke st = dab(Tool::Highlight, Vec2f(64, 64), 25.f, 0.8f);
    st.light.kind = StrokeLight::Kind::Index;
    st.light.index = 0;
    BrushEngine engine(s, none);
    engine.apply_view(view_with({st}), view);
    const std::vector<InstanceGeometry> &g = engine.world();
    size_t checked = 0;
    for (uint32_t v = 0; v < s.meshes[0].vertex_count(); ++v) {
        Vec3f p = g[0].positions[v], n = g[0].normals[v];
        if (glm::length(view.to_film(p) - Vec2f(64, 64)) > 0.8f * 25.f - 0.01f) continue;
        Vec3f wi = glm::normalize(s.lights[0].position - p);
        Vec3f h = glm::normalize(wi + Vec3f(0, 0, 1));
        Vec3f u = world_dir(s, 0, v);
        EXPECT_NEAR(glm::dot(u, h), 0.0, 2e-5) << v;
        EXPECT_NEAR(glm::dot(u, n), 0.0, 2e-5) << v;
        ++checked;
    }
    EXPECT_GT(checked, 150u);
}

TEST(Brush, SuppressCombEraseAndStrength) {
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    Scene s = plane_scene(48);
    s.lights.push_back(Light::directional(Vec3f(0.4f, 0.7f, 1.f), Color3f(1.f)));
    // Suppress: u ends ⟂ u*, i.e. along h's tangent projection.
    Stroke sup = dab(Tool::Suppress, Vec2f(40, 40), 15.f, 1.f);
    sup.light.kind = StrokeLight::Kind::Index;
    sup.light.index = 0;
    // Comb along a 30°-down diagonal (screen y down).
    Stroke comb = dab(Tool::Comb, Vec2f(70, 70), 12.f, 1.f);
    comb.points = {
        {Vec2f(60, 60), 1.f},
        {Vec2f(60 + 30 * std::cos(radians(30.f)), 60 + 30 * std::sin(radians(30.f))), 1.f}};
    BrushEngine engine(s, none);
    engine.apply_view(view_with({sup, comb}), view);
    const Vec3f wi = glm::normalize(Vec3f(0.4f, 0.7f, 1.f)),
                h = glm::normalize(wi + Vec3f(0, 0, 1));
    Vec3f ustar = glm::normalize(glm::cross(Vec3f(0, 0, 1), h));
    size_t sup_n = 0, comb_n = 0;
    for (uint32_t v = 0; v < s.meshes[0].vertex_count(); ++v) {
        Vec2f f = view.to_film(world_pos(s, 0, v));
        Vec3f u = world_dir(s, 0, v);
        if (glm::length(f - Vec2f(40, 40)) < 14.9f) {
            EXPECT_NEAR(std::abs(glm::dot(u, ustar)), 0.0, 1e-5);
            ++sup_n;
        }
        Vec2f a(60, 60), b(60 + 30 * std::cos(radians(30.f)), 60 + 30 * std::sin(radians(30.f)));
        Float t = std::clamp(glm::dot(f - a, b - a) / glm::dot(b - a, b - a), 0.f, 1.f);
        if (glm::length(f - (a + t * (b - a))) < 11.9f) {
            // Screen direction of the groove: (u.x, −u.y) in pixels.
            Float ang = degrees(std::atan2(-u.y, u.x));
            Float diff = std::fmod(std::abs(ang - 30.f), 180.f);
            EXPECT_LT(std::min(diff, 180.f - diff), 0.01f) << v;
            ++comb_n;
        }
    }
    EXPECT_GT(sup_n, 100u);
    EXPECT_GT(comb_n, 100u);

    // Erase with weight 1 restores the loaded bits; strength paints toward value.
    Stroke er = dab(Tool::Erase, Vec2f(64, 64), 40.f, 0.5f);
    Stroke sv = dab(Tool::Strength, Vec2f(64, 64), 10.f, 1.f);
    sv.value = 0.3f;
    engine.apply_view(view_with({sv, er}), view);
    const Mesh &m = s.meshes[0];
    size_t exact = 0;
    for (uint32_t v = 0; v < m.vertex_count(); ++v) {
        Float d = glm::length(view.to_film(world_pos(s, 0, v)) - Vec2f(64, 64));
        if (d <= 19.9f) {
            EXPECT_EQ(std::memcmp(&m.direction[v], &m.loaded_direction[v], sizeof(Vec3f)), 0);
            EXPECT_EQ(m.strength[v], m.loaded_strength[v]);
            ++exact;
        }
    }
    EXPECT_GT(exact, 250u);
}

TEST(Brush, SeamCopiesMoveTogether) {
    // The sphere's u = 0 / u = 1 columns and pole fans are split vertices; an edit over the
    // seam must leave every weld group with one direction.
    Scene s;
    s.meshes.push_back(make_uv_sphere(0.8f, 24, 48));
    // Turn it so the seam (the −Z… +X meridian at u = 0) faces the eye: u = 0 is +X.
    s.instances.push_back(Instance{0, glm::rotate(Mat4f(1.f), radians(-90.f), Vec3f(0, 1, 0)), -1});
    s.lights.push_back(Light::directional(Vec3f(0.3f, 1.f, 1.f), Color3f(1.f)));
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    Stroke st = dab(Tool::Highlight, Vec2f(64, 64), 30.f, 0.3f, 0.7f);
    st.light.kind = StrokeLight::Kind::Index;
    st.light.index = 0;
    st.points = {{Vec2f(64, 20), 1.f}, {Vec2f(64, 110), 1.f}};
    Stroke sm = st;
    sm.tool = Tool::Smooth;
    BrushEngine engine(s, none);
    engine.apply_view(view_with({st, sm}), view);
    const Mesh &m = s.meshes[0];
    MeshTopology topo(m);
    size_t seam_groups = 0;
    for (uint32_t r : topo.representatives()) {
        if (topo.copy_count(r) < 2 || m.direction[r] == m.loaded_direction[r]) continue;
        for (const uint32_t *c = topo.copies_begin(r); c != topo.copies_end(r); ++c)
            EXPECT_EQ(m.direction[*c], m.direction[r]) << r << " " << *c;
        ++seam_groups;
    }
    EXPECT_GT(seam_groups, 10u);
}

TEST(Brush, BrightestPicksTheBrightestAlignedHighlightAndTiesGoToTheLowerIndex) {
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    for (int bright : {0, 1}) {
        Scene s = plane_scene(32);
        // Two distant lights from different sides; `bright` is 3× stronger.
        s.lights.push_back(
            Light::directional(Vec3f(-0.5f, 0.3f, 1.f), Color3f(bright == 0 ? 3.f : 1.f)));
        s.lights.push_back(
            Light::directional(Vec3f(0.6f, -0.2f, 1.f), Color3f(bright == 1 ? 3.f : 1.f)));
        Stroke st = dab(Tool::Highlight, Vec2f(64, 64), 10.f);
        st.light.kind = StrokeLight::Kind::Brightest;
        BrushEngine engine(s, none);
        std::vector<StrokeReport> rep = engine.apply_view(view_with({st}), view);
        EXPECT_EQ(rep[0].light, bright);
        EXPECT_EQ(rep[0].choice.best, bright);
        EXPECT_EQ(rep[0].choice.runner_up, 1 - bright);
        EXPECT_GT(rep[0].choice.score, rep[0].choice.runner_up_score);
        EXPECT_EQ(rep[0].choice.scores.size(), 2u);
        std::string line = format_report(s, engine.candidates(), rep[0]);
        EXPECT_NE(line.find("light brightest -> light " + std::to_string(bright)),
                  std::string::npos)
            << line;
        EXPECT_NE(line.find("runner-up light " + std::to_string(1 - bright)), std::string::npos)
            << line;
    }
    // Identical lights: the lower index wins.
    Scene s = plane_scene(16);
    s.lights.push_back(Light::directional(Vec3f(0.2f, 0.3f, 1.f), Color3f(1.f)));
    s.lights.push_back(Light::directional(Vec3f(0.2f, 0.3f, 1.f), Color3f(1.f)));
    BrushEngine engine(s, none);
    for (StrokeLight::Kind kind : {StrokeLight::Kind::Brightest, StrokeLight::Kind::Auto}) {
        Stroke st = dab(Tool::Highlight, Vec2f(64, 64), 10.f);
        st.light.kind = kind;
        std::vector<StrokeReport> rep = engine.apply_view(view_with({st}), view);
        EXPECT_EQ(rep[0].choice.scores[0], rep[0].choice.scores[1]) << to_string(kind);
        EXPECT_EQ(rep[0].light, 0) << to_string(kind);
    }
}

TEST(Brush, SameBitsWithOneTwoAndFourThreads) {
    // 1 thread against 2 and 4 real ones (Threads raises TBB's limit, so a 1-core runner
    // interleaves them instead of running 1 against 1).
    microsculpt::test::Threads four(4);
    ASSERT_TRUE(four.all_ran());
    OrthoView view(128, 128, 50.f);
    SphereOccluders occ;
    occ.spheres.push_back({Vec3f(-0.3f, 0.2f, 0.8f), 0.25f});
    auto run = [&](int threads) {
        Scene s = plane_scene(64);
        s.lights.push_back(Light::point(Vec3f(1, 1, 2), Color3f(2.f)));
        s.lights.push_back(Light::directional(Vec3f(-1, 0.5f, 1), Color3f(1.f)));
        PCG32 rng(17);
        for (Vec3f &u : s.meshes[0].direction) {
            Vec3f n = s.meshes[0].normals[0];
            Vec3f t(rng.next_float() - 0.5f, 0.f, rng.next_float() - 0.5f);
            if (!project_to_tangent_plane(t, n, &u)) u = Vec3f(1, 0, 0);
        }
        std::vector<Stroke> strokes;
        Stroke a = dab(Tool::Highlight, Vec2f(30, 30), 15.f);
        a.light.kind = StrokeLight::Kind::AutoEach;
        a.points = {{Vec2f(30, 30), 1.f}, {Vec2f(100, 90), 0.5f}};
        Stroke b = dab(Tool::Smooth, Vec2f(60, 60), 20.f, 0.2f, 0.8f);
        b.points = {{Vec2f(20, 100), 1.f}, {Vec2f(110, 20), 1.f}};
        Stroke c = dab(Tool::Comb, Vec2f(0, 0), 9.f);
        c.points = {{Vec2f(10, 64), 1.f}, {Vec2f(120, 70), 1.f}};
        Stroke d;
        d.tool = Tool::AlignAll;
        d.strength = 0.3f;
        d.light.kind = StrokeLight::Kind::Index;
        d.light.index = 1;
        strokes = {a, b, c, d, b};
        BrushOptions o;
        o.threads = threads;
        BrushEngine engine(s, occ, o);
        engine.apply_view(view_with(strokes), view);
        return s.meshes[0];
    };
    const Mesh m1 = run(1);
    for (int threads : {2, 4}) {
        const Mesh mn = run(threads);
        ASSERT_EQ(m1.direction.size(), mn.direction.size());
        EXPECT_EQ(std::memcmp(m1.direction.data(), mn.direction.data(),
                              m1.direction.size() * sizeof(Vec3f)),
                  0)
            << threads << " threads";
        EXPECT_EQ(
            std::memcmp(m1.strength.data(), mn.strength.data(), m1.strength.size() * sizeof(Float)),
            0)
            << threads << " threads";
    }
}

TEST(Brush, RejectsBadViewsBeforeEditing) {
    Scene s = plane_scene(8);
    OrthoView view(128, 128, 50.f);
    SphereOccluders none;
    BrushEngine engine(s, none);
    Stroke st = dab(Tool::Highlight, Vec2f(64, 64), 10.f);
    st.light.kind = StrokeLight::Kind::Index;
    st.light.index = 2;
    EXPECT_THROW(engine.apply_view(view_with({dab(Tool::Erase, Vec2f(1, 1), 3.f), st}), view),
                 Error);
    EXPECT_THROW(engine.apply_view(view_with({dab(Tool::Erase, Vec2f(1, 1), 3.f)}, 64, 64), view),
                 Error);
    EXPECT_FALSE(s.meshes[0].field_edited);
}

}  // namespace
}  // namespace microsculpt

namespace microsculpt {
namespace {

TEST(Brush, ASecondViewWithTheSameCameraReusesTheGridAndItsVisibility) {
    // The plane faces +Z; a pinhole 3 units in front sees all of it. The same stroke applied
    // again in a new view with the same camera casts no visibility ray (the grid and what is
    // known of visibility are kept) and edits the field as a fresh engine does; a view whose
    // camera moved rebuilds the grid and casts rays again.
    auto run = [](BrushEngine &engine, const Camera &cam, const Stroke &st) {
        CameraProjection proj(cam, 128, 128);
        return engine.apply_view(view_with({st}), proj);
    };
    const Camera cam = Camera::look_at(Vec3f(0, 0, 3), Vec3f(0), Vec3f(0, 1, 0), radians(40.f));
    Camera moved = cam;
    moved.eye = Vec3f(0.01f, 0, 3);
    Stroke st = dab(Tool::Erase, Vec2f(64, 64), 14.f);
    Scene s = plane_scene(64);
    const std::vector<Vec3f> loaded = s.meshes[0].direction;
    SphereOccluders none;
    BrushEngine engine(s, none);
    run(engine, cam, st);
    const size_t first = none.rays.load();
    ASSERT_GT(first, 100u);
    // A comb over the same footprint: every sample's visibility is already known.
    Stroke comb = dab(Tool::Comb, Vec2f(64, 64), 12.f);
    comb.points = {{Vec2f(64, 64), 1.f}, {Vec2f(64.5f, 64.5f), 1.f}};  // combs to 45°
    run(engine, cam, comb);
    EXPECT_EQ(none.rays.load(), first);  // reused: not one ray more
    // The same two strokes with a fresh engine per view give the same field bits.
    Scene fresh = plane_scene(64);
    SphereOccluders none2;
    {
        BrushEngine e1(fresh, none2);
        run(e1, cam, st);
    }
    {
        BrushEngine e2(fresh, none2);
        run(e2, cam, comb);
    }
    EXPECT_NE(s.meshes[0].direction, loaded);  // the comb did turn the field
    EXPECT_EQ(fresh.meshes[0].direction, s.meshes[0].direction);
    run(engine, moved, st);
    EXPECT_GT(none.rays.load(), first);  // a moved camera: a new grid, rays again
}

}  // namespace
}  // namespace microsculpt
