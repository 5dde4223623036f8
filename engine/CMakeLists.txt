# The plugin ABI (engine/abi): C headers only, installed for out-of-tree
# plugins. The bottom layer: everything else may include it.
add_library(graspmap_plugin_api INTERFACE)
target_include_directories(graspmap_plugin_api INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/abi/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# The core vocabulary (engine/core, headers graspmap/core/): geometry, the
# host/device macro, voxel sets, the gripper, the memory budget, the probe
# terms, cancellation and parallel errors. io and the engine both build on it;
# io never sees the engine's headers.
file(GLOB GRASPMAP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/src/*.cpp)
add_library(graspmap_core STATIC ${GRASPMAP_CORE_SOURCES})
target_include_directories(graspmap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(graspmap_core PUBLIC graspmap_plugin_api)

# The engine, and its sweep backends (backends/: the interface, cpu/,
# reference/, cuda/), included as "backends/...".
file(GLOB GRASPMAP_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backends/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/backends/cpu/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backends/reference/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/backends/cuda/*.cpp)
list(REMOVE_ITEM GRASPMAP_ENGINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/backends/cuda/absent.cpp)
add_library(graspmap_engine STATIC ${GRASPMAP_ENGINE_SOURCES})
target_include_directories(graspmap_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(graspmap_engine SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(graspmap_engine PUBLIC graspmap_core graspmap_plugin_api OpenMP::OpenMP_CXX Eigen3::Eigen ${OCTOMAP_LIBRARIES} ${CMAKE_DL_LIBS})
target_compile_definitions(graspmap_engine PUBLIC GRASPMAP_VERSION="${PROJECT_VERSION}"
  GRASPMAP_PLUGIN_SUBDIR="${GRASPMAP_PLUGIN_SUBDIR}")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/build_module.cpp PROPERTIES COMPILE_DEFINITIONS
  "GRASPMAP_MODULE_SUBDIR=\"${GRASPMAP_MODULE_SUBDIR}\";GRASPMAP_MODULE_BUILD_ID=\"${GRASPMAP_MODULE_BUILD_ID}\"")

# The CUDA device (backends/cuda/sweep_device.hpp): the kernels are one-line
# wrappers of sweep_kernels.hpp's bodies. Spec section 7: no FMA contraction,
# IEEE division and square root (nvcc's defaults, stated anyway). Without
# nvcc, absent.cpp says so in one line.
if(GRASPMAP_HAVE_CUDA)
  target_sources(graspmap_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/backends/cuda/cuda_device.cu)
  target_compile_options(graspmap_engine PRIVATE
    $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false --prec-div=true --prec-sqrt=true --expt-relaxed-constexpr
     -diag-suppress=20012>)
  target_link_libraries(graspmap_engine PUBLIC CUDA::cudart_static)
  string(REPLACE ";" "," archs "${GRASPMAP_CUDA_ARCHITECTURES}")
  target_compile_definitions(graspmap_engine PUBLIC GRASPMAP_HAVE_CUDA=1 GRASPMAP_CUDA_ARCHS="${archs}")
else()
  target_sources(graspmap_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/backends/cuda/absent.cpp)
  target_compile_definitions(graspmap_engine PUBLIC GRASPMAP_CUDA_ARCHS="none")
endif()

# Capture trials (engine/sim): its own library over the core and MuJoCo.
add_subdirectory(sim)
