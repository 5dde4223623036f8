# The capture trials' own tests (engine/sim and the core's mass properties).
file(GLOB GRASPMAP_SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(graspmap_sim_tests ${GRASPMAP_SIM_TEST_SOURCES})
target_link_libraries(graspmap_sim_tests PRIVATE graspmap_sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(graspmap_sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
