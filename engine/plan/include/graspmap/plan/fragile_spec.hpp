// What a request marks fragile (graspmap/fragile.hpp): material name
// patterns matched against the reader's labels, label files of voxel
// indices, and boxes in metres. Parsed here from the text the command takes,
// resolved to voxels once the target is prepared.
#pragma once

#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap {

struct FragileBox {
  Box box;           // world metres, lo <= hi
  std::string text;  // as given, for the warning that it holds no voxel
};

struct FragileSpec {
  std::vector<std::string> patterns;    // shell-style globs (fnmatch) on the label names
  std::vector<std::string> label_files; // CSV rows i,j,k[,anything]; a first line that is not numbers is a header
  std::vector<FragileBox> boxes;
  bool empty() const { return patterns.empty() && label_files.empty() && boxes.empty(); }
};

// Adds one value: `box:X0,Y0,Z0,X1,Y1,Z1` (a box, corners in either order),
// a path ending in `.csv` (a label file), else comma-separated material
// patterns (`foil_*,dish_*`). Throws one line for a malformed box or an
// empty pattern.
void add_fragile_spec(FragileSpec& spec, const std::string& value);

}  // namespace graspmap
