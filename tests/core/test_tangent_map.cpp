// tests/core/test_tangent_map.cpp — the tangent-map baker and its encodings
// (edit/tangent_map.h): encode/decode pairs, bake → decode round trips at the vertices
// for khr, rotation and object, texel sign consistency, padding rings, conservative
// coverage, UDIM tiles and file names, wrapping, determinism across thread counts,
// errors, and the comparison with the reference anisotropy textures of the Khronos
// samples.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "edit/tangent_map.h"
#include "field/line_field.h"
#include "gltf/gltf_import.h"
#include "render/interaction.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "util/error.h"
#include "util/image_io.h"
#include "util/rng.h"

using namespace microsculpt;
using microsculpt::test::shared_data_path;
using microsculpt::test::TempDir;
using microsculpt::test::WarningCapture;
namespace fs = std::filesystem;

namespace {

/// Line-field angle in degrees (atan2 form: accurate near 0, unlike acos).
Float line_angle_deg(const Vec3f &a, const Vec3f &b) {
    Vec3f x = glm::normalize(a), y = glm::normalize(b);
    return degrees(std::atan2(glm::length(glm::cross(x, y)), std::abs(glm::dot(x, y))));
}

Vec3f rotate_about(const Vec3f &v, const Vec3f &n, Float angle) {
    return std::cos(angle) * v + std::sin(angle) * glm::cross(n, v) +
           (1 - std::cos(angle)) * glm::dot(n, v) * n;
}

/// Replaces the mesh's field by its UV tangent rotated about the normal by angle(p).
template <typename F>
void set_field(Mesh *m, F &&angle) {
    for (size_t i = 0; i < m->vertex_count(); ++i) {
        Vec3f t(m->tangents[i]);
        m->direction[i] = glm::normalize(rotate_about(t, m->normals[i], angle(m->positions[i])));
        m->strength[i] = 0.25f + 0.5f * std::abs(std::sin(3.f * m->positions[i].x));
    }
    m->field_edited = true;
}

Scene scene_of(Mesh mesh) {
    Scene s;
    s.meshes.push_back(std::move(mesh));
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    return s;
}

TangentFrame vertex_frame(const Mesh &m, size_t i) {
    TangentFrame f;
    make_tangent_frame(m.normals[i], Vec3f(m.tangents[i]), m.tangents[i].w, &f);
    return f;
}

Vec4f texel(const Image &img, int x, int y) {
    Vec4f v(0.f);
    for (int c = 0; c < img.channels(); ++c) v[c] = img.at(x, y, c);
    return v;
}

/// Decodes the baked image at uv for the frame f: the four texels around uv (texel
/// centres, clamped) are decoded separately and blended as a line field with bilinear
/// weights — sign-independent, so it also works across the 0/360° wrap of `rotation`.
bool decode_at(const Image &img, TangentEncoding e, const Vec2f &uv, const TangentFrame &f,
               bool grooves, Vec3f *groove) {
    const int S = img.width();
    Float fx = uv.x * S - 0.5f, fy = uv.y * S - 0.5f;
    int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    Float tx = fx - x0, ty = fy - y0;
    Vec3f sum(0.f), first(0.f);
    bool have_first = false;
    for (int dy = 0; dy <= 1; ++dy)
        for (int dx = 0; dx <= 1; ++dx) {
            int x = std::clamp(x0 + dx, 0, S - 1), y = std::clamp(y0 + dy, 0, S - 1);
            Float w = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty);
            Vec3f g;
            Float s;
            if (!decode_texel(e, texel(img, x, y), f, grooves, &g, &s)) continue;
            if (!have_first) first = g, have_first = true;
            sum += w * align_sign(g, first);
        }
    return have_first && project_to_tangent_plane(sum, f.n, groove);
}

/// Fraction of horizontally/vertically adjacent covered texel pairs whose stored
/// directions point in opposite directions (dot < 0).
double opposite_fraction(const BakedTile &t, TangentEncoding e) {
    const Image &img = t.image;
    const int S = img.width();
    auto dir = [&](int x, int y) {
        Vec4f v = texel(img, x, y);
        if (e == TangentEncoding::Khr) return Vec3f(2 * v.x - 1, 2 * v.y - 1, 0);
        if (e == TangentEncoding::Rotation) return Vec3f(decode_rotation(v.x), 0);
        return Vec3f(v) * 2.f - Vec3f(1.f);
    };
    size_t pairs = 0, opposite = 0;
    for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) {
            if (t.mask[size_t(y) * S + x] != kTexelCovered) continue;
            const int nb[2][2] = {{x + 1, y}, {x, y + 1}};
            for (auto &q : nb) {
                if (q[0] >= S || q[1] >= S || t.mask[size_t(q[1]) * S + q[0]] != kTexelCovered)
                    continue;
                ++pairs;
                opposite += glm::dot(dir(x, y), dir(q[0], q[1])) < 0;
            }
        }
    return pairs ? double(opposite) / double(pairs) : 1.0;
}

}  // namespace

