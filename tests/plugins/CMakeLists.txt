# Test plugins that the host must refuse (and two it must accept). They are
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

set(GRASPMAP_TEST_PLUGINS ${GRASPMAP_TEST_PLUGINS} PARENT_SCOPE)
