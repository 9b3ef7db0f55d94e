// core/field/src/uv_raster.cpp — texel-centre rasterisation of a mesh in uv space (uv_raster.h):
// edge functions with the top-left rule, whole-period placements for REPEAT, the
// nearest-point fallback for touched texels, and chart numbering by union–find.
#include "field/uv_raster.h"

#include <algorithm>
#include <numeric>

#include "util/error.h"

namespace microsculpt {

bool triangle_edges(const Vec2f q[3], TriangleEdges *edges) {
    const Float area =
        (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[2].x - q[0].x) * (q[1].y - q[0].y);
    if (!(std::abs(area) > 1e-12f)) return false;
    const Float sg = area > 0 ? 1.f : -1.f;
    TriangleEdges &t = *edges;
    t.inv_area = 1.f / std::abs(area);
    for (int e = 0; e < 3; ++e) {
        const Vec2f &a = q[(e + 1) % 3], &b = q[(e + 2) % 3];
        t.A[e] = sg * (a.y - b.y);
        t.B[e] = sg * (b.x - a.x);
        t.C[e] = sg * (a.x * b.y - a.y * b.x);
        t.R[e] = 0.5f * (std::abs(t.A[e]) + std::abs(t.B[e]));
        t.top_left[e] = t.A[e] > 0 || (t.A[e] == 0 && t.B[e] > 0);
    }
    return true;
}

Vec3f nearest_point_barycentrics(const Vec2f p[3], const Vec2f &q) {
    Float best = kInfinity;
    Vec3f out(1, 0, 0);
    for (int e = 0; e < 3; ++e) {
        const Vec2f &a = p[e], &b = p[(e + 1) % 3];
        Vec2f ab = b - a;
        Float l2 = glm::dot(ab, ab);
        Float t = l2 > 0 ? std::clamp(glm::dot(q - a, ab) / l2, 0.f, 1.f) : 0.f;
        Vec2f c = a + t * ab;
        Float d2 = glm::dot(q - c, q - c);
        if (d2 < best) {
            best = d2;
            out = Vec3f(0.f);
            out[e] = 1.f - t;
            out[(e + 1) % 3] = t;
        }
    }
    return out;
}

namespace {

constexpr uint32_t kNone = ~0u;

/// Calls f(texel, triangle, inside, barycentrics, corners, centre) for every texel whose
/// centre a placement of a triangle covers (inside: barycentrics of the centre) or whose
/// footprint it only touches (the placement's corners and the texel centre, both relative
/// to the placement's origin, to find its nearest point),
/// triangles in index order (see uv_raster.h for the rules).
template <typename F>
void for_each_texel(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &indices, int width,
                    int height, bool repeat, F &&f) {
    const Float W = Float(width), H = Float(height);
    for (size_t t = 0; t < indices.size() / 3; ++t) {
        Vec2f uv[3];
        for (int k = 0; k < 3; ++k) uv[k] = uvs[indices[3 * t + size_t(k)]];
        if (!is_finite(uv[0]) || !is_finite(uv[1]) || !is_finite(uv[2])) continue;
        Float umin = std::min({uv[0].x, uv[1].x, uv[2].x}),
              umax = std::max({uv[0].x, uv[1].x, uv[2].x});
        Float vmin = std::min({uv[0].y, uv[1].y, uv[2].y}),
              vmax = std::max({uv[0].y, uv[1].y, uv[2].y});
        double sx0 = 0, sx1 = 0, sy0 = 0, sy1 = 0;
        if (repeat) {
            sx0 = std::floor(-double(umax)) + 1, sx1 = std::ceil(1.0 - umin) - 1;
            sy0 = std::floor(-double(vmax)) + 1, sy1 = std::ceil(1.0 - vmin) - 1;
            if (sx1 - sx0 > 16 || sy1 - sy0 > 16) continue;
        }
        for (double sy = sy0; sy <= sy1; ++sy)
            for (double sx = sx0; sx <= sx1; ++sx) {
                // Texel coordinates relative to an integer origin near the triangle keep
                // the edge functions precise (absolute coordinates of a 4k texture would
                // cost them ~12 bits); texel centres are then exact too.
                Vec2f q[3];
                for (int k = 0; k < 3; ++k)
                    q[k] = Vec2f((uv[k].x + Float(sx)) * W, (uv[k].y + Float(sy)) * H);
                const Vec2f origin(std::floor(std::min({q[0].x, q[1].x, q[2].x})),
                                   std::floor(std::min({q[0].y, q[1].y, q[2].y})));
                for (Vec2f &v : q) v -= origin;
                const int ox = int(origin.x), oy = int(origin.y);
                TriangleEdges te;
                if (!triangle_edges(q, &te)) continue;
                const Float *A = te.A, *B = te.B, *C = te.C, *R = te.R;
                const bool *top_left = te.top_left;
                const Float inv_area = te.inv_area;
                int x0 = std::max(0, ox),
                    x1 = std::min(width - 1,
                                  ox + int(std::floor(std::max({q[0].x, q[1].x, q[2].x}))));
                int y0 = std::max(0, oy),
                    y1 = std::min(height - 1,
                                  oy + int(std::floor(std::max({q[0].y, q[1].y, q[2].y}))));
                for (int y = y0; y <= y1; ++y)
                    for (int x = x0; x <= x1; ++x) {
                        const Float cx = Float(x - ox) + 0.5f, cy = Float(y - oy) + 0.5f;
                        Float ec[3];
                        bool inside = true, touches = true;
                        for (int e = 0; e < 3; ++e) {
                            ec[e] = A[e] * cx + B[e] * cy + C[e];
                            if (!(ec[e] > 0 || (ec[e] == 0 && top_left[e]))) inside = false;
                            if (ec[e] + R[e] < 0) touches = false;
                        }
                        if (!touches) continue;
                        const size_t i = size_t(y) * size_t(width) + size_t(x);
                        // Barycentrics normalised to sum 1, so the point lies on the
                        // triangle even where the edge functions round.
                        Vec3f b(ec[0], ec[1], ec[2]);
                        Float sum = b.x + b.y + b.z;
                        b = sum > 0 ? b / sum : b * inv_area;
                        f(i, uint32_t(t), inside, b, q,
                          Vec2f(Float(x - ox) + 0.5f, Float(y - oy) + 0.5f));
                    }
            }
    }
}

}  // namespace

std::vector<TexelPoint> map_texel_centres(const std::vector<Vec2f> &uvs,
                                          const std::vector<uint32_t> &indices, int width,
                                          int height, bool repeat) {
    MICROSCULPT_CHECK(width > 0 && height > 0 && indices.size() % 3 == 0);
    const size_t n = size_t(width) * size_t(height);
    std::vector<uint32_t> tri(n, kNone);
    std::vector<uint8_t> covered(n, 0);
    std::vector<Vec3f> bary(n);
    for_each_texel(uvs, indices, width, height, repeat,
                   [&](size_t i, uint32_t t, bool inside, const Vec3f &b, const Vec2f *q,
                       const Vec2f &centre) {
                       if (covered[i]) return;
                       if (inside) {
                           tri[i] = t;
                           covered[i] = 1;
                           bary[i] = b;
                       } else if (tri[i] == kNone) {
                           tri[i] = t;
                           bary[i] = nearest_point_barycentrics(q, centre);
                       }
                   });
    std::vector<TexelPoint> out;
    for (size_t i = 0; i < n; ++i) {
        if (tri[i] == kNone) continue;
        TexelPoint p;
        p.texel = uint32_t(i);
        p.triangle = tri[i];
        p.bary = bary[i];
        p.covered = covered[i] != 0;
        out.push_back(p);
    }
    return out;
}

UvOverlap measure_uv_overlap(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &indices,
                             int resolution, bool repeat) {
    MICROSCULPT_CHECK(resolution > 0 && indices.size() % 3 == 0);
    std::vector<uint8_t> count(size_t(resolution) * size_t(resolution), 0);
    UvOverlap r;
    for_each_texel(
        uvs, indices, resolution, resolution, repeat,
        [&](size_t i, uint32_t, bool inside, const Vec3f &, const Vec2f *, const Vec2f &) {
            if (!inside) return;
            if (count[i] == 0) ++r.covered;
            if (count[i] == 1) ++r.overlapping;
            if (count[i] < 2) ++count[i];
        });
    return r;
}

std::vector<uint32_t> triangle_charts(const std::vector<uint32_t> &indices, size_t vertex_count) {
    std::vector<uint32_t> parent(vertex_count);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        uint32_t a = find(indices[t]);
        for (int k = 1; k < 3; ++k) {
            uint32_t b = find(indices[t + size_t(k)]);
            if (a != b) parent[std::max(a, b)] = std::min(a, b), a = std::min(a, b);
        }
    }
    std::vector<uint32_t> id(vertex_count, kNone), chart(indices.size() / 3);
    uint32_t next = 0;
    for (size_t t = 0; t < chart.size(); ++t) {
        uint32_t r = find(indices[3 * t]);
        if (id[r] == kNone) id[r] = next++;
        chart[t] = id[r];
    }
    return chart;
}

}  // namespace microsculpt
