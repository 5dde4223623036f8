#include "command_module.hpp"

namespace graspmap::app {

int run_command_module(const std::string& name, const void* options) {
  using Run = int (*)(const void*);
  auto run = reinterpret_cast<Run>(
      open_build_module("graspmap_cmd_" + name + ".so", "graspmap " + name, "graspmap_command_run"));
  return run(options);
}

}  // namespace graspmap::app
