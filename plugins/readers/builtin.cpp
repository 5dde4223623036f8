// Reader plugin for the built-in targets ("builtin:satellite", "builtin:box:...",
// see io/include/graspmap/io/builtin_shapes.hpp): the shapes are generated in
// code, so `graspmap plan` has a real target on a machine with no data files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>

#include "graspmap/io/builtin_shapes.hpp"
#include "graspmap/plugin_abi.h"

namespace {

void write_error(char* err, size_t err_len, const std::string& msg) {
  if (err == nullptr || err_len == 0) return;
  size_t n = std::min(msg.size(), err_len - 1);
  std::memcpy(err, msg.data(), n);
  err[n] = '\0';
}

// A failure reported by the host through the sink: stop, keep its words.
struct SinkError {
  std::string what;
};

double parse_leaf(const char* value) {
  std::string v = value ? value : "";
  char* end = nullptr;
  double leaf = v.empty() ? 0 : std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(leaf) || !(leaf > 0))
    throw std::invalid_argument("builtin reader: option leaf='" + v +
                                "' must be a finite number of metres > 0 (default 0.01)");
  return leaf;
}

int read_builtin(const char* source, const gm_option* options, size_t option_count,
                 const gm_voxel_sink* sink, char* err, size_t err_len) {
  try {
    if (source == nullptr || sink == nullptr || sink->set_resolution == nullptr || sink->add_box == nullptr)
      throw std::invalid_argument("builtin reader: called without a source or a complete voxel sink");
    double leaf = 0.01;
    for (size_t o = 0; o < option_count; ++o) {
      const char* key = options[o].key ? options[o].key : "";
      if (std::strcmp(key, "leaf") == 0) leaf = parse_leaf(options[o].value);
      else throw std::invalid_argument(std::string("builtin reader: unknown option '") + key +
                                       "' (accepted: leaf=METRES)");
    }
    graspmap::io::Shape shape = graspmap::io::builtin_shape(source);
    // Refuse before the host hears of the resolution, so a refusal leaves it untouched.
    graspmap::io::check_leaf(shape, leaf);
    if (sink->set_resolution(sink->host, leaf) != GM_OK) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "builtin reader: the host refused the leaf size %g m", leaf);
      throw std::runtime_error(buf);
    }
    graspmap::io::voxelize_runs(shape, leaf, [&](const graspmap::Index3& min, uint32_t length) {
      const int32_t lo[3] = {min.i, min.j, min.k};
      const uint32_t size[3] = {length, 1, 1};
      if (sink->add_box(sink->host, lo, size) != GM_OK)
        throw SinkError{"builtin reader: the host refused a voxel run of " + std::string(source)};
    });
    if (sink->set_info) sink->set_info(sink->host, "shape", shape.description.c_str());
    return GM_OK;
  } catch (const SinkError& e) {
    write_error(err, err_len, e.what);
  } catch (const std::exception& e) {
    write_error(err, err_len, e.what());
  } catch (...) {
    write_error(err, err_len, "builtin reader: unexpected internal error");
  }
  return GM_ERROR;
}

const gm_reader_api kApi = {sizeof(gm_reader_api), "", "builtin:", read_builtin};

const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_READER, "builtin", "1",
                              "procedural targets: builtin:satellite, builtin:box[:AxBxC], "
                              "builtin:cylinder[:R:L], builtin:sphere[:R]; option leaf=METRES (default 0.01)",
                              &kApi};

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
