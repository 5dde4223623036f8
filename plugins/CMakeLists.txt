# Every .cpp under metrics/ and readers/ is one plugin library, loaded by the
# host with dlopen through graspmap_plugin_info() (engine/abi/include/graspmap/plugin_abi.h).
function(graspmap_builtin_plugin src)
  get_filename_component(stem ${src} NAME_WE)
  get_filename_component(kind_dir ${src} DIRECTORY)
  get_filename_component(kind ${kind_dir} NAME)
  set(target gm_${kind}_${stem})
  add_library(${target} MODULE ${src})
  target_link_libraries(${target} PRIVATE graspmap_plugin_api ${ARGN})
  # The version the readers report (`graspmap plugins`): the project's.
  target_compile_definitions(${target} PRIVATE GRASPMAP_VERSION="${PROJECT_VERSION}")
  # Keep the static engine/io symbols private to the module.
  target_link_options(${target} PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target}
    LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_PLUGIN_BUILD_DIR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)
  install(TARGETS ${target} LIBRARY DESTINATION ${GRASPMAP_PLUGIN_SUBDIR})
  set_property(GLOBAL APPEND PROPERTY GRASPMAP_PLUGINS ${target})
endfunction()

file(GLOB GRASPMAP_METRIC_PLUGINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp)
list(FILTER GRASPMAP_METRIC_PLUGINS EXCLUDE REGEX "/wrench\\.cpp$")
foreach(src ${GRASPMAP_METRIC_PLUGINS})
  graspmap_builtin_plugin(${src})
endforeach()

# The wrench metric (id 8, docs/metrics.md) takes its convex hulls from
# Qhull's reentrant C library (Debian libqhull-dev).
find_package(Qhull CONFIG QUIET)
if(TARGET Qhull::qhull_r)
  graspmap_builtin_plugin(${CMAKE_CURRENT_SOURCE_DIR}/metrics/wrench.cpp Qhull::qhull_r)
  target_sources(gm_metrics_wrench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/metrics/wrench/wrench_space.cpp)
  set(GRASPMAP_HAVE_WRENCH ON PARENT_SCOPE)
else()
  message(WARNING "graspmap: Qhull (libqhull-dev) not found: the wrench metric (id 8) is not built; "
                  "run scripts/install-deps.sh")
  set(GRASPMAP_HAVE_WRENCH OFF PARENT_SCOPE)
