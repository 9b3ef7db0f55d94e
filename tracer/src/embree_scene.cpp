// tracer/src/embree_scene.cpp — the only file of microsculpt that includes Embree (3.13 here).
//
// Embree 3 vs 4: rtcIntersect1/rtcOccluded1 take an RTCIntersectContext in Embree 3 and
// optional RTCIntersectArguments in Embree 4; the stream calls rtcIntersect1M are
// Embree 3 only. Everything version-specific is in this file.
#include "embree_scene.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "util/error.h"

namespace microsculpt {

namespace {

/// Embree's ray.valid(): origin and direction components within ±1.844e18 (its
/// FLT_LARGE), tnear ≥ 0. Anything else (NaN/Inf from a degenerate transform) is dropped:
/// made inactive (tnear > tfar), so it misses and counts as occluded.
bool traceable(const RayQuery &q) {
    constexpr float kLarge = 1.8e18f;
    for (int k = 0; k < 3; ++k)
        if (!(std::fabs(q.o[k]) <= kLarge) || !(std::fabs(q.d[k]) <= kLarge)) return false;
    return q.tmin >= 0 && q.tmin <= kLarge && !std::isnan(q.tmax);
}

void to_embree(const RayQuery &q, RTCRay &r) {
    if (!traceable(q)) {
        r = RTCRay{};
        r.dir_z = 1;
        r.tnear = 1;
        r.tfar = -std::numeric_limits<float>::infinity();
        r.mask = 0xffffffffu;
        return;
    }
    r.org_x = q.o.x;
    r.org_y = q.o.y;
    r.org_z = q.o.z;
    r.tnear = q.tmin;
    r.dir_x = q.d.x;
    r.dir_y = q.d.y;
    r.dir_z = q.d.z;
    r.time = 0;
    r.tfar = q.tmax;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
}

void from_embree(const RTCRayHit &rh, RayQuery &q) {
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        q.instance = -1;
        return;
    }
    q.tmax = rh.ray.tfar;
    q.instance = int(rh.hit.geomID);
    q.primitive = int(rh.hit.primID);
    q.b1 = rh.hit.u;
    q.b2 = rh.hit.v;
}

}  // namespace

struct EmbreeScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::string build_error;  ///< set by the device error callback (lives with the device)
    // Released here, so that a throw from the constructor releases them too.
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) {
            rtcSetDeviceErrorFunction(device, nullptr, nullptr);
            rtcReleaseDevice(device);
        }
    }
};

EmbreeScene::EmbreeScene(const Scene &scene, const std::vector<InstanceGeometry> &geometry)
    : m_impl(std::make_unique<Impl>()) {
    m_impl->device = rtcNewDevice(nullptr);
    if (!m_impl->device) throw Error("Embree: cannot create a device");
    m_impl->scene = rtcNewScene(m_impl->device);
    rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_HIGH);
    // Device errors surface as exceptions only during the build (they cannot unwind
    // through Embree's traversal); traversal does not report errors for valid input.
    std::string &build_error = m_impl->build_error;
    rtcSetDeviceErrorFunction(
        m_impl->device,
        [](void *user, RTCError code, const char *str) {
            *static_cast<std::string *>(user) =
                "Embree error " + std::to_string(int(code)) + ": " + (str ? str : "");
        },
        &m_impl->build_error);
    for (size_t i = 0; i < geometry.size(); ++i) {
        const InstanceGeometry &g = geometry[i];
        RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        // Embree reads vertex buffers with 16-byte loads: the shared buffer gets one float of
        // padding at the end (a copy keeps InstanceGeometry free of Embree's needs).
        size_t nv = g.positions.size();
        float *verts = static_cast<float *>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv + 1));
        std::memcpy(verts, g.positions.data(), nv * 3 * sizeof(float));
        verts[3 * nv] = verts[3 * nv + 1] = verts[3 * nv + 2] = 0.f;
        const std::vector<uint32_t> &idx = scene.meshes[g.mesh].indices;
        uint32_t *tris = static_cast<uint32_t *>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(uint32_t), idx.size() / 3));
        if (!idx.empty()) std::memcpy(tris, idx.data(), idx.size() * sizeof(uint32_t));
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(m_impl->scene, geom, unsigned(i));
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(m_impl->scene);
    if (!build_error.empty()) throw Error(build_error);
}

EmbreeScene::~EmbreeScene() = default;

namespace {

/// Traces queries[index(0..n)] through rtcIntersect1M in chunks, in place.
template <typename Index>
void intersect_chunks(RTCScene scene, RayQuery *queries, size_t n, bool coherent, Index index) {
    constexpr size_t kChunk = 256;
    RTCRayHit buffer[kChunk];
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags =
        coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (size_t start = 0; start < n; start += kChunk) {
        size_t m = std::min(kChunk, n - start);
        for (size_t i = 0; i < m; ++i) {
            to_embree(queries[index(start + i)], buffer[i].ray);
            buffer[i].hit.geomID = RTC_INVALID_GEOMETRY_ID;
            buffer[i].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect1M(scene, &ctx, buffer, unsigned(m), sizeof(RTCRayHit));
        for (size_t i = 0; i < m; ++i) from_embree(buffer[i], queries[index(start + i)]);
    }
}

}  // namespace

void EmbreeScene::intersect(RayQuery *queries, size_t n, bool coherent) const {
    intersect_chunks(m_impl->scene, queries, n, coherent, [](size_t k) { return k; });
}

void EmbreeScene::intersect(RayQuery *queries, const int *indices, size_t n) const {
    intersect_chunks(m_impl->scene, queries, n, false,
                     [indices](size_t k) { return size_t(indices[k]); });
}

void EmbreeScene::occluded(const RayQuery *queries, size_t n, uint8_t *occluded) const {
    constexpr size_t kChunk = 256;
    RTCRay buffer[kChunk];
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (size_t start = 0; start < n; start += kChunk) {
        size_t m = std::min(kChunk, n - start);
        for (size_t i = 0; i < m; ++i) to_embree(queries[start + i], buffer[i]);
        rtcOccluded1M(m_impl->scene, &ctx, buffer, unsigned(m), sizeof(RTCRay));
        // Embree sets tfar to −inf for occluded rays.
        for (size_t i = 0; i < m; ++i) occluded[start + i] = buffer[i].tfar < 0 ? 1 : 0;
    }
}

void EmbreeScene::intersect1(RayQuery &query) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    to_embree(query, rh.ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_impl->scene, &ctx, &rh);
    from_embree(rh, query);
}

bool EmbreeScene::occluded1(const RayQuery &query) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    to_embree(query, r);
    rtcOccluded1(m_impl->scene, &ctx, &r);
    return r.tfar < 0;
}

}  // namespace microsculpt