TEST(TangentMap, EncodeDecodePairsAreInverse) {
    PCG32 rng(11);
    const TangentEncoding encs[3] = {TangentEncoding::Khr, TangentEncoding::Rotation,
                                     TangentEncoding::Object};
    Float worst = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        Vec3f n = glm::normalize(
            Vec3f(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f) +
            Vec3f(0, 0, 1e-3f));
        Vec3f t0 = Vec3f(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f);
        TangentFrame f;
        if (!make_tangent_frame(n, t0, rng.next_float() < 0.5f ? -1.f : 1.f, &f)) continue;
        Vec3f u;
        ASSERT_TRUE(project_to_tangent_plane(
            Vec3f(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f), f.n,
            &u));
        Float strength = rng.next_float();
        Float rot = 2 * kPi * rng.next_float();
        for (TangentEncoding e : encs)
            for (bool grooves : {false, true}) {
                Vec4f tex = encode_texel(e, u, strength, f, grooves, rot);
                for (int c = 0; c < 3; ++c) {
                    EXPECT_GE(tex[c], 0.f);
                    EXPECT_LE(tex[c], 1.f);
                }
                Vec3f back;
                Float s;
                ASSERT_TRUE(decode_texel(e, tex, f, grooves, &back, &s, rot));
                // Signs survive a round trip exactly (no line-field ambiguity here).
                worst = std::max(worst, degrees(std::atan2(glm::length(glm::cross(back, u)),
                                                           glm::dot(back, u))));
                if (e == TangentEncoding::Khr) EXPECT_NEAR(s, strength, 1e-6f);
            }
    }
    EXPECT_LT(worst, 0.01f) << "worst encode/decode error " << worst << " deg";
    std::printf("[ encodings  ] worst encode/decode error %.2e deg\n", worst);
}

TEST(TangentMap, EncodingConventions) {
    // n = +Z, T = +X, w = +1: B = cross(N, T) = +Y. Groove along T → stretch N × T = B.
    TangentFrame f;
    ASSERT_TRUE(make_tangent_frame(Vec3f(0, 0, 1), Vec3f(1, 0, 0), 1.f, &f));
    EXPECT_NEAR(f.b.y, 1.f, 1e-6f);
    Vec3f u(1, 0, 0);
    Vec4f k = encode_texel(TangentEncoding::Khr, u, 0.7f, f, false);
    EXPECT_NEAR(k.x, 0.5f, 1e-6f);  // stretch = +B: RG = (0, 1) × 0.5 + 0.5
    EXPECT_NEAR(k.y, 1.0f, 1e-6f);
    EXPECT_NEAR(k.z, 0.7f, 1e-6f);
    Vec4f kg = encode_texel(TangentEncoding::Khr, u, 0.7f, f, true);
    EXPECT_NEAR(kg.x, 1.0f, 1e-6f);  // grooves: RG = (1, 0)
    EXPECT_NEAR(kg.y, 0.5f, 1e-6f);
    // Rotation: stretch +B is 90° CCW from T → 0.25; grooves along T → 0.
    EXPECT_NEAR(encode_texel(TangentEncoding::Rotation, u, 1, f, false).x, 0.25f, 1e-6f);
    EXPECT_NEAR(encode_texel(TangentEncoding::Rotation, u, 1, f, true).x, 0.f, 1e-6f);
    // Object: stretch (0, 1, 0) → (0.5, 1, 0.5).
    Vec4f o = encode_texel(TangentEncoding::Object, u, 1, f, false);
    EXPECT_NEAR(o.x, 0.5f, 1e-6f);
    EXPECT_NEAR(o.y, 1.0f, 1e-6f);
    EXPECT_NEAR(o.z, 0.5f, 1e-6f);
    // Mirrored frame (w = −1): B = −Y, so the same groove encodes RG = (0, −1).
    TangentFrame m;
    make_tangent_frame(Vec3f(0, 0, 1), Vec3f(1, 0, 0), -1.f, &m);
    EXPECT_NEAR(encode_texel(TangentEncoding::Khr, u, 1, m, false).y, 0.f, 1e-6f);
    // A texture meant for anisotropyRotation = 90° stores the direction turned by −90°.
    Vec4f r = encode_texel(TangentEncoding::Khr, u, 1, f, false, kPiOver2);
    EXPECT_NEAR(r.x, 1.f, 1e-6f);
    EXPECT_NEAR(r.y, 0.5f, 1e-6f);
    EXPECT_EQ(parse_tangent_encoding("rotation"), TangentEncoding::Rotation);
    EXPECT_THROW(parse_tangent_encoding("normal"), Error);
}

