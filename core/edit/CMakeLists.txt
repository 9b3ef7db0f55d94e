# microsculpt_edit: stroke files (read and written), the brush engine, the dominant-light choice,
# the highlight-curve solver, field placement, the stroke replay, the tangent-map baker.
microsculpt_add_family(edit
  PUBLIC_HEADERS
  include/edit/brush.h
  include/edit/curve_solve.h
  include/edit/field_setup.h
  include/edit/light_select.h
  include/edit/replay.h
  include/edit/stroke.h
  include/edit/stroke_report.h
  include/edit/tangent_map.h
  PRIVATE_HEADERS
  src/bake_canvas.h
  src/brush_impl.h
  SOURCES
  src/bake_driver.cpp
  src/bake_eval.cpp
  src/bake_passes.cpp
  src/bake_raster.cpp
  src/brush.cpp
  src/curve_run.cpp
  src/curve_solve.cpp
  src/field_setup.cpp
  src/light_select.cpp
  src/replay.cpp
  src/stroke.cpp
  src/stroke_report.cpp
  src/stroke_writer.cpp
  src/tangent_map_io.cpp
  DEPENDS microsculpt_render
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json
)
