# microsculpt_util: math, frames, random numbers, errors and budgets, sampling warps and distributions,
# samplers, images and image I/O, atomic file writes, textures.
find_package(ZLIB REQUIRED)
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
  include/util/poly_fit.h
  include/util/ray.h
  include/util/rng.h
  include/util/sampler.h
  include/util/sampling.h
  include/util/sampling_spherical.h
  include/util/texture.h
  SOURCES
  src/atomic_file.cpp
  src/error.cpp
  src/image.cpp
  src/image_check.cpp
  src/image_io.cpp
  src/oiio_loader.cpp
  src/oiio_plugin.h
  src/overwrite_guard.cpp
  src/sampler.cpp
  src/sampling.cpp
  src/sampling_spherical.cpp
  src/texture.cpp
  DEPENDS glm::glm TBB::tbb
  PRIVATE_DEPENDS OpenEXR::OpenEXR ZLIB::ZLIB ${CMAKE_DL_LIBS}
)

# OpenImageIO (and its ~250 libraries) is not linked into anything: image_io.cpp reaches it
# through the module libmicrosculpt_oiio.so, dlopen'ed on the first image read or PNG/JPEG
# encode (src/oiio_plugin.h, src/oiio_loader.cpp), so that `microsculpt --version`, `info`
# and `import microsculpt` start without it. The loader finds the module beside the binary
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
