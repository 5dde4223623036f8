// --backend reference: the plain, slow sweep the fast one is checked and
// benchmarked against. The grid becomes a liboctomap OcTree and every
// candidate is probed by probe_reference through it (one search per centre
// of each box's bounding range and per ray cell): no brick index, no span
// templates, no score floor, every term counted.
#include <chrono>
#include <memory>

#include "backends/backend.hpp"
#include "backends/host_sweep.hpp"
#include "backends/reference/octree_oracle.hpp"
#include "backends/reference/reference_probe.hpp"

namespace graspmap {

namespace {

struct ReferenceSweep {
  template <class G>
  void operator()(const G& g, const SweepInput& in, SweepResult& r) const {
    const std::unique_ptr<octomap::OcTree> tree = octree_of(g);
    const OctreeOracle oracle{tree.get()};
    const RollTable roll(in.opt.rolls);
    r.seconds_setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - in.start).count();
    const uint32_t nrays = in.setup.rays();
    auto probe_voxel = [&](int64_t v, gm_probes* probes, gm_ray* rays) {
      const uint32_t si = in.voxels[size_t(v)];
      const Vec3 c = voxel_centre(in.surface.voxels[si], g.leaf());
      for (uint32_t k = 0; k < in.opt.rolls; ++k) {
        const Frame f = candidate_frame_cs(c, in.surface.normals[si], in.opt.standoff, roll.cos[k], roll.sin[k]);
        probe_reference(g, in.surface, in.setup, f, oracle, probes[k], rays + size_t(k) * nrays);
      }
      return uint64_t(0);
    };
    sweep_on_host(in, r, 0, 0, [](int64_t) {}, probe_voxel);
  }
};

}  // namespace

const SweepBackend& reference_backend() {
  static const HostBackend<ReferenceSweep> b("reference");
  return b;
}

}  // namespace graspmap
