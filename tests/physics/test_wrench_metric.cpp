// The wrench metric (id 8, docs/metrics.md), scored through its plugin as
// the engine calls it (PluginRegistry, select_metrics, the score callback
// with hand-built probes and contact geometry): a symmetric squeeze of a box
// through its centre of mass against an epsilon found here by brute force
// over every hyperplane through six wrenches (no Qhull), the same squeeze off
// the centre of mass, one jaw alone, relabelled contacts and a rotated scene;
// with gws_linf=1 the L-infinity space's score, its limit, its squeeze off the
// centre of mass and its rotated scene. Skipped where the plugin was not built
// (no Qhull).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "graspmap/metric_set.hpp"
#include "graspmap/plugin_abi.h"
#include "plugin_test_util.hpp"

using namespace graspmap;

namespace {

using V3 = std::array<double, 3>;
using W6 = std::array<double, 6>;

constexpr double kLeaf = 0.01;

// A scene: surface voxels with their inward normals, one candidate frame,
// the centre of mass, and each jaw ray's hit voxel (-1: a miss).
struct Scene {
  std::vector<int32_t> voxels;   // 3 per surface voxel
  std::vector<double> normals;   // 3 per surface voxel
  gm_frame frame{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  V3 com{0, 0, 0};
  double gyration = 0.1;
  std::vector<int> left, right;  // per ray pair: the hit surface voxel of each side
  uint32_t add(int32_t i, int32_t j, int32_t k, V3 n) {
    voxels.insert(voxels.end(), {i, j, k});
    normals.insert(normals.end(), n.begin(), n.end());
    return uint32_t(voxels.size() / 3 - 1);
  }
};

// The symmetric squeeze: a box whose faces x = -/+ 5 h are touched on a 2 x 2
// patch of voxels each, the voxel centres at y, z = -/+ 1.5 h about the centre
// of mass (0, 0, 0); the jaws close along x.
Scene squeeze() {
  Scene s;
  for (int32_t j : {-2, 1})
    for (int32_t k : {-2, 1}) {
      s.left.push_back(int(s.add(-5, j, k, {1, 0, 0})));
      s.right.push_back(int(s.add(4, j, k, {-1, 0, 0})));
    }
  return s;
}

struct Scored {
  double score = 0, epsilon = 0, contacts = 0;
};

const LoadedPlugin* wrench_plugin() {
  for (const LoadedPlugin& p : test::builtin_registry().plugins())
    if (p.kind == PluginKind::metric && std::string(p.name) == "wrench") return &p;
  return nullptr;
}

// `refusal`, when given, receives the plugin's one-line error instead of a
// failed expectation.
Scored score(const Scene& s, const std::vector<std::string>& params = {}, uint32_t collisions = 0,
             std::string* refusal = nullptr) {
  PluginRegistry& reg = test::builtin_registry();
  const std::vector<SelectedMetric> m = select_metrics(reg, "wrench", params);
  std::vector<gm_ray> rays;
  gm_probes p{};
  p.region_total = 100;
  p.region_occupied = 40;
  p.collisions = collisions;
  for (size_t q = 0; q < std::max(s.left.size(), s.right.size()); ++q)
    for (int side = 0; side < 2; ++side) {
      const std::vector<int>& hits = side == 0 ? s.left : s.right;
      gm_ray r{};
      if (q < hits.size() && hits[q] >= 0) {
        r.hit = r.has_normal = 1;
        r.surface_index = uint32_t(hits[q]);
        ++p.hits;
        ++p.hits_with_normal;
        ++(side == 0 ? p.hits_left : p.hits_right);
      }
      rays.push_back(r);
    }
  p.rays = uint32_t(rays.size());
  p.ray = rays.data();
  gm_metric_context ctx{kLeaf, 0.1, 0.04, 0.02, p.rays / 2, p.rays / 2, 1};
  gm_contact_geometry g{};
  g.struct_size = sizeof g;
  g.frames = &s.frame;
  g.surface_voxels = s.voxels.data();
  g.surface_normals = s.normals.data();
  g.surface_count = s.voxels.size() / 3;
  std::copy(s.com.begin(), s.com.end(), g.centre_of_mass);
  g.radius_of_gyration = s.gyration;
  double out = -1, terms[2] = {-1, -1};
  std::vector<double> scratch(rays.size() + 2);
  char err[256] = "";
  const gm_score_args a{sizeof(gm_score_args), m[0].values.data(), &ctx, &p, 1, &out, scratch.data(), err, sizeof err, &g, terms};
  const int status = m[0].plugin->score(a);
  if (refusal)
    *refusal = status == GM_OK ? "" : err;
  else
    EXPECT_EQ(status, GM_OK) << err;
  return {out, terms[0], terms[1]};
}

// ---- the test's own reading of docs/metrics.md, and a brute-force epsilon --

V3 cross(V3 a, V3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }

std::vector<W6> wrenches(const Scene& s, double mu, int edges, double torque_scale) {
  std::vector<W6> w;
  std::vector<int> all = s.left;
  all.insert(all.end(), s.right.begin(), s.right.end());
  for (int v : all) {
    const V3 p = {(s.voxels[3 * v] + 0.5) * kLeaf, (s.voxels[3 * v + 1] + 0.5) * kLeaf,
                  (s.voxels[3 * v + 2] + 0.5) * kLeaf};
    const V3 n = {s.normals[3 * v], s.normals[3 * v + 1], s.normals[3 * v + 2]};
    // The scenes' normals are along x and the frame's binormal is z: t1 = z.
    const V3 t1 = {0, 0, 1}, t2 = cross(n, t1);
    const V3 r = {p[0] - s.com[0], p[1] - s.com[1], p[2] - s.com[2]};
    for (int e = 0; e < edges; ++e) {
      const double a = 2 * M_PI * e / edges;
      V3 f;
      for (int c = 0; c < 3; ++c) f[c] = n[c] + mu * (std::cos(a) * t1[c] + std::sin(a) * t2[c]);
      const V3 tau = cross(r, f);
      w.push_back({f[0], f[1], f[2], tau[0] / torque_scale, tau[1] / torque_scale, tau[2] / torque_scale});
    }
  }
  return w;
}

// Solves A x = b (6 x 6) by Gaussian elimination with partial pivoting;
// false when A is singular.
bool solve6(std::array<std::array<double, 7>, 6> a, std::array<double, 6>& x) {
  for (int c = 0; c < 6; ++c) {
    int piv = c;
    for (int r = c + 1; r < 6; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    if (std::fabs(a[piv][c]) < 1e-10) return false;
    std::swap(a[c], a[piv]);
    for (int r = c + 1; r < 6; ++r) {
      const double q = a[r][c] / a[c][c];
      for (int k = c; k < 7; ++k) a[r][k] -= q * a[c][k];
    }
  }
  for (int r = 5; r >= 0; --r) {
    double v = a[r][6];
    for (int k = r + 1; k < 6; ++k) v -= a[r][k] * x[k];
    x[r] = v / a[r][r];
  }
  return true;
}

// The distance from the origin to the nearest facet of the hull of `w`:
// every hyperplane n.x = 1 through six of the points that has all of them
// on its origin side is a facet's (or a face's within one); -1 when some
// hyperplane has every point on its far side (the origin is outside).
double brute_force_epsilon(const std::vector<W6>& w) {
  const int n = int(w.size());
  double eps = HUGE_VAL;
  std::array<int, 6> idx;
  std::iota(idx.begin(), idx.end(), 0);
  while (true) {
    std::array<std::array<double, 7>, 6> a;
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) a[r][c] = w[size_t(idx[r])][size_t(c)];
      a[r][6] = 1;
    }
    std::array<double, 6> nrm;
    if (solve6(a, nrm)) {
      bool below = true, above = true;
      for (const W6& p : w) {
        double d = 0;
        for (int c = 0; c < 6; ++c) d += nrm[size_t(c)] * p[size_t(c)];
        below = below && d <= 1 + 1e-9;
        above = above && d >= 1 - 1e-9;
      }
      double len = 0;
      for (double v : nrm) len += v * v;
      if (below) eps = std::min(eps, 1 / std::sqrt(len));
      if (above) return -1;
    }
    int i = 5;
    while (i >= 0 && idx[size_t(i)] == n - 6 + i) --i;
    if (i < 0) break;
    ++idx[size_t(i)];
    for (int j = i + 1; j < 6; ++j) idx[size_t(j)] = idx[size_t(j - 1)] + 1;
  }
  return eps;
}

class WrenchMetric : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!wrench_plugin()) GTEST_SKIP() << "the wrench metric was not built (no Qhull)";
  }
};

