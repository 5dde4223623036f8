#include "graspmap/plan/update.hpp"

#include <algorithm>
#include <chrono>

#include "graspmap/core/cancel.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/influence.hpp"

namespace graspmap {

namespace {

std::string box_text(const Box& b) {
  return exact_text(b.lo.x) + "," + exact_text(b.lo.y) + "," + exact_text(b.lo.z) + "," + exact_text(b.hi.x) + "," +
         exact_text(b.hi.y) + "," + exact_text(b.hi.z);
}

// The state's candidates, walked once in voxel order: a voxel's record
// index (candidate * rolls is its first record) or -1 where it was not a
// candidate there. Voxels are asked for in ascending order.
class StateCandidates {
 public:
  explicit StateCandidates(const io::RunState& s) : s_(s) {}
  int64_t index_of(const Index3& v) {
    const std::vector<Index3>& old = s_.voxels;
    while (at_ < old.size() && in_voxel_order(old[at_], v)) before_ += s_.candidate[at_++] != 0;
    return at_ < old.size() && old[at_] == v && s_.candidate[at_] ? int64_t(before_) : -1;
  }

 private:
  const io::RunState& s_;
  size_t at_ = 0;        // in the state's surface voxels
  uint64_t before_ = 0;  // candidates before at_
};

void check_state(const io::RunState& old, const std::vector<std::pair<std::string, std::string>>& now) {
  for (size_t o = 0; o < std::max(old.options.size(), now.size()); ++o) {
    const std::string key = o < now.size() ? now[o].first : old.options[o].first;
    const std::string was = o < old.options.size() && old.options[o].first == key ? old.options[o].second : "(none)";
    const std::string is = o < now.size() ? now[o].second : "(none)";
    if (was != is)
      throw UpdateRefused("the state was made with " + key + " " + was + ", this update has " + is +
                          ": give the plan's options, or run a full plan");
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> score_options(const PreparedPlan& p, const PlanRequest& q) {
  std::vector<std::pair<std::string, std::string>> o;
  o.emplace_back("leaf", exact_text(p.target.leaf));
  const Gripper& g = p.gripper;
  o.emplace_back("gripper", g.name);
  o.emplace_back("gripper_size", exact_text(g.width) + "," + exact_text(g.depth) + "," + exact_text(g.thickness));
  std::string body;
  for (const Box& b : g.body) body += (body.empty() ? "" : ";") + box_text(b);
  o.emplace_back("gripper_body", body);
  std::string metrics;
  for (const SelectedMetric& m : p.metrics) {
    metrics += (metrics.empty() ? "" : ",") + m.name;
    std::string params;
    for (const auto& [k, v] : m.params()) params += (params.empty() ? "" : ",") + k + "=" + exact_text(v);
    o.emplace_back("params_" + m.name, params);
  }
  o.emplace_back("metrics", metrics);
  o.emplace_back("rolls", std::to_string(q.rolls));
  o.emplace_back("standoff", exact_text(q.standoff));
  NormalParams np;
  np.radius = q.normal_radius;
  o.emplace_back("normal_radius", std::to_string(normal_radius(np)));
  o.emplace_back("roi", q.roi ? box_text(*q.roi) : "none");
  return o;
}

void check_state_request(const PlanRequest& q) {
  if (!q.fragile.empty())
    throw UpdateRefused("--fragile is not covered by plan --state and update: run a full plan");
  if (q.at) throw UpdateRefused("a state covers a whole map; `local` scores one voxel");
  // Their probes reach beyond the influence boxes (graspmap/influence.hpp) or
  // their candidates are not the surface's: a state cannot say what they changed.
  if (!q.depths.empty()) throw UpdateRefused("--depths is not covered by plan --state and update: run a full plan");
  if (q.approach_clearance > 0)
    throw UpdateRefused("--approach-clearance is not covered by plan --state and update: run a full plan");
  if (!q.filters.empty())
    throw UpdateRefused("--approach-cone and --reach are not covered by plan --state and update: run a full plan");
}

namespace {

// The state keeps the probe terms and scores, not a metric's own terms.
void check_state_metrics(const PreparedPlan& p) {
  for (const SelectedMetric& m : p.metrics)
    if (m.api->term_count)
      throw UpdateRefused("metric " + m.name + " has terms of its own, which plan --state does not keep: run a full plan");
}

}  // namespace

io::RunState run_state_of(const PlanResult& r, const PlanRequest& q) {
  const PreparedPlan& p = *r.prepared;
  check_state_metrics(p);
  io::RunState s;
  s.options = score_options(p, q);
  s.leaf = p.target.leaf;
  if (p.voxels) s.occupied = p.voxels->runs();
  s.rolls = r.sweep.rolls;
  s.metrics = uint32_t(r.sweep.scores.size());
  s.voxels = p.target.surface.voxels;
  s.normals = p.target.surface.normals;
  s.candidate.assign(s.voxels.size(), 0);
  for (uint32_t si : r.sweep.voxels) s.candidate[si] = 1;
  s.terms.assign(r.sweep.terms.begin(), r.sweep.terms.end());
  s.settled = r.sweep.settled;
  s.scores = r.sweep.scores;
  return s;
}

UpdateResult run_update(PlanRequest request, io::OpenedRunState earlier, PlanHooks hooks) {
  check_state_request(request);
  if (request.backend == PlanBackend::Mpi) throw UpdateRefused("--backend mpi is for plan: update runs in one process");
  auto head = std::make_shared<const io::RunState>(std::move(earlier.head));
  const io::RunState& old = *head;
  io::StateRecords& records = earlier.records;
  request.earlier = std::move(head);
  const PlanRequest q = request;
  const std::atomic<bool>* cancel = hooks.cancel;
  Planner planner(std::move(request), std::move(hooks));
  planner.prepare();
  const PreparedPlan& p = planner.prepared();
  check_state(old, score_options(p, q));
  check_state_metrics(p);
  if (old.rolls != q.rolls || old.metrics != p.metrics.size()) throw UpdateRefused("the state's rolls or metrics differ");

  UpdateResult out;
  const auto t0 = std::chrono::steady_clock::now();
  const ChangedVoxels& changed = *p.changed;
  out.changed_voxels = changed.count();
  NormalParams np;
  np.radius = q.normal_radius;
  const InfluenceSetup in(p.setup, q.standoff, q.rolls, normal_radius(np));
  const std::vector<Index3>& voxels = p.target.surface.voxels;
  // 1 for a candidate scored again: touched by a change, or new.
  std::vector<uint8_t> fresh = touched_voxels(changed, in, p.target.surface, p.candidates, q.threads);
  std::vector<uint32_t> again;
  StateCandidates was(old);
  for (size_t c = 0; c < p.candidates.size(); ++c) {
    fresh[c] = fresh[c] || was.index_of(voxels[p.candidates[c]]) < 0;
    if (fresh[c]) again.push_back(p.candidates[c]);
  }
  out.rescored = again.size();
  out.seconds_dirty = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  SweepResult part = planner.sweep(again);
  if (part.cancelled || cancelled(cancel)) throw Interrupted();
  // The whole sweep: the rescored candidates' results and the state's.
  const uint32_t R = q.rolls;
  SweepResult all;
  all.voxels = p.candidates;
  all.rolls = R;
  // Appended in candidate order rather than sized first: each array's
  // pages are touched once, by the values themselves.
  const size_t n = size_t(p.candidates.size()) * R;
  all.terms.reserve(n);
  all.scores.resize(p.metrics.size());
  for (std::vector<double>& m : all.scores) m.reserve(n);
  const bool settled = !part.settled.empty() || records.has_settled();
  if (settled) all.settled.reserve(n);
  std::vector<double> scores(all.scores.size());
  size_t next = 0;  // in `again`, which is in candidate order
  StateCandidates record_of(old);
  for (size_t c = 0; c < p.candidates.size(); ++c) {
    // The state's records are in candidate order, as the candidates are.
    if (!fresh[c]) {
      const uint64_t first = uint64_t(record_of.index_of(voxels[p.candidates[c]])) * R;
      while (records.position() < first) records.skip();
    }
    for (uint32_t k = 0; k < R; ++k) {
      if (fresh[c]) {
        const size_t from = next * R + k;
        all.terms.push_back(part.terms[from]);
        if (settled) all.settled.push_back(part.settled.empty() ? 0 : part.settled[from]);
        for (size_t m = 0; m < all.scores.size(); ++m) all.scores[m].push_back(part.scores[m][from]);
      } else {
        uint8_t flag;
        records.read(all.terms.emplace_back(), flag, scores.data());
        if (settled) all.settled.push_back(flag);
        for (size_t m = 0; m < all.scores.size(); ++m) all.scores[m].push_back(scores[m]);
      }
    }
    next += fresh[c];
  }
  while (records.position() < records.size()) records.skip();
  records.check_end();
  all.threads = part.threads;
  all.seconds = part.seconds;
  all.seconds_setup = part.seconds_setup;
  all.cpu_seconds = part.cpu_seconds;
  all.templated = part.templated;
  all.templates = part.templates;
  all.device = part.device;
  all.notes = part.notes;
  out.plan = std::move(planner).finish(std::move(all));
  return out;
}

}  // namespace graspmap
