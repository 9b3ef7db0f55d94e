// tracer/prepared_scene.h — a scene made ready for rays: the one place that builds a
// scene's world-space geometry, its Embree BVH and its emissive triangles.
//
// Everything that traces rays through a scene goes through a PreparedScene: render() and
// the field-lines overlay (tracer/render.h), serve's progressive passes, the Dask tiles
// (one per worker), and the brush engine's visibility queries, which it answers as core's
// SceneQueries (scene/scene_queries.h). The build happens once, in the constructor; a
// stroke changes only the field, so refresh_field() brings the world-space groove
// directions up to date and keeps the BVH (what an editor needs between two passes).
//
// Ownership: a PreparedScene reads its scene and never modifies it. Two ways to hold it:
//  - shared (std::shared_ptr<const Scene>): a snapshot nobody edits afterwards; Python's
//    ms.PreparedScene copies the Scene into one, so later edits of the Python Scene do not
//    reach it (prepare it again).
//  - borrowed (const Scene &): the caller keeps the scene alive for the PreparedScene's
//    whole life and may edit its FIELD in place (serve's session, a stroke replay), then
//    calls refresh_field() before the next render. Positions, instances, meshes, materials,
//    lights and the environment are read at the build and must not change: anything but
//    the field needs a new PreparedScene.
// Threads: render(), occluded() and the accessors may run concurrently from any number of
// threads; refresh_field() may not run concurrently with any of them.
// Geometry: one triangle geometry per scene instance, in world space (scene/world_geometry.h);
// ray hits name the instance and the triangle of its mesh.
#pragma once

#include <cstdint>
#include <memory>

#include "scene/scene.h"
#include "scene/scene_queries.h"

namespace microsculpt {

class PreparedScene : public SceneQueries {
  public:
    /// Prepares a shared scene that nobody edits afterwards. Builds on `threads` cores
    /// (0: all). Throws Error when Embree refuses the geometry.
    explicit PreparedScene(std::shared_ptr<const Scene> scene, int threads = 0);
    /// Prepares a borrowed scene: `scene` must outlive this object; its field may be
    /// edited in place, followed by refresh_field().
    explicit PreparedScene(const Scene &scene, int threads = 0);
    PreparedScene(const Scene &&, int = 0) = delete;  ///< a temporary cannot be borrowed
    ~PreparedScene() override;
    PreparedScene(const PreparedScene &) = delete;
    PreparedScene &operator=(const PreparedScene &) = delete;
    PreparedScene(PreparedScene &&) noexcept;
    PreparedScene &operator=(PreparedScene &&) noexcept;

    const Scene &scene() const;
    /// Wall time the build took (s).
    double build_seconds() const;

    /// Re-reads the scene's per-vertex field (the world-space groove directions) after an
    /// edit of it; keeps the geometry, the BVH and the lights. Texture fields are read per
    /// hit and need no refresh. Not concurrent with renders or queries.
    void refresh_field();

    /// SceneQueries: occluded[i] = 1 when a surface lies on rays[i] within (tmin, tmax).
    /// Chunks of 256 rays spread over TBB workers (of the calling arena); each ray is
    /// answered on its own, so the answers depend neither on the thread count nor on the
    /// batch order.
    void occluded(const ShadowRay *rays, size_t n, uint8_t *occluded) const override;
    /// SceneQueries: the world geometry the BVH was built from (the brush reads it).
    const std::vector<InstanceGeometry> *world_geometry() const override;

    /// A statistic: how many PreparedScenes (each one BVH build) this process has built so
    /// far. Lets a pipeline check that it builds once — serve one per session, a Dask
    /// worker one per scene it renders (tests/python/test_dask_render.py).
    static uint64_t build_count();

    /// The tracer's internals (tracer/src/prepared_scene_impl.h); opaque outside tracer/.
    struct Impl;
    const Impl &impl() const { return *m_impl; }

  private:
    std::unique_ptr<Impl> m_impl;
};

}  // namespace microsculpt