TEST_F(WrenchMetric, SymmetricSqueezeMatchesTheBruteForceHull) {
  const Scene s = squeeze();
  // Non-default cone and torque scale: 4 edges, mu 0.3, 2 cm.
  const Scored got = score(s, {"mu=0.3", "cone_edges=4", "torque_scale=0.02"});
  const double expected = brute_force_epsilon(wrenches(s, 0.3, 4, 0.02));
  ASSERT_GT(expected, 0);
  EXPECT_NEAR(got.epsilon, expected, 1e-9 * expected);
  EXPECT_EQ(got.contacts, 8);
  // f = 1 (no collision): the score is epsilon / mu.
  EXPECT_NEAR(got.score, std::min(1.0, expected / 0.3), 1e-9);
  // Half the collision factor halves the score: f = 1 - 10 * 5 / 100.
  const Scored half = score(s, {"mu=0.3", "cone_edges=4", "torque_scale=0.02"}, 5);
  EXPECT_NEAR(half.score, 0.5 * got.score, 1e-12);
}

// Three contacts (two on the left jaw, one on the right, off the closing
// line) with the default cone of 8 edges and mu 0.5: the torque scale is the
// radius of gyration the host passes.
TEST_F(WrenchMetric, DefaultConeUsesTheRadiusOfGyration) {
  Scene s;
  s.left = {int(s.add(-5, -2, -2, {1, 0, 0})), int(s.add(-5, 1, -2, {1, 0, 0}))};
  s.right = {int(s.add(4, 0, 2, {-1, 0, 0}))};
  s.gyration = 0.05;
  const Scored by_default = score(s);
  const Scored explicit_scale = score(s, {"torque_scale=0.05"});
  EXPECT_EQ(by_default.epsilon, explicit_scale.epsilon);
  EXPECT_EQ(by_default.contacts, 3);
  const double expected = std::max(brute_force_epsilon(wrenches(s, 0.5, 8, 0.05)), 0.0);
  EXPECT_NEAR(by_default.epsilon, expected, 1e-9 * std::max(expected, 1e-3));
  EXPECT_NEAR(by_default.score, std::min(1.0, expected / 0.5), 1e-9);
  EXPECT_NE(score(s, {"torque_scale=0.2"}).epsilon, by_default.epsilon);
}

