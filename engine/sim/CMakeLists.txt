# Capture trials in MuJoCo (graspmap_sim, headers graspmap/sim/): built only
# when CMake finds Debian's libmujoco-dev; it needs the core alone. The
# isotonic calibration needs no physics, so it is its own library, always
# built: `graspmap calibrate` and `plan --calibration` work without MuJoCo.
add_library(graspmap_calibration STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/isotonic_calibration.cpp)
target_include_directories(graspmap_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

find_package(mujoco CONFIG QUIET)
if(NOT mujoco_FOUND)
  message(STATUS "graspmap: no MuJoCo (libmujoco-dev): capture trials are not built")
  return()
endif()
message(STATUS "graspmap: MuJoCo ${mujoco_VERSION} found: capture trials are built")

file(GLOB GRASPMAP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM GRASPMAP_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/isotonic_calibration.cpp)
add_library(graspmap_sim STATIC ${GRASPMAP_SIM_SOURCES})
target_include_directories(graspmap_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(graspmap_sim PUBLIC graspmap_core graspmap_calibration PRIVATE mujoco::mujoco OpenMP::OpenMP_CXX)
