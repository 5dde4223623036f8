# Micro-benchmarks (Google Benchmark) of the hot operations, the scaling plot
# tool, and the CI smoke run of `graspmap bench` (docs/performance.md).
find_package(benchmark REQUIRED)
add_executable(graspmap_micro ${CMAKE_CURRENT_SOURCE_DIR}/micro_hot_paths.cpp)
set_target_properties(graspmap_micro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
target_link_libraries(graspmap_micro PRIVATE graspmap_engine graspmap_io benchmark::benchmark)

# bench_plot: the PNG of the scaling curves from `graspmap bench --json-out`
# files (drawn on a tiny canvas, encoded by graspmap_io's libpng writer).
add_executable(graspmap_bench_plot ${CMAKE_CURRENT_SOURCE_DIR}/bench_plot.cpp)
set_target_properties(graspmap_bench_plot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
target_link_libraries(graspmap_bench_plot PRIVATE graspmap_io nlohmann_json::nlohmann_json)

# The wrench metric's hulls, L1 against L-infinity (docs/metrics.md 8).
if(GRASPMAP_HAVE_WRENCH)
  find_package(Qhull CONFIG QUIET)
  add_executable(graspmap_wrench_cost ${CMAKE_CURRENT_SOURCE_DIR}/wrench_space_cost.cpp
                                      ${CMAKE_SOURCE_DIR}/plugins/metrics/wrench/wrench_space.cpp)
  set_target_properties(graspmap_wrench_cost PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  target_include_directories(graspmap_wrench_cost PRIVATE ${CMAKE_SOURCE_DIR}/plugins/metrics ${CMAKE_SOURCE_DIR}/tests/support)
  target_link_libraries(graspmap_wrench_cost PRIVATE graspmap_plugin_api Qhull::qhull_r benchmark::benchmark)
endif()

if(GRASPMAP_BUILD_TESTS)
  # Asserts only that the fast and the reference path agree (exit status 1
  # otherwise: largest score difference or any probe term), never a time.
  add_test(NAME bench_smoke_paths_agree COMMAND graspmap bench --smoke --quiet)
  set_tests_properties(bench_smoke_paths_agree PROPERTIES TIMEOUT 300 LABELS bench)
endif()
