// core/util/src/sampling_spherical.cpp — Arvo's spherical-triangle sampling and the solid angle of
// a triangle, in double precision (see sampling_spherical.h): SphericalTriangle on one
// double and the batch in 4 SSE2 lanes (two registers) here, its groups of eight in AVX2
// lanes in sampling_spherical_avx2.cpp, all from the kernel of spherical_lanes.h.
#include "util/sampling_spherical.h"

#include "spherical_lanes.h"

namespace microsculpt {

namespace {

using L1 = spherical_lanes::V3<simd::Double1>;

L1 to_lane(const Vec3f &v) { return {double(v.x), double(v.y), double(v.z)}; }
L1 to_lane(const glm::dvec3 &v) { return {v.x, v.y, v.z}; }
glm::dvec3 to_dvec(const L1 &v) { return {v.x, v.y, v.z}; }

}  // namespace

std::optional<SphericalTriangle> SphericalTriangle::from(const Vec3f &ref, const Vec3f &p0,
                                                         const Vec3f &p1, const Vec3f &p2) {
    L1 a, b, c;
    bool ok = false;
    const double area = spherical_lanes::prepare<simd::Double1>(
        to_lane(ref), to_lane(p0), to_lane(p1), to_lane(p2), &a, &b, &c, &ok);
    if (!ok) return std::nullopt;
    SphericalTriangle t;
    t.m_a = to_dvec(a);
    t.m_b = to_dvec(b);
    t.m_c = to_dvec(c);
    t.m_area = area;
    return t;
}

std::optional<Vec3f> SphericalTriangle::sample(Vec2f u) const {
    bool ok = false;
    const L1 w = spherical_lanes::sample<simd::Double1>(to_lane(m_a), to_lane(m_b), to_lane(m_c),
                                                        m_area, double(u.x), double(u.y), &ok);
    if (!ok) return std::nullopt;
    return Vec3f(Float(w.x), Float(w.y), Float(w.z));
}

Float spherical_triangle_solid_angle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                     const Vec3f &p2) {
    const std::optional<SphericalTriangle> t = SphericalTriangle::from(ref, p0, p1, p2);
    return t ? t->solid_angle() : 0.f;
}

std::optional<Vec3f> sample_spherical_triangle(const Vec3f &ref, const Vec3f &p0, const Vec3f &p1,
                                               const Vec3f &p2, Vec2f u) {
    const std::optional<SphericalTriangle> t = SphericalTriangle::from(ref, p0, p1, p2);
    return t ? t->sample(u) : std::nullopt;
}

namespace spherical_lanes {

void gather(const SphericalTriangleQuery *q, int width, int lanes, double *rows) {
    for (int j = 0; j < lanes; ++j) {
        const SphericalTriangleQuery &r = q[j < width ? j : width - 1];
        const Vec3f *pts[4] = {&r.ref, &r.p0, &r.p1, &r.p2};
        for (int k = 0; k < 4; ++k)
            for (int c = 0; c < 3; ++c) rows[(3 * k + c) * lanes + j] = double((*pts[k])[c]);
        rows[12 * lanes + j] = double(r.u.x);
        rows[13 * lanes + j] = double(r.u.y);
    }
}

void scatter(const double *rows, int direction_bits, int width, int lanes,
             SphericalTriangleSample *out) {
    for (int j = 0; j < width; ++j) {
        SphericalTriangleSample &o = out[j];
        o.solid_angle = Float(rows[3 * lanes + j]);
        o.has_direction = (direction_bits >> j) & 1;
        o.direction = o.has_direction ? Vec3f(Float(rows[j]), Float(rows[lanes + j]),
                                              Float(rows[2 * lanes + j]))
                                      : Vec3f(0.f);
    }
}

}  // namespace spherical_lanes

#if defined(MICROSCULPT_AVX2_KERNELS)
namespace spherical_avx2 {
void sample(const SphericalTriangleQuery *q, size_t n, SphericalTriangleSample *out);
}
#endif

void sample_spherical_triangles(const SphericalTriangleQuery *q, size_t n,
                                SphericalTriangleSample *out) {
    size_t k = 0;
#if defined(MICROSCULPT_AVX2_KERNELS)
    if (simd::level() == simd::Level::Avx2) {
        k = n - n % 8;
        if (k > 0) spherical_avx2::sample(q, k, out);
    }
#endif
#if defined(__SSE2__)
    using Lanes = simd::Sse2dx2;  // 4 lanes in two registers: see Avx2dx2 in util/simd.h
#else
    using Lanes = simd::Double1;
#endif
    for (; k < n; k += Lanes::kWidth)
        spherical_lanes::sample_group<Lanes>(q + k, int(std::min<size_t>(Lanes::kWidth, n - k)),
                                             out + k);
}

}  // namespace microsculpt
