#include "graspmap/build_module.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

#include "graspmap/plugin_host.hpp"

namespace graspmap {

namespace {

const char* const kRebuild = "rebuild (scripts/build.sh) or reinstall graspmap";

[[noreturn]] void refuse(const std::string& what, const std::string& path, const std::string& why,
                         const std::string& remedy = kRebuild) {
  throw std::runtime_error(what + " runs in the module " + path + ", which " + why + "; " + remedy);
}

}  // namespace

void* open_build_module(const std::string& file, const std::string& what, const char* entry) {
  const std::string path = executable_dir() + "/../" GRASPMAP_MODULE_SUBDIR "/" + file;
  const std::string unsafe = writable_by_others(path, false);
  if (!unsafe.empty()) refuse(what, path, "is refused", unsafe);
  if (::access(path.c_str(), F_OK) != 0) refuse(what, path, "is missing");
  void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!module) {
    const char* why = dlerror();
    refuse(what, path, std::string("could not be opened (") + (why ? why : "unknown reason") + ")");
  }
  using BuildId = const char* (*)();
  auto build_id = reinterpret_cast<BuildId>(dlsym(module, "graspmap_module_build_id"));
  if (!build_id) refuse(what, path, "is not a graspmap module");
  const char* built = build_id();
  if (std::strcmp(built, GRASPMAP_MODULE_BUILD_ID) != 0)
    refuse(what, path, std::string("belongs to another build (") + built + "; this one: " +
                           GRASPMAP_MODULE_BUILD_ID + ")");
  void* symbol = dlsym(module, entry);
  if (!symbol) refuse(what, path, std::string("is not a graspmap module (no ") + entry + ")");
  return symbol;
}

}  // namespace graspmap