// gws_linf=1 scores the L-infinity space (its epsilon against every
// combination: test_wrench_space.cpp) over mu 2P: 2 pairs here.
TEST_F(WrenchMetric, LinfScoreIsItsEpsilonOverMuPerRay) {
  Scene s;
  s.com = {0.002, -0.003, 0.001};
  s.left = {int(s.add(-5, -2, -2, {1, 0, 0})), int(s.add(-5, 2, 1, {1, 0, 0}))};
  s.right = {int(s.add(4, 1, -2, {-1, 0, 0})), int(s.add(4, -1, 3, {-1, 0, 0}))};
  const Scored l1 = score(s, {"mu=0.4", "cone_edges=4", "torque_scale=0.03"});
  const Scored linf = score(s, {"mu=0.4", "cone_edges=4", "torque_scale=0.03", "gws_linf=1"});
  ASSERT_GT(l1.epsilon, 0);
  EXPECT_GT(linf.epsilon, l1.epsilon);  // the union's hull lies inside the sum
  EXPECT_EQ(linf.contacts, 4);
  EXPECT_NEAR(linf.score, linf.epsilon / (0.4 * 4), 1e-15);
  EXPECT_NEAR(l1.score, l1.epsilon / 0.4, 1e-15);
}

// The squeeze's 8 contacts of 8 edges are 9^8 combinations, past the
// L-infinity space's limit of 9^4; 4 of its contacts with 3 edges (4^4) are
// within it.
TEST_F(WrenchMetric, LinfRefusesTooManyCombinationsInOneLine) {
  std::string refusal;
  score(squeeze(), {"gws_linf=1"}, 0, &refusal);
  EXPECT_NE(refusal.find("gws_linf=1: a candidate has 8 jaw contacts, (cone_edges + 1)^8 = 43046721 combinations"),
            std::string::npos)
      << refusal;
  EXPECT_NE(refusal.find("up to 6561"), std::string::npos) << refusal;
  EXPECT_EQ(refusal.find('\n'), std::string::npos);
  Scene four = squeeze();
  four.left.resize(2);
  four.right.resize(2);
  score(four, {"gws_linf=1", "cone_edges=3"}, 0, &refusal);
  EXPECT_EQ(refusal, "");
}