TEST(TangentMap, RoundTripAtVerticesAllEncodings) {
    // A sphere (frames vary, one UV chart with a seam and poles) and a plane, each with a
    // smooth synthetic field; the bake decoded at the interior vertices must give the
    // vertex field back within 1°.
    Mesh sphere = make_uv_sphere(1.f, 16, 32);
    set_field(&sphere, [](const Vec3f &p) { return 1.3f * p.x + 0.9f * p.y * p.z; });
    Mesh plane = make_plane(2.f, 12);
    set_field(&plane, [](const Vec3f &p) { return 1.1f * p.x + 0.7f * p.z + 0.3f; });
    const int S = 128;
    for (Mesh *mesh : {&sphere, &plane}) {
        Scene scene = scene_of(*mesh);
        const Mesh &m = scene.meshes[0];
        for (TangentEncoding e :
             {TangentEncoding::Khr, TangentEncoding::Rotation, TangentEncoding::Object})
            for (bool grooves : {false, true}) {
                BakeOptions o;
                o.size = S;
                o.encoding = e;
                o.grooves = grooves;
                o.padding = 4;
                BakeResult r = bake_tangent_map(scene, 0, o);
                ASSERT_EQ(r.tiles.size(), 1u);
                Float worst = 0;
                int tested = 0;
                for (size_t i = 0; i < m.vertex_count(); ++i) {
                    const Vec2f &uv = m.uv0[i];
                    // Chart interior: 2 texels from the chart border (u, v seams, poles).
                    const Float margin = 2.f / S;
                    if (uv.x < margin || uv.x > 1 - margin || uv.y < margin || uv.y > 1 - margin)
                        continue;
                    Vec3f g;
                    ASSERT_TRUE(
                        decode_at(r.tiles[0].image, e, uv, vertex_frame(m, i), grooves, &g));
                    worst = std::max(worst, line_angle_deg(g, m.direction[i]));
                    ++tested;
                }
                EXPECT_GT(tested, 100);
                EXPECT_LT(worst, 1.f) << to_string(e) << (grooves ? " grooves" : "") << " on "
                                      << m.name << ": worst " << worst << " deg";
                std::printf("[ round trip ] %-8s %-7s %-8s %4d vertices, worst %.4f deg\n",
                            to_string(e), grooves ? "grooves" : "stretch",
                            mesh == &sphere ? "sphere" : "plane", tested, worst);
            }
    }
}

TEST(TangentMap, RoundTripThroughFiles) {
    // PNG 16 and EXR half keep the round trip below 1° too (linear, no sRGB curve).
    Mesh plane = make_plane(2.f, 10);
    set_field(&plane, [](const Vec3f &p) { return 2.f * p.x - 0.5f * p.z; });
    Scene scene = scene_of(plane);
    const Mesh &m = scene.meshes[0];
    TempDir dir("tmap");
    for (const char *name : {"map.png", "map.exr"}) {
        BakeOptions o;
        o.size = 96;
        BakeResult r = bake_tangent_map(scene, 0, o);
        std::string path = dir.file(name);
        write_tangent_map(path, r, false);
        Image back = read_image(path);
        ASSERT_EQ(back.width(), 96);
        ASSERT_EQ(back.channels(), 3);
        Float worst = 0;
        for (size_t i = 0; i < m.vertex_count(); ++i) {
            const Vec2f &uv = m.uv0[i];
            if (std::min(uv.x, uv.y) < 2.f / 96 || std::max(uv.x, uv.y) > 1 - 2.f / 96)
                continue;  // chart interior only
            Vec3f g;
            ASSERT_TRUE(
                decode_at(back, TangentEncoding::Khr, m.uv0[i], vertex_frame(m, i), false, &g));
            worst = std::max(worst, line_angle_deg(g, m.direction[i]));
        }
        EXPECT_LT(worst, 1.f) << name;
        std::printf("[ file trip  ] %s worst %.4f deg\n", name, worst);
    }
}

