# bindings/: the pybind11 module microsculpt._core and the thin `microsculpt` package.
# CMake build: _core is written to <build>/bindings/microsculpt/ next to copies of
# bindings/microsculpt/{__init__.py,__init__.pyi,py.typed}, so PYTHONPATH=<build>/bindings
# imports the package (the pytest suite in tests/python does). pip install . (scikit-build-core,
# pyproject.toml) installs _core into the wheel's microsculpt/ package (component python).
# The version is the project's (CMakeLists.txt project(... VERSION)); pyproject.toml reads it
# from there.

# scikit-build-core and scripts/build.sh name the interpreter; use the same one for both
# spellings of FindPython so the module and the tests agree.
if(DEFINED Python_EXECUTABLE AND NOT DEFINED Python3_EXECUTABLE)
  set(Python3_EXECUTABLE "${Python_EXECUTABLE}")
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
# Debian's pybind11-dev (2.10) in the CMake build; pip's (3.x) in an isolated wheel build.
# The code uses only what both have.
find_package(pybind11 2.10 CONFIG REQUIRED)

file(GLOB MICROSCULPT_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE ${MICROSCULPT_BINDING_SOURCES})
target_link_libraries(_core PRIVATE microsculpt_tracer microsculpt_warnings)
target_compile_definitions(_core PRIVATE MICROSCULPT_VERSION="${PROJECT_VERSION}")

set(MICROSCULPT_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/microsculpt)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MICROSCULPT_PYTHON_PACKAGE_DIR})

# The pure-Python files, copied at build time so edits reach the build tree.
set(package_outputs)
foreach(name __init__.py __init__.pyi py.typed dask.py batch.py blender.py)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/microsculpt/${name})
  set(dst ${MICROSCULPT_PYTHON_PACKAGE_DIR}/${name})
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${dst}
                     DEPENDS ${src} COMMENT "Copying microsculpt/${name}")
  list(APPEND package_outputs ${dst})
endforeach()
# The Blender add-on (blender/microsculpt_blender) ships inside the package as
# microsculpt/blender_addon/, where `python -m microsculpt.blender install` finds it.
file(GLOB MICROSCULPT_ADDON_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/blender/microsculpt_blender/*.py)
foreach(src ${MICROSCULPT_ADDON_SOURCES})
  get_filename_component(name ${src} NAME)
  set(dst ${MICROSCULPT_PYTHON_PACKAGE_DIR}/blender_addon/microsculpt_blender/${name})
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${dst}
                     DEPENDS ${src} COMMENT "Copying the add-on's ${name}")
  list(APPEND package_outputs ${dst})
endforeach()
add_custom_target(microsculpt_python_package ALL DEPENDS ${package_outputs})
add_dependencies(_core microsculpt_python_package)

if(SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION microsculpt COMPONENT python)
  install(FILES ${MICROSCULPT_ADDON_SOURCES}
          DESTINATION microsculpt/blender_addon/microsculpt_blender COMPONENT python)
endif()
