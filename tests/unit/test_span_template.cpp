// Span templates (span_template.hpp): a candidate counted through its
// orientation's template has the solved path's terms, bit for bit, and an
// orientation with a centre on a face gets no template.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "graspmap/io/builtin_shapes.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/span_template.hpp"
#include "graspmap/sweep.hpp"
#include "graspmap/target.hpp"
#include "plugin_test_util.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

PluginRegistry& registry() { return test::builtin_registry(); }

std::vector<uint32_t> every_voxel(const Surface& s, uint32_t step = 1) {
  std::vector<uint32_t> v;
  for (uint32_t i = 0; i < s.voxels.size(); i += step) v.push_back(i);
  return v;
}

// The half-width `half` with half + eps == 4 h in double, eps = 1e-6 h: a
// face there passes through the centres 4 voxels away.
double half_on_lattice(double h) {
  const double eps = 1e-6 * h, four = 4 * h;
  double half = four - eps;
  while (half + eps < four) half = std::nextafter(half, 1.0);
  while (half + eps > four) half = std::nextafter(half, 0.0);
  return half;
}

// A slab far from the origin, voxels [1000, 1300] x [1000, 1010] x [1000,
// 1012] of leaf h, and its top face's voxels with the normal exactly
// (0, -1, 0) (set by hand: the tests are about the frame, not the estimator).
struct TopFace {
  PreparedTarget target;
  Surface face;
};
TopFace top_face(double h, const Gripper& g) {
  TopFace t{prepare_target(test::voxel_block(h, {1000, 1000, 1000}, {1300, 1010, 1012}), g, 0, NormalParams{}, 2),
            {}};
  const Surface& all = t.target.surface;
  for (size_t i = 0; i < all.voxels.size(); ++i)
    if (all.voxels[i].j == 1010) {
      t.face.voxels.push_back(all.voxels[i]);
      t.face.keys.push_back(all.keys[i]);
      t.face.normals.push_back({0.0, -1.0, 0.0});
    }
  return t;
}

}  // namespace