namespace {

/// Bakes mesh `mi` with one sample per texel and no padding, and compares every covered
/// texel whose centre lies inside a triangle with what the renderer shades there
/// (compute_interaction: groove and normal; the tangent frame built as interaction.cpp
/// builds it). Returns the worst line-field angle (degrees) and counts the texels.
Float worst_against_renderer(const Scene &scene, int mi, TangentEncoding e, int S, int *checked) {
    BakeOptions o;
    o.size = S;
    o.supersample = 1;
    o.padding = 0;
    o.encoding = e;
    BakedTile t = bake_tangent_map(scene, mi, o).tiles[0];
    Scene one = scene;
    one.instances = {Instance{mi, Mat4f(1.f), -1}};
    std::vector<InstanceGeometry> geom = build_world_geometry(one);
    const Mesh &m = scene.meshes[size_t(mi)];
    Float worst = 0;
    *checked = 0;
    for (size_t tri = 0; tri < m.triangle_count(); tri += 3) {
        uint32_t i0 = m.indices[3 * tri], i1 = m.indices[3 * tri + 1], i2 = m.indices[3 * tri + 2];
        Vec2f a = m.uv0[i0] * Float(S), b = m.uv0[i1] * Float(S), c = m.uv0[i2] * Float(S);
        Float area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if (std::abs(area) < 1e-6f) continue;
        int x0 = int(std::floor(std::min({a.x, b.x, c.x}))),
            x1 = int(std::ceil(std::max({a.x, b.x, c.x})));
        int y0 = int(std::floor(std::min({a.y, b.y, c.y}))),
            y1 = int(std::ceil(std::max({a.y, b.y, c.y})));
        for (int y = std::max(0, y0); y < std::min(S, y1); ++y)
            for (int x = std::max(0, x0); x < std::min(S, x1); ++x) {
                Vec2f p(x + 0.5f, y + 0.5f);
                Float w1 = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / area;
                Float w2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / area;
                Float w0 = 1 - w1 - w2;
                // Strictly inside (away from edges shared with other triangles).
                if (w0 < 1e-3f || w1 < 1e-3f || w2 < 1e-3f) continue;
                Vec3f nb =
                    glm::normalize(w0 * m.normals[i0] + w1 * m.normals[i1] + w2 * m.normals[i2]);
                SurfaceInteraction si;
                compute_interaction(one, geom[0], int(tri), w1, w2, -nb, &si);
                TangentFrame f;
                make_tangent_frame(si.ns,
                                   w0 * Vec3f(m.tangents[i0]) + w1 * Vec3f(m.tangents[i1]) +
                                       w2 * Vec3f(m.tangents[i2]),
                                   m.tangents[i0].w, &f);
                Vec3f g;
                Float s;
                EXPECT_TRUE(decode_texel(e, texel(t.image, x, y), f, false, &g, &s));
                worst = std::max(worst, line_angle_deg(g, si.groove));
                ++*checked;
            }
    }
    return worst;
}

}  // namespace

TEST(TangentMap, MatchesRendererInteraction) {
    // An edited per-vertex field (the vectorised khr path and the per-sample object
    // path).
    Mesh sphere = make_uv_sphere(1.f, 12, 24);
    set_field(&sphere, [](const Vec3f &p) { return 1.1f * p.x - 0.6f * p.y; });
    Scene s = scene_of(sphere);
    for (TangentEncoding e : {TangentEncoding::Khr, TangentEncoding::Object}) {
        int n = 0;
        Float worst = worst_against_renderer(s, 0, e, 128, &n);
        std::printf("[ renderer   ] edited sphere, %-6s %d texels, worst %.4f deg\n", to_string(e),
                    n, worst);
        EXPECT_GT(n, 1000);
        EXPECT_LT(worst, 0.01f);
    }
    // An unedited KHR mesh without texture (the demo disc: rotation π/2 from TANGENT).
    TempDir dir("tmap");
    Scene demo = load_gltf(write_demo_scene(dir.file("demo")).gltf);
    int disc = find_mesh(demo, "disc");
    ASSERT_EQ(demo.meshes[size_t(disc)].field_source, FieldSource::KhrAnisotropy);
    int n = 0;
    Float worst = worst_against_renderer(demo, disc, TangentEncoding::Khr, 128, &n);
    std::printf("[ renderer   ] demo disc (KHR, no texture), %d texels, worst %.4f deg\n", n,
                worst);
    EXPECT_GT(n, 1000);
    EXPECT_LT(worst, 0.01f);
}

TEST(TangentMap, SignConsistency) {
    // The stretch direction turns by ~26 rad across the plane: a naive per-texel sign
    // (the doubled-angle mean picks (−90°, 90°]) flips along whole lines; the sign pass
    // must leave fewer than 1% of adjacent pairs opposite.
    Mesh plane = make_plane(2.f, 16);
    set_field(&plane, [](const Vec3f &p) { return 9.f * p.x + 4.f * p.z; });
    Scene scene = scene_of(plane);
    for (TangentEncoding e :
         {TangentEncoding::Khr, TangentEncoding::Rotation, TangentEncoding::Object}) {
        BakeOptions o;
        o.size = 256;  // 16 sign tiles
        o.encoding = e;
        double good = opposite_fraction(bake_tangent_map(scene, 0, o).tiles[0], e);
        o.consistent_signs = false;
        double naive = opposite_fraction(bake_tangent_map(scene, 0, o).tiles[0], e);
        std::printf("[ signs      ] %-8s opposite pairs %.4f%% (without the pass %.2f%%)\n",
                    to_string(e), 100 * good, 100 * naive);
        EXPECT_LT(good, 0.01) << to_string(e);
        if (e != TangentEncoding::Object) EXPECT_GT(naive, 0.01) << to_string(e);
    }
}

