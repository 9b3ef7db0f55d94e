file(GLOB MICROSCULPT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT MICROSCULPT_CLI_SOURCES)
  return()
endif()
# `microsculpt serve` (cli/serve/): cpp-httplib (Debian's libcpp-httplib-dev, linked with the
# flags of its pkg-config file) and the page embedded as a generated header.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The session, its renderer and the POST bodies (requests.h) are a library of their own, which
# fuzz/fuzz_serve_request links; the executable adds the HTTP front (server.cpp).
file(GLOB MICROSCULPT_SERVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/serve/*.cpp)
list(REMOVE_ITEM MICROSCULPT_SERVE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/serve/server.cpp)
add_library(microsculpt_serve STATIC ${MICROSCULPT_SERVE_SOURCES})
target_include_directories(microsculpt_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(microsculpt_serve PUBLIC microsculpt_tracer nlohmann_json::nlohmann_json
                      PRIVATE microsculpt_warnings)
set(MICROSCULPT_SERVE_PAGE ${CMAKE_CURRENT_SOURCE_DIR}/serve/page/index.html)
set(MICROSCULPT_SERVE_PAGE_H ${CMAKE_CURRENT_BINARY_DIR}/generated/serve/serve_page.h)
add_custom_command(
  OUTPUT ${MICROSCULPT_SERVE_PAGE_H}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated/serve
  COMMAND ${CMAKE_COMMAND} -DINPUT=${MICROSCULPT_SERVE_PAGE} -DOUTPUT=${MICROSCULPT_SERVE_PAGE_H}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/serve/embed_page.cmake
  DEPENDS ${MICROSCULPT_SERVE_PAGE} ${CMAKE_CURRENT_SOURCE_DIR}/serve/embed_page.cmake
  COMMENT "Embedding the serve page")

add_executable(microsculpt ${MICROSCULPT_CLI_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/serve/server.cpp
               ${MICROSCULPT_SERVE_PAGE_H})
target_include_directories(microsculpt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(microsculpt PRIVATE microsculpt_serve microsculpt_bench microsculpt_tracer
                      microsculpt_warnings CLI11::CLI11 PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
# `microsculpt --version` prints the project version.
target_compile_definitions(microsculpt PRIVATE MICROSCULPT_VERSION="${PROJECT_VERSION}")
