// tests/core/test_surface_point.cpp — the one surface-point builder (field/surface_point.h):
// interpolation, the fallback rule pinned on a degenerate triangle and on normals that cancel,
// the sides with and without a view, handedness, the normal map, and that the renderer, the
// brush's texel samples and the baker see the same point. Expected values are worked out by
// hand from the rule in the header, not by calling the builder.
#include <gtest/gtest.h>

#include <memory>

#include "edit/tangent_map.h"
#include "field/surface_point.h"
#include "field/texel_samples.h"
#include "render/interaction.h"
#include "scene/world_geometry.h"

namespace microsculpt {
namespace {

/// One triangle's arrays (the caller fills what the case needs).
struct Tri {
    std::vector<Vec3f> p, n;
    std::vector<Vec4f> t;
    std::vector<Vec2f> uv0, uv1;
    std::vector<uint32_t> idx{0, 1, 2};
    SurfaceMesh mesh() const { return surface_mesh(p, n, t, uv0, uv1, idx); }
};

/// The counter-clockwise triangle (0,0,0), (1,0,0), (0,1,0): its front side is +Z.
Tri ccw_xy() {
    Tri t;
    t.p = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0)};
    t.n = {Vec3f(0, 0, 1), Vec3f(0, 0, 1), Vec3f(0, 0, 1)};
    t.t = {Vec4f(1, 0, 0, 1), Vec4f(1, 0, 0, 1), Vec4f(1, 0, 0, 1)};
    t.uv0 = {Vec2f(0, 1), Vec2f(1, 1), Vec2f(0, 0)};
    return t;
}

void expect_vec(const Vec3f &a, const Vec3f &b, Float tol = 1e-6f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

void expect_orthonormal(const TangentFrame &f) {
    EXPECT_NEAR(glm::length(f.n), 1.f, 1e-6f);
    EXPECT_NEAR(glm::length(f.t), 1.f, 1e-6f);
    EXPECT_NEAR(glm::dot(f.n, f.t), 0.f, 1e-6f);
    EXPECT_NEAR(std::abs(glm::dot(glm::cross(f.n, f.t), f.b)), 1.f, 1e-6f);
}

TEST(SurfacePoint, InterpolatesPositionUvAndFrame) {
    Tri t = ccw_xy();
    // Tilted normals and tangents: the frame is Gram–Schmidt of the interpolated tangent.
    t.n = {Vec3f(0, 0, 1), Vec3f(0.6f, 0, 0.8f), Vec3f(0, 0, 1)};
    t.t = {Vec4f(1, 0, 0, -1), Vec4f(1, 0, 0, 1), Vec4f(0, 1, 0, 1)};
    const Vec3f b(0.5f, 0.5f, 0.f);
    SurfacePoint sp = surface_point(t.mesh(), 0, b);
    expect_vec(sp.p, Vec3f(0.5f, 0, 0));
    EXPECT_NEAR(sp.uv0.x, 0.5f, 1e-6f);
    EXPECT_NEAR(sp.uv0.y, 1.f, 1e-6f);
    EXPECT_EQ(sp.uv1, Vec2f(0.f));  // no TEXCOORD_1
    // n = normalize(0.3, 0, 0.9), T = (1,0,0) made ⟂ n, w of the FIRST vertex (−1).
    const Vec3f n = glm::normalize(Vec3f(0.3f, 0, 0.9f));
    const Vec3f T = glm::normalize(Vec3f(1, 0, 0) - n.x * n);
    EXPECT_TRUE(sp.has_frame);
    EXPECT_EQ(sp.w, -1.f);
    expect_vec(sp.frame.n, n);
    expect_vec(sp.frame.t, T);
    expect_vec(sp.frame.b, -glm::cross(n, T));
    expect_vec(sp.ng, Vec3f(0, 0, 1));
    EXPECT_EQ(sp.fallback_groove(), sp.frame.t);
}

/// Rule 1 on a zero-area triangle, and rule 2 when its normals are zero as well.
TEST(SurfacePoint, FallbackRuleOnADegenerateTriangle) {
    Tri t = ccw_xy();
    t.p = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(2, 0, 0)};  // collinear
    t.n = {Vec3f(1, 0, 0), Vec3f(1, 0, 0), Vec3f(1, 0, 0)};
    SurfacePoint sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3));
    expect_vec(sp.ng, Vec3f(0, 1, 0));       // +Y for a zero-area triangle
    expect_vec(sp.frame.n, Vec3f(1, 0, 0));  // the interpolated normal is kept
    // The tangent (1,0,0) is parallel to n: the fallback frame around n.
    EXPECT_FALSE(sp.has_frame);
    EXPECT_EQ(sp.w, 1.f);
    expect_orthonormal(sp.frame);
    expect_vec(sp.frame.b, glm::cross(sp.frame.n, sp.frame.t));

    // Zero normals too: ns = ng = +Y (no view), also with a view from below (both flip).
    t.n.assign(3, Vec3f(0.f));
    sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3));
    expect_vec(sp.ng, Vec3f(0, 1, 0));
    expect_vec(sp.frame.n, Vec3f(0, 1, 0));
    expect_vec(sp.frame.t, Vec3f(1, 0, 0));  // the tangent is usable against +Y
    EXPECT_TRUE(sp.has_frame);
    const Vec3f below(0, -1, 0);
    sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3), &below);
    expect_vec(sp.ng, Vec3f(0, -1, 0));
    expect_vec(sp.frame.n, Vec3f(0, -1, 0));
}