namespace {

/// Two separate square charts and one sliver triangle thinner than a texel.
Mesh two_charts_and_a_sliver(int S) {
    Mesh m;
    m.name = "charts/0";
    auto quad = [&](Vec2f uv0, Vec2f uv1, Float z) {
        uint32_t b = uint32_t(m.positions.size());
        Vec2f uvs[4] = {uv0, {uv1.x, uv0.y}, uv1, {uv0.x, uv1.y}};
        for (int k = 0; k < 4; ++k) {
            m.positions.push_back(Vec3f(uvs[k].x, z, uvs[k].y));
            m.uv0.push_back(uvs[k]);
        }
        m.indices.insert(m.indices.end(), {b, b + 2, b + 1, b, b + 3, b + 2});
    };
    quad({0.20f, 0.20f}, {0.45f, 0.40f}, 0.f);
    quad({0.60f, 0.55f}, {0.80f, 0.85f}, 1.f);
    // Sliver: 0.3 texel wide, 20 texels long, between texel centres.
    uint32_t b = uint32_t(m.positions.size());
    const Float x = (40.f + 0.6f) / S, w = 0.3f / S;
    Vec2f sl[3] = {{x, 0.05f}, {x + w, 0.05f}, {x + w / 2, 0.05f + 20.f / S}};
    for (const Vec2f &uv : sl) {
        m.positions.push_back(Vec3f(uv.x, 2.f, uv.y));
        m.uv0.push_back(uv);
    }
    m.indices.insert(m.indices.end(), {b, b + 2, b + 1});
    m.normals.assign(m.positions.size(), Vec3f(0, 1, 0));
    m.tangents.assign(m.positions.size(), Vec4f(1, 0, 0, 1));
    m.direction.assign(m.positions.size(), Vec3f(1, 0, 0));
    m.strength.assign(m.positions.size(), 0.6f);
    m.field_source = FieldSource::UvTangent;
    return m;
}

}  // namespace

TEST(TangentMap, PaddingFillsNRingsAroundEveryChart) {
    const int S = 64, N = 5;
    Scene scene = scene_of(two_charts_and_a_sliver(S));
    BakeOptions o;
    o.size = S;
    o.padding = N;
    BakeResult r = bake_tangent_map(scene, 0, o);
    const BakedTile &t = r.tiles[0];
    // Chebyshev distance of every texel to the covered set (brute force: small image).
    int wrong = 0, padded = 0;
    for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) {
            int best = 1 << 20;
            for (int yy = 0; yy < S; ++yy)
                for (int xx = 0; xx < S; ++xx)
                    if (t.mask[size_t(yy) * S + xx] == kTexelCovered)
                        best = std::min(best, std::max(std::abs(xx - x), std::abs(yy - y)));
            uint8_t m = t.mask[size_t(y) * S + x];
            int expect = best == 0 ? kTexelCovered : best <= N ? kTexelCovered + best : 0;
            wrong += m != expect;
            if (best > 0 && best <= N) {
                ++padded;
                // Padded texels carry the chart's value: direction (0, 1) (stretch of a
                // groove along T), strength 0.6.
                EXPECT_NEAR(t.image.at(x, y, 1), 1.f, 1e-5f);
                EXPECT_NEAR(t.image.at(x, y, 2), 0.6f, 1e-5f);
            } else if (best > N) {
                EXPECT_EQ(t.image.at(x, y, 2), 0.f);
            }
        }
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(uint64_t(padded), r.padded_texels);
    std::printf("[ padding    ] %d rings: %d padded texels, %d mismatches\n", N, padded, wrong);
}

TEST(TangentMap, ConservativeCoverageOfSlivers) {
    const int S = 64;
    Scene scene = scene_of(two_charts_and_a_sliver(S));
    BakeOptions o;
    o.size = S;
    o.padding = 0;
    o.supersample = 2;
    BakedTile t = bake_tangent_map(scene, 0, o).tiles[0];
    // The sliver spans texel column 40 (x ∈ [40.6, 40.9]) over rows 3..23; no sample
    // centre (40.25, 40.75 with k = 2) lies inside most of it, yet every row is covered.
    int covered = 0;
    for (int y = 4; y < 22; ++y) covered += t.mask[size_t(y) * S + 40] == kTexelCovered;
    EXPECT_EQ(covered, 18);
    EXPECT_EQ(t.mask[size_t(10) * S + 39], kTexelEmpty);
    EXPECT_EQ(t.mask[size_t(10) * S + 41], kTexelEmpty);
}

