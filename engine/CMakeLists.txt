# The plugin ABI: header only, installed for out-of-tree plugins.
add_library(graspmap_plugin_api INTERFACE)
target_include_directories(graspmap_plugin_api INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

file(GLOB GRASPMAP_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(graspmap_engine STATIC ${GRASPMAP_ENGINE_SOURCES})
target_include_directories(graspmap_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(graspmap_engine PUBLIC graspmap_plugin_api OpenMP::OpenMP_CXX Eigen3::Eigen ${OCTOMAP_LIBRARIES} ${CMAKE_DL_LIBS})
target_compile_definitions(graspmap_engine PUBLIC GRASPMAP_VERSION="${PROJECT_VERSION}"
  GRASPMAP_PLUGIN_SUBDIR="${GRASPMAP_PLUGIN_SUBDIR}")
