# microsculpt_render: the GGX microfacet distribution, the BSDF (scalar and batch), surface
# interactions, light sampling.
microsculpt_add_family(render
  PUBLIC_HEADERS
  include/render/bsdf.h
  include/render/interaction.h
  include/render/light_sampler.h
  include/render/microfacet.h
  PRIVATE_HEADERS
  src/bsdf_lanes.h
  SOURCES
  src/bsdf.cpp
  src/bsdf_batch.cpp
  src/interaction.cpp
  src/light_sampler.cpp
  src/microfacet.cpp
  DEPENDS microsculpt_scene
)
# The 8-lane BSDF kernels (x86-64 only; chosen at run time, core/CMakeLists.txt).
microsculpt_avx2_sources(render DISPATCH src/bsdf_batch.cpp AVX2 src/bsdf_batch_avx2.cpp)
