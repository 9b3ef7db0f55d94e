# microsculpt_util: math, frames, random numbers, errors and budgets, sampling warps and distributions,
# samplers, SIMD lanes and their run-time choice, images and image I/O, atomic file writes,
# textures, display view transforms.
find_package(ZLIB REQUIRED)
# stb_image (PNG reading): Debian's libstb, which tinygltf maps already.
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
microsculpt_add_family(util
  PUBLIC_HEADERS
  include/util/atomic_file.h
  include/util/budget.h
  include/util/error.h
  include/util/frame.h
  include/util/image.h
  include/util/image_io.h
  include/util/limits.h
  include/util/math.h
  include/util/overwrite_guard.h
  include/util/png.h
  include/util/poly_fit.h
  include/util/poly_fit_lanes.h
  include/util/ray.h
  include/util/rng.h
  include/util/sampler.h
  include/util/sampling.h
  include/util/sampling_spherical.h
  include/util/simd.h
  include/util/texture.h
  include/util/view_transform.h
  SOURCES
  src/atomic_file.cpp
  src/error.cpp
  src/image.cpp
  src/image_check.cpp
  src/image_io.cpp
  src/image_readers.cpp
  src/image_readers.h
  src/oiio_loader.cpp
  src/oiio_plugin.h
  src/plugin_loader.cpp
  src/png.cpp
  src/plugin_loader.h
  src/overwrite_guard.cpp
  src/sampler.cpp
  src/sampler_bits.h
  src/distribution.cpp
  src/distribution_lanes.h
  src/sampling.cpp
  src/sampling_spherical.cpp
  src/spherical_lanes.h
  src/simd.cpp
  src/texture.cpp
  src/view_transform.cpp
  DEPENDS glm::glm TBB::tbb
  PRIVATE_DEPENDS OpenEXR::OpenEXR ZLIB::ZLIB PkgConfig::STB ${CMAKE_DL_LIBS}
)
# simd::level() offers AVX2 where the build has the AVX2 kernels (core/CMakeLists.txt); the
# spherical-triangle batch has 8 AVX2 double lanes, the film positions' Sobol' pairs 8,
# Distribution2D's batch sample 4.
microsculpt_avx2_sources(util DISPATCH src/simd.cpp src/sampling_spherical.cpp src/sampler.cpp
                         src/distribution.cpp
                         AVX2 src/sampling_spherical_avx2.cpp src/sampler_avx2.cpp
                         src/distribution_avx2.cpp)

# The core unit tests also reach the AVX2 table kernel's header (core/util/src/
# distribution_lanes.h): tests/core/test_distribution_batch.cpp calls the kernel directly to
# count what it leaves to the scalar code.
add_library(microsculpt_util_internals INTERFACE)
target_include_directories(microsculpt_util_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(microsculpt_util_internals INTERFACE microsculpt_util)

# OpenImageIO (and its ~250 libraries) is not linked into anything: image_io.cpp reaches it
# through the module libmicrosculpt_oiio.so, dlopen'ed on the first JPEG encode or read of a
# format other than PNG and OpenEXR (src/oiio_plugin.h, src/oiio_loader.cpp), so that
# `microsculpt --version`, `info`, PNG renders and `import microsculpt` start without it. The loader finds the module beside the binary
# that holds util (wheel: microsculpt/, beside _core), else at its build-tree path.
add_library(microsculpt_oiio MODULE src/oiio_plugin.cpp src/oiio_plugin.h)
set_target_properties(microsculpt_oiio PROPERTIES PREFIX "lib" OUTPUT_NAME microsculpt_oiio
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(microsculpt_oiio PRIVATE microsculpt_warnings PkgConfig::OIIO)
add_dependencies(microsculpt_util microsculpt_oiio)
target_compile_definitions(microsculpt_util PRIVATE
                           MICROSCULPT_OIIO_PLUGIN_BUILD_PATH="$<TARGET_FILE:microsculpt_oiio>")
if(SKBUILD)
  install(TARGETS microsculpt_oiio LIBRARY DESTINATION microsculpt COMPONENT python)
endif()

# The OpenColorIO plugin (ocio/ocio_plugin.cpp): a module view_transform.cpp dlopens on the
# first --ocio, so OpenColorIO is never mapped otherwise. view_transform.cpp looks for it
# beside the binary holding it, then at this build-tree path; pip installs it beside _core.
# Debian puts OpenColorIO's CMake config in /usr/share/cmake, where find_package does not
# look; its pkg-config file is the reliable way in.
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET GLOBAL OpenColorIO)
add_library(microsculpt_ocio MODULE ocio/ocio_plugin.cpp)
set_target_properties(microsculpt_ocio PROPERTIES OUTPUT_NAME microsculpt_ocio PREFIX "lib"
                      CXX_VISIBILITY_PRESET hidden)
target_link_libraries(microsculpt_ocio PRIVATE PkgConfig::OCIO microsculpt_warnings)
set_source_files_properties(src/view_transform.cpp PROPERTIES COMPILE_DEFINITIONS
  "MICROSCULPT_OCIO_PLUGIN_BUILD_PATH=\"$<TARGET_FILE:microsculpt_ocio>\"")
add_dependencies(microsculpt_util microsculpt_ocio)
if(SKBUILD)
  install(TARGETS microsculpt_ocio LIBRARY DESTINATION microsculpt COMPONENT python)
endif()
