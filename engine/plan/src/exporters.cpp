#include "graspmap/plan/exporters.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>

#include "graspmap/io/atomic_file.hpp"

namespace graspmap {

namespace {

void put_error(char* err, size_t len, const std::string& msg) {
  if (!err || !len) return;
  size_t n = std::min(msg.size(), len - 1);
  std::memcpy(err, msg.data(), n);
  err[n] = 0;
}

// The files one exporter call opened; committed together after GM_OK.
struct SinkState {
  std::string dir;
  std::vector<std::unique_ptr<io::AtomicFile>> files;
  std::vector<std::string> names;
};

int sink_open(void* host, const char* name, char* err, size_t err_len) {
  auto* s = static_cast<SinkState*>(host);
  std::string n = name ? name : "";
  if (n.empty() || n == "." || n == ".." || n.find('/') != std::string::npos || n[0] == '.') {
    put_error(err, err_len, "output file name '" + n + "' is not a plain file name");
    return -1;
  }
  for (const std::string& o : s->names)
    if (o == n) {
      put_error(err, err_len, "output file '" + n + "' opened twice");
      return -1;
    }
  try {
    s->files.push_back(std::make_unique<io::AtomicFile>(s->dir + "/" + n));
    s->names.push_back(n);
    return int(s->files.size() - 1);
  } catch (const std::exception& e) {
    put_error(err, err_len, e.what());
    return -1;
  }
}

int sink_write(void* host, int file, const void* data, size_t size, char* err, size_t err_len) {
  auto* s = static_cast<SinkState*>(host);
  if (file < 0 || size_t(file) >= s->files.size() || (size && !data)) {
    put_error(err, err_len, "write to an output file that was not opened");
    return GM_ERROR;
  }
  s->files[size_t(file)]->write(data, size);
  if (!s->files[size_t(file)]->stream()) {
    put_error(err, err_len, "cannot write '" + s->names[size_t(file)] + "'; check free disk space");
    return GM_ERROR;
  }
  return GM_OK;
}

// Owns every array a gm_run_view points into.
struct ViewStorage {
  gm_run_view v{};
  std::vector<const char*> command;
  std::vector<gm_named_value> normal_params, metric_params;
  std::vector<std::string> normal_names;
  std::vector<gm_box3> body;
  std::vector<gm_grasp_view> grasps;
  std::vector<gm_option> props;
  std::vector<const char*> label_names;
  std::vector<uint8_t> grasp_fragile;
  gm_mass_properties mass{};
  std::vector<double> com_distance;
  std::vector<double> grasp_p_success;
  std::vector<double> grasp_standoff;
  std::vector<uint32_t> grasp_corridor;
  std::vector<const char*> metric_term_names;
  std::vector<double> grasp_metric_terms;
};

void put_corridor_and_filters(ViewStorage& st, const io::GraspsDocument& d) {
  gm_run_view& v = st.v;
  if (d.approach_clearance > 0) {
    v.approach_clearance = d.approach_clearance;
    v.corridor_candidates_failed = d.corridor_failed;
    for (const io::GraspRecord& r : d.grasps) st.grasp_corridor.push_back(uint32_t(r.corridor_collisions));
    v.grasp_corridor_collisions = st.grasp_corridor.data();
  }
  const io::CandidateFiltersRecord& f = d.filters;
  v.has_approach_cone = f.cone;
  for (int a = 0; a < 3; ++a) v.approach_cone_axis[a] = f.cone_axis[a], v.reach_centre[a] = f.reach_centre[a];
  v.approach_cone_deg = f.cone_deg;
  v.approach_cone_filtered = f.cone_filtered;
  v.has_reach = f.reach;
  v.reach_radius = f.reach_radius;
  v.reach_filtered = f.reach_filtered;
  v.candidates_filtered = f.filtered;
  v.grasps_are_route = d.grasps_are_route;
}

// The map's corridor flags and the voxels the filters removed.
void put_map_corridor_and_filtered(ViewStorage& st, const io::MapPlyData& m) {
  gm_run_view& v = st.v;
  v.voxel_corridor_failed = m.corridor_failed.empty() ? nullptr : m.corridor_failed.data();
  v.filtered_voxel_count = m.filtered_voxels.size();
  v.filtered_voxels = m.filtered_voxels.empty() ? nullptr : io::voxel_triples(m.filtered_voxels);
  v.filtered_normals = m.filtered_normals.empty() ? nullptr : io::normal_triples(m.filtered_normals);
  v.filtered_by = m.filtered_by.empty() ? nullptr : m.filtered_by.data();
}

void put_mass_properties(ViewStorage& st, const io::GraspsDocument& d) {
  if (!d.mass_properties) return;
  const io::TargetMassRecord& r = *d.mass_properties;
  gm_mass_properties& m = st.mass;
  m.volume = r.volume, m.mass = r.mass, m.density = r.density;
  m.centre_of_mass[0] = r.centre_of_mass.x, m.centre_of_mass[1] = r.centre_of_mass.y;
  m.centre_of_mass[2] = r.centre_of_mass.z;
  for (size_t i = 0; i < 9; ++i) m.inertia[i] = r.inertia[i];
  for (size_t a = 0; a < 3; ++a) {
    m.principal_moments[a] = r.principal_moments[a];
    m.principal_axes[3 * a] = r.principal_axes[a].x;
    m.principal_axes[3 * a + 1] = r.principal_axes[a].y;
    m.principal_axes[3 * a + 2] = r.principal_axes[a].z;
  }
  for (const io::GraspRecord& g : d.grasps) st.com_distance.push_back(g.com_distance);
  st.v.mass_properties = &st.mass;
  st.v.grasp_com_distance = st.com_distance.data();
}

// --depths: the list, each voxel's best depth and each grasp's standoff;
// nothing in a run at one standoff.
void put_depths(ViewStorage& st, const io::GraspsDocument& d, const io::MapPlyData& m) {
  if (d.depths.empty()) return;
  for (const io::GraspRecord& r : d.grasps) st.grasp_standoff.push_back(r.standoff);
  st.v.depth_count = d.depths.size();
  st.v.depths = d.depths.data();
  st.v.voxel_best_depth = m.best_depth.data();
  st.v.grasp_standoff = st.grasp_standoff.data();
}

// The metric's own terms of every grasp, grasp-major.
void put_metric_terms(ViewStorage& st, const io::GraspsDocument& d) {
  if (d.metric_term_names.empty()) return;
  for (const std::string& n : d.metric_term_names) st.metric_term_names.push_back(n.c_str());
  for (const io::GraspRecord& g : d.grasps)
    for (size_t t = 0; t < d.metric_term_names.size(); ++t)
      st.grasp_metric_terms.push_back(t < g.metric_terms.size() ? g.metric_terms[t]
                                                                 : std::numeric_limits<double>::quiet_NaN());
  st.v.metric_term_count = uint32_t(st.metric_term_names.size());
  st.v.metric_term_names = st.metric_term_names.data();
  st.v.grasp_metric_terms = st.grasp_metric_terms.data();
}

void build_view(ViewStorage& st, const io::GraspsDocument& d, const io::MapPlyData& m,
                const std::vector<uint32_t>& grasp_map_index, const std::string& dir) {
  gm_run_view& v = st.v;
  v.struct_size = sizeof(gm_run_view);
  v.engine_version = d.version.c_str();
  v.backend = d.backend.c_str();
  v.threads = d.threads;
  v.grid_layout = d.grid_layout.empty() ? nullptr : d.grid_layout.c_str();
  v.grid_bytes = d.grid_bytes;
  v.grid_dense_need_bytes = d.dense_need;
  v.grid_sparse_need_bytes = d.sparse_need;
  v.memory_budget_bytes = d.budget;
  v.terms_computed = d.computed_terms;
  for (const std::string& c : d.command) st.command.push_back(c.c_str());
  v.command_count = st.command.size();
  v.command = st.command.data();
  v.input_sha256 = d.input_sha256.c_str();
  v.seconds_load = d.s_load, v.seconds_prepare = d.s_prepare, v.seconds_score = d.s_score;
  v.seconds_write = d.s_write;
  v.source = d.source.c_str();
  v.reader = d.reader.c_str();
  v.leaf = d.leaf;
  v.occupied_voxels = d.occupied;
  v.surface_voxels = d.surface;
  v.normal_estimator = d.normal_estimator.c_str();
  for (const auto& kv : d.normal_params) st.normal_params.push_back({kv.first.c_str(), kv.second});
  v.normal_param_count = st.normal_params.size();
  v.normal_params = st.normal_params.data();
  v.gripper_name = d.gripper.name.c_str();
  v.gripper_source = d.gripper.source.c_str();
  v.gripper_width = d.gripper.width, v.gripper_depth = d.gripper.depth, v.gripper_thickness = d.gripper.thickness;
  for (const Box& b : d.gripper.body) st.body.push_back({{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}});
  v.gripper_body_count = st.body.size();
  v.gripper_body = st.body.data();
  v.metric_name = d.metric.c_str();
  v.metric_id = d.metric_id;
  for (const auto& kv : d.params) st.metric_params.push_back({kv.first.c_str(), kv.second});
  v.metric_param_count = st.metric_params.size();
  v.metric_params = st.metric_params.data();
  v.rolls = d.rolls;
  v.standoff = d.standoff;
  v.nms_radius = d.nms_radius;
  v.top_k = d.top_k;
  v.candidates_evaluated = d.candidates;
  v.voxel_count = m.voxels.size();
  v.voxels = io::voxel_triples(m.voxels);
  v.normals = io::normal_triples(m.normals);
  v.value = m.value.data();
  v.best_roll = m.best_roll.data();
  v.roll_scores = m.roll_scores.data();
  for (size_t g = 0; g < d.grasps.size(); ++g) {
    const io::GraspRecord& r = d.grasps[g];
    gm_grasp_view x{};
    x.rank = r.rank;
    x.map_index = grasp_map_index[g];
    x.score = r.score;
    x.voxel[0] = r.voxel.i, x.voxel[1] = r.voxel.j, x.voxel[2] = r.voxel.k;
    auto put3 = [](double* o, const Vec3& a) { o[0] = a.x, o[1] = a.y, o[2] = a.z; };
    put3(x.position, r.frame.o);
    put3(x.approach, r.frame.y);
    put3(x.closing, r.frame.x);
    put3(x.binormal, r.frame.z);
    for (int q = 0; q < 4; ++q) x.quaternion_wxyz[q] = r.quaternion_wxyz[size_t(q)];
    x.roll_index = r.roll_index;
    x.roll_deg = r.roll_deg;
    const ProbeTerms& t = r.terms;
    x.terms = {t.region_total, t.region_occupied, t.collisions, t.rays, t.hits,
               t.hits_left,    t.hits_right,      t.hits_with_normal, nullptr};
    st.grasps.push_back(x);
  }
  v.grasp_count = st.grasps.size();
  v.grasps = st.grasps.data();
  for (const auto& kv : m.comments) st.props.push_back({kv.first.c_str(), kv.second.c_str()});
  v.property_count = st.props.size();
  v.properties = st.props.data();
  for (const std::string& n : m.label_names) st.label_names.push_back(n.c_str());
  v.label_count = st.label_names.size();
  v.label_names = st.label_names.empty() ? nullptr : st.label_names.data();
  v.voxel_label = m.label.empty() ? nullptr : m.label.data();
  v.voxel_fragile = m.fragile.empty() ? nullptr : m.fragile.data();
  for (const io::GraspRecord& r : d.grasps)
    if (r.fragile >= 0) st.grasp_fragile.push_back(uint8_t(r.fragile));
  v.grasp_fragile = v.voxel_fragile && st.grasp_fragile.size() == d.grasps.size() ? st.grasp_fragile.data() : nullptr;
  v.output_folder = dir.c_str();
  put_mass_properties(st, d);
  put_depths(st, d, m);
  put_corridor_and_filters(st, d);
  put_map_corridor_and_filtered(st, m);
  put_metric_terms(st, d);
  if (!m.p_success.empty()) {
    for (const io::GraspRecord& r : d.grasps) st.grasp_p_success.push_back(r.p_success);
    v.p_success = m.p_success.data();
    v.grasp_p_success = st.grasp_p_success.data();
  }
}

}  // namespace

void make_output_dirs(const std::string& path) {
  std::string cur;
  for (size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!cur.empty() && cur != "." && mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST)
        throw std::runtime_error("cannot create output folder '" + cur + "': " + std::strerror(errno));
    }
    if (i < path.size()) cur += path[i];
  }
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw std::runtime_error("output path '" + path + "' is not a folder");
}

