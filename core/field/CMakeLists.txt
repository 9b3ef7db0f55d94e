# microsculpt_field: the groove field as a line field, tangent frames and the KHR / tangent-space
# codec, texture fields, UV rasterisation.
microsculpt_add_family(field
  PUBLIC_HEADERS
  include/field/line_field.h
  include/field/surface_point.h
  include/field/tangent.h
  include/field/tangent_codec.h
  include/field/tangent_frame.h
  include/field/texel_samples.h
  include/field/texture_field.h
  include/field/udim.h
  include/field/uv_raster.h
  SOURCES
  src/line_field.cpp
  src/surface_point.cpp
  src/tangent.cpp
  src/tangent_codec.cpp
  src/tangent_frame.cpp
  src/texel_samples.cpp
  src/texture_field.cpp
  src/udim.cpp
  src/uv_raster.cpp
  DEPENDS microsculpt_util
)
