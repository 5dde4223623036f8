# The plan facade (graspmap/plan/): a request in, a result out, above the
# engine and io (gripper files, input hashes); the command and the tests
# call it, and so will other front ends.
file(GLOB GRASPMAP_PLAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(graspmap_plan STATIC ${GRASPMAP_PLAN_SOURCES})
target_include_directories(graspmap_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(graspmap_plan PUBLIC graspmap_engine graspmap_io graspmap_calibration)

# Capture trials through the facade (graspmap/plan/simulate.hpp): only where
# engine/sim found MuJoCo; GRASPMAP_HAVE_MUJOCO tells the callers. A library of
# its own, so that only what runs trials (the simulate module, the Python
# module, the tests) links MuJoCo.
if(TARGET graspmap_sim)
  file(GLOB GRASPMAP_SIMULATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/simulate/src/*.cpp)
  add_library(graspmap_plan_simulate STATIC ${GRASPMAP_SIMULATE_SOURCES})
  target_include_directories(graspmap_plan_simulate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/simulate/include)
  target_link_libraries(graspmap_plan_simulate PUBLIC graspmap_plan graspmap_sim)
  target_compile_definitions(graspmap_plan PUBLIC GRASPMAP_HAVE_MUJOCO=1)
endif()
