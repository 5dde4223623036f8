// Reader plugin for binvox files (graspmap/io/binvox.hpp), the thesis's
// intermediate voxel format. The leaf size is fixed by the file (scale / dim).
#include <fstream>
#include <sstream>
#include <string>

#include "graspmap/io/binvox.hpp"
#include "reader_common.hpp"

namespace {

int read_bv(const char* source, const gm_option* options, size_t option_count, const gm_voxel_sink* sink,
            char* err, size_t err_len) {
  return graspmap::readers::guarded_read("binvox", source, sink, err, err_len, [&] {
    graspmap::readers::refuse_options("binvox", options, option_count,
                                      "a binvox file's leaf size is scale / dim, fixed by the file");
    std::ifstream f(source, std::ios::binary);
    if (!f) throw std::runtime_error(std::string("cannot open binvox file '") + source + "'");
    std::stringstream ss;
    ss << f.rdbuf();
    graspmap::io::read_binvox(source, ss.str(), *sink);
  });
}

}  // namespace

GM_DEFINE_READER("binvox", GRASPMAP_VERSION, "binvox", "",
                 "binvox voxel files (the thesis's intermediate format); leaf = scale / dim", &read_bv)
