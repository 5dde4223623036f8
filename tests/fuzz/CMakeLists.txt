# libFuzzer targets, one per parser (configure with the `fuzz` preset, clang).
# The libraries they link are compiled with -fsanitize=fuzzer-no-link,address,
# undefined by the preset; only the targets below link libFuzzer's main.
# scripts/fuzz.sh builds them (target graspmap_fuzzers) and runs each one on
# its seed corpus tests/fuzz/corpus/<name>/ for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRASPMAP_BUILD_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
endif()

add_custom_target(graspmap_fuzzers)
set(GRASPMAP_FUZZ_TARGETS "" CACHE INTERNAL "")

function(graspmap_fuzzer name src)
  add_executable(${name} ${src} ${ARGN})
  target_link_libraries(${name} PRIVATE graspmap_engine graspmap_io)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(graspmap_fuzzers ${name})
endfunction()

graspmap_fuzzer(fuzz_octree_bt fuzz_octree.cpp)
target_compile_definitions(fuzz_octree_bt PRIVATE GRASPMAP_FUZZ_OT=0)
graspmap_fuzzer(fuzz_octree_ot fuzz_octree.cpp)
target_compile_definitions(fuzz_octree_ot PRIVATE GRASPMAP_FUZZ_OT=1)
graspmap_fuzzer(fuzz_gripper_json fuzz_gripper_json.cpp)
# The default metric's own descriptor (plugins/metrics), adopted in-process.
graspmap_fuzzer(fuzz_params fuzz_params.cpp
                ${CMAKE_SOURCE_DIR}/plugins/metrics/thesis.cpp)
graspmap_fuzzer(fuzz_builtin_spec fuzz_builtin_spec.cpp)
graspmap_fuzzer(fuzz_binvox fuzz_binvox.cpp)
graspmap_fuzzer(fuzz_calibration fuzz_calibration.cpp)
target_link_libraries(fuzz_calibration PRIVATE graspmap_plan)
graspmap_fuzzer(fuzz_map_ply fuzz_map_ply.cpp)

# Mesh files through assimp (the mesh reader's io/mesh library), one target
# per format so that each corpus stays in its format.
if(TARGET graspmap_io_mesh)
  foreach(ext obj stl ply)
    graspmap_fuzzer(fuzz_mesh_${ext} fuzz_mesh.cpp)
    target_link_libraries(fuzz_mesh_${ext} PRIVATE graspmap_io_mesh)
    target_compile_definitions(fuzz_mesh_${ext} PRIVATE GRASPMAP_FUZZ_EXT=".${ext}")
  endforeach()
endif()
# Point clouds through PCL (io/cloud).
if(TARGET graspmap_io_cloud)
  foreach(ext pcd ply)
    graspmap_fuzzer(fuzz_cloud_${ext} fuzz_cloud.cpp)
    target_link_libraries(fuzz_cloud_${ext} PRIVATE graspmap_io_cloud)
    target_compile_definitions(fuzz_cloud_${ext} PRIVATE GRASPMAP_FUZZ_EXT=".${ext}")
  endforeach()
endif()
