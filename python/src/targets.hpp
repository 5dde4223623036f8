// What `target=` may be in Python: a path or builtin: source as on the
// command line, a bool occupancy array (X, Y, Z) with its leaf and origin, or
// an (N, 3) point cloud with a leaf, read by the cloud reader.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "graspmap/plan/target_sources.hpp"

namespace graspmap::python {

// A temporary folder removed with its files when the last copy goes.
class ScratchFolder {
 public:
  ScratchFolder();
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct PythonTarget {
  TargetSources sources;
  std::vector<std::string> files;         // the files it names (for FileNotFoundError)
  std::shared_ptr<ScratchFolder> scratch;  // holds a point cloud's file while it is read
};

// `leaf` NaN: none given. `origin` (may be None): the minimum corner of an
// occupancy array's voxel [0, 0, 0], in metres. Throws ValueError for an array
// of another shape or type, a point cloud without a leaf, an origin off the lattice.
PythonTarget python_target(const pybind11::object& target, double leaf, const pybind11::object& origin,
                           const std::vector<std::string>& reader_options);

// The occupied voxels of a target as an occupancy array: (array, leaf, origin).
pybind11::tuple occupancy_of(const VoxelSet& set);

}  // namespace graspmap::python
