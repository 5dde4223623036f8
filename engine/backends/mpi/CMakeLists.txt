# `plan --backend mpi`: the block split and the gather around the single-
# process sweep (graspmap/backends/mpi/ranks.hpp), the only code that calls
# MPI. With MPI (found by the top-level CMakeLists.txt) it links the C API;
# without, the same functions describe one rank. Linked by the command alone.
add_library(graspmap_backend_mpi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/ranks.cpp)
target_include_directories(graspmap_backend_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(graspmap_backend_mpi PUBLIC graspmap_engine)
# With MPI the calls themselves are in the module graspmap_mpi.so
# (src/ranks_mpi.cpp, built by apps/modules/CMakeLists.txt), opened only for
# --backend mpi under a launcher: this library does not link MPI.
if(MPI_CXX_FOUND)
  target_compile_definitions(graspmap_backend_mpi PUBLIC GRASPMAP_HAVE_MPI=1)
endif()
