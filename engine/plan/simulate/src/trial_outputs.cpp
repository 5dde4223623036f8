#include "graspmap/plan/trial_outputs.hpp"

#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "graspmap/core/text.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/sim/trial_statistics.hpp"

namespace graspmap {

namespace trial_outputs_internal {

using ojson = nlohmann::ordered_json;

ojson vec(const Vec3& v) { return ojson::array({v.x, v.y, v.z}); }

ojson optional_number(const std::optional<double>& v) { return v ? ojson(*v) : ojson(nullptr); }

ojson engine_json(const SimulateResult& s, const TrialsRun& run) {
  return {{"name", "graspmap"}, {"version", run.version}, {"threads", s.threads}};
}

ojson run_json(const SimulateResult& s, const TrialsRun& run) {
  return {{"command", run.command}, {"input_sha256", s.plan.prepared->input_sha256}};
}

ojson protocol_json(const sim::TrialProtocol& p) {
  ojson o = ojson::object();
  for (const auto& kv : p.parameters()) o[kv.first] = kv.second;
  return o;
}

ojson target_json(const PreparedPlan& job) {
  const MassProperties& m = job.mass;
  ojson inertia = ojson::array();
  for (const auto& row : m.inertia)
    for (double v : row) inertia.push_back(v + 0.0);  // a zero product of inertia is 0, not -0
  return {{"source", job.target.source},
          {"reader", job.target.reader},
          {"resolution", job.target.leaf},
          {"occupied_voxels", job.target.occupied},
          {"surface_voxels", job.target.surface.voxels.size()},
          {"volume", m.volume},
          {"mass", m.mass},
          {"centre_of_mass", vec(m.centre_of_mass)},
          {"inertia", inertia}};
}

ojson gripper_json(const Gripper& g) {
  ojson body = ojson::array();
  for (const Box& b : g.body) body.push_back({{"min", vec(b.lo)}, {"max", vec(b.hi)}});
  return {{"name", g.name},   {"source", g.source},       {"width", g.width},
          {"depth", g.depth}, {"thickness", g.thickness}, {"body", body}};
}

ojson trial_json(const SimulatedTrial& t, const std::vector<SelectedMetric>& metrics) {
  ojson scores = ojson::object();
  for (size_t m = 0; m < metrics.size(); ++m) scores[metrics[m].name] = t.scores[m];
  const sim::TrialResult& r = t.result;
  ojson tests = ojson::array();
  for (const sim::DisturbanceTest& d : r.tests)
    tests.push_back({{"axis", sim::axis_name(d.axis)},
                     {"kind", d.torque ? "torque" : "force"},
                     {"reached", d.reached},
                     {"limit", d.limit}});
  const char* failure = sim::failure_name(r.failure);
  return {{"voxel", {t.voxel.i, t.voxel.j, t.voxel.k}},
          {"roll_index", t.candidate.roll},
          {"position", vec(t.frame.o)},
          {"quaternion_wxyz", frame_quaternion(t.frame)},
          {"scores", scores},
          {"success", r.success},
          {"failure", *failure ? ojson(failure) : ojson(nullptr)},
          {"held", r.held},
          {"tests", tests}};
}

double trials_per_second(const SimulateResult& s) {
  return s.seconds > 0 ? double(s.trials.size()) / s.seconds : 0.0;
}

}  // namespace trial_outputs_internal

std::string encode_trials_json(const SimulateResult& s, const TrialsRun& run) {
  using namespace trial_outputs_internal;
  const PreparedPlan& job = *s.plan.prepared;
  ojson j;
  j["format_version"] = 1;
  j["engine"] = engine_json(s, run);
  j["run"] = run_json(s, run);
  j["target"] = target_json(job);
  j["gripper"] = gripper_json(job.gripper);
  j["protocol"] = protocol_json(s.protocol);
  ojson metrics = ojson::array();
  for (const SelectedMetric& m : job.metrics) {
    ojson params = ojson::object();
    for (const auto& kv : m.params()) params[kv.first] = kv.second;
    metrics.push_back({{"name", m.name}, {"id", m.id}, {"params", params}});
  }
  j["metrics"] = metrics;
  j["rolls"] = s.plan.sweep.rolls;
  j["seconds"] = {{"load", job.target.seconds_load},
                  {"prepare", job.target.seconds_prepare},
                  {"score", s.plan.sweep.seconds},
                  {"trials", s.seconds}};
  ojson trials = ojson::array();
  for (const SimulatedTrial& t : s.trials) trials.push_back(trial_json(t, job.metrics));
  j["trials"] = trials;
  return j.dump(2) + "\n";
}

std::string encode_trials_csv(const SimulateResult& s) {
  const std::vector<SelectedMetric>& metrics = s.plan.prepared->metrics;
  std::ostringstream o;
  o << "voxel_i,voxel_j,voxel_k,roll_index,x,y,z,qw,qx,qy,qz";
  for (const SelectedMetric& m : metrics) o << ",score_" << m.name;
  o << ",success,failure,held";
  for (int t = 0; t < sim::kDisturbanceTests; ++t) {
    const std::string name = std::string(t < 6 ? "force" : "torque") + "_" + sim::axis_name(t % 6);
    o << "," << name << "_reached," << name << "_limit";
  }
  o << "\n";
  for (const SimulatedTrial& t : s.trials) {
    const std::array<double, 4> q = frame_quaternion(t.frame);
    o << t.voxel.i << "," << t.voxel.j << "," << t.voxel.k << "," << t.candidate.roll << "," << exact_text(t.frame.o.x)
      << "," << exact_text(t.frame.o.y) << "," << exact_text(t.frame.o.z);
    for (double v : q) o << "," << exact_text(v);
    for (double v : t.scores) o << "," << exact_text(v);
    const sim::TrialResult& r = t.result;
    o << "," << (r.success ? "true" : "false") << "," << sim::failure_name(r.failure) << "," << exact_text(r.held);
    for (const sim::DisturbanceTest& d : r.tests) o << "," << exact_text(d.reached) << "," << exact_text(d.limit);
    o << "\n";
  }
  return o.str();
}

std::string encode_summary_json(const SimulateResult& s, const TrialsRun& run) {
  using namespace trial_outputs_internal;
  const std::vector<SelectedMetric>& metrics = s.plan.prepared->metrics;
  std::vector<bool> success;
  std::vector<double> held;
  size_t successes = 0;
  for (const SimulatedTrial& t : s.trials) {
    success.push_back(t.result.success);
    held.push_back(t.result.held);
    successes += t.result.success;
  }
  ojson j;
  j["format_version"] = 1;
  j["engine"] = engine_json(s, run);
  j["run"] = run_json(s, run);
  j["protocol"] = protocol_json(s.protocol);
  j["trials"] = s.trials.size();
  j["successes"] = successes;
  j["trials_per_second"] = trials_per_second(s);
  j["top_k"] = run.top;
  ojson per_metric = ojson::object();
  for (size_t m = 0; m < metrics.size(); ++m) {
    std::vector<double> scores;
    for (const SimulatedTrial& t : s.trials) scores.push_back(t.scores[m]);
    ojson bins = ojson::array();
    for (const sim::ScoreBin& b : sim::score_bins(scores, success))
      bins.push_back({{"lo", b.lo}, {"hi", b.hi}, {"trials", b.trials}, {"successes", b.successes}});
    per_metric[metrics[m].name] = {{"auc", optional_number(sim::roc_auc(scores, success))},
                                   {"spearman", optional_number(sim::spearman(scores, held))},
                                   {"success_rate_top_k", optional_number(sim::top_k_success_rate(scores, success, run.top))},
                                   {"deciles", bins}};
  }
  j["metrics"] = per_metric;
  return j.dump(2) + "\n";
}

}  // namespace graspmap
