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
