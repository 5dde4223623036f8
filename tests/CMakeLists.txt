find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB GRASPMAP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(graspmap_tests ${GRASPMAP_TEST_SOURCES})
target_include_directories(graspmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(graspmap_tests PRIVATE graspmap_plan GTest::gtest GTest::gtest_main)
target_compile_definitions(graspmap_tests PRIVATE
  GRASPMAP_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  GRASPMAP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  GRASPMAP_EXE="$<TARGET_FILE:graspmap>"
  GRASPMAP_PLUGIN_DIR="${GRASPMAP_PLUGIN_BUILD_DIR}"
  GRASPMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(graspmap_tests graspmap)
gtest_discover_tests(graspmap_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# ---- capture trials (tests/sim): only where engine/sim found MuJoCo
if(TARGET graspmap_sim)
  add_subdirectory(sim)
endif()

# ---- plugin host: refused/extra test plugins, out-of-tree example ----------
# (tests/plugins, tests/unit/test_plugin_host.cpp, tests/plugin_example,
#  docs/examples/example_metric; see docs/plugin-abi.md)
add_subdirectory(plugins)
add_dependencies(graspmap_tests ${GRASPMAP_TEST_PLUGINS})
target_compile_definitions(graspmap_tests PRIVATE
  GRASPMAP_TEST_PLUGIN_DIR="${GRASPMAP_TEST_PLUGIN_DIR}"
  GRASPMAP_TEST_GPU_PLUGIN_DIR="${GRASPMAP_TEST_GPU_PLUGIN_DIR}"
  GRASPMAP_TEST_SCORE_PLUGIN_DIR="${GRASPMAP_TEST_SCORE_PLUGIN_DIR}"
  GRASPMAP_TEST_MANIFEST_PLUGIN_DIR="${GRASPMAP_TEST_MANIFEST_PLUGIN_DIR}")
add_test(NAME plugin_example_out_of_tree
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/plugin_example/test_example_metric.sh
          ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} $<TARGET_FILE:graspmap>
          ${CMAKE_C_COMPILER})
set_tests_properties(plugin_example_out_of_tree PROPERTIES TIMEOUT 120 LABELS plugin)

# ---- modules (engine/include/graspmap/build_module.hpp): the refusals of a
# missing module, one of another build and a library that is not a module
add_library(gmtest_stale_command_module MODULE ${CMAKE_CURRENT_SOURCE_DIR}/modules/stale_module.c)
set_target_properties(gmtest_stale_command_module PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-modules)
set(_modules_mpiexec "")
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  set(_modules_mpiexec ${MPIEXEC_EXECUTABLE})
endif()
add_test(NAME command_modules_refused
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/modules/test_command_modules.sh $<TARGET_FILE:graspmap>
          $<TARGET_FILE:gmtest_stale_command_module> $<TARGET_FILE:gmtest_summary_exporter> "${_modules_mpiexec}")
set_tests_properties(command_modules_refused PROPERTIES TIMEOUT 120)
add_dependencies(graspmap_tests gmtest_stale_command_module)

# ---- real targets: the voxeliser and cloud loader are tested directly
target_link_libraries(graspmap_tests PRIVATE graspmap_io_mesh graspmap_io_cloud)

# ---- exporters: two test exporters in C, in their own folder (never seen by
# a run without --plugin-dir), and the PNG reader of the picture tests -------
set(GRASPMAP_TEST_EXPORTER_DIR ${CMAKE_BINARY_DIR}/test-exporters)
foreach(x fail summary)
  add_library(gmtest_${x}_exporter MODULE ${CMAKE_CURRENT_SOURCE_DIR}/exporters/${x}_exporter.c)
  target_link_libraries(gmtest_${x}_exporter PRIVATE graspmap_plugin_api)
  set_target_properties(gmtest_${x}_exporter PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_TEST_EXPORTER_DIR}
    C_VISIBILITY_PRESET hidden)
  add_dependencies(graspmap_tests gmtest_${x}_exporter)
endforeach()
find_package(PNG REQUIRED)
target_link_libraries(graspmap_tests PRIVATE PNG::PNG)
target_compile_definitions(graspmap_tests PRIVATE GRASPMAP_TEST_EXPORTER_DIR="${GRASPMAP_TEST_EXPORTER_DIR}")

# ---- map.html in headless Chromium (tests/viewer) --------------------------
# playwright-core drives Debian's chromium; it is fetched with npm into the
# build tree when CMake configures (kept afterwards, so later runs are offline).
# The test skips (exit 77) when chromium, node or playwright-core is missing.
if(GRASPMAP_HAVE_HTML)
  set(GRASPMAP_PLAYWRIGHT_VERSION 1.66.0 CACHE STRING "playwright-core version for the viewer test")
  set(_pw ${CMAKE_BINARY_DIR}/third_party/playwright)
  if(NOT EXISTS ${_pw}/node_modules/playwright-core/package.json)
    find_program(GRASPMAP_NPM npm)
    if(GRASPMAP_NPM)
      file(MAKE_DIRECTORY ${_pw})
      execute_process(COMMAND ${GRASPMAP_NPM} install --prefix ${_pw} --no-save --no-audit --no-fund --silent
                              playwright-core@${GRASPMAP_PLAYWRIGHT_VERSION}
                      RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET TIMEOUT 300)
      if(NOT _rc EQUAL 0)
        message(STATUS "graspmap: npm could not install playwright-core: the viewer test will skip")
      endif()
    endif()
  endif()
  add_test(NAME viewer_html_chromium
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/test_viewer.sh $<TARGET_FILE:graspmap> ${_pw})
  set_tests_properties(viewer_html_chromium PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS viewer)
endif()

# ---- MPI: tests/unit/test_mpi.cpp runs `plan --backend mpi` under
# mpirun with 1, 2 and 3 ranks, and a test metric that fails on one rank
# (its own folder, seen only through --plugin-dir). Without MPI the tests skip.
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  set(GRASPMAP_MPI_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-mpi-plugins)
  add_library(gmtest_fail_on_rank MODULE ${CMAKE_CURRENT_SOURCE_DIR}/mpi/fail_on_rank.c)
  target_link_libraries(gmtest_fail_on_rank PRIVATE graspmap_plugin_api)
  set_target_properties(gmtest_fail_on_rank PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_MPI_TEST_PLUGIN_DIR}
    C_VISIBILITY_PRESET hidden)
  add_dependencies(graspmap_tests gmtest_fail_on_rank)
  target_compile_definitions(graspmap_tests PRIVATE GRASPMAP_MPIEXEC="${MPIEXEC_EXECUTABLE}"
    GRASPMAP_MPI_TEST_PLUGIN_DIR="${GRASPMAP_MPI_TEST_PLUGIN_DIR}")
