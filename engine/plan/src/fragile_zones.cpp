// The request's fragile specification resolved to voxels of the prepared
// target (the fragile grid), and the fragile candidates of a sweep.
#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "graspmap/fragile.hpp"
#include "plan_internal.hpp"

namespace graspmap::plan_detail {

namespace {

// Surface voxels whose label matches one of the patterns; each pattern that
// matches no label name is reported with the names there are.
void add_pattern_voxels(const PreparedTarget& t, const std::vector<std::string>& patterns, PlanObserver* seen,
                        std::vector<Index3>& out) {
  std::vector<uint8_t> chosen(t.label_names.size(), 0);
  for (const std::string& p : patterns) {
    bool any = false;
    for (size_t n = 0; n < t.label_names.size(); ++n)
      if (fnmatch(p.c_str(), t.label_names[n].c_str(), 0) == 0) chosen[n] = 1, any = true;
    if (!any && seen) seen->fragile_pattern_unmatched(p, t.label_names);
  }
  for (size_t s = 0; s < t.surface_label.size(); ++s)
    if (t.surface_label[s] != PreparedTarget::kNoLabel && chosen[t.surface_label[s]])
      out.push_back(t.surface.voxels[s]);
}

// Rows i,j,k[,...] of a label file; a first line that does not start with
// a number is its header.
void add_label_file_voxels(const std::string& path, std::vector<Index3>& out) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read fragile label file '" + path + "'");
  std::string line;
  for (uint64_t n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::istringstream row(line);
    long long v[3];
    char c1 = 0, c2 = 0;
    if (row >> v[0] >> c1 >> v[1] >> c2 >> v[2] && c1 == ',' && c2 == ',') {
      const int rest = row.peek();
      const bool whole = rest == EOF || rest == ',';
      const bool fits = std::all_of(v, v + 3, [](long long x) { return x >= INT32_MIN && x <= INT32_MAX; });
      if (whole && fits) {
        out.push_back({int32_t(v[0]), int32_t(v[1]), int32_t(v[2])});
        continue;
      }
    }
    if (n == 1) continue;
    throw std::runtime_error("fragile label file '" + path + "' line " + std::to_string(n) +
                             ": expected i,j,k voxel indices");
  }
}

// Occupied voxels whose centre lies in the box (inclusive); a box holding
// none is reported.
void add_box_voxels(const PreparedTarget& t, const FragileBox& fb, PlanObserver* seen, std::vector<Index3>& out) {
  const GridShape& sh = t.grid.shape();
  const double h = t.leaf;
  int64_t lo[3], hi[3];
  const double bl[3] = {fb.box.lo.x, fb.box.lo.y, fb.box.lo.z}, bh[3] = {fb.box.hi.x, fb.box.hi.y, fb.box.hi.z};
  const int64_t gl[3] = {sh.min.i, sh.min.j, sh.min.k}, gn[3] = {sh.nx, sh.ny, sh.nz};
  for (int a = 0; a < 3; ++a) {
    // Centres (i + 1/2) h in [bl, bh], clamped to the grid (one past it when
    // the box lies beyond: a box far outside must not overflow an index).
    const double first = std::clamp(std::ceil(bl[a] / h - 0.5), double(gl[a]), double(gl[a] + gn[a]));
    const double last = std::clamp(std::floor(bh[a] / h - 0.5), double(gl[a] - 1), double(gl[a] + gn[a] - 1));
    lo[a] = int64_t(first), hi[a] = int64_t(last);
  }
  const size_t before = out.size();
  t.grid.visit([&](const auto& g) {
    for (int64_t k = lo[2]; k <= hi[2]; ++k)
      for (int64_t j = lo[1]; j <= hi[1]; ++j)
        for (int64_t i = lo[0]; i <= hi[0]; ++i)
          if (g.occupied(int32_t(i), int32_t(j), int32_t(k))) out.push_back({int32_t(i), int32_t(j), int32_t(k)});
  });
  if (out.size() == before && seen) seen->fragile_box_empty(fb.text);
}

}  // namespace

Grid fragile_target_grid(const PreparedTarget& t, const FragileSpec& spec, PlanObserver* seen) {
  std::vector<Index3> voxels;
  add_pattern_voxels(t, spec.patterns, seen, voxels);
  for (const std::string& f : spec.label_files) add_label_file_voxels(f, voxels);
  for (const FragileBox& b : spec.boxes) add_box_voxels(t, b, seen, voxels);
  return fragile_grid(t.grid, voxels);
}

std::vector<uint8_t> count_fragile(const PreparedPlan& p, const PlanRequest& q, const std::vector<uint32_t>& voxels) {
  const FragileCount how = q.backend == PlanBackend::Reference ? FragileCount::BruteForce : FragileCount::Spans;
  // Each depth's poses have their own boxes: one block of flags per depth,
  // as the sweep's scores, before each candidate keeps its best depth.
  std::vector<uint8_t> out;
  const std::vector<double> standoffs = q.depths.empty() ? std::vector<double>{q.standoff} : q.depths;
  for (double standoff : standoffs) {
    const std::vector<uint8_t> block =
        fragile_candidates(*p.fragile, p.target.surface, p.gripper, voxels, q.rolls, standoff, q.threads, how);
    out.insert(out.end(), block.begin(), block.end());
  }
  return out;
}

void mark_fragile(const PreparedPlan& p, const PlanRequest& q, PlanResult& out, std::vector<uint8_t> flags) {
  const SweepResult& r = out.sweep;
  out.fragile = flags.empty() ? count_fragile(p, q, r.voxels) : std::move(flags);
  out.fragile_voxel.resize(r.voxels.size());
  p.fragile->visit([&](const auto& g) {
    for (size_t v = 0; v < r.voxels.size(); ++v) {
      const Index3& x = p.target.surface.voxels[r.voxels[v]];
      out.fragile_voxel[v] = g.occupied(x.i, x.j, x.k) ? 1 : 0;
    }
  });
  for (std::vector<double>& scores : out.sweep.scores)
    for (size_t c = 0; c < scores.size(); ++c)
      if (out.fragile[c]) scores[c] = 0.0;
}

}  // namespace graspmap::plan_detail