TEST(TangentMap, UdimTwoTiles) {
    // A plane whose u runs over [0, 2] and a second one in the row above (v in [−1, 0]).
    Mesh m = make_plane(2.f, 8);
    for (Vec2f &uv : m.uv0) uv.x *= 2.f;
    Scene scene = scene_of(m);
    BakeOptions o;
    o.size = 32;
    o.udim = true;
    BakeResult r = bake_tangent_map(scene, 0, o);
    ASSERT_EQ(r.tiles.size(), 2u);
    EXPECT_EQ(r.tiles[0].udim, 1001);
    EXPECT_EQ(r.tiles[1].udim, 1002);
    for (const BakedTile &t : r.tiles)
        EXPECT_EQ(std::count(t.mask.begin(), t.mask.end(), kTexelCovered), 32 * 32);
    TempDir dir("tmap");
    std::vector<std::string> written = write_tangent_map(dir.file("aniso.png"), r, true);
    ASSERT_EQ(written.size(), 2u);
    EXPECT_TRUE(fs::exists(dir.file("aniso.1001.png")));
    EXPECT_TRUE(fs::exists(dir.file("aniso.1002.png")));
    EXPECT_FALSE(fs::exists(dir.file("aniso.png")));
    EXPECT_EQ(udim_path("a/b.c/map.exr", 1013), "a/b.c/map.1013.exr");

    // v in [−1, 0] is the UDIM row above (glTF's v runs down): tile 1011.
    Mesh up = make_plane(2.f, 4);
    for (Vec2f &uv : up.uv0) uv.y -= 1.f;
    BakeResult ru = bake_tangent_map(scene_of(up), 0, o);
    ASSERT_EQ(ru.tiles.size(), 1u);
    EXPECT_EQ(ru.tiles[0].udim, 1011);
    // u < 0 is no UDIM tile.
    Mesh bad = make_plane(2.f, 4);
    for (Vec2f &uv : bad.uv0) uv.x -= 3.f;
    EXPECT_THROW(bake_tangent_map(scene_of(bad), 0, o), Error);
}

TEST(TangentMap, UdimStraddlingTrianglesWarnOnceWithTheirCount) {
    // u over [0, 2] in 3 columns of quads: the middle column spans u in [2/3, 4/3], so its
    // 6 triangles cross the border u = 1 of tiles 1001 and 1002.
    Mesh m = make_plane(2.f, 3);
    for (Vec2f &uv : m.uv0) uv.x *= 2.f;
    EXPECT_EQ(count_udim_straddling(m.uv0, m.indices), 6u);
    BakeOptions o;
    o.size = 32;
    o.udim = true;
    {
        WarningCapture w;
        bake_tangent_map(scene_of(m), 0, o);
        EXPECT_EQ(w.count("cross a UDIM tile border"), 1);
        EXPECT_EQ(w.count("6 triangle(s)"), 1);
    }
    // The row border: 1 − v over [0, 2] in 3 rows, u within tile column 0.
    Mesh rows = make_plane(2.f, 3);
    for (Vec2f &uv : rows.uv0) uv.y = 2.f * uv.y - 1.f;
    EXPECT_EQ(count_udim_straddling(rows.uv0, rows.indices), 6u);
    // 4 columns: vertices on u = 1 belong to both tiles, no triangle crosses; and a
    // wrapped (non-UDIM) bake has no tile borders at all.
    Mesh even = make_plane(2.f, 4);
    for (Vec2f &uv : even.uv0) uv.x *= 2.f;
    EXPECT_EQ(count_udim_straddling(even.uv0, even.indices), 0u);
    {
        WarningCapture w;
        bake_tangent_map(scene_of(even), 0, o);
        o.udim = false;
        bake_tangent_map(scene_of(m), 0, o);
        EXPECT_EQ(w.count("UDIM"), 0);
    }
}

TEST(TangentMap, WrapsWithoutUdim) {
    // The same plane shifted by whole UV units bakes to the same texture (REPEAT).
    Mesh m = make_plane(2.f, 6);
    set_field(&m, [](const Vec3f &p) { return p.x; });
    Mesh shifted = m;
    for (Vec2f &uv : shifted.uv0) uv += Vec2f(2.f, -1.f);
    BakeOptions o;
    o.size = 32;
    Image a = bake_mesh_to_image(scene_of(m), 0, o);
    Image b = bake_mesh_to_image(scene_of(shifted), 0, o);
    double maxdiff = 0;
    for (size_t i = 0; i < a.data().size(); ++i)
        maxdiff = std::max(maxdiff, double(std::abs(a.data()[i] - b.data()[i])));
    EXPECT_LT(maxdiff, 1e-4);
}

