/* A command module of another build (apps/graspmap/command_module.hpp): its
 * build id differs, so the executable must refuse it before running it. */
__attribute__((visibility("default"))) const char* graspmap_module_build_id(void) { return "0.0.0 another build"; }
