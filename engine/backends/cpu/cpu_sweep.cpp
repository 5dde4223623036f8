// --backend cpu: the row-span fast path (probe_fast) over the grid's own
// layout, with the brick index, the span templates, the score floor, the
// roll-free body boxes and the surface hash, none of which changes a term.
#include <chrono>
#include <cstdint>
#include <new>
#include <vector>

#include "backends/backend.hpp"
#include "backends/host_sweep.hpp"
#include "graspmap/surface_hash.hpp"

namespace graspmap {

namespace {

// The sweep of one layout.
struct FastSweep {
  template <class G>
  void operator()(const G& g, const SweepInput& in, SweepResult& r) const {
    const Surface& s = in.surface;
    const ProbeSetup& setup = in.setup;
    const SweepOptions& opt = in.opt;
    const uint32_t R = opt.rolls;
    const uint32_t nrays = setup.rays();
    const double h = g.leaf();
    BrickIndex bricks;
    if (setup.needs & GM_NEEDS_BODY) bricks = BrickIndex(g);  // lets body boxes in free space be skipped
    const ScoreFloor floor = opt.exact_terms ? ScoreFloor() : ScoreFloor(in.metrics);
    if (floor.active()) r.settled.assign(r.terms.size(), 0);
    const BrickIndex* bi = bricks.empty() ? nullptr : &bricks;
    // Span templates for the normals many voxels share: planned here (timed
    // as CPU time of the scoring), built by the threads before the sweep.
    const int64_t plan0 = thread_cpu_ns();
    SpanTemplates templates = opt.span_templates ? SpanTemplates(s, in.voxels, setup.boxes, g.shape(), R, opt.standoff,
                                                                 kTemplateMinVoxels, kTemplateMaxRows)
                                                 : SpanTemplates();
    // The jaw rays' hit cells are looked up by hash, not by binary search.
    const SurfaceHash surface_hash = nrays ? SurfaceHash(s) : SurfaceHash();
    const int64_t plan_ns = thread_cpu_ns() - plan0;
    const RollTable roll(R);
    r.seconds_setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - in.start).count();

    auto build_template = [&](int64_t j) {
      if (j == 0 && test_fault("span-template-build")) throw std::bad_alloc();
      templates.build(size_t(j), setup.boxes);
    };
    auto probe_voxel = [&](int64_t v, gm_probes* probes, gm_ray* rays) {
      const uint32_t si = in.voxels[size_t(v)];
      const Vec3 c = voxel_centre(s.voxels[si], h);
      const Frame f0 = candidate_frame_cs(c, s.normals[si], opt.standoff, roll.cos[0], roll.sin[0]);
      // Body boxes free at every roll of this voxel, proven once for all R
      // (not with a score floor: it settles most candidates before their
      // base, and the proof would cost more than it saves; nor when every
      // roll has a span template, which does not use it).
      bool solved_roll = false;
      for (uint32_t k = 0; k < R && !solved_roll; ++k) solved_roll = !templates.at(size_t(v), k);
      FastProbeOptions po;
      po.bricks = bi;
      po.surface_hash = surface_hash.empty() ? nullptr : &surface_hash;
      po.free_body = (R > 1 && !floor.active() && solved_roll) ? roll_free_body(g, setup, f0, bi) : 0;
      po.at = s.voxels[si];
      // The floor pays only where candidates settle (a candidate it does not
      // settle costs more than one pass over every term): roll 0 tries it,
      // and each later roll while the rolls before it settled; after the
      // first that does not, the voxel's other rolls count every term in one
      // pass (neighbouring rolls mostly agree). The choice depends on the
      // voxel alone, so no thread or rank count changes it.
      bool try_floor = floor.active();
      uint64_t templated = 0;
      for (uint32_t k = 0; k < R; ++k) {
        const Frame f = k == 0 ? f0 : candidate_frame_cs(c, s.normals[si], opt.standoff, roll.cos[k], roll.sin[k]);
        po.tpl = templates.at(size_t(v), k);
        templated += bool(po.tpl);
        // A template's floored count never costs more than its full one
        // (its parts are counted in order either way): it always tries.
        po.floor = floor.active() && (try_floor || bool(po.tpl)) ? &floor : nullptr;
        const bool settled = probe_fast(g, s, setup, f, probes[k], rays + size_t(k) * nrays, po);
        if (settled) r.settled[size_t(v) * R + k] = 1;
        try_floor = try_floor && settled;
      }
      return templated;
    };
    sweep_on_host(in, r, plan_ns, int64_t(templates.jobs()), build_template, probe_voxel);
    r.templates = templates.built();
  }
};

}  // namespace

const SweepBackend& cpu_backend() {
  static const HostBackend<FastSweep> b("cpu");
  return b;
}

}  // namespace graspmap
