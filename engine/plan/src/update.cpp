#include "graspmap/plan/update.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "graspmap/core/cancel.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/corridor.hpp"
#include "graspmap/influence.hpp"
#include "graspmap/plan/mass_summary.hpp"
#include "plan_internal.hpp"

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
  o.emplace_back("approach_clearance", exact_text(q.approach_clearance));
  std::string depths;
  for (double d : q.depths) depths += (depths.empty() ? "" : ",") + exact_text(d);
  o.emplace_back("depths", depths.empty() ? "none" : depths);
  return o;
}

void check_state_request(const PlanRequest& q) {
  if (q.at) throw UpdateRefused("a state covers a whole map; `local` scores one voxel");
}

namespace {

// The fragile voxels of a plan, as sorted runs.
std::vector<VoxelRun> fragile_runs(const PreparedPlan& p) {
  if (!p.fragile) return {};
  VoxelSet set;
  set.leaf = p.target.leaf;
  p.fragile->visit([&](const auto& g) {
    const GridShape& sh = g.shape();
    g.for_each_word([&](int64_t w, int64_t dj, int64_t dk, uint64_t word) {
      while (word) {
        const int b = __builtin_ctzll(word);
        const uint64_t rest = ~(word >> b);
        const int len = rest ? __builtin_ctzll(rest) : 64 - b;
        VoxelBox x;
        x.min = {int32_t(sh.min.i + w * 64 + b), int32_t(sh.min.j + dj), int32_t(sh.min.k + dk)};
        x.size[0] = uint32_t(len);
        set.boxes.push_back(x);
        word = len + b >= 64 ? 0 : word & ~(((uint64_t(1) << len) - 1) << b);
      }
    });
  });
  return VoxelRuns(set).runs();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Why every candidate is scored again, or "": a metric that reads contacts
// also reads the whole target's centre of mass and radius of gyration.
std::string whole_target_changed(const io::RunState& old, const PreparedPlan& p) {
  const Vec3& c = p.mass.centre_of_mass;
  if (same_bits(old.centre_of_mass.x, c.x) && same_bits(old.centre_of_mass.y, c.y) &&
      same_bits(old.centre_of_mass.z, c.z) && same_bits(old.radius_of_gyration, radius_of_gyration(p.mass)))
    return "";
  for (const SelectedMetric& m : p.metrics)
    if (m.api->needs & GM_NEEDS_CONTACTS)
      return "metric " + m.name + " reads the target's centre of mass and radius of gyration, which changed";
  return "";
}

// The body boxes whose occupancy decides a candidate's result: with a
// corridor the gripper's swept back (they hold the posed ones), with
// fragile zones the gripper's whole body (the fragile test reads it
// whatever the metrics need), else the probes' (InfluenceSetup's default).
std::optional<std::vector<Box>> read_body(const PreparedPlan& p, const PlanRequest& q) {
  if (q.approach_clearance > 0) return swept_back_gripper(p.gripper, q.approach_clearance).body;
  if (p.fragile) return p.gripper.body;
  return std::nullopt;
}

}  // namespace

io::RunState run_state_of(const PlanResult& r, const PlanRequest& q) {
  const PreparedPlan& p = *r.prepared;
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
  s.depth_blocks = r.sweep.depth_blocks();
  if (s.depth_blocks > 1 && r.depth_scores.empty())
    throw UpdateRefused("a state of a plan with depths needs every depth's scores (PlanRequest::keep_depth_scores)");
  s.scores = s.depth_blocks > 1 ? r.depth_scores : r.sweep.scores;
  s.fragile = fragile_runs(p);
  s.fragile_candidates = r.fragile;
  s.centre_of_mass = p.mass.centre_of_mass;
  s.radius_of_gyration = radius_of_gyration(p.mass);
  s.corridor = r.corridor;
  s.metric_terms = r.sweep.metric_terms;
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
  const uint32_t D = q.depths.empty() ? 1u : uint32_t(q.depths.size());
  if (old.rolls != q.rolls || old.metrics != p.metrics.size() || old.depth_blocks != D)
    throw UpdateRefused("the state's rolls, metrics or depths differ");
  if (old.corridor.size() != (q.approach_clearance > 0 ? records.size() : 0))
    throw UpdateRefused("the state's corridor counts do not match its candidates: run a full plan");
  if (!old.fragile_candidates.empty() && old.fragile_candidates.size() != records.size())
    throw UpdateRefused("the state's fragile flags do not match its candidates: run a full plan");

  UpdateResult out;
  const auto t0 = std::chrono::steady_clock::now();
  const ChangedVoxels& changed = *p.changed;
  out.changed_voxels = changed.count();
  NormalParams np;
  np.radius = q.normal_radius;
  const InfluenceSetup in(p.setup, q.depths.empty() ? std::vector<double>{q.standoff} : q.depths, q.rolls,
                          normal_radius(np), read_body(p, q));
  const std::vector<Index3>& voxels = p.target.surface.voxels;
  out.rescored_why = whole_target_changed(old, p);
  // 1 for a candidate scored again: touched by a change, or new.
  std::vector<uint8_t> fresh(p.candidates.size(), 1);
  if (out.rescored_why.empty()) {
    fresh = touched_voxels(changed, in, p.target.surface, p.candidates, q.threads);
    // A voxel that became fragile, or stopped being, changes the candidates
    // whose boxes hold it as an occupancy change would.
    const ChangedVoxels fragile(old.fragile, fragile_runs(p), p.target.leaf);
    if (fragile.count()) {
      const std::vector<uint8_t> more = touched_voxels(fragile, in, p.target.surface, p.candidates, q.threads);
      for (size_t c = 0; c < fresh.size(); ++c) fresh[c] |= more[c];
    }
  }
  std::vector<uint32_t> again;
  StateCandidates in_state(old);
  for (size_t c = 0; c < p.candidates.size(); ++c) {
    fresh[c] = fresh[c] || in_state.index_of(voxels[p.candidates[c]]) < 0;
    if (fresh[c]) again.push_back(p.candidates[c]);
  }
  out.rescored = again.size();
  out.seconds_dirty = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  SweepResult part = planner.sweep(again);
  if (part.cancelled || cancelled(cancel)) throw Interrupted();
  const std::vector<uint32_t> part_corridor =
      q.approach_clearance > 0 ? plan_detail::count_corridor(p, q, again) : std::vector<uint32_t>{};
  const std::vector<uint8_t> part_fragile = p.fragile ? plan_detail::count_fragile(p, q, again) : std::vector<uint8_t>{};
  // The whole sweep: the rescored candidates' results and the state's.
  const uint32_t R = q.rolls;
  SweepResult all;
  all.voxels = p.candidates;
  all.rolls = R;
  all.standoff = part.standoff;
  all.depths = part.depths;
  // Appended in candidate order rather than sized first: each array's
  // pages are touched once, by the values themselves. With depths, one
  // block of every candidate per depth, as the state's records and the
  // rescored sweep's.
  const size_t n = size_t(p.candidates.size()) * R * D;
  const uint64_t old_block = records.size() / D, part_block = uint64_t(again.size()) * R;
  all.terms.reserve(n);
  all.scores.resize(p.metrics.size());
  for (std::vector<double>& m : all.scores) m.reserve(n);
  const bool settled = !part.settled.empty() || records.has_settled();
  if (settled) all.settled.reserve(n);
  const bool with_corridor = q.approach_clearance > 0;
  CandidateMarks marks;
  if (with_corridor) marks.corridor.reserve(n);
  // A state without fragile zones had no fragile candidate, and a reused
  // candidate's boxes hold no voxel whose fragility changed.
  const bool with_fragile = p.fragile.has_value();
  if (with_fragile) marks.fragile.reserve(n);
  // A metric's own terms, `width` per candidate (0: none).
  all.metric_terms.resize(p.metrics.size());
  std::vector<size_t> width(p.metrics.size(), 0);
  for (size_t m = 0; m < width.size(); ++m)
    if ((width[m] = p.metrics[m].api->term_count)) {
      if (old.metric_terms.size() <= m || old.metric_terms[m].size() != records.size() * width[m])
        throw UpdateRefused("the state lacks metric " + p.metrics[m].name + "'s own terms: run a full plan");
      all.metric_terms[m].reserve(n * width[m]);
    }
  std::vector<double> scores(all.scores.size());
  for (uint32_t d = 0; d < D; ++d) {
    size_t next = 0;  // in `again`, which is in candidate order
    StateCandidates record_of(old);
    for (size_t c = 0; c < p.candidates.size(); ++c) {
      // The state's records are in candidate order, as the candidates are.
      const uint64_t was = fresh[c] ? 0 : uint64_t(record_of.index_of(voxels[p.candidates[c]]));
      while (!fresh[c] && records.position() < d * old_block + was * R) records.skip();
      for (uint32_t k = 0; k < R; ++k) {
        const size_t from = fresh[c] ? d * part_block + next * R + k : d * old_block + was * R + k;
        if (fresh[c]) {
          all.terms.push_back(part.terms[from]);
          if (settled) all.settled.push_back(part.settled.empty() ? 0 : part.settled[from]);
          for (size_t m = 0; m < all.scores.size(); ++m) all.scores[m].push_back(part.scores[m][from]);
        } else {
          uint8_t flag;
          records.read(all.terms.emplace_back(), flag, scores.data());
          if (settled) all.settled.push_back(flag);
          for (size_t m = 0; m < all.scores.size(); ++m) all.scores[m].push_back(scores[m]);
        }
        if (with_corridor) marks.corridor.push_back(fresh[c] ? part_corridor[from] : old.corridor[from]);
        if (with_fragile)
          marks.fragile.push_back(fresh[c]                           ? part_fragile[from]
                                  : old.fragile_candidates.empty() ? uint8_t(0)
                                                                   : old.fragile_candidates[from]);
        for (size_t m = 0; m < width.size(); ++m) {
          if (!width[m]) continue;
          const double* t = (fresh[c] ? part.metric_terms[m].data() : old.metric_terms[m].data()) + from * width[m];
          all.metric_terms[m].insert(all.metric_terms[m].end(), t, t + width[m]);
        }
      }
      next += fresh[c];
    }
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
  out.plan = std::move(planner).finish(std::move(all), std::move(marks));
  return out;
}

}  // namespace graspmap
