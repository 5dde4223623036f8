# File codecs shared by readers, exporters and the app. No scoring here:
# io builds on the core vocabulary (engine/core) alone, never on the engine.
find_package(PNG REQUIRED)  # map pictures and depth images (libpng-dev)
# libcrypto (the inputs' SHA-256, src/sha256.cpp) is linked statically where
# libssl-dev ships libcrypto.a: the shared one costs every run about 2.5 ms of
# page faults at start-up (docs/performance.md, "Start-up"). Else the shared one.
get_filename_component(_crypto_dir "${OPENSSL_CRYPTO_LIBRARY}" DIRECTORY)
find_library(GRASPMAP_LIBCRYPTO_STATIC NAMES libcrypto.a HINTS ${_crypto_dir})
if(GRASPMAP_LIBCRYPTO_STATIC)
  find_package(Threads REQUIRED)
  add_library(graspmap_crypto STATIC IMPORTED)
  set_target_properties(graspmap_crypto PROPERTIES IMPORTED_LOCATION ${GRASPMAP_LIBCRYPTO_STATIC}
    INTERFACE_INCLUDE_DIRECTORIES "${OPENSSL_INCLUDE_DIR}" INTERFACE_LINK_LIBRARIES "Threads::Threads;${CMAKE_DL_LIBS}")
  set(_crypto graspmap_crypto)
else()
  message(STATUS "graspmap: no static libcrypto.a: linked against the shared libcrypto")
  set(_crypto OpenSSL::Crypto)
endif()
file(GLOB GRASPMAP_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(graspmap_io STATIC ${GRASPMAP_IO_SOURCES})
target_include_directories(graspmap_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(graspmap_io SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(graspmap_io PUBLIC graspmap_core ${OCTOMAP_LIBRARIES} nlohmann_json::nlohmann_json ${_crypto}
                      PNG::PNG)

# ---- real targets -----------------------------------------------------------
# Kept out of graspmap_io so that only the mesh and cloud readers (and the
# tests) link assimp, Embree and PCL. io/mesh: assimp loading + Embree
# voxeliser; io/cloud: PCL loading and preprocessing (the only PCL code, one
# translation unit, because PCL headers compile slowly).
file(GLOB GRASPMAP_IO_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mesh/*.cpp)
add_library(graspmap_io_mesh STATIC ${GRASPMAP_IO_MESH_SOURCES})
target_link_libraries(graspmap_io_mesh PUBLIC graspmap_io PRIVATE assimp::assimp embree OpenMP::OpenMP_CXX)
file(GLOB GRASPMAP_IO_CLOUD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cloud/*.cpp)
add_library(graspmap_io_cloud STATIC ${GRASPMAP_IO_CLOUD_SOURCES})
target_include_directories(graspmap_io_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(graspmap_io_cloud PRIVATE ${PCL_DEFINITIONS})
# Only the PCL modules used (PCL_LIBRARIES would add VTK, OpenNI, Qt to the link).
target_link_libraries(graspmap_io_cloud PUBLIC graspmap_io PRIVATE pcl_common pcl_io pcl_filters pcl_kdtree pcl_search pcl_registration)