endif()

# ---- the layers include only downwards (scripts/check-layers.sh) -----------
add_test(NAME layers_include_downwards COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-layers.sh)
set_tests_properties(layers_include_downwards PROPERTIES TIMEOUT 60)

# ---- physics of a grasp (tests/physics): the target's mass properties
# against closed forms, and the wrench metric (id 8) through its plugin and
# the command; the wrench tests skip where Qhull was missing ----------------
file(GLOB GRASPMAP_PHYSICS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp)
add_executable(graspmap_physics_tests ${GRASPMAP_PHYSICS_TEST_SOURCES})
target_include_directories(graspmap_physics_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(graspmap_physics_tests PRIVATE graspmap_plan GTest::gtest GTest::gtest_main)
target_compile_definitions(graspmap_physics_tests PRIVATE GRASPMAP_EXE="$<TARGET_FILE:graspmap>")
add_dependencies(graspmap_physics_tests graspmap)
gtest_discover_tests(graspmap_physics_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# The wrench space's maths, called directly (test_wrench_space.cpp).
if(GRASPMAP_HAVE_WRENCH)
  find_package(Qhull CONFIG QUIET)
  target_sources(graspmap_physics_tests PRIVATE ${CMAKE_SOURCE_DIR}/plugins/metrics/wrench/wrench_space.cpp)
  target_include_directories(graspmap_physics_tests PRIVATE ${CMAKE_SOURCE_DIR}/plugins/metrics)
  target_link_libraries(graspmap_physics_tests PRIVATE Qhull::qhull_r)
  target_compile_definitions(graspmap_physics_tests PRIVATE GRASPMAP_HAVE_WRENCH=1)
endif()
