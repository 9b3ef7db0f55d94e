file(GLOB MICROSCULPT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT MICROSCULPT_CLI_SOURCES)
  return()
endif()
add_executable(microsculpt ${MICROSCULPT_CLI_SOURCES})
target_link_libraries(microsculpt PRIVATE microsculpt_bench microsculpt_tracer microsculpt_warnings
                      CLI11::CLI11)
# `microsculpt --version` prints the project version.
target_compile_definitions(microsculpt PRIVATE MICROSCULPT_VERSION="${PROJECT_VERSION}")
