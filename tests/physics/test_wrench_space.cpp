// The wrench metric's maths (plugins/metrics/wrench/wrench_space.*, docs/
// metrics.md 3-5), called directly: the supports of a two-contact squeeze's
// L1 and L-infinity wrench spaces along the pure force and torque axes
// against closed forms, and the L-infinity epsilon, built contact by contact
// with only hull vertices kept, against the hull of every combination of one
// choice per contact enumerated here. Compiled where Qhull was found.
#if GRASPMAP_HAVE_WRENCH
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "wrench_contacts.hpp"

namespace {

using W6 = std::array<double, 6>;
using Contacts = test::WrenchContacts;
constexpr double kLeaf = Contacts::kLeaf;

std::vector<W6> as_points(const std::vector<double>& w) {
  std::vector<W6> p(w.size() / 6);
  for (size_t i = 0; i < p.size(); ++i) std::copy(&w[6 * i], &w[6 * i + 6], p[i].begin());
  return p;
}

// Every sum of one choice per contact, the choice being no force (0) or one
// of its `edges` edge wrenches: (edges + 1)^contacts points, the vertices of
// the Minkowski sum among them.
std::vector<double> every_combination(const std::vector<double>& w, uint32_t edges) {
  const std::vector<W6> p = as_points(w);
  const size_t contacts = p.size() / edges;
  std::vector<size_t> pick(contacts, 0);  // 0: no force, e + 1: edge e
  std::vector<double> out;
  while (true) {
    W6 s{};
    for (size_t c = 0; c < contacts; ++c)
      if (pick[c])
        for (int d = 0; d < 6; ++d) s[size_t(d)] += p[c * edges + pick[c] - 1][size_t(d)];
    out.insert(out.end(), s.begin(), s.end());
    size_t c = 0;
    while (c < contacts && ++pick[c] == edges + 1) pick[c++] = 0;
    if (c == contacts) break;
  }
  return out;
}

double support(const std::vector<double>& w, const W6& u) {
  double best = -HUGE_VAL;
  for (const W6& p : as_points(w)) {
    double d = 0;
    for (int i = 0; i < 6; ++i) d += u[size_t(i)] * p[size_t(i)];
    best = std::max(best, d);
  }
  return best;
}

W6 axis(int i, double sign) {
  W6 u{};
  u[size_t(i)] = sign;
  return u;
}

// Two opposite point contacts at -a and +a on the x axis through the centre
// of mass, unit normal force each (normals +x and -x), friction mu, m edges,
// torque scale s. With t1 = z and t2 = n x t1 (= -y on the left, +y on the
// right) and theta_e = 2 pi e / m, the edges' wrenches are
//   left:  ( 1, -mu sin, mu cos, 0,  (a/s) mu cos, (a/s) mu sin )
//   right: (-1,  mu sin, mu cos, 0, -(a/s) mu cos, (a/s) mu sin ).
// With S = max_e |sin theta_e| (1 for m = 0 mod 4, cos(pi/m) for m = 2 mod 4,
// cos(pi/(2m)) for odd m; the edges are symmetric under theta -> -theta) and
// C = max_e (-cos theta_e) (1 for even m, cos(pi/m) for odd m), the supports
// h(u) = max over the points of u . w are, L1 (the union of the edges):
//   +-fx 1;  +-fy mu S;  +fz mu, -fz mu C;  +-tx 0;  +-ty (a/s) mu;  +-tz (a/s) mu S
// and L-infinity (the sum over both contacts of max(0, that contact's max)):
//   +-fx 1;  +-fy 2 mu S;  +fz 2 mu, -fz 2 mu C;  +-tx 0;  +-ty (a/s) mu (1 + C);  +-tz 2 (a/s) mu S.
// No point has a torque about x (the closing line): both spaces are 5-D
// and epsilon is 0.
struct SqueezeCase {
  uint32_t m;
  double s_factor, c_factor;
};

TEST(WrenchSpace, TwoContactSqueezeSupportsMatchTheClosedForms) {
  const double mu = 0.3, s = 0.04, a = 0.035;  // a = 3.5 h: voxels i = -4 and 3
  for (const SqueezeCase& k : {SqueezeCase{8, 1.0, 1.0}, SqueezeCase{6, std::cos(M_PI / 6), 1.0},
                               SqueezeCase{5, std::cos(M_PI / 10), std::cos(M_PI / 5)}}) {
    Contacts c;
    c.com = {0, 0.5 * kLeaf, 0.5 * kLeaf};  // the voxels' centre line is the x axis through it
    c.add(0, -4, 0, 0, 1);
    c.add(1, 3, 0, 0, -1);
    const std::vector<double> l1 = c.wrenches(mu, k.m, s);
    const std::vector<double> linf = every_combination(l1, k.m);
    const double r = a / s;
    const double l1_plus[6] = {1, mu * k.s_factor, mu, 0, r * mu, r * mu * k.s_factor};
    const double l1_minus[6] = {1, mu * k.s_factor, mu * k.c_factor, 0, r * mu, r * mu * k.s_factor};
    const double inf_plus[6] = {1, 2 * mu * k.s_factor, 2 * mu, 0, r * mu * (1 + k.c_factor), 2 * r * mu * k.s_factor};
    const double inf_minus[6] = {1, 2 * mu * k.s_factor, 2 * mu * k.c_factor, 0, r * mu * (1 + k.c_factor),
                                 2 * r * mu * k.s_factor};
    for (int i = 0; i < 6; ++i) {
      SCOPED_TRACE("m " + std::to_string(k.m) + " axis " + std::to_string(i));
      EXPECT_NEAR(support(l1, axis(i, 1)), l1_plus[i], 1e-12);
      EXPECT_NEAR(support(l1, axis(i, -1)), l1_minus[i], 1e-12);
      EXPECT_NEAR(support(linf, axis(i, 1)), inf_plus[i], 1e-12);
      EXPECT_NEAR(support(linf, axis(i, -1)), inf_minus[i], 1e-12);
    }
    // The torque-to-force proportion is a/s: a torque scale twice as long
    // halves every torque support.
    const std::vector<double> wide = c.wrenches(mu, k.m, 2 * s);
    EXPECT_NEAR(support(wide, axis(4, 1)), 0.5 * r * mu, 1e-12);
    std::vector<double> flat = l1;
    EXPECT_EQ(wrench::ferrari_canny_epsilon(flat), 0);
    EXPECT_EQ(wrench::linf_epsilon(l1, k.m), 0);
  }
}

// Contacts off the closing line (so that the wrenches span 6-D), on both
// sides, at asymmetric places; normals along x.
Contacts asymmetric(size_t count) {
  Contacts c;
  c.com = {0.002, -0.003, 0.001};
  const int32_t place[4][4] = {{0, -5, -2, -2}, {1, 4, 1, -2}, {0, -5, 2, 1}, {1, 4, -1, 3}};
  for (size_t i = 0; i < count; ++i)
    c.add(uint32_t(place[i][0]), place[i][1], place[i][2], place[i][3], place[i][0] == 0 ? 1 : -1);
  return c;
}

TEST(WrenchSpace, LinfEpsilonMatchesTheHullOfEveryCombination) {
  struct Case {
    size_t contacts;
    uint32_t edges;
    double mu, s;
  };
  for (const Case& k : {Case{2, 4, 0.5, 0.05}, Case{3, 4, 0.3, 0.02}, Case{3, 7, 0.6, 0.05}, Case{4, 4, 0.4, 0.03}}) {
    SCOPED_TRACE(std::to_string(k.contacts) + " contacts, " + std::to_string(k.edges) + " edges");
    const std::vector<double> w = asymmetric(k.contacts).wrenches(k.mu, k.edges, k.s);
    std::vector<double> all = every_combination(w, k.edges);
    ASSERT_EQ(all.size() / 6, size_t(std::pow(k.edges + 1, k.contacts)));
    const double expected = wrench::ferrari_canny_epsilon(all);
    const double got = wrench::linf_epsilon(w, k.edges);
    if (k.contacts == 2) {
      EXPECT_EQ(expected, 0);  // two contacts span 5-D
      EXPECT_EQ(got, 0);
      continue;
    }
    ASSERT_GT(expected, 0);
    EXPECT_NEAR(got, expected, 1e-9 * expected);
    // The L1 space lies inside the L-infinity one, and no ball reaches past
    // the support along any axis (the sum of the contacts' supports).
    std::vector<double> l1 = w;
    EXPECT_GE(got, wrench::ferrari_canny_epsilon(l1));
    for (int i = 0; i < 6; ++i)
      for (double sign : {1.0, -1.0}) EXPECT_LE(got, support(every_combination(w, k.edges), axis(i, sign)) + 1e-12);
  }
}

TEST(WrenchSpace, LinfEpsilonIsTheSameForAnyContactOrder) {
  const Contacts c = asymmetric(4);
  const std::vector<double> w = c.wrenches(0.5, 4, 0.05);
  const double a = wrench::linf_epsilon(w, 4);
  ASSERT_GT(a, 0);
  const long block = 4 * 6;  // one contact's edges
  std::vector<double> permuted;
  for (long o : {2, 0, 3, 1}) permuted.insert(permuted.end(), w.begin() + o * block, w.begin() + (o + 1) * block);
  EXPECT_EQ(wrench::linf_epsilon(permuted, 4), a);
}

}  // namespace
#endif
