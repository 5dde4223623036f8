# File codecs shared by readers, exporters and the app. No scoring here.
file(GLOB GRASPMAP_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(graspmap_io STATIC ${GRASPMAP_IO_SOURCES})
target_include_directories(graspmap_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(graspmap_io PUBLIC graspmap_engine ${OCTOMAP_LIBRARIES} nlohmann_json::nlohmann_json OpenSSL::Crypto)
