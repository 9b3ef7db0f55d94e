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
  src/overwrite_guard.cpp
  src/sampler.cpp
  src/sampling.cpp
  src/sampling_spherical.cpp
  src/texture.cpp
  DEPENDS glm::glm TBB::tbb
  PRIVATE_DEPENDS PkgConfig::OIIO OpenEXR::OpenEXR ZLIB::ZLIB
)
