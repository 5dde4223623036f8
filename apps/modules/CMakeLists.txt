# Command modules (../graspmap/command_module.hpp): a command whose libraries
# no other command uses is a shared library the executable opens with dlopen
# only when that command runs. Built like the plugins (plugins/CMakeLists.txt):
# hidden visibility, its own static copies of the engine and io, two extern
# "C" entry points; --as-needed keeps out the libraries of the static
# libraries' parts it does not use (MuJoCo behind graspmap_plan).
function(graspmap_command_module name)
  set(target graspmap_cmd_${name})
  add_library(${target} MODULE ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/module_build_id.cpp
              ${GRASPMAP_APP_DIR}/command_errors.cpp)
  target_include_directories(${target} PRIVATE ${GRASPMAP_APP_DIR})
  target_compile_definitions(${target} PRIVATE GRASPMAP_COMMAND_BUILD_ID="${GRASPMAP_COMMAND_BUILD_ID}")
  target_link_options(${target} PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined -Wl,--as-needed)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${GRASPMAP_MODULE_SUBDIR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)
  install(TARGETS ${target} LIBRARY DESTINATION ${GRASPMAP_MODULE_SUBDIR})
  set_property(GLOBAL APPEND PROPERTY GRASPMAP_COMMAND_MODULES ${target})
endfunction()

# `graspmap depthmap`: assimp, Embree, TBB and draco (graspmap_io_mesh).
graspmap_command_module(depthmap ${CMAKE_CURRENT_SOURCE_DIR}/depthmap.cpp ${GRASPMAP_APP_DIR}/plugin_notes.cpp)
target_link_libraries(graspmap_cmd_depthmap PRIVATE graspmap_plan graspmap_io_mesh OpenMP::OpenMP_CXX)

# `graspmap simulate`: MuJoCo, ccd, lodepng, qhull, tinyxml2 (graspmap_sim),
# and MPI for `simulate --backend mpi`; built where engine/sim found MuJoCo.
if(TARGET graspmap_plan_simulate)
  graspmap_command_module(simulate ${CMAKE_CURRENT_SOURCE_DIR}/simulate.cpp ${GRASPMAP_APP_DIR}/request.cpp
                          ${GRASPMAP_APP_DIR}/plugin_notes.cpp)
  target_link_libraries(graspmap_cmd_simulate PRIVATE graspmap_plan_simulate graspmap_backend_mpi)
endif()
