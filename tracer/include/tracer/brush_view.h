// tracer/brush_view.h — removed at merge: BrushView is PreparedScene now
// (tracer/prepared_scene.h), which answers the brush's SceneQueries on the BVH it shares
// with renders. Kept so that files of other parts of issue 19 still build until they
// construct PreparedScene themselves. A class, not an alias, because cli/serve/session.h
// forward-declares `class BrushView`. The private embree_scene.h is included for
// tests/tracer/test_sculpt.cpp, whose brute-force checks trace EmbreeScene rays directly.
#pragma once

#include "../../src/embree_scene.h"
#include "tracer/prepared_scene.h"

namespace microsculpt {

class BrushView : public PreparedScene {  // removed at merge
  public:
    using PreparedScene::PreparedScene;
};

}  // namespace microsculpt