endif()
file(GLOB GRASPMAP_READER_PLUGINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/readers/*.cpp)
foreach(src ${GRASPMAP_READER_PLUGINS})
  graspmap_builtin_plugin(${src} graspmap_io)
endforeach()

# ---- exporters (plugin_abi.h, GM_KIND_EXPORTER): one module per format ------
# map.ply, map.ot, grasps.json, grasps.csv need only io/; the picture needs
# libpng (and FreeType with a DejaVu font for its text); the viewer needs
# three.js from the npm registry (fetched at configure time, see below).
foreach(fmt ply ot json csv)
  graspmap_builtin_plugin(${CMAKE_CURRENT_SOURCE_DIR}/exporters/${fmt}.cpp graspmap_io)
endforeach()

find_package(PNG)
find_package(Freetype)
if(PNG_FOUND AND FREETYPE_FOUND)
  # OpenMP: the picture's rows are drawn in parallel.
  graspmap_builtin_plugin(${CMAKE_CURRENT_SOURCE_DIR}/exporters/png.cpp graspmap_io PNG::PNG Freetype::Freetype
                          OpenMP::OpenMP_CXX)
else()
  message(WARNING "graspmap: libpng or FreeType not found: the png exporter (map.png) is not built; "
                  "run scripts/install-deps.sh")
endif()

# three.js for map.html: `npm pack three@VERSION` once into the build tree (the
# tarball is kept, so later configures are offline). GRASPMAP_THREE_JS may name
# a three.min.js to use instead. Without npm or network the html exporter is
# skipped with a message; everything else builds.
set(GRASPMAP_THREE_VERSION 0.158.0 CACHE STRING "three.js version inlined into map.html")
set(GRASPMAP_THREE_JS "" CACHE FILEPATH "a three.min.js (UMD build) to inline instead of fetching from npm")
set(_three_dir ${CMAKE_BINARY_DIR}/third_party/three-${GRASPMAP_THREE_VERSION})
set(_three_js "${GRASPMAP_THREE_JS}")
if(NOT _three_js)
  set(_three_js ${_three_dir}/package/build/three.min.js)
  if(NOT EXISTS ${_three_js})
    find_program(GRASPMAP_NPM npm)
    if(GRASPMAP_NPM)
      file(MAKE_DIRECTORY ${_three_dir})
      execute_process(COMMAND ${GRASPMAP_NPM} pack three@${GRASPMAP_THREE_VERSION} --silent
                      WORKING_DIRECTORY ${_three_dir} RESULT_VARIABLE _rc OUTPUT_VARIABLE _tgz
                      ERROR_VARIABLE _err OUTPUT_STRIP_TRAILING_WHITESPACE TIMEOUT 300)
      if(_rc EQUAL 0 AND EXISTS ${_three_dir}/three-${GRASPMAP_THREE_VERSION}.tgz)
        execute_process(COMMAND ${CMAKE_COMMAND} -E tar xzf three-${GRASPMAP_THREE_VERSION}.tgz
                                package/build/three.min.js package/LICENSE
                        WORKING_DIRECTORY ${_three_dir} RESULT_VARIABLE _rc)
      endif()
    endif()
  endif()
endif()
if(EXISTS ${_three_js})
  graspmap_builtin_plugin(${CMAKE_CURRENT_SOURCE_DIR}/exporters/html.cpp graspmap_io)
  target_compile_definitions(gm_exporters_html PRIVATE GRASPMAP_THREE_JS_PATH="${_three_js}"
                             GRASPMAP_THREE_VERSION="${GRASPMAP_THREE_VERSION}")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/exporters/html.cpp PROPERTIES
                              OBJECT_DEPENDS "${_three_js};${CMAKE_CURRENT_SOURCE_DIR}/exporters/viewer.html")
  # The two files are pulled in with .incbin, which ccache cannot see: their
  # hashes go on the command line, and editing them reconfigures.
  file(SHA256 ${CMAKE_CURRENT_SOURCE_DIR}/exporters/viewer.html _viewer_hash)
  file(SHA256 ${_three_js} _three_hash)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
               ${CMAKE_CURRENT_SOURCE_DIR}/exporters/viewer.html ${_three_js})
  target_compile_definitions(gm_exporters_html PRIVATE
                             GRASPMAP_VIEWER_HTML_PATH="${CMAKE_CURRENT_SOURCE_DIR}/exporters/viewer.html"
                             GRASPMAP_EMBEDDED_HASH="${_viewer_hash}-${_three_hash}")
  set(GRASPMAP_HAVE_HTML ON PARENT_SCOPE)
else()
  message(WARNING "graspmap: three.js ${GRASPMAP_THREE_VERSION} could not be fetched with npm (no npm or no "
                  "network) and GRASPMAP_THREE_JS is not set: the html exporter (map.html) is skipped")
  set(GRASPMAP_HAVE_HTML OFF PARENT_SCOPE)
endif()

# ---- real targets: the readers that need extra libraries --------------------
# mesh.cpp (assimp + Embree) and cloud.cpp (PCL) link their own io library on
# top of graspmap_io; binvox.cpp needs nothing more.
if(TARGET gm_readers_mesh)
  target_link_libraries(gm_readers_mesh PRIVATE graspmap_io_mesh)
endif()
if(TARGET gm_readers_cloud)
  target_link_libraries(gm_readers_cloud PRIVATE graspmap_io_cloud)
endif()
