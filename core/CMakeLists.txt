# core/: everything that knows no Embree and no pybind11, as one static library per family
# (DESIGN §1). Each family publishes only its include/<family>/ folder; its src/ (sources
# and private headers) is seen by no other target. Dependencies run one way:
#   util <- field <- scene <- render <- edit <- gltf
# and each family links only the one below it (the rest come transitively).

# microsculpt_add_family(NAME PUBLIC_HEADERS ... [PRIVATE_HEADERS ...] SOURCES ...
#                        [DEPENDS targets...] [PRIVATE_DEPENDS targets...])
# makes the static library microsculpt_NAME from the files of core/NAME/.
function(microsculpt_add_family name)
  cmake_parse_arguments(F "" "" "PUBLIC_HEADERS;PRIVATE_HEADERS;SOURCES;DEPENDS;PRIVATE_DEPENDS"
                        ${ARGN})
  add_library(microsculpt_${name} STATIC ${F_SOURCES} ${F_PUBLIC_HEADERS} ${F_PRIVATE_HEADERS})
  target_include_directories(microsculpt_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(microsculpt_${name} PUBLIC ${F_DEPENDS}
                        PRIVATE microsculpt_warnings ${F_PRIVATE_DEPENDS})
endfunction()

add_subdirectory(util)
add_subdirectory(field)
add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(edit)
add_subdirectory(gltf)
target_compile_definitions(microsculpt_util PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)

# All of core, for the targets above it (tracer, tests, fuzzers).
add_library(microsculpt_core INTERFACE)
target_link_libraries(microsculpt_core INTERFACE microsculpt_gltf)
