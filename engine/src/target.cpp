#include "graspmap/target.hpp"

#include "graspmap/sweep.hpp"
#include "backends/cuda/cuda_backend.hpp"

#include <omp.h>

#include <chrono>
#include <climits>
#include <cmath>
#include <stdexcept>

#include "graspmap/core/cancel.hpp"
#include "graspmap/core/text.hpp"

namespace graspmap {

namespace {

struct SinkState {
  VoxelSet* set;
  bool have_leaf = false;
  std::string error;
};

int sink_set_resolution(void* host, double leaf) {
  auto* s = static_cast<SinkState*>(host);
  if (!(std::isfinite(leaf) && leaf > 0)) {
    s->error = "the reader reported resolution " + std::to_string(leaf) + ", which is not > 0";
    return GM_ERROR;
  }
  s->set->leaf = leaf;
  s->have_leaf = true;
  return GM_OK;
}

int sink_add_box(void* host, const int32_t min[3], const uint32_t size[3]) {
  auto* s = static_cast<SinkState*>(host);
  if (!s->have_leaf) {
    s->error = "the reader sent voxels before its resolution";
    return GM_ERROR;
  }
  for (int a = 0; a < 3; ++a)
    if (size[a] == 0 || int64_t(min[a]) + int64_t(size[a]) - 1 > INT32_MAX) {
      s->error = "the reader sent an empty or out-of-range voxel box";
      return GM_ERROR;
    }
  VoxelBox b;
  b.min = {min[0], min[1], min[2]};
  b.size[0] = size[0], b.size[1] = size[1], b.size[2] = size[2];
  s->set->boxes.push_back(b);
  return GM_OK;
}

void sink_set_info(void* host, const char* key, const char* value) {
  auto* s = static_cast<SinkState*>(host);
  if (key && value) s->set->info[key] = value;
}

int sink_add_label(void* host, const int32_t index[3], const char* label) {
  auto* s = static_cast<SinkState*>(host);
  if (!label) {
    s->error = "the reader sent a NULL label";
    return GM_ERROR;
  }
  s->set->labels.push_back({{index[0], index[1], index[2]}, s->set->label_id(label)});
  return GM_OK;
}

}  // namespace

VoxelSet read_target(const PluginRegistry& reg, const TargetRequest& req, std::string* reader_name) {
  const LoadedPlugin& p = reg.reader_for(req.source, req.reader);
  if (reader_name) *reader_name = p.name;
  VoxelSet set;
  SinkState st{&set, false, {}};
  gm_voxel_sink sink{&st, sink_set_resolution, sink_add_box, sink_set_info, sink_add_label};
  std::vector<gm_option> opts;
  for (const auto& kv : req.options) opts.push_back({kv.first.c_str(), kv.second.c_str()});
  char err[1024] = {0};
  const gm_read_args args{sizeof(gm_read_args), req.source.c_str(), opts.data(), opts.size(), &sink, err, sizeof err};
  int rc = p.read(args);
  if (rc != GM_OK || !st.error.empty()) {
    std::string msg = st.error.empty() ? std::string(err[0] ? err : "the reader failed without a message") : st.error;
    throw std::runtime_error("cannot read '" + req.source + "' (reader " + p.name + "): " + msg);
  }
  if (!st.have_leaf) throw std::runtime_error("cannot read '" + req.source + "': the reader gave no resolution");
  if (set.boxes.empty())
    throw std::runtime_error("'" + req.source + "' holds no occupied voxel; nothing to grasp (check the file or its occupancy threshold)");
  return set;
}

static std::string num(double v) { return number_text(v, 6); }

std::vector<std::string> check_resolution(double h, const Gripper& g) {
  if (h > g.width / 2)
    throw std::runtime_error("leaf size " + num(h) + " m is larger than half the opening width W/2 = " +
                             num(g.width / 2) + " m of gripper '" + g.name +
                             "': the map would alias into noise; use a finer target or a wider gripper (a gripper file)");
  std::vector<std::string> w;
  if (h > g.width / 6) w.push_back("leaf size " + num(h) + " m is larger than W/6 = " + num(g.width / 6) + " m");
  if (h > g.depth) w.push_back("leaf size " + num(h) + " m is larger than the jaw depth D = " + num(g.depth) + " m");
  if (h > g.thickness) w.push_back("leaf size " + num(h) + " m is larger than the jaw thickness T = " + num(g.thickness) + " m");
  return w;
}

int32_t grid_margin(const Gripper& g, double h, double standoff) {
  // In double: a gripper file's boxes may reach farther than 2^31 voxels,
  // and the cast of such a margin to int32 is undefined (it printed grids
  // of "-4294967015 x ..." voxels).
  const double m = std::ceil((g.reach() + std::fabs(standoff)) / h) + 2;
  if (!(m <= double(INT32_MAX)))
    throw std::runtime_error("gripper '" + g.name + "' reaches " + num(g.reach()) + " m (standoff " + num(standoff) +
                             " m): a grid margin of " + num(m) + " voxels at leaf " + num(h) +
                             " m, beyond the 32-bit voxel index range; use a coarser leaf size or smaller gripper boxes");
  return int32_t(m);
}

PreparedTarget prepare_target(VoxelSet&& set, const Gripper& g, double standoff,
                              const NormalParams& np, int threads, GridLayout layout) {
  LayoutPlan plan = plan_layout(set, grid_margin(g, set.leaf, standoff), layout, memory_budget_bytes());
  return prepare_target(std::move(set), std::move(plan), np, threads);
}

PreparedTarget prepare_target(VoxelSet&& set, LayoutPlan&& layout, const NormalParams& np, int threads,
                              bool device_surface, const NormalReuse* reuse) {
  auto t0 = std::chrono::steady_clock::now();
  PreparedTarget t;
  t.leaf = set.leaf;
  t.info = set.info;
  throw_if_cancelled(np.cancel);
  t.grid = build_layout(set, layout);
  t.layout = std::move(layout);
  VoxelSet().boxes.swap(set.boxes);  // release the reader's boxes now
  throw_if_cancelled(np.cancel);
  t.occupied = t.grid.count_all();
  // The run's thread count for the surface and the normals, restored on
  // every way out.
  struct Threads {
    int saved = omp_get_max_threads();
    explicit Threads(int n) { omp_set_num_threads(n > 0 ? n : omp_get_num_procs()); }
    ~Threads() { omp_set_num_threads(saved); }
  } use_threads(threads);
  // On the device: the surface and its normals at once (one upload).
  t.surface = device_surface ? prepare_surface_cuda(t.grid, np) : extract_surface(t.grid);
  if (!set.labels.empty()) {
    // A voxel labelled twice keeps its first label (the order the reader sent).
    t.label_names = set.label_names;
    t.surface_label.assign(t.surface.voxels.size(), PreparedTarget::kNoLabel);
    for (const VoxelLabelEntry& e : set.labels) {
      int64_t s = t.surface.find(t.grid, e.voxel.i, e.voxel.j, e.voxel.k);
      if (s >= 0 && t.surface_label[size_t(s)] == PreparedTarget::kNoLabel) t.surface_label[size_t(s)] = e.label;
    }
  }
  std::vector<VoxelLabelEntry>().swap(set.labels);
  throw_if_cancelled(np.cancel);
  if (!device_surface && reuse) {
    const std::vector<uint8_t> estimate = reuse_normals(*reuse, t.surface, normal_radius(np));
    NormalParams some = np;
    some.only = &estimate;
    estimate_normals(t.grid, t.surface, some);
  } else if (!device_surface) {
    estimate_normals(t.grid, t.surface, np);
  }
  throw_if_cancelled(np.cancel);  // the normals may be incomplete
  t.seconds_prepare = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

}  // namespace graspmap
