// Reader plugin for OctoMap .bt and .ot files: a thin C wrapper over
// graspmap::io::read_octree_file, which validates the bytes before the real
// liboctomap reads them. No C++ exception crosses the ABI.
#include <cstdio>
#include <exception>
#include <string>

#include "graspmap/io/octree_read.hpp"
#include "graspmap/plugin_abi.h"

#ifndef GRASPMAP_VERSION
#define GRASPMAP_VERSION "unknown"
#endif

namespace {

int report(char* err, size_t err_len, const std::string& message) {
  if (err && err_len > 0) std::snprintf(err, err_len, "%s", message.c_str());
  return GM_ERROR;
}

int read_octomap(const char* source, const gm_option* options, size_t option_count,
                 const gm_voxel_sink* sink, char* err, size_t err_len) {
  try {
    if (!source || !sink || !sink->set_resolution || !sink->add_box)
      return report(err, err_len, "reader 'octomap': called without a source or a complete sink (host error)");
    if (option_count > 0) {
      const std::string key = options && options[0].key ? options[0].key : "";
      return report(err, err_len, "reader 'octomap' takes no options, got '" + key + "'" +
                                      (key == "leaf" ? ": an octree's leaf size is its resolution, fixed by the file" : "") +
                                      "; remove the option");
    }
    graspmap::io::read_octree_file(source, *sink);
    return GM_OK;
  } catch (const std::exception& e) {
    return report(err, err_len, e.what());
  } catch (...) {
    return report(err, err_len, std::string("reader 'octomap': unknown error reading '") + source + "'");
  }
}

const gm_reader_api kApi = {sizeof(gm_reader_api), "bt,ot", "", &read_octomap};

const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_READER, "octomap", GRASPMAP_VERSION,
                              "OctoMap OcTree files: .bt (binary) and .ot (OcTree, ColorOcTree), "
                              "read with liboctomap after validation",
                              &kApi};

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
