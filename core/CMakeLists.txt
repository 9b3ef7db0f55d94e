# microsculpt_core: everything that knows no Embree and no pybind11.
file(GLOB MICROSCULPT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(microsculpt_core STATIC ${MICROSCULPT_CORE_SOURCES})
target_include_directories(microsculpt_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(microsculpt_core PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
target_link_libraries(microsculpt_core
  PUBLIC glm::glm TBB::tbb
  PRIVATE microsculpt_warnings PkgConfig::OIIO OpenEXR::OpenEXR
          TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
