# microsculpt_gltf: glTF import (with its pre-parse hardening) and export, the binary scene
# state built on them, and the asset job (sculpt and bake of one asset, for `sculpt` and
# `microsculpt.batch`).
microsculpt_add_family(gltf
  PUBLIC_HEADERS
  include/gltf/asset_job.h
  include/gltf/gltf_export.h
  include/gltf/gltf_import.h
  include/gltf/scene_state.h
  PRIVATE_HEADERS
  src/gltf_accessors.h
  src/gltf_export_document.h
  src/gltf_field_source.h
  src/gltf_hardening.h
  src/gltf_primitive.h
  src/gltf_source.h
  SOURCES
  src/asset_job.cpp
  src/gltf_accessors.cpp
  src/gltf_document_writer.cpp
  src/gltf_export.cpp
  src/gltf_field_source.cpp
  src/gltf_hardening.cpp
  src/gltf_schema_types.cpp
  src/gltf_import.cpp
  src/gltf_new_document.cpp
  src/gltf_primitive.cpp
  src/gltf_source_copy.cpp
  src/scene_state.cpp
  DEPENDS microsculpt_edit
  PRIVATE_DEPENDS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
)
