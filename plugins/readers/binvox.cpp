// Reader plugin for binvox files (graspmap/io/binvox.hpp), the thesis's
// intermediate voxel format. The leaf size is fixed by the file (scale / dim).
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>

#include "graspmap/io/binvox.hpp"
#include "graspmap/plugin_abi.h"

#ifndef GRASPMAP_VERSION
#define GRASPMAP_VERSION "unknown"
#endif

namespace {

int report(char* err, size_t err_len, const std::string& message) {
  if (err && err_len > 0) std::snprintf(err, err_len, "%s", message.c_str());
  return GM_ERROR;
}

int read_bv(const char* source, const gm_option* options, size_t option_count, const gm_voxel_sink* sink,
            char* err, size_t err_len) {
  try {
    if (!source || !sink || !sink->set_resolution || !sink->add_box)
      return report(err, err_len, "reader 'binvox': called without a source or a complete sink (host error)");
    if (option_count > 0) {
      const std::string key = options && options[0].key ? options[0].key : "";
      return report(err, err_len, "reader 'binvox' takes no options, got '" + key + "'" +
                                      (key == "leaf" ? ": a binvox file's leaf size is scale / dim, fixed by the file" : "") +
                                      "; remove the option");
    }
    std::ifstream f(source, std::ios::binary);
    if (!f) return report(err, err_len, std::string("cannot open binvox file '") + source + "'");
    std::stringstream ss;
    ss << f.rdbuf();
    graspmap::io::read_binvox(source, ss.str(), *sink);
    return GM_OK;
  } catch (const std::exception& e) {
    return report(err, err_len, e.what());
  } catch (...) {
    return report(err, err_len, std::string("reader 'binvox': unknown error reading '") + source + "'");
  }
}

const gm_reader_api kApi = {sizeof(gm_reader_api), "binvox", "", &read_bv};

const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_READER, "binvox", GRASPMAP_VERSION,
                              "binvox voxel files (the thesis's intermediate format); leaf = scale / dim",
                              &kApi};

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