/// Rule 2: vertex normals that cancel at the point give the counter-clockwise normal.
TEST(SurfacePoint, FallbackRuleOnAZeroNormal) {
    Tri t = ccw_xy();
    t.p = {Vec3f(0, 0, 0), Vec3f(0, 1, 0), Vec3f(1, 0, 0)};  // clockwise in xy: front is −Z
    t.n = {Vec3f(0.6f, 0, 0.8f), Vec3f(-0.6f, 0, -0.8f), Vec3f(0, 0, 1)};
    const Vec3f b(0.5f, 0.5f, 0.f);
    SurfacePoint sp = surface_point(t.mesh(), 0, b);
    expect_vec(sp.ng, Vec3f(0, 0, -1));
    expect_vec(sp.frame.n, Vec3f(0, 0, -1));
    EXPECT_TRUE(sp.has_frame);
    expect_vec(sp.frame.t, Vec3f(1, 0, 0));
    expect_vec(sp.frame.b, glm::cross(Vec3f(0, 0, -1), Vec3f(1, 0, 0)));
    // Seen from +Z: ng faces the viewer and ns follows it.
    const Vec3f above(0, 0, 1);
    sp = surface_point(t.mesh(), 0, b, &above);
    expect_vec(sp.ng, Vec3f(0, 0, 1));
    expect_vec(sp.frame.n, Vec3f(0, 0, 1));
}

/// Rule 3: without a view ng goes to ns's side; with one, ng faces it and ns follows.
TEST(SurfacePoint, Sides) {
    Tri t = ccw_xy();
    t.n.assign(3, Vec3f(0, 0, -1));  // normals against the winding
    SurfacePoint sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3));
    expect_vec(sp.ng, Vec3f(0, 0, -1));
    expect_vec(sp.frame.n, Vec3f(0, 0, -1));
    const Vec3f above(0, 0.2f, 1);
    sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3), &above);
    expect_vec(sp.ng, Vec3f(0, 0, 1));
    expect_vec(sp.frame.n, Vec3f(0, 0, 1));
    // No tangents: the fallback frame, w = 1.
    t.t.clear();
    sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3));
    EXPECT_FALSE(sp.has_frame);
    EXPECT_EQ(sp.w, 1.f);
    expect_vec(sp.frame.n, Vec3f(0, 0, -1));
    expect_orthonormal(sp.frame);
}

/// Rule 5: the normal map only on a real frame, refused when it would go below ng.
TEST(SurfacePoint, NormalMap) {
    Tri t = ccw_xy();
    auto img = std::make_shared<Image>(1, 1, 3);
    // Tangent-space normal (0.6, 0, 0.8): rgb = n × 0.5 + 0.5.
    img->set_rgb(0, 0, Vec3f(0.8f, 0.5f, 0.9f));
    Texture tex;
    tex.image = img;
    NormalMapRef nm;
    nm.texture = &tex;
    SurfacePoint sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3), nullptr, &nm);
    expect_vec(sp.frame.n, glm::normalize(Vec3f(0.6f, 0, 0.8f)), 1e-5f);
    EXPECT_NEAR(glm::dot(sp.frame.n, sp.frame.t), 0.f, 1e-6f);
    // Without tangents the map is not applied.
    Tri nt = t;
    nt.t.clear();
    sp = surface_point(nt.mesh(), 0, Vec3f(1.f / 3), nullptr, &nm);
    expect_vec(sp.frame.n, Vec3f(0, 0, 1));
    // A map that points below the geometric normal is refused.
    img->set_rgb(0, 0, Vec3f(0.5f, 0.5f, 0.f));  // (0, 0, −1)
    sp = surface_point(t.mesh(), 0, Vec3f(1.f / 3), nullptr, &nm);
    expect_vec(sp.frame.n, Vec3f(0, 0, 1));
}

/// A one-triangle scene whose vertex normals cancel at the triangle's edge midpoint.
Scene cancelling_normals_scene() {
    Scene s;
    Mesh m;
    m.name = "tri";
    m.positions = {Vec3f(0, 0, 0), Vec3f(0, 1, 0), Vec3f(1, 0, 0)};  // front −Z
    m.normals = {Vec3f(0.6f, 0, 0.8f), Vec3f(-0.6f, 0, -0.8f), Vec3f(0, 0, 1)};
    m.uv0 = {Vec2f(0, 1), Vec2f(0, 0), Vec2f(1, 1)};
    m.tangents.assign(3, Vec4f(1, 0, 0, 1));
    m.indices = {0, 1, 2};
    m.direction.assign(3, Vec3f(1, 0, 0));
    m.strength.assign(3, 1.f);
    s.meshes.push_back(m);
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    return s;
}

