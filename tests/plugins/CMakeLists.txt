# Test plugins that the host must refuse (and three it must accept). Those
# that include graspmap/abi/v1.h are ABI 1 plugins, built as they were. They are
# built into ${CMAKE_BINARY_DIR}/test-plugins, never into the real plugin
# folder, and are never installed: a normal `graspmap` run does not see them.
set(GRASPMAP_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-plugins)
set(GRASPMAP_TEST_PLUGIN_DIR ${GRASPMAP_TEST_PLUGIN_DIR} PARENT_SCOPE)
set(GRASPMAP_TEST_PLUGINS "")

function(graspmap_test_plugin target src)
  add_library(${target} MODULE ${src})
  target_link_libraries(${target} PRIVATE graspmap_plugin_api)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target}
    LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_TEST_PLUGIN_DIR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)
  set(GRASPMAP_TEST_PLUGINS ${GRASPMAP_TEST_PLUGINS} ${target} PARENT_SCOPE)
endfunction()

graspmap_test_plugin(gmtest_bad_abi bad_abi.c)              # abi_version = GM_ABI_VERSION + 1
graspmap_test_plugin(gmtest_bad_no_entry bad_no_entry.c)    # no graspmap_plugin_info()
graspmap_test_plugin(gmtest_bad_no_score bad_no_score.c)    # metric with a NULL score callback
graspmap_test_plugin(gmtest_bad_kind bad_kind.c)            # kind 99
graspmap_test_plugin(gmtest_dup_superimposition dup_superimposition.cpp)  # a second "superimposition"
graspmap_test_plugin(gmtest_good_extra good_extra.c)        # a valid metric with a new name
graspmap_test_plugin(gmtest_two_metrics two_metrics.c)      # ABI 2: two metrics from one library

# The GPU declaration (tests/unit/test_cuda_backend.cpp), in a folder of
# their own so the listing tests above keep theirs.
set(GRASPMAP_TEST_GPU_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-gpu-plugins)
set(GRASPMAP_TEST_GPU_PLUGIN_DIR ${GRASPMAP_TEST_GPU_PLUGIN_DIR} PARENT_SCOPE)
foreach(case_name IN ITEMS 1:m1 2:bad_formula 3:bad_params 4:old_table)
  string(REPLACE ":" ";" parts ${case_name})
  list(GET parts 0 n)
  list(GET parts 1 stem)
  graspmap_test_plugin(gmtest_gpu_${stem} gpu_formulas.c)
  target_compile_definitions(gmtest_gpu_${stem} PRIVATE GM_TEST_CASE=${n})
  set_target_properties(gmtest_gpu_${stem} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_TEST_GPU_PLUGIN_DIR})
endforeach()

# Metrics returning NaN and 1.5 (tests/unit/test_hostile_numbers.cpp), in a
# folder used only through --plugin-dir.
set(GRASPMAP_TEST_SCORE_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-score-plugins)
set(GRASPMAP_TEST_SCORE_PLUGIN_DIR ${GRASPMAP_TEST_SCORE_PLUGIN_DIR} PARENT_SCOPE)
foreach(case_name IN ITEMS 1:nan 2:high)
  string(REPLACE ":" ";" parts ${case_name})
  list(GET parts 0 n)
  list(GET parts 1 stem)
  graspmap_test_plugin(gmtest_score_${stem} bad_scores.c)
  target_compile_definitions(gmtest_score_${stem} PRIVATE GM_TEST_CASE=${n})
  target_link_libraries(gmtest_score_${stem} PRIVATE m)
  set_target_properties(gmtest_score_${stem} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_TEST_SCORE_PLUGIN_DIR})
endforeach()

# Manifests (tests/unit/test_plugin_on_demand.cpp): the two-metric library
# with a manifest that lists both and with one that lists only test-fill.
set(GRASPMAP_TEST_MANIFEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-manifest-plugins)
set(GRASPMAP_TEST_MANIFEST_PLUGIN_DIR ${GRASPMAP_TEST_MANIFEST_PLUGIN_DIR} PARENT_SCOPE)
foreach(variant IN ITEMS right wrong)
  graspmap_test_plugin(gmtest_manifest_${variant} two_metrics.c)
  string(TOUPPER ${variant} upper)
  target_compile_definitions(gmtest_manifest_${variant} PRIVATE GM_TEST_MANIFEST_${upper})
  set_target_properties(gmtest_manifest_${variant} PROPERTIES LIBRARY_OUTPUT_DIRECTORY
    ${GRASPMAP_TEST_MANIFEST_PLUGIN_DIR}/${variant})
endforeach()

set(GRASPMAP_TEST_PLUGINS ${GRASPMAP_TEST_PLUGINS} PARENT_SCOPE)
