find_package(GTest REQUIRED)
include(GoogleTest)

# Statistical helpers shared by the suites (chi² harness).
file(GLOB MICROSCULPT_STATS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stats/*.cpp)
add_library(microsculpt_stats STATIC ${MICROSCULPT_STATS_SOURCES})
target_link_libraries(microsculpt_stats PUBLIC microsculpt_core GTest::gtest)
target_include_directories(microsculpt_stats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# core's tests link core alone: that is what keeps Embree out of core.
file(GLOB MICROSCULPT_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
# (zlib: test_image_io.cpp writes PNG chunks of its own; OpenImageIO: it is the oracle there,
# while util itself reaches OIIO only through its dlopen'ed plugin; OpenEXR:
# test_image_readers.cpp writes EXRs with data windows, channel sets and tiles of its own.)
find_package(ZLIB REQUIRED)
add_executable(microsculpt_core_tests ${MICROSCULPT_CORE_TESTS})
target_link_libraries(microsculpt_core_tests PRIVATE microsculpt_core microsculpt_stats
                      microsculpt_util_internals GTest::gtest_main ZLIB::ZLIB PkgConfig::OIIO OpenEXR::OpenEXR)
target_compile_definitions(microsculpt_core_tests PRIVATE
  MICROSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(microsculpt_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

# The --ocio view against OpenColorIO's own processor: the one test program that links
# OpenColorIO directly (the product reaches it only through the dlopened plugin).
add_executable(microsculpt_ocio_tests ${CMAKE_CURRENT_SOURCE_DIR}/ocio/test_ocio_view.cpp)
target_link_libraries(microsculpt_ocio_tests PRIVATE microsculpt_util PkgConfig::OCIO
                      GTest::gtest_main)
add_dependencies(microsculpt_ocio_tests microsculpt_ocio)
gtest_discover_tests(microsculpt_ocio_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

file(GLOB MICROSCULPT_TRACER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tracer/*.cpp)
if(MICROSCULPT_TRACER_TESTS AND TARGET microsculpt_tracer)
  add_executable(microsculpt_tracer_tests ${MICROSCULPT_TRACER_TESTS})
  target_link_libraries(microsculpt_tracer_tests PRIVATE microsculpt_tracer_internals
                        microsculpt_stats GTest::gtest_main)
  target_compile_definitions(microsculpt_tracer_tests PRIVATE
    MICROSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(microsculpt_tracer_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tracer)
endif()

# Each pytest group also writes a JUnit report here, which scripts/test_summary.py reads to
# list what was skipped and why (-rs prints the same in the group's own output).
set(MICROSCULPT_TEST_RESULTS ${PROJECT_BINARY_DIR}/test-results)

# End-to-end tests of the executable (exit codes, messages, no half-written outputs).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
if(TARGET microsculpt)
add_test(NAME cli COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs ${CMAKE_CURRENT_SOURCE_DIR}/cli
         --junitxml=${MICROSCULPT_TEST_RESULTS}/cli.xml
         --microsculpt=$<TARGET_FILE:microsculpt>)
set_tests_properties(cli PROPERTIES LABELS cli)
endif()

# The Python API against the module in the build tree (bindings/): PYTHONPATH points at the
# package directory's parent; the CLI is passed for the CLI-parity tests.
if(MICROSCULPT_BUILD_PYTHON AND TARGET _core AND TARGET microsculpt)
add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs ${CMAKE_CURRENT_SOURCE_DIR}/python
         --junitxml=${MICROSCULPT_TEST_RESULTS}/python.xml
         --microsculpt=$<TARGET_FILE:microsculpt>)
set_tests_properties(python PROPERTIES LABELS python
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/bindings")
endif()

# `microsculpt serve` end to end: the page in headless chromium (Playwright, the system
# browser), the JSON API and its security checks. Screenshots go to serve_artefacts/.
if(TARGET microsculpt)
add_test(NAME serve COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs ${CMAKE_CURRENT_SOURCE_DIR}/serve
         --junitxml=${MICROSCULPT_TEST_RESULTS}/serve.xml
         --microsculpt=$<TARGET_FILE:microsculpt>
         --artefacts=${CMAKE_CURRENT_BINARY_DIR}/serve_artefacts)
# The time-out bounds a hung run, not the suite's speed: ~2 min on the 2-core machine,
# 3-7 min under the sanitizers (scripts/sanitize.sh), more on a loaded machine.
set_tests_properties(serve PROPERTIES LABELS serve TIMEOUT 1500)
endif()

# The layout rules of DESIGN §1 on the source tree, and the checker against broken copies.
add_test(NAME layout COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs ${CMAKE_CURRENT_SOURCE_DIR}/layout
         --junitxml=${MICROSCULPT_TEST_RESULTS}/layout.xml)
set_tests_properties(layout PROPERTIES LABELS layout)

# The AVX2 units of the batch kernels define nothing but their entry points (util/simd.h).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
add_test(NAME avx2_units COMMAND ${Python3_EXECUTABLE}
         ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_avx2_units.py
         $<TARGET_FILE:microsculpt_scene> $<TARGET_FILE:microsculpt_render>)
set_tests_properties(avx2_units PROPERTIES LABELS layout)
endif()

# The Blender add-on in headless Blender (Debian's blender, scripts/setup_blender.sh): the
# package from the build tree is installed into a temporary HOME; skips without Blender
# (fails under MICROSCULPT_REQUIRE_SHARED=1).
if(MICROSCULPT_BUILD_PYTHON AND TARGET _core AND TARGET microsculpt)
add_test(NAME blender COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs ${CMAKE_CURRENT_SOURCE_DIR}/blender
         --junitxml=${MICROSCULPT_TEST_RESULTS}/blender.xml
         --microsculpt=$<TARGET_FILE:microsculpt>)
set_tests_properties(blender PROPERTIES LABELS blender TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/bindings")
endif()
