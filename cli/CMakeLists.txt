file(GLOB MICROSCULPT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT MICROSCULPT_CLI_SOURCES)
  return()
endif()
# `microsculpt serve` (cli/serve/): cpp-httplib (Debian's libcpp-httplib-dev, linked with the
# flags of its pkg-config file) and the page embedded as a generated header.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(ZLIB REQUIRED)
file(GLOB MICROSCULPT_SERVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/serve/*.cpp)
set(MICROSCULPT_SERVE_PAGE ${CMAKE_CURRENT_SOURCE_DIR}/serve/page/index.html)
set(MICROSCULPT_SERVE_PAGE_H ${CMAKE_CURRENT_BINARY_DIR}/generated/serve/serve_page.h)
add_custom_command(
  OUTPUT ${MICROSCULPT_SERVE_PAGE_H}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated/serve
  COMMAND ${CMAKE_COMMAND} -DINPUT=${MICROSCULPT_SERVE_PAGE} -DOUTPUT=${MICROSCULPT_SERVE_PAGE_H}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/serve/embed_page.cmake
  DEPENDS ${MICROSCULPT_SERVE_PAGE} ${CMAKE_CURRENT_SOURCE_DIR}/serve/embed_page.cmake
  COMMENT "Embedding the serve page")

add_executable(microsculpt ${MICROSCULPT_CLI_SOURCES} ${MICROSCULPT_SERVE_SOURCES}
               ${MICROSCULPT_SERVE_PAGE_H})
target_include_directories(microsculpt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(microsculpt PRIVATE microsculpt_bench microsculpt_tracer microsculpt_warnings
                      CLI11::CLI11 PkgConfig::HTTPLIB ZLIB::ZLIB nlohmann_json::nlohmann_json)
# `microsculpt --version` prints the project version.
target_compile_definitions(microsculpt PRIVATE MICROSCULPT_VERSION="${PROJECT_VERSION}")