/// The renderer's interaction and the brush's texel samples build the builder's point.
TEST(SurfacePoint, RendererAndTexelSamplesUseTheBuilder) {
    Scene s = cancelling_normals_scene();
    const Mesh &m = s.meshes[0];
    const Vec3f b(0.5f, 0.5f, 0.f);
    std::vector<InstanceGeometry> g = build_world_geometry(s);
    SurfaceInteraction si;
    compute_interaction(s, g[0], 0, b.y, b.z, Vec3f(0, 0, -1), &si);
    // Seen from +Z (ray toward −Z): ng faces +Z, the zero normal falls back to it.
    expect_vec(si.ng, Vec3f(0, 0, 1));
    expect_vec(si.ns, Vec3f(0, 0, 1));
    expect_vec(si.p, Vec3f(0, 0.5f, 0));

    // The texel samples of a 4×4 field: each sample's frame is the rule's at its point (no
    // view), recomputed here from the barycentrics its position gives (p = b1·Y + b2·X).
    TextureField tf;
    tf.width = tf.height = 4;
    tf.add_tile(kUdimFirst, std::vector<Vec3f>(16, Vec3f(1, 0, 1)));
    TexelSamples ts = map_texel_samples(local_surface(m), tf);
    ASSERT_GT(ts.size(), 4u);
    for (size_t k = 0; k < ts.size(); ++k) {
        const Vec3f &p = ts.p[k];
        const Float b1 = p.y, b2 = p.x, b0 = 1.f - b1 - b2;
        Vec3f n = b0 * m.normals[0] + b1 * m.normals[1] + b2 * m.normals[2];
        n = glm::length(n) > 0 ? glm::normalize(n) : Vec3f(0, 0, -1);
        const Vec3f T = glm::normalize(Vec3f(1, 0, 0) - n.x * n);
        expect_vec(ts.frame[k].n, n, 1e-5f);
        expect_vec(ts.frame[k].t, T, 1e-5f);
        expect_vec(ts.frame[k].b, glm::cross(n, T), 1e-5f);
        EXPECT_NEAR(ts.uv0[k].x, b2, 1e-5f);  // uv = b0·(0,1) + b2·(1,1)
        EXPECT_NEAR(ts.uv0[k].y, b0 + b2, 1e-5f);
    }
}

/// The baker's fallback is the builder's: a triangle whose normals are all zero is baked in
/// the plane of its counter-clockwise normal (here −Z), for vertex and texture fields alike.
TEST(SurfacePoint, BakerUsesTheFallbackRule) {
    Scene s = cancelling_normals_scene();
    Mesh &m = s.meshes[0];
    m.normals.assign(3, Vec3f(0.f));
    m.direction.assign(3, Vec3f(1, 0, 0));
    BakeOptions o;
    o.size = 8;
    o.padding = 0;
    o.encoding = TangentEncoding::Object;
    o.consistent_signs = false;
    o.threads = 1;
    // Stretch = ns × u = (−Z) × X = −Y: object texel (0.5, 0, 0.5).
    BakeResult r = bake_tangent_map(s, 0, o);
    const BakedTile &tile = r.tiles.front();
    size_t checked = 0;
    for (int y = 0; y < o.size; ++y)
        for (int x = 0; x < o.size; ++x) {
            if (tile.mask[size_t(y) * size_t(o.size) + size_t(x)] != kTexelCovered) continue;
            Vec3f c = tile.image.rgb(x, y);
            EXPECT_NEAR(c.x, 0.5f, 1e-5f);
            EXPECT_NEAR(c.y, 0.f, 1e-5f);
            EXPECT_NEAR(c.z, 0.5f, 1e-5f);
            ++checked;
        }
    EXPECT_GT(checked, 10u);

    // The same from a texture field, writing grooves: direction (1, 0) in (T, B) is the
    // stretch T = +X, its groove T × ns = X × (−Z) = +Y: object texel (0.5, 1, 0.5).
    m.texture_field.width = m.texture_field.height = 4;
    m.texture_field.add_tile(kUdimFirst, std::vector<Vec3f>(16, Vec3f(1, 0, 1)));
    o.grooves = true;
    r = bake_tangent_map(s, 0, o);
    const BakedTile &ft = r.tiles.front();
    checked = 0;
    for (int y = 0; y < o.size; ++y)
        for (int x = 0; x < o.size; ++x) {
            if (ft.mask[size_t(y) * size_t(o.size) + size_t(x)] != kTexelCovered) continue;
            Vec3f c = ft.image.rgb(x, y);
            EXPECT_NEAR(c.x, 0.5f, 1e-5f);
            EXPECT_NEAR(c.y, 1.f, 1e-5f);
            EXPECT_NEAR(c.z, 0.5f, 1e-5f);
            ++checked;
        }
    EXPECT_GT(checked, 10u);
}

}  // namespace
}  // namespace microsculpt