std::vector<const LoadedPlugin*> select_exporters(const PluginRegistry& reg, const std::string& formats) {
  std::vector<const LoadedPlugin*> out;
  auto add = [&](const LoadedPlugin* p) {
    for (const LoadedPlugin* q : out)
      if (q == p) return;
    out.push_back(p);
  };
  if (formats.empty() || formats == "all") {
    std::vector<const LoadedPlugin*> all = reg.exporters();
    for (const char* f : {"ply", "ot", "csv", "png", "html"})
      for (const LoadedPlugin* p : all)
        if (std::strcmp(p->exporter()->format, f) == 0) add(p);
    for (const LoadedPlugin* p : all)
      if (std::strcmp(p->exporter()->format, "json") != 0) add(p);
    for (const LoadedPlugin* p : all) add(p);
    if (out.empty()) throw std::runtime_error("no exporter plugin found (see `graspmap plugins`)");
    return out;
  }
  size_t start = 0;
  const LoadedPlugin* json = nullptr;
  while (start <= formats.size()) {
    size_t end = formats.find(',', start);
    if (end == std::string::npos) end = formats.size();
    std::string f = formats.substr(start, end - start);
    if (f.empty()) throw std::runtime_error("--formats '" + formats + "' has an empty entry");
    const LoadedPlugin& p = reg.exporter(f);
    if (f == "json") json = &p;
    else add(&p);
    start = end + 1;
  }
  if (json) add(json);  // last: its seconds.write covers the files before it
  return out;
}

