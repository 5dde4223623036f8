// A PLY header check made before assimp or PCL sees the file. Both trust the
// header: a malformed header line kept assimp's reader busy for many seconds,
// a large element count makes them allocate before reading a byte of the
// body, a first line that only starts with "ply" is still taken for PLY (all
// found by tests/fuzz). Checked: the first line is "ply", every header line
// is a PLY keyword (format, comment, obj_info, element, property,
// end_header), element and property lines are well formed with known types,
// and the declared elements fit in the file's size. Throws std::runtime_error
// naming `what` ("mesh", "cloud") and the file.
#pragma once

#include <string>

namespace graspmap::io {

void check_ply_header(const std::string& path, const std::string& what);

}  // namespace graspmap::io
