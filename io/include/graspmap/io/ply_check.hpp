// A PLY check made before assimp or PCL sees the file. Both trust it: a
// malformed header line kept assimp's reader busy for many seconds, a large
// element count or list length makes them allocate before reading the data,
// a first line that only starts with "ply" is still taken for PLY (all found
// by tests/fuzz). Checked:
//   - the header: the first line is "ply", every line is a PLY keyword
//     (format, comment, obj_info, element, property, end_header), element and
//     property lines are well formed with known types, element names are
//     words, and the declared elements fit in the file's size;
//   - the body, walked once: an ascii body holds one element instance a line
//     (as both readers read it), numbers only, each list's length within its
//     count type and equal to the numbers that follow it on the line; a
//     binary body holds every instance, each list's length read from the file.
// Throws std::runtime_error naming `what` ("mesh", "cloud") and the file.
#pragma once

#include <string>

namespace graspmap::io {

void check_ply_file(const std::string& path, const std::string& what);

}  // namespace graspmap::io