// Every candidate that has a template, counted both ways: every term equal
// without a floor; with M7's floor, the same settled candidates, the exact
// region counts, and every term equal where the floor does not settle.
// Templates used through a row symmetry (the box's corners, the cylinder's
// rim) are among them, and a gripper that is not mirror-symmetric gets
// only the mappings its boxes allow.
TEST(SpanTemplate, TemplatedTermsAreTheSolvedPath) {
  struct Case {
    const char* name;
    VoxelSet set;
    const char* gripper;
    double standoff;
    double share;         // of the candidates, at least, that templates carry
    double mapped = 0;    // of the candidates, at least, carried by a mapped template
    double thicker = 0;   // one jaw pad this much thicker (no mirror symmetry in x)
  };
  const double h8 = 0.0835 / 8, h16 = 0.0835 / 16;
  std::vector<Case> cases;
  cases.push_back({"satellite W/8", io::voxelize(io::builtin_shape("builtin:satellite"), h8), "robotiq-2f85", 0, 0.6});
  cases.push_back({"ball and plate W/16, standoff",
                   test::voxels_where(h16, {-24, -24, -24}, {24, 24, 24},
                                      [](const Vec3& p) {
                                        return p.x * p.x + p.y * p.y + p.z * p.z < 0.08 * 0.08 ||
                                               (std::fabs(p.x) < 0.02 && std::fabs(p.y) < 0.12 && std::fabs(p.z) < 0.03);
                                      }),
                   "robotiq-2f85", 0.004, 0.01});
  // Far from the origin: coordinates of about 40 m, where the exact test's
  // rounding is largest.
  cases.push_back({"cylinder far away, simple",
                   test::voxels_where(h8, {3800, -20, -20}, {3840, 20, 20},
                                      [](const Vec3& p) { return p.y * p.y + p.z * p.z < 0.12 * 0.12; }),
                   "simple", 0, 0.5});
  cases.push_back({"box W/8", io::voxelize(io::builtin_shape("builtin:box:0.3x0.2x0.1"), h8), "robotiq-2f85", 0,
                   0.9, 0.1});
  cases.push_back({"cylinder W/8", io::voxelize(io::builtin_shape("builtin:cylinder:0.1:0.3"), h8),
                   "robotiq-2f85", 0, 0.7, 0.1});
  cases.push_back({"box W/8, one jaw pad thicker", io::voxelize(io::builtin_shape("builtin:box:0.3x0.2x0.1"), h8),
                   "robotiq-2f85", 0, 0.6, 0.05, 0.006});
  const std::vector<SelectedMetric> m7 = select_metrics(registry(), "7", {});
  const ScoreFloor floor(m7);
  uint64_t templated_all = 0, settled_all = 0;
  for (Case& c : cases) {
    SCOPED_TRACE(c.name);
    Gripper g = gripper_preset(c.gripper, c.set.leaf);
    g.body.front().hi.x += c.thicker;
    PreparedTarget t = prepare_target(std::move(c.set), g, 0, NormalParams{}, 2);
    const ProbeSetup setup = make_probe_setup(g, t.leaf, metric_needs(m7));
    const std::vector<uint32_t> voxels = every_voxel(t.surface);
    const uint32_t R = 4;
    SpanTemplates tpl(t.surface, voxels, setup.boxes, t.grid.shape(), R, c.standoff, 2, kTemplateMaxRows);
    for (size_t j = 0; j < tpl.jobs(); ++j) tpl.build(j, setup.boxes);
    ASSERT_GT(tpl.built(), 0u);
    uint64_t templated = 0, settled = 0, mapped = 0;
    t.grid.visit([&](const auto& grid) {
      const BrickIndex bricks(grid);
      std::vector<gm_ray> rays(setup.rays());
      for (size_t v = 0; v < voxels.size(); ++v) {
        const uint32_t si = voxels[v];
        for (uint32_t k = 0; k < R; ++k) {
          const TemplateRef tp = tpl.at(v, k);
          if (!tp) continue;
          ++templated;
          const RowSymmetry& y = tp.sym;
          mapped += y.sx < 0 || y.sy < 0 || y.sz < 0 || y.swap;
          const Frame f = candidate_frame(voxel_centre(t.surface.voxels[si], t.leaf), t.surface.normals[si],
                                          c.standoff, k, R);
          gm_probes a, b;
          FastProbeOptions solved(&bricks), spans(&bricks);
          spans.through(tp, t.surface.voxels[si]);
          probe_fast(grid, t.surface, setup, f, a, rays.data(), spans);
          probe_fast(grid, t.surface, setup, f, b, rays.data(), solved);
          ASSERT_TRUE(terms_of(a) == terms_of(b)) << "voxel " << si << " roll " << k;
          solved.floor = spans.floor = &floor;
          const bool sa = probe_fast(grid, t.surface, setup, f, a, rays.data(), spans);
          const bool sb = probe_fast(grid, t.surface, setup, f, b, rays.data(), solved);
          ASSERT_EQ(sa, sb) << "voxel " << si << " roll " << k;
          ASSERT_EQ(a.region_total, b.region_total);
          ASSERT_EQ(a.region_occupied, b.region_occupied);
          if (!sa) {
            ASSERT_TRUE(terms_of(a) == terms_of(b)) << "voxel " << si << " roll " << k;
          }
          settled += sa;
        }
      }
    });
    EXPECT_GT(double(templated), c.share * double(voxels.size() * R));
    EXPECT_GE(double(mapped), c.mapped * double(voxels.size() * R));
    templated_all += templated;
    settled_all += settled;
  }
  // Both floor outcomes occur among the templated candidates.
  EXPECT_GT(settled_all, 0u);
  EXPECT_LT(settled_all, templated_all);
}

// The sweep with and without templates: the same bits of every score and
// every term, for any thread count; templates do carry candidates.
TEST(SpanTemplate, SweepIsTheSameWithAndWithoutTemplates) {
  const double h = 0.0835 / 8;
  const Gripper g = gripper_preset("robotiq-2f85", h);
  PreparedTarget t =
      prepare_target(io::voxelize(io::builtin_shape("builtin:box:0.3x0.2x0.1"), h), g, 0, NormalParams{}, 2);
  const std::vector<uint32_t> voxels = every_voxel(t.surface);
  for (const char* list : {"1", "7", "1,5,7"}) {
    SCOPED_TRACE(list);
    const std::vector<SelectedMetric> metrics = select_metrics(registry(), list, {});
    const ProbeSetup setup = make_probe_setup(g, t.leaf, metric_needs(metrics));
    SweepOptions o;
    for (bool exact : {false, true}) {
      o.exact_terms = exact;
      o.span_templates = false;
      o.threads = 1;
      const SweepResult solved = run_sweep(t.grid, t.surface, setup, metrics, voxels, o);
      o.span_templates = true;
      o.threads = 2;
      const SweepResult with = run_sweep(t.grid, t.surface, setup, metrics, voxels, o);
      EXPECT_EQ(solved.templated, 0u);
      EXPECT_GT(with.templated, with.candidates() / 8);
      EXPECT_GT(with.templates, 0u);
      for (size_t m = 0; m < metrics.size(); ++m)
        ASSERT_EQ(std::memcmp(with.scores[m].data(), solved.scores[m].data(), solved.scores[m].size() * 8), 0);
      // A templated candidate always tries the floor (the solved path not
      // after a roll it did not settle): it may settle more, never fewer.
      ASSERT_EQ(with.settled.size(), solved.settled.size());
      for (size_t q = 0; q < solved.settled.size(); ++q) ASSERT_GE(with.settled[q], solved.settled[q]) << q;
      for (size_t q = 0; q < solved.terms.size(); ++q) {
        if (!with.settled.empty() && with.settled[q]) {
          ASSERT_EQ(with.terms[q].region_total, solved.terms[q].region_total);
          ASSERT_EQ(with.terms[q].region_occupied, solved.terms[q].region_occupied);
        } else {
          ASSERT_TRUE(with.terms[q] == solved.terms[q]) << q;
        }
      }
    }
  }
}

