#include "command_module.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

#include "graspmap/plugin_host.hpp"

namespace graspmap::app {

namespace {

std::string module_path(const std::string& name) {
  return executable_dir() + "/../" GRASPMAP_MODULE_SUBDIR "/graspmap_cmd_" + name + ".so";
}

const char* const kRebuild = "rebuild (scripts/build.sh) or reinstall graspmap";

[[noreturn]] void refuse(const std::string& name, const std::string& path, const std::string& why,
                         const std::string& remedy = kRebuild) {
  throw std::runtime_error("graspmap " + name + " runs in the module " + path + ", which " + why + "; " + remedy);
}

}  // namespace

int run_command_module(const std::string& name, const void* options) {
  const std::string path = module_path(name);
  const std::string unsafe = writable_by_others(path, false);
  if (!unsafe.empty()) refuse(name, path, "is refused", unsafe);
  if (::access(path.c_str(), F_OK) != 0) refuse(name, path, "is missing");
  // Never closed: the module's static objects and OpenMP threads live until exit.
  void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!module) {
    const char* why = dlerror();
    refuse(name, path, std::string("could not be opened (") + (why ? why : "unknown reason") + ")");
  }
  using BuildId = const char* (*)();
  using Run = int (*)(const void*);
  auto build_id = reinterpret_cast<BuildId>(dlsym(module, "graspmap_command_build_id"));
  if (!build_id) refuse(name, path, "is not a graspmap command module");
  const char* built = build_id();
  if (std::strcmp(built, GRASPMAP_COMMAND_BUILD_ID) != 0)
    refuse(name, path, std::string("belongs to another build (") + built + "; this command: " +
                           GRASPMAP_COMMAND_BUILD_ID + ")");
  auto run = reinterpret_cast<Run>(dlsym(module, "graspmap_command_run"));
  if (!run) refuse(name, path, "is not a graspmap command module");
  return run(options);
}

}  // namespace graspmap::app
