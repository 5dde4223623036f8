#include "graspmap/sim/trial_geometry.hpp"

#include <sstream>
#include <stdexcept>
#include <vector>

#include "graspmap/sim/crop.hpp"

namespace graspmap::sim {

namespace trial_geometry_internal {

bool strictly_inside(const Box& b, Vec3 p) {
  return p.x > b.lo.x && p.x < b.hi.x && p.y > b.lo.y && p.y < b.hi.y && p.z > b.lo.z && p.z < b.hi.z;
}

// A body box at most one voxel thick along an axis can lie inside the
// material with no voxel centre strictly inside it: robotiq-2f85's 8 mm pads
// between the centres of 1 cm voxels, or yumi's one-voxel palm with a voxel
// centre on each face. For the test it is widened along that axis to a hair
// over one voxel (the spec's 1e-6 h), away from the region's centre, so that
// a box buried in the material collides while the region's side of a jaw
// stays where it is.
Box widened_to_a_voxel(Box b, const Box& region, double leaf) {
  const double widened = leaf * (1 + 1e-6);
  for (double Vec3::*axis : {&Vec3::x, &Vec3::y, &Vec3::z}) {
    if (b.hi.*axis - b.lo.*axis > leaf * (1 + 1e-9)) continue;
    if (b.lo.*axis + b.hi.*axis >= region.lo.*axis + region.hi.*axis)
      b.hi.*axis = b.lo.*axis + widened;
    else
      b.lo.*axis = b.hi.*axis - widened;
  }
  return b;
}

bool body_overlaps(const CroppedVoxels& crop, double leaf, const Frame& f, const Gripper& g) {
  std::vector<Box> body;
  for (const Box& b : g.body) body.push_back(widened_to_a_voxel(b, g.region(), leaf));
  for (int32_t k = 0; k < crop.size[2]; ++k)
    for (int32_t j = 0; j < crop.size[1]; ++j)
      for (int32_t i = 0; i < crop.size[0]; ++i) {
        if (!crop.at(i, j, k)) continue;
        const Vec3 c = voxel_centre(Index3{crop.min.i + i, crop.min.j + j, crop.min.k + k}, leaf);
        const Vec3 local{local_coord(f.x, f.o, c.x, c.y, c.z), local_coord(f.y, f.o, c.x, c.y, c.z),
                         local_coord(f.z, f.o, c.x, c.y, c.z)};
        for (const Box& b : body)
          if (strictly_inside(b, local)) return true;
      }
  return false;
}

}  // namespace trial_geometry_internal

TrialGeometry trial_geometry(const VoxelRuns& voxels, double leaf, const Frame& candidate,
                             const Gripper& gripper, double radius) {
  const CroppedVoxels crop = crop_voxels(voxels, leaf, candidate.o, radius);
  if (crop.count == 0) {
    std::ostringstream s;
    s << "the crop around the grasp origin (" << candidate.o.x << ", " << candidate.o.y << ", " << candidate.o.z
      << ") holds no occupied voxel within " << radius << " m: nothing to grasp there";
    throw std::runtime_error(s.str());
  }
  TrialGeometry g;
  g.collides = trial_geometry_internal::body_overlaps(crop, leaf, candidate, gripper);
  if (!g.collides) g.boxes = merge_into_boxes(crop);
  return g;
}

}  // namespace graspmap::sim