// A region whose widened face passes through lattice centres: whether such
// a centre is inside depends on the rounding at each voxel (the exact
// path's region total changes along a row of voxels), so no template may
// stand for them: the orientation is refused, and every candidate is solved.
TEST(SpanTemplate, CentreOnAFaceRefusesTheTemplate) {
  const double h = 0.01;
  // W/2 + eps == 4 h in double: the centres 4 voxels away in x lie on the face.
  const double half = half_on_lattice(h);
  ASSERT_EQ(half + 1e-6 * h, 4 * h);
  Gripper on_face{"on-face", "test", 2 * half, 0.035, 0.019, {}};
  // The same gripper with its face away from the lattice.
  Gripper clear{"clear", "test", 2 * (half - 0.3 * h), 0.035, 0.019, {}};
  TopFace top = top_face(h, clear);
  const PreparedTarget& t = top.target;
  const Surface& s = top.face;
  ASSERT_GT(s.voxels.size(), 1000u);
  const std::vector<SelectedMetric> m1 = select_metrics(registry(), "1", {});
  for (const Gripper* g : {&on_face, &clear}) {
    SCOPED_TRACE(g->name);
    const ProbeSetup setup = make_probe_setup(*g, h, metric_needs(m1));
    const std::vector<uint32_t> voxels = every_voxel(s);
    SpanTemplates tpl(s, voxels, setup.boxes, t.grid.shape(), 1, 0, 2, kTemplateMaxRows);
    ASSERT_EQ(tpl.jobs(), 1u);
    tpl.build(0, setup.boxes);
    std::set<uint32_t> totals;
    t.grid.visit([&](const auto& grid) {
      std::vector<gm_ray> rays(1);
      for (size_t v = 0; v < voxels.size(); ++v) {
        const Frame f = candidate_frame(voxel_centre(s.voxels[v], h), s.normals[v], 0, 0, 1);
        gm_probes p;
        probe_fast(grid, s, setup, f, p, rays.data());
        totals.insert(p.region_total);
        if (const TemplateRef tp = tpl.at(v, 0)) {
          gm_probes q;
          probe_fast(grid, s, setup, f, q, rays.data(), FastProbeOptions().through(tp, s.voxels[v]));
          ASSERT_TRUE(terms_of(p) == terms_of(q)) << v;
        }
      }
    });
    if (g == &on_face) {
      EXPECT_GT(totals.size(), 1u) << "the rounding decides some centres";
      EXPECT_EQ(tpl.built(), 0u);
      EXPECT_FALSE(tpl.at(0, 0));
    } else {
      EXPECT_EQ(totals.size(), 1u);
      EXPECT_EQ(tpl.built(), 1u);
    }
  }
}