PendingOutputs::PendingOutputs() = default;
PendingOutputs::~PendingOutputs() = default;

void PendingOutputs::add(std::unique_ptr<io::AtomicFile> f, ExportedFile what) {
  files_.push_back(std::move(f));
  what_.push_back(std::move(what));
}

void PendingOutputs::commit_all() {
  for (auto& f : files_) f->commit();
  files_.clear();
}

void run_exporters(const std::vector<const LoadedPlugin*>& exporters, io::GraspsDocument& doc,
                   const io::MapPlyData& map, const std::vector<uint32_t>& grasp_map_index,
                   const std::string& dir, PendingOutputs& pending) {
  auto t0 = std::chrono::steady_clock::now();
  // One view for every exporter (a plugin sees it const): a map of millions
  // of voxels is copied into it once, not once per format.
  ViewStorage st;
  build_view(st, doc, map, grasp_map_index, dir);
  for (const LoadedPlugin* p : exporters) {
    doc.s_write = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.v.seconds_write = doc.s_write;
    SinkState sink_state;
    sink_state.dir = dir;
    gm_output_sink sink{&sink_state, sink_open, sink_write};
    char err[1024] = {0};
    const gm_exporter* x = p->exporter();
    int rc = p->export_run({sizeof(gm_export_args), &st.v, &sink, err, sizeof err});
    if (rc != GM_OK)
      throw std::runtime_error(std::string("exporter '") + p->name + "' (" + x->format + ") failed: " +
                               (*err ? err : "no reason given") + " (" + p->path + ")");
    for (size_t f = 0; f < sink_state.files.size(); ++f)
      pending.add(std::move(sink_state.files[f]), {x->format, dir + "/" + sink_state.names[f]});
  }
}

}  // namespace graspmap
