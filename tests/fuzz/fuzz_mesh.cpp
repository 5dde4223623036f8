// Mesh files through the mesh reader's path: io::load_mesh (assimp, with the
// extension GRASPMAP_FUZZ_EXT) and, for a mesh it accepts, io::voxelize_mesh
// at a leaf that keeps the working grid small. Invariants: an accepted mesh
// has finite vertices and in-range triangle indices; voxelising it (one input
// in 8) refuses or gives shell + inside = occupied.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <functional>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/io/mesh.hpp"

using namespace graspmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static fuzz::ScratchFile scratch(GRASPMAP_FUZZ_EXT);
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  io::TriMesh m;
  try {
    m = io::load_mesh(scratch.write(bytes), io::GeometryOptions{});
  } catch (const std::exception&) {
    return 0;
  }
  for (const Vec3& v : m.vertices)
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) fuzz::broken("a non-finite vertex was accepted");
  for (const auto& t : m.triangles)
    for (uint32_t i : t)
      if (i >= m.vertices.size()) fuzz::broken("a triangle index past the vertices was accepted");
  // Voxelising starts an Embree device (tens of milliseconds): only one input
  // in 8, chosen by its bytes so that a rerun takes the same path.
  if (m.triangles.empty() || std::hash<std::string>()(bytes) % 8 != 0) return 0;
  Vec3 lo, hi;
  io::mesh_bounds(m, lo, hi);
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  io::VoxelizeOptions opt;
  opt.leaf = extent > 0 && std::isfinite(extent) ? extent / 16 : 1;
  if (!(opt.leaf > 0) || !std::isfinite(opt.leaf)) return 0;
  try {
    io::VoxelizeStats st = io::voxelize_mesh(m, opt, [](const Index3&, uint32_t len) {
      if (len == 0) fuzz::broken("an empty run");
    });
    if (st.shell + st.inside != st.occupied) fuzz::broken("shell + inside != occupied");
  } catch (const std::exception&) {
  }
  return 0;
}
