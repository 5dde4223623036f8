cmake_minimum_required(VERSION 3.20)
project(graspmap VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the engine is a number cruncher.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRASPMAP_BUILD_TESTS "Build the test suite" ON)
option(GRASPMAP_BUILD_BENCH "Build the micro-benchmarks" ON)
option(GRASPMAP_BUILD_FUZZ "Build the libFuzzer targets (clang; see CMakePresets.json, scripts/fuzz.sh)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)

# Every path that computes a score must round identically (spec section 7):
# no fused multiply-add contraction, no fast-math, anywhere.
# (nvcc gets its own equivalents below: --fmad=false, IEEE div and sqrt.)
add_compile_options($<$<COMPILE_LANGUAGE:C,CXX>:-ffp-contract=off> $<$<COMPILE_LANGUAGE:C,CXX>:-fno-fast-math>
                    $<$<COMPILE_LANGUAGE:C,CXX>:-Wall> $<$<COMPILE_LANGUAGE:C,CXX>:-Wextra>)

# Build tree mirrors the install tree, so the plugin search relative to the
# executable (../lib/graspmap/plugins) works in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(GRASPMAP_PLUGIN_SUBDIR ${CMAKE_INSTALL_LIBDIR}/graspmap/plugins)
set(GRASPMAP_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/${GRASPMAP_PLUGIN_SUBDIR})
# The modules (engine/include/graspmap/build_module.hpp): shared libraries of
# this build opened on demand, beside the plugins. A module's build id is the
# version, the compiler and the hashes of the headers whose types cross to it.
set(GRASPMAP_MODULE_SUBDIR ${CMAKE_INSTALL_LIBDIR}/graspmap/modules)
set(GRASPMAP_MODULE_BUILD_ID "${PROJECT_VERSION} ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
foreach(_crossing apps/graspmap/options.hpp engine/backends/mpi/src/mpi_ranks.hpp engine/include/graspmap/sweep.hpp)
  file(SHA256 ${CMAKE_SOURCE_DIR}/${_crossing} _hash)
  string(SUBSTRING ${_hash} 0 16 _hash)
  string(APPEND GRASPMAP_MODULE_BUILD_ID " ${_hash}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${_crossing})
endforeach()

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# ---- real targets: meshes, voxelisation, point clouds ----------------------
# assimp loads OBJ/STL/PLY/OFF/glTF; Embree 3 casts the inside/outside parity
# rays of the voxeliser; PCL reads PCD/PLY clouds and does outlier removal
# and ICP. Each is confined to its own io library (io/CMakeLists.txt) and
# reader plugin, so the engine and the other plugins never see them.
find_package(assimp CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
# QUIET: PCL's config prints "** WARNING **" lines for optional libraries of
# components not used here (pcap, png of pcl_io); a missing required part
# still stops the configure.
find_package(PCL 1.10 REQUIRED QUIET COMPONENTS common io filters kdtree search registration)
# ---- MPI: `plan --backend mpi` splits the surface voxels across
# ranks. Optional: without it --backend mpi runs as one rank. Only the
# module graspmap_mpi.so (engine/backends/mpi/src/ranks_mpi.cpp) links it; the C API alone is used.
option(GRASPMAP_WITH_MPI "Build the MPI backend when CMake finds MPI (Open MPI on Debian)" ON)
if(GRASPMAP_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
endif()
if(MPI_CXX_FOUND)
  message(STATUS "graspmap: MPI ${MPI_CXX_VERSION} found: --backend mpi splits the work across ranks")
else()
  message(STATUS "graspmap: no MPI (GRASPMAP_WITH_MPI=${GRASPMAP_WITH_MPI}): --backend mpi runs as one rank")
endif()

# ---- CUDA: `--backend cuda` runs the probes and metric formulas
# in kernels. Built when CMake finds nvcc (the CUDA install's nvcc is looked
# for too); otherwise the backend says so at run time. CI has no GPU to
# detect, so the architectures are named: 90 (H100/H200) as SASS, plus PTX
# for newer GPUs to JIT. GRASPMAP_CUDA_ARCHITECTURES overrides them.
option(GRASPMAP_WITH_CUDA "Build the CUDA backend when CMake finds nvcc" ON)
set(GRASPMAP_CUDA_ARCHITECTURES "90-real;90-virtual" CACHE STRING "CUDA architectures of the GPU backend")
set(GRASPMAP_HAVE_CUDA OFF)
if(GRASPMAP_WITH_CUDA)
  if(NOT CMAKE_CUDA_COMPILER AND NOT DEFINED ENV{CUDACXX} AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    set(CMAKE_CUDA_ARCHITECTURES ${GRASPMAP_CUDA_ARCHITECTURES})
    enable_language(CUDA)
    set(CMAKE_CUDA_STANDARD 17)
    set(CMAKE_CUDA_STANDARD_REQUIRED ON)
    find_package(CUDAToolkit REQUIRED)
    if(CCACHE_PROGRAM)
      set(CMAKE_CUDA_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
    endif()
    set(GRASPMAP_HAVE_CUDA ON)
  endif()
endif()
if(GRASPMAP_HAVE_CUDA)
  message(STATUS "graspmap: CUDA ${CMAKE_CUDA_COMPILER_VERSION} found (${CMAKE_CUDA_COMPILER}): --backend cuda for ${GRASPMAP_CUDA_ARCHITECTURES}")
else()
  message(STATUS "graspmap: no nvcc (GRASPMAP_WITH_CUDA=${GRASPMAP_WITH_CUDA}): --backend cuda reports that it is not built")
endif()

add_subdirectory(engine)
add_subdirectory(io)
add_subdirectory(engine/plan)          # above the engine and io
add_subdirectory(engine/backends/mpi)
add_subdirectory(plugins)
add_subdirectory(apps)
if(GRASPMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(python)               # optional: pybind11, Python headers, numpy; after enable_testing for its test
if(GRASPMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GRASPMAP_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ---- install: the ABI headers and a find_package(graspmap) config ----------
include(CMakePackageConfigHelpers)
install(FILES engine/abi/include/graspmap/plugin_abi.h engine/abi/include/graspmap/scoring.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspmap)
install(DIRECTORY engine/abi/include/graspmap/abi DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspmap
        FILES_MATCHING PATTERN "*.h")
# Exported as graspmap::plugin_api, the name graspmapConfig.cmake and
# graspmap_add_plugin() use (the in-tree name stays graspmap_plugin_api).
set_target_properties(graspmap_plugin_api PROPERTIES EXPORT_NAME plugin_api)
install(TARGETS graspmap_plugin_api EXPORT graspmapTargets)
install(EXPORT graspmapTargets NAMESPACE graspmap:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspmap)
configure_package_config_file(cmake/graspmapConfig.cmake.in
  ${CMAKE_BINARY_DIR}/graspmapConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspmap
  PATH_VARS GRASPMAP_PLUGIN_SUBDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/graspmapConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/graspmapConfig.cmake ${CMAKE_BINARY_DIR}/graspmapConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspmap)
