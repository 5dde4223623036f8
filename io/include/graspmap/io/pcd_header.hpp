// A PCD header check made before PCL's PCDReader sees the file: the reader
// trusts the header and crashes on some malformed ones (a SEGV inside
// pcl::PCDReader::read, found by tests/fuzz/fuzz_cloud.cpp). Checked: only
// PCD keywords before DATA; FIELDS, SIZE, TYPE and COUNT agree in number and
// hold valid entries (sizes 1, 2, 4, 8; types I, U, F); WIDTH, HEIGHT and
// POINTS are plain counts with WIDTH x HEIGHT = POINTS; DATA is ascii, binary
// or binary_compressed, and the body is large enough for the points it
// declares. Throws std::runtime_error naming the file and the line.
#pragma once

#include <string>

namespace graspmap::io {

void check_pcd_header(const std::string& path);

}  // namespace graspmap::io