TEST_F(WrenchMetric, TheSameSqueezeOffTheCentreOfMassScoresLower) {
  Scene centred = squeeze(), off = squeeze();
  off.com = {0.0, 0.03, -0.02};
  const Scored a = score(centred, {"cone_edges=4"}), b = score(off, {"cone_edges=4"});
  EXPECT_GT(a.score, 0);
  EXPECT_LT(b.score, a.score);
  const double expected = brute_force_epsilon(wrenches(off, 0.5, 4, 0.1));
  EXPECT_NEAR(b.epsilon, std::max(expected, 0.0), 1e-9 * std::max(expected, 1e-3));
}

TEST_F(WrenchMetric, OneJawAloneScoresZero) {
  Scene s = squeeze();
  s.right.assign(s.right.size(), -1);
  const Scored r = score(s);
  EXPECT_EQ(r.score, 0);
  EXPECT_EQ(r.epsilon, 0);
  EXPECT_EQ(r.contacts, 4);
}

TEST_F(WrenchMetric, RelabellingContactsGivesTheSameBits) {
  const Scene s = squeeze();
  const Scored a = score(s);
  // The rays in another order, and the surface voxels renumbered.
  Scene t;
  t.com = s.com;
  t.gyration = s.gyration;
  const size_t nv = s.voxels.size() / 3;
  std::vector<int> new_index(nv);
  for (size_t v = 0; v < nv; ++v) {
    const size_t from = nv - 1 - v;
    new_index[from] = int(t.add(s.voxels[3 * from], s.voxels[3 * from + 1], s.voxels[3 * from + 2],
                                {s.normals[3 * from], s.normals[3 * from + 1], s.normals[3 * from + 2]}));
  }
  for (size_t q = s.left.size(); q-- > 0;) {
    t.left.push_back(new_index[size_t(s.left[q])]);
    t.right.push_back(new_index[size_t(s.right[(q + 1) % s.right.size()])]);
  }
  const Scored b = score(t);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.epsilon, b.epsilon);
}

