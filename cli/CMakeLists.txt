file(GLOB MICROSCULPT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT MICROSCULPT_CLI_SOURCES)
  return()
endif()
add_executable(microsculpt ${MICROSCULPT_CLI_SOURCES})
target_link_libraries(microsculpt PRIVATE microsculpt_tracer microsculpt_warnings CLI11::CLI11)
# The benchmark looks for ../shared/data beside the source tree when run from elsewhere.
target_compile_definitions(microsculpt PRIVATE MICROSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
