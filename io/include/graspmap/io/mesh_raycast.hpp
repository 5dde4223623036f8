// Exact ray casts against a triangle mesh with Embree 3, for depth images of
// meshes (`graspmap depthmap`): the depth of the true surface, not of its
// voxels. Vertices are stored relative to the mesh's bounding-box centre
// (Embree works in float), so metre-sized meshes keep sub-micrometre detail.
#pragma once

#include <memory>

#include "graspmap/core/geometry.hpp"
#include "graspmap/io/mesh.hpp"

namespace graspmap::io {

struct MeshHit {
  bool hit = false;
  double t = 0;  // origin + t * dir is the hit point (dir need not be unit)
};

// Built once (the BVH is committed in the constructor), then cast from any
// number of threads. Throws std::runtime_error when Embree refuses the mesh.
class MeshScene {
 public:
  explicit MeshScene(const TriMesh& mesh);
  ~MeshScene();
  MeshScene(const MeshScene&) = delete;
  MeshScene& operator=(const MeshScene&) = delete;
  // The nearest hit with t > 0, either facing.
  MeshHit cast(const Vec3& origin, const Vec3& dir) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspmap::io
