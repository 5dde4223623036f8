# An out-of-tree graspmap plugin library (two metrics), built against an installed graspmap:
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/graspmap/is/installed
#   cmake --build build
#   graspmap plugins --plugin-dir build          # lists region-fill and region-void
#   graspmap plan --target builtin:box --metric region-fill --plugin-dir build
#
# `cmake --install build` copies the plugin next to graspmap's own plugins
# (GRASPMAP_PLUGIN_DIR), where every graspmap run finds it without --plugin-dir.
cmake_minimum_required(VERSION 3.20)
project(example_metric VERSION 1.0.0 LANGUAGES C)

find_package(graspmap 0.1 REQUIRED)

# A MODULE library named region_fill.so, linked to graspmap::plugin_api
# (plugin_abi.h and scoring.h), hidden symbols except the entry point,
# compiled with -ffp-contract=off like the engine.
graspmap_add_plugin(region_fill region_fill.c)

install(TARGETS region_fill LIBRARY DESTINATION "${GRASPMAP_PLUGIN_DIR}")
