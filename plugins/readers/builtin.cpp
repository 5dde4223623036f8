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
#include "reader_common.hpp"

namespace {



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
  return graspmap::readers::guarded_read("builtin", source, sink, err, err_len, [&] {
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
    graspmap::readers::send_resolution(sink, leaf, "builtin", std::to_string(leaf));
    graspmap::io::voxelize_runs(shape, leaf, [&](const graspmap::Index3& min, uint32_t length) {
      graspmap::readers::send_run(sink, min, length, "builtin");
    });
    if (sink->set_info) sink->set_info(sink->host, "shape", shape.description.c_str());
  });
}

}  // namespace

GM_DEFINE_READER("builtin", "1", "", "builtin:",
                 "procedural targets: builtin:satellite, builtin:pyramid, builtin:box[:AxBxC], "
                 "builtin:cylinder[:R:L], builtin:sphere[:R], builtin:boom-array[:L:W:H]; option leaf=METRES (default 0.01)",
                 &read_builtin)
