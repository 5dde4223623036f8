# Every .cpp under metrics/ and readers/ is one plugin module, loaded by the
# host with dlopen through graspmap_plugin_info() (engine/include/graspmap/plugin_abi.h).
function(graspmap_builtin_plugin src)
  get_filename_component(stem ${src} NAME_WE)
  get_filename_component(kind_dir ${src} DIRECTORY)
  get_filename_component(kind ${kind_dir} NAME)
  set(target gm_${kind}_${stem})
  add_library(${target} MODULE ${src})
  target_link_libraries(${target} PRIVATE graspmap_plugin_api ${ARGN})
  # Keep the static engine/io symbols private to the module.
  target_link_options(${target} PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target}
    LIBRARY_OUTPUT_DIRECTORY ${GRASPMAP_PLUGIN_BUILD_DIR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)
  install(TARGETS ${target} LIBRARY DESTINATION ${GRASPMAP_PLUGIN_SUBDIR})
  set_property(GLOBAL APPEND PROPERTY GRASPMAP_PLUGINS ${target})
endfunction()

file(GLOB GRASPMAP_METRIC_PLUGINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp)
foreach(src ${GRASPMAP_METRIC_PLUGINS})
  graspmap_builtin_plugin(${src})
endforeach()
file(GLOB GRASPMAP_READER_PLUGINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/readers/*.cpp)
foreach(src ${GRASPMAP_READER_PLUGINS})
  graspmap_builtin_plugin(${src} graspmap_io)
endforeach()
