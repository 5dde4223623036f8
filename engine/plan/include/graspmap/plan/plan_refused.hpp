// What the plan facade refuses, in its own terms and with the values: the
// caller words each for its user (the command line names its flags there).
#pragma once

#include <stdexcept>
#include <string>

#include "graspmap/core/geometry.hpp"

namespace graspmap {

// A request that cannot be run as given. what() says why in the facade's
// terms; `subject` is the value concerned (a reader's name, an option).
class PlanRefused : public std::runtime_error {
 public:
  enum class Reason {
    LeafAndVoxelCount,             // both a leaf size and a voxel count
    ScaleNotPositive,              // the scale is not a finite number > 0
    ReaderNeedsLeaf,               // subject: the reader, which voxelises and got no leaf rule
    VoxelCountOfSeveralSources,    // a voxel count would give each source its own leaf
    ReaderOptionNotKeyValue,       // subject: the option as given
    RegistrationNeedsTwoSources,   // registration of fewer than two views
    RegistrationNeedsClouds,       // subject: the reader of the first source
    NoSurfaceVoxel,                // the target has none
    NoSurfaceVoxelInRoi,           // none lies inside the region of interest
    NoCandidateAfterFilters,       // the approach cone and reach sphere leave no candidate
  };
  PlanRefused(Reason reason, std::string subject = "");
  Reason reason() const { return reason_; }
  const std::string& subject() const { return subject_; }

 private:
  Reason reason_;
  std::string subject_;
};

// The point of a one-voxel request lies outside the target's grid [lo, hi)
// (the occupied voxels grown by the gripper's margin), in metres.
struct PointOutsideGrid : std::runtime_error {
  PointOutsideGrid(const Vec3& lo, const Vec3& hi);
  Vec3 lo, hi;
};

// The point of a one-voxel request is in no surface voxel; `nearest` is the
// centre of the nearest one.
struct PointNotOnSurface : std::runtime_error {
  explicit PointNotOnSurface(const Vec3& nearest);
  Vec3 nearest;
};

}  // namespace graspmap
