// core/field/src/uv_raster.cpp — the uv-space rasteriser (uv_raster.h): edge functions with the
// top-left rule, UDIM placements, the bins of the supersampling baker, the texel-centre mapping
// (whole-period placements for REPEAT, the nearest-point fallback for touched texels), the
// overlap measure, and chart numbering by union–find.
#include "field/uv_raster.h"

#include <algorithm>
#include <numeric>

#include "field/udim.h"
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

int place_udim(const Vec2f uv[3], uint32_t triangle, UvPlacement *out) {
    const int udim = udim_of_triangle(uv[0], uv[1], uv[2]);
    if (udim == 0) return 0;
    const Vec2f origin = udim_origin(udim);
    out->triangle = triangle;
    out->sx = -int32_t(origin.x);
    out->sy = -int32_t(origin.y);
    return udim;
}

UvBins::UvBins(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &indices,
               const std::vector<UvPlacement> &placements, int width, int height)
    : m_width(width),
      m_height(height),
      m_nx((width + kSize - 1) / kSize),
      m_ny((height + kSize - 1) / kSize) {
    const size_t nbins = bin_count();
    // The bins of a placement: those its corners' texel bounding box (clipped) overlaps.
    auto bin_range = [&](const UvPlacement &pl, int *bx0, int *by0, int *bx1, int *by1) {
        Vec2f p[3];
        placement_corners(uvs, indices, pl, width, height, p);
        Float x0 = std::min({p[0].x, p[1].x, p[2].x}), x1 = std::max({p[0].x, p[1].x, p[2].x});
        Float y0 = std::min({p[0].y, p[1].y, p[2].y}), y1 = std::max({p[0].y, p[1].y, p[2].y});
        int ix0 = std::max(0, int(std::floor(x0))), ix1 = std::min(width - 1, int(std::floor(x1)));
        int iy0 = std::max(0, int(std::floor(y0))), iy1 = std::min(height - 1, int(std::floor(y1)));
        if (ix0 > ix1 || iy0 > iy1) return false;
        *bx0 = ix0 / kSize, *bx1 = ix1 / kSize, *by0 = iy0 / kSize, *by1 = iy1 / kSize;
        return true;
    };
    // Counting sort: a bin's placements stay in placement order.
    m_start.assign(nbins + 1, 0);
    for (const UvPlacement &pl : placements) {
        int bx0, by0, bx1, by1;
        if (!bin_range(pl, &bx0, &by0, &bx1, &by1)) continue;
        for (int by = by0; by <= by1; ++by)
            for (int bx = bx0; bx <= bx1; ++bx) ++m_start[size_t(by) * m_nx + size_t(bx) + 1];
    }
    for (size_t i = 0; i < nbins; ++i) m_start[i + 1] += m_start[i];
    m_list.resize(m_start[nbins]);
    std::vector<uint32_t> fill(m_start.begin(), m_start.end() - 1);
    for (size_t k = 0; k < placements.size(); ++k) {
        int bx0, by0, bx1, by1;
        if (!bin_range(placements[k], &bx0, &by0, &bx1, &by1)) continue;
        for (int by = by0; by <= by1; ++by)
            for (int bx = bx0; bx <= bx1; ++bx)
                m_list[fill[size_t(by) * m_nx + size_t(bx)]++] = uint32_t(k);
    }
}

UvBin UvBins::bin(size_t b) const {
    UvBin out;
    out.index = b;
    out.x0 = int(b % size_t(m_nx)) * kSize;
    out.y0 = int(b / size_t(m_nx)) * kSize;
    out.x1 = std::min(m_width, out.x0 + kSize);
    out.y1 = std::min(m_height, out.y0 + kSize);
    out.list = m_list.data() + m_start[b];
    out.count = m_start[b + 1] - m_start[b];
    return out;
}

namespace {

constexpr uint32_t kNone = ~0u;

/// Calls f(texel, triangle, inside, barycentrics, corners, centre) for every texel whose
/// centre a placement of a triangle covers (inside: barycentrics of the centre) or whose
/// footprint it only touches (the placement's corners and the texel centre, both relative
/// to the placement's origin, to find its nearest point), triangles in index order and
/// each triangle's placements in place_repeat's order (see uv_raster.h for the rules).
template <typename F>
void for_each_texel(const std::vector<Vec2f> &uvs, const std::vector<uint32_t> &indices, int width,
                    int height, bool repeat, F &&f) {
    for (size_t t = 0; t < indices.size() / 3; ++t) {
        Vec2f uv[3];
        for (int k = 0; k < 3; ++k) uv[k] = uvs[indices[3 * t + size_t(k)]];
        auto place = [&](int32_t sx, int32_t sy) {
            Vec2f q[3];
            placement_corners(uvs, indices, UvPlacement{uint32_t(t), sx, sy}, width, height, q);
            // Texel coordinates relative to an integer origin near the triangle keep the edge
            // functions precise (absolute coordinates of a 4k texture would cost them ~12
            // bits); texel centres are then exact too.
            const Vec2f origin(std::floor(std::min({q[0].x, q[1].x, q[2].x})),
                               std::floor(std::min({q[0].y, q[1].y, q[2].y})));
            for (Vec2f &v : q) v -= origin;
            const int ox = int(origin.x), oy = int(origin.y);
            TriangleEdges te;
            if (!triangle_edges(q, &te)) return;
            const int x0 = std::max(0, ox),
                      x1 = std::min(width - 1,
                                    ox + int(std::floor(std::max({q[0].x, q[1].x, q[2].x}))));
            const int y0 = std::max(0, oy),
                      y1 = std::min(height - 1,
                                    oy + int(std::floor(std::max({q[0].y, q[1].y, q[2].y}))));
            for_each_touched_texel(
                te, x0 - ox, x1 - ox, y0 - oy, y1 - oy,
                [&](int x, int y, const Vec2f &centre, const Float *e) {
                    const size_t i = size_t(y + oy) * size_t(width) + size_t(x + ox);
                    f(i, uint32_t(t), te.covers(e), te.barycentrics(e), q, centre);
                });
        };
        if (repeat)
            place_repeat(uv, place);
        else if (is_finite(uv[0]) && is_finite(uv[1]) && is_finite(uv[2]))
            place(0, 0);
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
