// tracer/brush_view.h — the brush engine's scene queries answered by Embree.
//
// BrushView builds the world-space geometry of a scene (render/interaction.h
// build_world_geometry) and an EmbreeScene over it once, and implements core's
// SceneQueries: occlusion of ray segments, in chunks spread over TBB workers. Each ray is
// answered on its own, so the answers do not depend on the thread count or the batch
// order. The geometry is the scene's as it was when the view was built: the brush only
// changes the field, never positions, so one BrushView serves a whole replay.
#pragma once

#include <memory>
#include <vector>

#include "edit/brush.h"
#include "render/interaction.h"
#include "tracer/embree_scene.h"

namespace microsculpt {

class BrushView final : public SceneQueries {
  public:
    explicit BrushView(const Scene &scene);

    void occluded(const ShadowRay *rays, size_t n, uint8_t *occluded) const override;

    const std::vector<InstanceGeometry> &geometry() const { return m_geometry; }
    const EmbreeScene &embree() const { return *m_bvh; }

  private:
    std::vector<InstanceGeometry> m_geometry;
    std::unique_ptr<EmbreeScene> m_bvh;
};

}  // namespace microsculpt
