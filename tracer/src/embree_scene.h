// tracer/src/embree_scene.h — ray queries against the scene (the Embree wrapper's
// interface; private to tracer/: other targets trace through tracer/prepared_scene.h).
//
// This header does not include Embree: embree_scene.cpp is the ONLY file of the project
// that does (DESIGN §1), so moving to Embree 4 touches one file. Queries work on arrays
// (a tile's rays at once), which lets the implementation use Embree's stream/packet
// calls; single-ray calls exist for the benchmark baseline (tracer/ray_benchmark.h).
// Geometry: one triangle geometry per scene instance, in world space (InstanceGeometry);
// hit.instance is the instance index, hit.primitive the triangle index in the mesh, and
// (b1, b2) Embree's barycentrics: p = (1 − b1 − b2)·p0 + b1·p1 + b2·p2.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/interaction.h"
#include "util/ray.h"

namespace microsculpt {

struct RayQuery {
    Vec3f o{0.f};
    Float tmin = 0;
    Vec3f d{0, 0, 1};
    Float tmax = kInfinity;
    // Results of intersect(): t = tmax of the closest hit; instance = −1 on a miss.
    int instance = -1;
    int primitive = -1;
    Float b1 = 0, b2 = 0;
    bool hit() const { return instance >= 0; }
};

class EmbreeScene {
  public:
    /// Builds the BVH over `geometry` (world-space copies of the scene's instances, with the
    /// triangles of scene.meshes). Throws Error on Embree failures.
    EmbreeScene(const Scene &scene, const std::vector<InstanceGeometry> &geometry);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene &) = delete;
    EmbreeScene &operator=(const EmbreeScene &) = delete;

    /// Closest hits for n queries; `coherent` hints that the rays are camera rays.
    void intersect(RayQuery *queries, size_t n, bool coherent = false) const;
    /// Closest hits for queries[indices[0..n)] in place (the surviving paths of a
    /// wavefront, without compacting them into a separate array first); incoherent rays.
    void intersect(RayQuery *queries, const int *indices, size_t n) const;
    /// occluded[i] = 1 when something lies on queries[i] within (tmin, tmax).
    void occluded(const RayQuery *queries, size_t n, uint8_t *occluded) const;

    /// One ray, one plain rtcIntersect1 call (the benchmark's raw-Embree baseline).
    void intersect1(RayQuery &query) const;
    bool occluded1(const RayQuery &query) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace microsculpt
