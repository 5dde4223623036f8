#include "graspmap/plan/route.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

namespace graspmap {

namespace route_internal {

// Step bounds hold within this relative rounding: origins are sums of
// voxel centres and normals, so a step of exactly L may come out an ulp over.
constexpr double kStepRounding = 1e-9;

// The nodes within [lo, hi] of each node's origin, ascending, through a
// hash of cubic cells of edge hi.
class Neighbours {
 public:
  Neighbours(const std::vector<Vec3>& at, double lo, double hi)
      : at_(at), lo_(lo * (1 - kStepRounding)), hi_(hi * (1 + kStepRounding)) {
    for (uint32_t n = 0; n < at.size(); ++n) cells_[key(cell(at[n]))].push_back(n);
  }
  std::vector<uint32_t> of(uint32_t n) const {
    std::vector<uint32_t> out;
    const std::array<int64_t, 3> c = cell(at_[n]);
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (uint32_t m : it->second) {
            const double d = norm(at_[m] - at_[n]);
            if (m != n && d >= lo_ && d <= hi_) out.push_back(m);
          }
        }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  std::array<int64_t, 3> cell(const Vec3& p) const {
    return {int64_t(std::floor(p.x / hi_)), int64_t(std::floor(p.y / hi_)), int64_t(std::floor(p.z / hi_))};
  }
  static uint64_t key(const std::array<int64_t, 3>& c) {
    return (uint64_t(c[0]) * 73856093u) ^ (uint64_t(c[1]) * 19349663u) ^ (uint64_t(c[2]) * 83492791u);
  }
  const std::vector<Vec3>& at_;
  double lo_, hi_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

uint32_t nearest(const std::vector<Vec3>& at, const Vec3& p) {
  uint32_t best = 0;
  for (uint32_t n = 1; n < at.size(); ++n)
    if (norm(at[n] - p) < norm(at[best] - p)) best = n;
  return best;
}

// Fewest steps, then the largest weakest score: a breadth-first search
// whose every node keeps the best weakest score over its shortest paths.
std::vector<uint32_t> fewest_steps(const std::vector<Vec3>& at, const std::vector<double>& score, uint32_t from,
                                   uint32_t to, double lo, double hi, double& weakest) {
  const Neighbours near(at, lo, hi);
  constexpr uint32_t kUnseen = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> steps(at.size(), kUnseen);
  std::vector<double> best(at.size(), 0);
  std::queue<uint32_t> q;
  steps[from] = 0, best[from] = score[from];
  q.push(from);
  while (!q.empty()) {
    const uint32_t u = q.front();
    q.pop();
    if (steps[to] != kUnseen && steps[u] >= steps[to]) break;
    for (uint32_t w : near.of(u)) {
      const double through = std::min(score[w], best[u]);
      if (steps[w] == kUnseen) {
        steps[w] = steps[u] + 1, best[w] = through;
        q.push(w);
      } else if (steps[w] == steps[u] + 1) {
        best[w] = std::max(best[w], through);
      }
    }
  }
  if (steps[to] == kUnseen) return {};
  weakest = best[to];
  std::vector<uint32_t> path{to};
  while (path.back() != from) {
    const uint32_t v = path.back();
    for (uint32_t u : near.of(v))
      if (steps[u] + 1 == steps[v] && best[u] >= weakest) {
        path.push_back(u);
        break;
      }
  }
  std::reverse(path.begin(), path.end());
  return path;
}

// The largest step on the best connection: Prim's tree grown from `from`
// over pairs at least lo apart until it reaches `to`; the largest edge it
// took by then is the minimax distance between them.
double largest_gap(const std::vector<Vec3>& at, uint32_t from, uint32_t to, double lo) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> key(at.size(), inf);
  std::vector<uint8_t> in(at.size(), 0);
  key[from] = 0;
  double gap = 0;
  for (size_t added = 0; added < at.size(); ++added) {
    uint32_t u = 0;
    double k = inf;
    for (uint32_t n = 0; n < at.size(); ++n)
      if (!in[n] && key[n] < k) k = key[n], u = n;
    if (k == inf) return inf;
    in[u] = 1;
    gap = std::max(gap, k);
    if (u == to) return gap;
    for (uint32_t n = 0; n < at.size(); ++n) {
      const double d = norm(at[n] - at[u]);
      if (!in[n] && d >= lo * (1 - kStepRounding) && d < key[n]) key[n] = d;
    }
  }
  return inf;
}

}  // namespace route_internal

RouteResult plan_route(const RouteMap& m, const RouteRequest& q) {
  SweepResult sweep;
  sweep.rolls = m.rolls;
  Surface surface;
  surface.voxels = m.voxels;
  surface.normals = m.normals;
  for (uint32_t v = 0; v < m.voxels.size(); ++v) sweep.voxels.push_back(v);
  RouteResult r;
  for (const Grasp& g : best_grasps(sweep, m.roll_scores, surface, m.leaf, m.standoff,
                                    std::numeric_limits<uint32_t>::max(), m.nms_radius))
    if (g.score >= q.score_min) r.nodes.push_back(g);
  if (r.nodes.empty()) return r;
  std::vector<Vec3> at;
  std::vector<double> score;
  for (const Grasp& g : r.nodes) at.push_back(g.frame.o), score.push_back(g.score);
  r.start_node = route_internal::nearest(at, q.start);
  r.goal_node = route_internal::nearest(at, q.goal);
  r.route = route_internal::fewest_steps(at, score, r.start_node, r.goal_node, q.step_min, q.step_max, r.weakest_score);
  if (r.route.empty()) r.gap = route_internal::largest_gap(at, r.start_node, r.goal_node, q.step_min);
  return r;
}

}  // namespace graspmap
