// Shared by the built-in reader plugins: the call checks, the one-line error
// into the host's buffer (no C++ exception crosses the ABI), sending voxel
// runs through the host's sink, and the entry point. Header only: every
// reader is its own module and keeps these symbols private.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include "graspmap/core/geometry.hpp"
#include "graspmap/plugin_abi.h"
#include "../plugin_common.hpp"

#ifndef GRASPMAP_VERSION
#define GRASPMAP_VERSION "unknown"
#endif

namespace graspmap::readers {

using plugins::put_error;

// Runs `body` (which reads `source` and throws std::exception with one line
// on any failure) for reader `name`, after checking the host's call; every
// exception becomes GM_ERROR and its line in `err`.
template <class F>
int guarded_read(const char* name, const char* source, const gm_voxel_sink* sink, char* err, size_t err_len,
                 F&& body) {
  const std::string who = std::string("reader '") + name + "'";
  try {
    if (!source || !sink || !sink->set_resolution || !sink->add_box)
      throw std::invalid_argument(who + ": called without a source or a complete sink (host error)");
    body();
    return GM_OK;
  } catch (const std::bad_alloc&) {
    put_error(err, err_len, who + ": out of memory reading '" + source + "'; use a coarser leaf");
  } catch (const std::exception& e) {
    put_error(err, err_len, e.what());
  } catch (...) {
    put_error(err, err_len, who + ": unknown error reading '" + (source ? source : "") + "'");
  }
  return GM_ERROR;
}

// For readers whose resolution is fixed by the file: any option is refused,
// and `leaf` with the reason.
inline void refuse_options(const char* name, const gm_option* options, size_t count, const char* why_no_leaf) {
  if (count == 0) return;
  const std::string key = options && options[0].key ? options[0].key : "";
  throw std::invalid_argument(std::string("reader '") + name + "' takes no options, got '" + key + "'" +
                              (key == "leaf" ? std::string(": ") + why_no_leaf : "") + "; remove the option");
}

inline void send_resolution(const gm_voxel_sink* sink, double leaf, const char* name, const std::string& shown) {
  if (sink->set_resolution(sink->host, leaf) != GM_OK)
    throw std::runtime_error(std::string("reader '") + name + "': the host refused the leaf size " + shown + " m");
}

// One run of `length` voxels along x from `min`.
inline void send_run(const gm_voxel_sink* sink, const Index3& min, uint32_t length, const char* name) {
  const int32_t lo[3] = {min.i, min.j, min.k};
  const uint32_t size[3] = {length, 1, 1};
  if (sink->add_box(sink->host, lo, size) != GM_OK)
    throw std::runtime_error(std::string("reader '") + name + "': the host refused a voxel run");
}

}  // namespace graspmap::readers

// The library of one reader: its table, registered by its one exported entry
// point (plugin_abi.h). FN takes read's arguments one by one.
#define GM_DEFINE_READER(NAME, VERSION, EXTENSIONS, PREFIXES, DESCRIPTION, FN)                               \
  namespace {                                                                                                \
  int read_entry(const gm_read_args* a) {                                                                    \
    return (FN)(a->source, a->options, a->option_count, a->sink, a->err, a->err_len);                        \
  }                                                                                                          \
  const gm_reader kReader = {sizeof(gm_reader), NAME, DESCRIPTION, EXTENSIONS, PREFIXES, read_entry};        \
  int register_reader(const gm_registrar* r) { return r->add_reader(r->host, &kReader); }                    \
  const gm_plugin_library_info kReaderLibrary = {GM_ABI_VERSION, NAME, VERSION, register_reader};            \
  GM_PLUGIN_MANIFEST(GM_MANIFEST_READER(NAME, EXTENSIONS, PREFIXES));                                        \
  }                                                                                                          \
  extern "C" GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void) { return &kReaderLibrary; }
