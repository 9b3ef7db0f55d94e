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

# The AVX2 batch kernels (util/simd.h): on x86-64 each family names its AVX2 units and the
# baseline units that dispatch to them with
#   microsculpt_avx2_sources(NAME DISPATCH files... AVX2 files...);
# only the AVX2 units are built with -mavx2, without -mfma and with -ffp-contract=off (a
# fused multiply-add would change the bits), the rest of the binary stays baseline x86-64,
# and simd::level() picks the kernels at run time. The dispatching units (and simd.cpp)
# see MICROSCULPT_AVX2_KERNELS; other targets build no AVX2 unit and define nothing.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(MICROSCULPT_AVX2_KERNELS ON)
else()
  set(MICROSCULPT_AVX2_KERNELS OFF)
endif()
function(microsculpt_avx2_sources name)
  cmake_parse_arguments(A "" "" "DISPATCH;AVX2" ${ARGN})
  if(MICROSCULPT_AVX2_KERNELS)
    target_sources(microsculpt_${name} PRIVATE ${A_AVX2})
    set_source_files_properties(${A_AVX2} PROPERTIES
                                COMPILE_OPTIONS "-mavx2;-mno-fma;-ffp-contract=off")
    set_source_files_properties(${A_DISPATCH} PROPERTIES
                                COMPILE_DEFINITIONS MICROSCULPT_AVX2_KERNELS)
  endif()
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