// A sweep's templates hold the region and the jaws; the late parts, added on
// first need, are exactly the rows the whole template has after them.
TEST(SpanTemplate, LatePartsAreTheWholeTemplatesRows) {
  const double h = 0.0835 / 8;
  const Gripper g = gripper_preset("robotiq-2f85", h);
  PreparedTarget t = prepare_target(io::voxelize(io::builtin_shape("builtin:satellite"), h), g, 0, NormalParams{}, 2);
  const ProbeSetup setup = make_probe_setup(g, h, uint32_t(GM_NEEDS_REGION | GM_NEEDS_BODY));
  size_t compared = 0;
  for (size_t v = 0; v < t.surface.voxels.size(); v += 997)
    for (uint32_t k = 0; k < 4; ++k) {
      const Frame f = candidate_frame(Vec3{0, 0, 0}, t.surface.normals[v], 0, k, 4);
      SpanTemplate whole, part;
      const bool ok = build_span_template(setup.boxes, f.x, f.y, f.z, Vec3{0, 0, 0}, 1e-11, whole);
      if (!build_span_template(setup.boxes, f.x, f.y, f.z, Vec3{0, 0, 0}, 1e-11, part, true)) {
        EXPECT_FALSE(ok);
        continue;
      }
      ASSERT_EQ(whole.early, whole.nparts());
      ASSERT_LT(part.early, part.nparts()) << "robotiq-2f85 has boxes behind its jaws";
      ASSERT_EQ(part.late.v.load(), 0);
      ASSERT_EQ(complete_span_template(part), ok);
      if (!ok) continue;
      ++compared;
      ASSERT_EQ(part.region_total, whole.region_total);
      ASSERT_EQ(part.region_end, whole.region_end);
      const uint32_t base = whole.part[part.early - 1].end;
      ASSERT_EQ(part.rows.size(), base);
      ASSERT_TRUE(std::equal(part.rows.begin(), part.rows.end(), whole.rows.begin(),
                             [](const SpanRow& a, const SpanRow& b) { return std::memcmp(&a, &b, sizeof a) == 0; }));
      ASSERT_EQ(part.late_rows.size(), whole.rows.size() - base);
      ASSERT_TRUE(std::equal(part.late_rows.begin(), part.late_rows.end(), whole.rows.begin() + base,
                             [](const SpanRow& a, const SpanRow& b) { return std::memcmp(&a, &b, sizeof a) == 0; }));
      for (uint32_t p = 0; p < whole.nparts(); ++p) {
        ASSERT_EQ(part.part[p].end + (p < part.early ? 0 : base), whole.part[p].end) << p;
        ASSERT_EQ(part.part[p].bricks, whole.part[p].bricks);
        for (int a = 0; a < 3; ++a) {
          ASSERT_EQ(part.part[p].lo[a], whole.part[p].lo[a]);
          ASSERT_EQ(part.part[p].hi[a], whole.part[p].hi[a]);
          // The late boxes' pre-test range holds every late part.
          if (p >= part.early && whole.part[p].lo[a] <= whole.part[p].hi[a]) {
            ASSERT_LE(part.late_lo[a], whole.part[p].lo[a]);
            ASSERT_GE(part.late_hi[a], whole.part[p].hi[a]);
          }
        }
      }
    }
  EXPECT_GT(compared, 100u);
}

// A box behind the jaws (not level with the region) whose faces pass
// through lattice centres, deep in the material: the first build (region
// and jaws) stands, the late parts are refused, and every candidate that
// needs them gets the solved path's terms, although the rounding at each
// voxel changes its collisions.
TEST(SpanTemplate, RefusedLatePartsLeaveTheSolvedPath) {
  const double h = 0.01;
  const double half = half_on_lattice(h);
  ASSERT_EQ(half + 1e-6 * h, 4 * h);
  const double W = 2 * (half - 0.3 * h), D = 0.035, T = 0.019;
  Gripper g{"late-on-face", "test", W, D, T, {}};
  g.body.push_back({{W / 2, 0, -T / 2}, {W / 2 + h, D, T / 2}});    // jaws, level with the region
  g.body.push_back({{-W / 2 - h, 0, -T / 2}, {-W / 2, D, T / 2}});
  g.body.push_back({{-half, D + h, -T / 2}, {half, D + 3 * h, T / 2}});  // beyond them, faces on the lattice
  TopFace top = top_face(h, g);
  const PreparedTarget& t = top.target;
  const Surface& s = top.face;
  ASSERT_GT(s.voxels.size(), 1000u);
  const std::vector<SelectedMetric> m1 = select_metrics(registry(), "1", {});
  const ProbeSetup setup = make_probe_setup(g, h, metric_needs(m1));
  ASSERT_EQ(setup.boxes.jaws, 3u);
  const std::vector<uint32_t> voxels = every_voxel(s);
  SpanTemplates tpl(s, voxels, setup.boxes, t.grid.shape(), 1, 0, 2, kTemplateMaxRows);
  ASSERT_EQ(tpl.jobs(), 1u);
  tpl.build(0, setup.boxes);
  ASSERT_EQ(tpl.built(), 1u) << "the region and the jaws are clear of the lattice";
  const TemplateRef tp = tpl.at(0, 0);
  ASSERT_TRUE(tp);
  std::set<uint32_t> collisions;
  t.grid.visit([&](const auto& grid) {
    std::vector<gm_ray> rays(1);
    for (size_t v = 0; v < voxels.size(); ++v) {
      const Frame f = candidate_frame(voxel_centre(s.voxels[v], h), s.normals[v], 0, 0, 1);
      gm_probes p, q;
      probe_fast(grid, s, setup, f, p, rays.data());
      probe_fast(grid, s, setup, f, q, rays.data(), FastProbeOptions().through(tp, s.voxels[v]));
      ASSERT_TRUE(terms_of(p) == terms_of(q)) << v;
      collisions.insert(p.collisions);
    }
  });
  EXPECT_EQ(tp.t->late.v.load(), 3) << "the late part was refused";
  EXPECT_GT(collisions.size(), 1u) << "the rounding decides some centres of the late box";
}
