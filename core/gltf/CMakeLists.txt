# microsculpt_gltf: glTF import (with its pre-parse hardening) and export; the asset job (sculpt
# and bake of one asset, for `sculpt` and `microsculpt.batch`).
microsculpt_add_family(gltf
  PUBLIC_HEADERS
  include/gltf/asset_job.h
  include/gltf/gltf_export.h
  include/gltf/gltf_import.h
  PRIVATE_HEADERS
  src/gltf_source.h
  SOURCES
  src/asset_job.cpp
  src/gltf_export.cpp
  src/gltf_import.cpp
  DEPENDS microsculpt_edit
  PRIVATE_DEPENDS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
)
