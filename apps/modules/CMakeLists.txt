# The modules (engine/include/graspmap/build_module.hpp): the commands whose
# libraries no other command uses (../graspmap/command_module.hpp) and MPI's,
# each a shared library the executable opens with dlopen only when it needs
# it. Built like the plugins (plugins/CMakeLists.txt):
# hidden visibility, its own static copies of the engine and io, two extern
# "C" entry points; --as-needed keeps out the libraries of the static
# libraries' parts it does not use (MuJoCo behind graspmap_plan).
function(graspmap_module target)
  add_library(${target} MODULE ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/module_build_id.cpp)
  target_compile_definitions(${target} PRIVATE GRASPMAP_MODULE_BUILD_ID="${GRASPMAP_MODULE_BUILD_ID}")
  target_link_options(${target} PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined -Wl,--as-needed)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${GRASPMAP_MODULE_SUBDIR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)
  install(TARGETS ${target} LIBRARY DESTINATION ${GRASPMAP_MODULE_SUBDIR})
  set_property(GLOBAL APPEND PROPERTY GRASPMAP_MODULES ${target})
endfunction()

function(graspmap_command_module name)
  graspmap_module(graspmap_cmd_${name} ${ARGN} ${GRASPMAP_APP_DIR}/command_errors.cpp)
  target_include_directories(graspmap_cmd_${name} PRIVATE ${GRASPMAP_APP_DIR})
endfunction()

# `graspmap depthmap`: assimp, Embree, TBB and draco (graspmap_io_mesh).
graspmap_command_module(depthmap ${CMAKE_CURRENT_SOURCE_DIR}/depthmap.cpp ${GRASPMAP_APP_DIR}/plugin_notes.cpp)
target_link_libraries(graspmap_cmd_depthmap PRIVATE graspmap_plan graspmap_io_mesh OpenMP::OpenMP_CXX)

# `graspmap simulate`: MuJoCo, ccd, lodepng, qhull, tinyxml2 (graspmap_sim),
# built where engine/sim found MuJoCo (`--backend mpi` opens graspmap_mpi.so).
if(TARGET graspmap_plan_simulate)
  graspmap_command_module(simulate ${CMAKE_CURRENT_SOURCE_DIR}/simulate.cpp ${GRASPMAP_APP_DIR}/request.cpp
                          ${GRASPMAP_APP_DIR}/plugin_notes.cpp)
  target_link_libraries(graspmap_cmd_simulate PRIVATE graspmap_plan_simulate graspmap_backend_mpi)
endif()

# MPI for `--backend mpi` under a launcher (engine/backends/mpi/src/mpi_ranks.hpp):
# Open MPI, hwloc, libevent.
if(MPI_CXX_FOUND)
  graspmap_module(graspmap_mpi ${CMAKE_SOURCE_DIR}/engine/backends/mpi/src/ranks_mpi.cpp)
  target_link_libraries(graspmap_mpi PRIVATE graspmap_backend_mpi MPI::MPI_CXX)
endif()