TEST(TangentMap, SameBitsWithOneTwoAndFourThreads) {
    // 1 thread against 2 and 4 real ones (Threads raises TBB's limit, so a 1-core runner
    // interleaves them instead of running 1 against 1).
    microsculpt::test::Threads four(4);
    ASSERT_TRUE(four.all_ran());
    Mesh m = make_uv_sphere(1.f, 24, 48);
    set_field(&m, [](const Vec3f &p) { return 2.f * p.y + p.x; });
    Scene scene = scene_of(m);
    BakeOptions o;
    o.size = 256;
    o.threads = 1;
    Image one = bake_mesh_to_image(scene, 0, o);
    o.threads = 2;
    Image two = bake_mesh_to_image(scene, 0, o);
    o.threads = 4;
    Image four_threads = bake_mesh_to_image(scene, 0, o);
    EXPECT_TRUE(one.data() == two.data());
    EXPECT_TRUE(one.data() == four_threads.data());
}

TEST(TangentMap, Errors) {
    Mesh m = make_plane(1.f, 2);
    Scene scene = scene_of(m);
    BakeOptions o;
    o.size = 0;
    EXPECT_THROW(bake_tangent_map(scene, 0, o), Error);
    o.size = 32769;
    EXPECT_THROW(bake_tangent_map(scene, 0, o), Error);
    o.size = 16;
    o.supersample = 0;
    EXPECT_THROW(bake_tangent_map(scene, 0, o), Error);
    o.supersample = 2;
    EXPECT_THROW(bake_tangent_map(scene, 3, o), Error);
    Scene no_uv = scene_of(m);
    no_uv.meshes[0].uv0.clear();
    try {
        bake_tangent_map(no_uv, 0, o);
        FAIL() << "no UVs must throw";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("TEXCOORD_0"), std::string::npos) << e.what();
    }
    try {
        find_mesh(scene, "nope");
        FAIL() << "unknown mesh must throw";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find(m.name), std::string::npos) << e.what();
    }
    BakeResult r = bake_tangent_map(scene, 0, o);
    TempDir dir("tmap");
    std::string missing = dir.file("no/such/dir/map.png");
    EXPECT_THROW(write_tangent_map(missing, r, false), Error);
    EXPECT_THROW(write_tangent_map(dir.file("map.tga"), r, false), Error);
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

namespace {

/// Median, 90th percentile, maximum and count of the line-field angle (degrees) between
/// the baked RG and the reference RG over texels whose reference strength (B) is > 0 and,
/// given the bake's mask, that the bake covers.
struct Comparison {
    double median = 180, p90 = 180, worst = 180;
    size_t texels = 0;
};
Comparison compare_with_reference(const Image &baked, const Image &ref,
                                  const std::vector<uint8_t> *mask = nullptr) {
    std::vector<double> err;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x) {
            if (!(ref.at(x, y, 2) > 0)) continue;
            if (mask && (*mask)[size_t(y) * size_t(ref.width()) + size_t(x)] != kTexelCovered)
                continue;
            Vec2f a(2 * ref.at(x, y, 0) - 1, 2 * ref.at(x, y, 1) - 1);
            Vec2f b(2 * baked.at(x, y, 0) - 1, 2 * baked.at(x, y, 1) - 1);
            if (glm::length(a) < 1e-3f || glm::length(b) < 1e-3f) {
                err.push_back(90);
                continue;
            }
            // atan2 in double: acos of a float dot product cannot resolve angles below ~0.03°.
            const glm::dvec2 da(a), db(b);
            err.push_back(
                std::atan2(std::abs(da.x * db.y - da.y * db.x), std::abs(glm::dot(da, db))) *
                180.0 / 3.14159265358979323846);
        }
    Comparison c;
    c.texels = err.size();
    if (err.empty()) return c;
    std::sort(err.begin(), err.end());
    c.median = err[err.size() / 2];
    c.p90 = err[err.size() * 9 / 10];
    c.worst = err.back();

    return c;
}

}  // namespace

