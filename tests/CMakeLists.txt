find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB GRASPMAP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(graspmap_tests ${GRASPMAP_TEST_SOURCES})
target_include_directories(graspmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(graspmap_tests PRIVATE graspmap_engine graspmap_io GTest::gtest GTest::gtest_main)
target_compile_definitions(graspmap_tests PRIVATE
  GRASPMAP_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  GRASPMAP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  GRASPMAP_EXE="$<TARGET_FILE:graspmap>"
  GRASPMAP_PLUGIN_DIR="${GRASPMAP_PLUGIN_BUILD_DIR}"
  GRASPMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(graspmap_tests graspmap)
gtest_discover_tests(graspmap_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# ---- plugin host: refused/extra test plugins, out-of-tree example ----------
# (tests/plugins, tests/unit/test_plugin_host.cpp, tests/plugin_example,
#  docs/examples/example_metric; see docs/plugin-abi.md)
add_subdirectory(plugins)
add_dependencies(graspmap_tests ${GRASPMAP_TEST_PLUGINS})
target_compile_definitions(graspmap_tests PRIVATE
  GRASPMAP_TEST_PLUGIN_DIR="${GRASPMAP_TEST_PLUGIN_DIR}")
add_test(NAME plugin_example_out_of_tree
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/plugin_example/test_example_metric.sh
          ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} $<TARGET_FILE:graspmap>
          ${CMAKE_C_COMPILER})
set_tests_properties(plugin_example_out_of_tree PROPERTIES TIMEOUT 120 LABELS plugin)