// A quarter turn about z, then one about x, of every voxel, normal, frame
// axis and the centre of mass: lattice to lattice.
Scene rotated(const Scene& s) {
  auto rz = [](V3 v) { return V3{-v[1], v[0], v[2]}; };
  auto rx = [](V3 v) { return V3{v[0], -v[2], v[1]}; };
  Scene t = s;
  for (size_t v = 0; v < s.voxels.size() / 3; ++v) {
    // Voxel centres (i + 0.5) h: a quarter turn maps index i to -i - 1.
    int32_t* p = &t.voxels[3 * v];
    const int32_t i = p[0], j = p[1], k = p[2];
    const int32_t i1 = -j - 1, j1 = i, k1 = k;  // about z
    p[0] = i1, p[1] = -k1 - 1, p[2] = j1;        // then about x
    V3 n = {s.normals[3 * v], s.normals[3 * v + 1], s.normals[3 * v + 2]};
    n = rx(rz(n));
    std::copy(n.begin(), n.end(), &t.normals[3 * v]);
  }
  auto turn = [&](double* a) {
    V3 v = {a[0], a[1], a[2]};
    v = rx(rz(v));
    std::copy(v.begin(), v.end(), a);
  };
  turn(t.frame.origin), turn(t.frame.x), turn(t.frame.y), turn(t.frame.z);
  t.com = rx(rz(s.com));
  return t;
}

TEST_F(WrenchMetric, RotatingTheWholeSceneLeavesTheScore) {
  Scene s = squeeze();
  s.com = {0.004, -0.011, 0.007};  // off centre, so that torques about every axis matter
  const Scored a = score(s), b = score(rotated(s));
  ASSERT_GT(a.epsilon, 0);
  EXPECT_NEAR(b.epsilon, a.epsilon, 1e-12 * a.epsilon);
  EXPECT_NEAR(b.score, a.score, 1e-12);
}

// Two contacts a jaw, crosswise (not coplanar), through the centre of mass:
// the L-infinity space within its limit (5^4 combinations with 4 edges).
Scene crossed_squeeze() {
  Scene s;
  s.left = {int(s.add(-5, -2, -2, {1, 0, 0})), int(s.add(-5, 1, 1, {1, 0, 0}))};
  s.right = {int(s.add(4, -2, 1, {-1, 0, 0})), int(s.add(4, 1, -2, {-1, 0, 0}))};
  return s;
}

TEST_F(WrenchMetric, LinfSqueezeOffTheCentreOfMassScoresLower) {
  Scene centred = crossed_squeeze(), off = crossed_squeeze();
  off.com = {0.0, 0.03, -0.02};
  const std::vector<std::string> linf = {"gws_linf=1", "cone_edges=4"};
  const Scored a = score(centred, linf), b = score(off, linf);
  EXPECT_GT(a.score, 0);
  EXPECT_LT(b.score, a.score);
}

TEST_F(WrenchMetric, LinfRotatingTheWholeSceneLeavesTheScore) {
  Scene s = crossed_squeeze();
  s.com = {0.004, -0.011, 0.007};
  const std::vector<std::string> linf = {"gws_linf=1", "cone_edges=4", "mu=0.6"};
  const Scored a = score(s, linf), b = score(rotated(s), linf);
  ASSERT_GT(a.epsilon, 0);
  EXPECT_NEAR(b.epsilon, a.epsilon, 1e-12 * a.epsilon);
  EXPECT_NEAR(b.score, a.score, 1e-12);
}

TEST_F(WrenchMetric, BadParametersAreRefusedInOneLine) {
  PluginRegistry& reg = test::builtin_registry();
  for (const char* bad : {"mu=-0.1", "mu=0", "cone_edges=2", "cone_edges=4.5", "mu=nan", "torque_scale=-1",
                          "gws_linf=2", "gws_linf=0.5"}) {
    try {
      select_metrics(reg, "wrench", {bad});
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::exception& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_NE(what.find(std::string(bad).substr(0, std::string(bad).find('='))), std::string::npos) << what;
    }
  }
}

TEST_F(WrenchMetric, IsListedWithItsTerms) {
  const LoadedPlugin* p = wrench_plugin();
  ASSERT_TRUE(p);
  const gm_metric* m = p->metric();
  EXPECT_EQ(m->id, 8);
  EXPECT_TRUE(m->needs & GM_NEEDS_CONTACTS);
  EXPECT_EQ(m->gpu_formula, 0u);
  ASSERT_EQ(m->term_count, 2u);
  EXPECT_STREQ(m->term_names[0], "epsilon");
  EXPECT_STREQ(m->term_names[1], "contacts");
}

}  // namespace