// The Khronos samples' meshes carry an unedited KHR field. The baker reads what the
// renderer shades for such a mesh: the anisotropy texture at every sample, in the file's
// TANGENT frame, with anisotropyRotation undone (relative_to_material_rotation) so the
// result is comparable with the material's texture. The comparison therefore checks that
// bake ∘ render is the identity on real files (frames from TANGENT, texture lookup,
// rotation, KHR encoding, signs, padding), against the reference PNGs extracted from the
// .glb. The per-vertex path (BakeFieldSource::Vertices) is checked on the
// RotationTest (715 vertices per mesh); the DiscTest quads have 9 vertices each, so their
// per-vertex field cannot hold the disc pattern — that figure is printed, not asserted.
/// Bake ∘ render is the identity: every covered texel of an as-rendered bake at the
/// texture's size, one sample per texel (its centre, where the bilinear lookup is the texel
/// itself), holds the reference's direction up to float rounding (~1e-5°); a wrong frame,
/// rotation, lookup, sign or neighbour mix is far larger.
constexpr double kIdentityTolerance = 1e-3;

TEST(TangentMap, KhronosAnisotropyDiscTest) {
    MICROSCULPT_REQUIRE_SHARED_DATA();
    Scene scene = load_gltf(shared_data_path("gltf/AnisotropyDiscTest/AnisotropyDiscTest.glb"));
    Image ref = read_image(
        shared_data_path("gltf/AnisotropyDiscTest/textures_extracted/AnisotropyDiscs.png"));
    ASSERT_EQ(ref.width(), 1024);
    int baked = 0;
    for (const std::string name : {"Box000/0"}) {
        int mi = find_mesh(scene, name);
        ASSERT_EQ(scene.meshes[mi].field_source, FieldSource::KhrAnisotropy);
        BakeOptions o;
        o.size = ref.width();
        o.relative_to_material_rotation = true;
        o.supersample = 1;
        const BakeResult r = bake_tangent_map(scene, mi, o);
        Comparison c = compare_with_reference(r.tiles[0].image, ref, &r.tiles[0].mask);
        std::printf(
            "[ khronos    ] DiscTest %s: median %.4f deg, p90 %.4f deg, max %.4f deg over %zu "
            "texels\n",
            name.c_str(), c.median, c.p90, c.worst, c.texels);
        EXPECT_GT(c.texels, 100000u);
        EXPECT_LT(c.worst, kIdentityTolerance) << name;
        ++baked;
        if (name == "Box000/0") {
            o.field_source = BakeFieldSource::Vertices;
            o.size = 256;
            Image ref_small(256, 256, 3);
            for (int y = 0; y < 256; ++y)
                for (int x = 0; x < 256; ++x)
                    for (int ch = 0; ch < 3; ++ch)
                        ref_small.at(x, y, ch) = ref.at(4 * x + 2, 4 * y + 2, ch);
            Comparison v = compare_with_reference(bake_mesh_to_image(scene, mi, o), ref_small);
            std::printf(
                "[ khronos    ] DiscTest %s from its 9 vertices (not asserted): "
                "median %.2f deg\n",
                name.c_str(), v.median);
        }
    }
    EXPECT_EQ(baked, 1);
}

TEST(TangentMap, KhronosAnisotropyRotationTest) {
    MICROSCULPT_REQUIRE_SHARED_DATA();
    Scene scene =
        load_gltf(shared_data_path("gltf/AnisotropyRotationTest/AnisotropyRotationTest.glb"));
    const struct {
        const char *mesh, *texture;
    } cases[] = {{"Aniso Mesh Tan + Texture/0", "AnisoRotation30_Linear.png"},
                 {"Aniso Mesh Tan + Rotation + Texture/0", "AnisoRotation10_Linear.png"}};
    for (const auto &c : cases) {
        Image ref = read_image(shared_data_path(
            std::string("gltf/AnisotropyRotationTest/textures_extracted/") + c.texture));
        int mi = find_mesh(scene, c.mesh);
        for (BakeFieldSource src : {BakeFieldSource::AsRendered, BakeFieldSource::Vertices}) {
            BakeOptions o;
            o.size = ref.width();
            o.relative_to_material_rotation = true;
            o.field_source = src;
            const bool rendered = src == BakeFieldSource::AsRendered;
            if (rendered) o.supersample = 1;
            const BakeResult r = bake_tangent_map(scene, mi, o);
            // As rendered, the bake covers every texel; per vertex it is compared where
            // the reference has strength, as before.
            Comparison cmp = compare_with_reference(r.tiles[0].image, ref,
                                                    rendered ? &r.tiles[0].mask : nullptr);
            std::printf(
                "[ khronos    ] RotationTest %s (%s) vs %s: median %.4f deg, max %.4f deg over "
                "%zu texels\n",
                c.mesh, rendered ? "as rendered" : "per-vertex", c.texture, cmp.median, cmp.worst,
                cmp.texels);
            EXPECT_EQ(cmp.texels, size_t(ref.width() * ref.height()));
            if (rendered)
                EXPECT_LT(cmp.worst, kIdentityTolerance) << c.mesh;
            else
                EXPECT_LT(cmp.median, 2.0) << c.mesh;
        }
    }
}
