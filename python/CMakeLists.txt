# The Python module (docs/python.md): pybind11 over the plan facade, built
# when pybind11, the Python headers and numpy are found. The package folder
# in the build tree (build/python/graspmap) imports as is; `cmake --install`
# puts it, with the plugins it loads, into GRASPMAP_PYTHON_INSTALL_DIR.
option(GRASPMAP_WITH_PYTHON "Build the Python module when pybind11, the Python headers and numpy are found" ON)
if(NOT GRASPMAP_WITH_PYTHON)
  message(STATUS "graspmap: GRASPMAP_WITH_PYTHON=OFF: built without the Python module")
  return()
endif()
if(DEFINED Python3_EXECUTABLE AND NOT DEFINED GRASPMAP_PYTHON_NAMED)
  set(GRASPMAP_PYTHON_NAMED ON CACHE INTERNAL "Python3_EXECUTABLE was given")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module NumPy)
# An interpreter first on PATH without numpy (pyenv's, say): the system's,
# where Debian's python3-numpy lives, unless one was named (-DPython3_EXECUTABLE).
if(NOT Python3_FOUND AND NOT GRASPMAP_PYTHON_NAMED AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The interpreter of the Python module" FORCE)
  get_cmake_property(_cached CACHE_VARIABLES)
  foreach(v ${_cached})
    if(v MATCHES "^_Python3_")  # FindPython's own, found for the other interpreter
      unset(${v} CACHE)
    endif()
  endforeach()
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module NumPy)
endif()
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "graspmap: no pybind11 or Python 3 headers with numpy (python3-dev, pybind11-dev, python3-numpy): "
                 "built without the Python module")
  return()
endif()
message(STATUS "graspmap: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

set(GRASPMAP_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/graspmap)
file(GLOB GRASPMAP_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (the engine's libraries are not built for it).
pybind11_add_module(graspmap_python MODULE NO_EXTRAS ${GRASPMAP_PYTHON_SOURCES})
target_link_libraries(graspmap_python PRIVATE graspmap_plan)
if(TARGET graspmap_plan_simulate)
  target_link_libraries(graspmap_python PRIVATE graspmap_plan_simulate)  # graspmap.simulate
endif()
target_compile_definitions(graspmap_python PRIVATE GRASPMAP_VERSION="${PROJECT_VERSION}")
set_target_properties(graspmap_python PROPERTIES OUTPUT_NAME _graspmap
  LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_PYTHON_PACKAGE_DIR})
get_property(_plugins GLOBAL PROPERTY GRASPMAP_PLUGINS)
if(_plugins)
  add_dependencies(graspmap_python ${_plugins})
endif()

# The package's Python files, copied next to the extension.
file(GLOB GRASPMAP_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/graspmap/*)
foreach(f ${GRASPMAP_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${GRASPMAP_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# The interpreter's site-packages by default; a relative folder is under the
# install prefix. The plugins go into the package (graspmap/plugins).
set(GRASPMAP_PYTHON_INSTALL_DIR "${Python3_SITEARCH}" CACHE PATH "Where cmake --install puts the graspmap package")
install(TARGETS graspmap_python LIBRARY DESTINATION ${GRASPMAP_PYTHON_INSTALL_DIR}/graspmap)
install(FILES ${GRASPMAP_PYTHON_FILES} DESTINATION ${GRASPMAP_PYTHON_INSTALL_DIR}/graspmap)
foreach(p ${_plugins})
  install(FILES $<TARGET_FILE:${p}> DESTINATION ${GRASPMAP_PYTHON_INSTALL_DIR}/graspmap/plugins)
endforeach()

if(GRASPMAP_BUILD_TESTS)
  add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GRASPMAP_BIN=$<TARGET_FILE:graspmap>;GRASPMAP_SOURCE_DIR=${CMAKE_SOURCE_DIR};MPLBACKEND=Agg")
endif()
