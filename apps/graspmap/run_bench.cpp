// `graspmap bench`: the end-to-end benchmark (docs/performance.md).
//
// In one process and on the same prepared target, for every configuration
// (target x gripper x leaf W/div) and metric: the reference path (one
// liboctomap search per voxel centre of each posed box's bounding box and per
// ray cell, one thread) on a fixed, evenly spaced sample of the candidates,
// and the fast path on all of them with each requested thread count. Prints
// rates, speed-ups, two-thread scaling, the largest score difference on the
// shared sample (must be 0), memory while scoring, and what one candidate
// touches. Exit status 1 when the two paths disagree anywhere: that, never a
// time, is what the CI smoke test asserts.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/core/text.hpp"
#include "graspmap/plan/gripper_choice.hpp"
#include "graspmap/plan/target_sources.hpp"
#include "graspmap/target.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/sweep.hpp"
#include "options.hpp"
#include "request.hpp"
#include "targets.hpp"

namespace graspmap::app {

namespace {

using nlohmann::json;

// Heap bytes in use (glibc's mallinfo2, every arena): the small blocks
// handed out plus the blocks mmapped on their own. The difference across a
// sweep is the heap it leaves held: its result's arrays, nothing per thread
// or per candidate (the per-thread buffers are freed when it returns; the
// terms come from HugePageAllocator's own mmap, not from malloc).
uint64_t heap_in_use() {
  const struct mallinfo2 mi = mallinfo2();
  return uint64_t(mi.uordblks) + uint64_t(mi.hblkhd);
}

struct BenchOptions {
  std::vector<std::string> targets;
  std::vector<std::string> grippers{"simple", "robotiq-2f85"};
  std::vector<int> divs{8, 16, 32};
  std::string metrics = "1,7";
  unsigned sample = 10000;
  std::vector<int> threads{1, 2};
  unsigned rolls = 4;
  uint64_t max_candidates = 0;
  int repeat = 3;
  bool json = false, smoke = false, quiet = false, no_cassini = false;
  std::string json_out;
  std::vector<std::string> plugin_dirs;
  std::string layout = "auto";  // --layout, --max-memory: as for plan
  uint64_t max_memory = 0;
};

BenchOptions g_opt;

// ---- process memory ----------------------------------------------------------
uint64_t status_kib(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const size_t n = std::strlen(key);
  while (std::getline(f, line))
    if (line.compare(0, n, key) == 0) return std::strtoull(line.c_str() + n + 1, nullptr, 10);
  return 0;
}
uint64_t rss_bytes() { return status_kib("VmRSS") * 1024; }
uint64_t hwm_bytes() { return status_kib("VmHWM") * 1024; }
uint64_t g_run_peak = 0;  // the whole run's peak, kept across resets of VmHWM
// Resets VmHWM to the current RSS (Linux: "5" to clear_refs); false when refused.
bool reset_hwm() {
  g_run_peak = std::max(g_run_peak, hwm_bytes());
  std::ofstream f("/proc/self/clear_refs");
  if (!f) return false;
  f << "5";
  f.close();
  return !f.fail();
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// ---- the machine's word throughput ------------------------------------------
struct Machine {
  double popcount_words_per_s = 0;  // L1-resident popcount, one thread
  double memory_words_per_s = 0;    // streaming popcount over 256 MiB, one thread
};

__attribute__((noinline)) uint64_t popcount_words(const uint64_t* w, size_t n) {
  uint64_t s = 0;
  for (size_t i = 0; i < n; ++i) s += uint64_t(__builtin_popcountll(w[i]));
  return s;
}
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
__attribute__((target("popcnt"), noinline)) uint64_t popcount_words_hw(const uint64_t* w, size_t n) {
  uint64_t s = 0;
  for (size_t i = 0; i < n; ++i) s += uint64_t(__builtin_popcountll(w[i]));
  return s;
}
#endif

Machine measure_machine() {
  Machine m;
  auto pc = [](const uint64_t* w, size_t n) {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
    if (__builtin_cpu_supports("popcnt")) return popcount_words_hw(w, n);
#endif
    return popcount_words(w, n);
  };
  std::vector<uint64_t> small(512);
  for (size_t i = 0; i < small.size(); ++i) small[i] = 0x9E3779B97F4A7C15ull * (i + 1);
  volatile uint64_t sink = 0;
  double best = 0;
  for (int rep = 0; rep < 5; ++rep) {
    double t0 = now_s();
    for (int it = 0; it < 20000; ++it) sink = sink + pc(small.data(), small.size());
    double t = now_s() - t0;
    best = std::max(best, 20000.0 * double(small.size()) / t);
  }
  m.popcount_words_per_s = best;
  std::vector<uint64_t> big(size_t(32) << 20, 0x5555555555555555ull);  // 256 MiB
  best = 0;
  for (int rep = 0; rep < 3; ++rep) {
    double t0 = now_s();
    sink = sink + pc(big.data(), big.size());
    double t = now_s() - t0;
    best = std::max(best, double(big.size()) / t);
  }
  m.memory_words_per_s = best;
  (void)sink;
  return m;
}

// ---- one configuration ---------------------------------------------------------
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<uint32_t> evenly(size_t total, size_t want) {
  std::vector<uint32_t> v;
  if (want >= total) {
    for (size_t i = 0; i < total; ++i) v.push_back(uint32_t(i));
    return v;
  }
  for (size_t q = 0; q < want; ++q) v.push_back(uint32_t(q * total / want));
  return v;
}

std::string div_name(int d) { return "W/" + std::to_string(d); }

struct FastRun {
  int threads = 1;
  std::vector<double> loop_s, cpu_s;
  double setup_s = 0;
  uint64_t peak_rss = 0, heap_held = 0;
};

// One configuration's prepared target and the candidates both paths score.
struct Config {
  Gripper gripper;
  PreparedTarget target;
  uint64_t prepare_peak = 0;
  std::vector<uint32_t> fast_voxels;  // the fast path's candidates' voxels
  std::vector<uint32_t> pos;          // the reference sample: places in fast_voxels
  std::vector<uint32_t> ref_voxels;   // and their voxels
  uint64_t cand = 0;
};

// What the memory table adds up over a configuration's metrics.
struct ScoringMemory {
  uint64_t peak = 0, heap = 0, map_bytes = 0;
};

// The target read at leaf W/div of the gripper (the plan facade's target
// loading and gripper, shaped once at that leaf), prepared without the
// plan's resolution check: any W/div is measured; the fast path's evenly
// spaced voxels and the reference's sample.
Config prepare_config(const PluginRegistry& reg, const std::string& source, const std::string& gripper_name, int div,
                      json& J) {
  GripperChoice gripper(gripper_name);
  const double leaf = gripper.region().width / div;
  J["target"] = source;
  J["gripper"] = gripper_name;
  J["leaf_div"] = div;
  J["leaf"] = leaf;
  malloc_trim(0);
  reset_hwm();
  const double t0 = now_s();
  TargetSources sources;
  sources.sources = {source};
  sources.leaf = leaf;
  LoadedTargets loaded = load_targets(reg, sources, nullptr);
  const double load_s = now_s() - t0;
  Config c;
  c.gripper = std::move(gripper).at_leaf(loaded.set.leaf);
  c.target = prepare_target(std::move(loaded.set), c.gripper, 0, NormalParams{}, 0, layout_option(g_opt.layout));
  c.prepare_peak = hwm_bytes();
  const PreparedTarget& T = c.target;
  const Surface& S = T.surface;
  J["reader"] = loaded.reader;
  J["occupied"] = T.occupied;
  J["surface_voxels"] = S.voxels.size();
  J["seconds_load"] = load_s;
  J["seconds_prepare"] = T.seconds_prepare;
  const GridShape& gs = T.grid.shape();
  J["grid"] = {gs.nx, gs.ny, gs.nz};
  J["layout"] = layout_name(T.grid.layout());
  c.fast_voxels = evenly(S.voxels.size(), g_opt.max_candidates ? (g_opt.max_candidates + g_opt.rolls - 1) / g_opt.rolls
                                                               : S.voxels.size());
  c.cand = uint64_t(c.fast_voxels.size()) * g_opt.rolls;
  c.pos = evenly(c.fast_voxels.size(), (g_opt.sample + g_opt.rolls - 1) / g_opt.rolls);
  for (uint32_t p : c.pos) c.ref_voxels.push_back(c.fast_voxels[p]);
  J["candidates"] = c.cand;
  J["reference_sample"] = uint64_t(c.ref_voxels.size()) * g_opt.rolls;
  if (!g_opt.quiet)
    std::fprintf(stderr, "bench: %s, %s, h = %s = %.6g m: %zu surface voxels, %" PRIu64 " candidates\n",
                 source.c_str(), gripper_name.c_str(), div_name(div).c_str(), leaf, S.voxels.size(), c.cand);
  return c;
}

// The fast path, every thread count, repeated. The thread counts take turns
// within each repetition, so that a slow minute of this shared machine hits
// both sides of a scaling ratio (scaling_paired_median). `keep1` is the
// first sweep; `identical` whether every other one gave its bits.
struct FastSweeps {
  std::vector<FastRun> runs;
  SweepResult keep1;
  bool identical = true;
};

FastSweeps fast_sweeps(const Config& c, const ProbeSetup& setup, const std::vector<SelectedMetric>& one,
                       ScoringMemory& mem) {
  FastSweeps f;
  f.runs.resize(g_opt.threads.size());
  for (size_t ti = 0; ti < f.runs.size(); ++ti) f.runs[ti].threads = g_opt.threads[ti];
  SweepOptions so;
  so.rolls = g_opt.rolls;
  so.backend = Backend::Cpu;
  for (int rep = 0; rep < std::max(1, g_opt.repeat); ++rep) {
    for (FastRun& fr : f.runs) {
      malloc_trim(0);
      reset_hwm();
      so.threads = fr.threads;
      const uint64_t h0 = heap_in_use();
      SweepResult r = run_sweep(c.target.grid, c.target.surface, setup, one, c.fast_voxels, so);
      const uint64_t h1 = heap_in_use();
      fr.heap_held = h1 > h0 ? h1 - h0 : 0;
      // The scoring peak of a plan run: the first sweep, before this
      // harness keeps a result around to compare the others with.
      if (f.keep1.voxels.empty()) mem.peak = std::max(mem.peak, hwm_bytes());
      fr.peak_rss = std::max(fr.peak_rss, hwm_bytes());
      fr.loop_s.push_back(r.seconds - r.seconds_setup);
      fr.cpu_s.push_back(r.cpu_seconds);
      fr.setup_s = r.seconds_setup;
      mem.map_bytes = r.voxels.size() * 4 + r.terms.size() * sizeof(ProbeTerms) +
                      r.scores.size() * r.candidates() * sizeof(double);
      if (f.keep1.voxels.empty()) {
        f.keep1 = std::move(r);
      } else if (r.scores[0] != f.keep1.scores[0] || !(r.terms == f.keep1.terms)) {
        f.identical = false;
      }
      mem.heap = std::max(mem.heap, fr.heap_held);
    }
  }
  return f;
}

// One thread, after malloc_trim: the variants of the fast path and the reference.
SweepResult one_thread_sweep(const Config& c, const ProbeSetup& setup, const std::vector<SelectedMetric>& one,
                             const std::vector<uint32_t>& voxels, Backend backend, bool exact_terms,
                             bool span_templates) {
  malloc_trim(0);
  SweepOptions so;
  so.rolls = g_opt.rolls;
  so.threads = 1;
  so.backend = backend;
  so.exact_terms = exact_terms;
  so.span_templates = span_templates;
  return run_sweep(c.target.grid, c.target.surface, setup, one, voxels, so);
}

// The largest score difference and the term mismatches on the shared sample.
struct Agreement {
  double maxdiff = 0;
  uint64_t term_mismatch = 0;
};

Agreement compare_with_reference(const Config& c, const SweepResult& keep1, const SweepResult& all_terms,
                                 const SweepResult& ref) {
  Agreement a;
  for (size_t q = 0; q < c.pos.size(); ++q)
    for (uint32_t k = 0; k < g_opt.rolls; ++k) {
      const size_t cf = size_t(c.pos[q]) * g_opt.rolls + k, cr = q * g_opt.rolls + k;
      a.maxdiff = std::max(a.maxdiff, std::fabs(keep1.scores[0][cf] - ref.scores[0][cr]));
      a.maxdiff = std::max(a.maxdiff, std::fabs(all_terms.scores[0][cf] - ref.scores[0][cr]));
      if (!(all_terms.terms[cf] == ref.terms[cr])) ++a.term_mismatch;
      // A settled candidate: the region's counts exact, the collisions a
      // lower bound of the reference's; any other candidate: every term.
      const ProbeTerms &x = keep1.terms[cf], &y = ref.terms[cr];
      const bool ok = !keep1.settled.empty() && keep1.settled[cf]
                          ? x.region_total == y.region_total && x.region_occupied == y.region_occupied &&
                                x.collisions <= y.collisions
                          : x == y;
      if (!ok) ++a.term_mismatch;
    }
  return a;
}

// The one-thread rates of the fast runs (median, best, per CPU second).
struct OneThreadRates {
  double median = 0, best = 0, cpu = 0;
};

json fast_json(const std::vector<FastRun>& runs, uint64_t cand, OneThreadRates& rate1) {
  json F = json::array();
  for (const FastRun& fr : runs) {
    const double best = *std::min_element(fr.loop_s.begin(), fr.loop_s.end());
    const double med = median(fr.loop_s);
    const double cpu = median(fr.cpu_s);
    const double r_best = double(cand) / best / fr.threads, r_med = double(cand) / med / fr.threads;
    if (fr.threads == 1) rate1 = {r_med, r_best, double(cand) / cpu};
    F.push_back({{"threads", fr.threads},
                 {"seconds_best", best},
                 {"seconds_median", med},
                 {"cpu_seconds_median", cpu},
                 {"seconds_brick_index", fr.setup_s},
                 {"candidates_per_s_per_thread_best", r_best},
                 {"candidates_per_s_per_thread_median", r_med},
                 {"candidates_per_cpu_s", double(cand) / cpu},
                 {"peak_rss_harness_bytes", fr.peak_rss},  // with the harness's kept copy of a result
                 {"heap_bytes_held", fr.heap_held},
                 {"repeats", fr.loop_s.size()}});
  }
  const FastRun* one_thread = nullptr;
  for (const FastRun& fr : runs)
    if (fr.threads == 1) one_thread = &fr;
  for (size_t ti = 0; ti < F.size(); ++ti) {
    json& f = F[ti];
    // Throughput with n threads over one thread, repetition by repetition
    // (the two sweeps ran back to back), then the median of those ratios.
    if (one_thread) {
      std::vector<double> ratio;
      for (size_t rep = 0; rep < runs[ti].loop_s.size() && rep < one_thread->loop_s.size(); ++rep)
        ratio.push_back(one_thread->loop_s[rep] / runs[ti].loop_s[rep]);
      f["scaling_paired_median"] = median(ratio);
    }
    if (rate1.best > 0)
      f["scaling_best"] = f["candidates_per_s_per_thread_best"].get<double>() * f["threads"].get<double>() / rate1.best;
    // What the threads would give on free cores: per-thread CPU efficiency
    // times the thread count (memory and cache sharing show here, time
    // slicing by other processes does not).
    if (rate1.cpu > 0)
      f["scaling_cpu"] = f["candidates_per_cpu_s"].get<double>() * f["threads"].get<double>() / rate1.cpu;
  }
  return F;
}

// What one candidate touches (fast path with its score floor, one thread,
// the sample): the counters and the words per candidate.
ProbeStats per_candidate_stats(const Config& c, const ProbeSetup& setup, const std::vector<SelectedMetric>& one,
                               const BrickIndex& bricks) {
  const PreparedTarget& T = c.target;
  const Surface& S = T.surface;
  ProbeStats st;
  std::vector<gm_ray> rays(std::max<uint32_t>(setup.rays(), 1));
  gm_probes p;
  const ScoreFloor floor(one);
  // The templates the sweep of every candidate plans (the sample's
  // candidates take them where that sweep would).
  SpanTemplates tpl(S, c.fast_voxels, setup.boxes, T.grid.shape(), g_opt.rolls, 0, kTemplateMinVoxels,
                    kTemplateMaxRows);
  for (size_t j = 0; j < tpl.jobs(); ++j) tpl.build(j, setup.boxes);
  T.grid.visit([&](const auto& g) {
    for (uint32_t v : c.ref_voxels)
      for (uint32_t k = 0; k < g_opt.rolls; ++k) {
        Frame f = candidate_frame(voxel_centre(S.voxels[v], T.leaf), S.normals[v], 0, k, g_opt.rolls);
        FastProbeOptions o((setup.needs & GM_NEEDS_BODY) ? &bricks : nullptr);
        o.stats = &st;
        o.floor = &floor;
        o.through(tpl.find(S.normals[v], k), S.voxels[v]);
        probe_fast(g, S, setup, f, p, rays.data(), o);
      }
  });
  return st;
}

json per_candidate_json(const ProbeStats& st) {
  const double n = double(std::max<uint64_t>(st.candidates, 1));
  const double words = (double(st.span_words) + double(st.ray_cells)) / n;
  return {{"rows", double(st.rows) / n},
          {"row_intervals", double(st.box_rows) / n},
          {"membership_tests", double(st.tests) / n},
          {"span_words", double(st.span_words) / n},
          {"brick_queries", double(st.brick_queries) / n},
          {"ray_cells", double(st.ray_cells) / n},
          {"surface_lookups", double(st.surface_lookups) / n},
          {"templated", double(st.templated) / n},
          {"words", words}};
}

// One metric of a configuration: every sweep, their agreement, the rates.
json bench_metric(const Config& c, const SelectedMetric& m, const BrickIndex& bricks, const Machine& mach,
                  ScoringMemory& mem, bool& agree) {
  const std::vector<SelectedMetric> one{m};
  const ProbeSetup setup = make_probe_setup(c.gripper, c.target.leaf, metric_needs(one));
  json M;
  M["metric"] = m.name;
  M["metric_id"] = m.id;
  FastSweeps fast = fast_sweeps(c, setup, one, mem);
  const SweepResult& keep1 = fast.keep1;
  // The fast path with every term counted (no score floor), one thread:
  // what the floor saves, and every term checked against the reference.
  const SweepResult all_terms = one_thread_sweep(c, setup, one, c.fast_voxels, Backend::Cpu, true, true);
  if (all_terms.scores[0] != keep1.scores[0]) fast.identical = false;
  // Without span templates (every box solved row by row), one thread:
  // what the templates save on this target, whose normals may repeat
  // less or more than another's.
  const SweepResult solved = one_thread_sweep(c, setup, one, c.fast_voxels, Backend::Cpu, false, false);
  if (solved.scores[0] != keep1.scores[0]) fast.identical = false;
  uint64_t settled = 0;
  for (uint8_t x : keep1.settled) settled += x;
  // Reference path on the sample, one thread.
  const SweepResult ref = one_thread_sweep(c, setup, one, c.ref_voxels, Backend::Reference, false, true);
  const double ref_loop = ref.seconds - ref.seconds_setup;
  const Agreement a = compare_with_reference(c, keep1, all_terms, ref);
  if (a.maxdiff != 0 || a.term_mismatch != 0 || !fast.identical) agree = false;
  const double ref_rate = double(ref.candidates()) / ref_loop;
  const double ref_cpu_rate = double(ref.candidates()) / std::max(ref.cpu_seconds, 1e-9);
  const double all_terms_cpu_rate = double(c.cand) / std::max(all_terms.cpu_seconds, 1e-9);
  const double solved_cpu_rate = double(c.cand) / std::max(solved.cpu_seconds, 1e-9);
  M["reference"] = {{"candidates", ref.candidates()},
                    {"seconds", ref_loop},
                    {"seconds_octree", ref.seconds_setup},
                    {"cpu_seconds", ref.cpu_seconds},
                    {"candidates_per_s_per_thread", ref_rate},
                    {"candidates_per_cpu_s", ref_cpu_rate}};
  OneThreadRates rate1;
  M["fast"] = fast_json(fast.runs, c.cand, rate1);
  M["speedup_median"] = rate1.median > 0 ? rate1.median / ref_rate : 0;
  M["speedup_best"] = rate1.best > 0 ? rate1.best / ref_rate : 0;
  // On CPU time (one thread each): what a shared machine's preemption cannot inflate.
  M["speedup_cpu"] = rate1.cpu > 0 ? rate1.cpu / ref_cpu_rate : 0;
  M["settled_share"] = double(settled) / double(std::max<uint64_t>(c.cand, 1));
  M["all_terms"] = {{"candidates_per_cpu_s", all_terms_cpu_rate},
                    {"cpu_seconds", all_terms.cpu_seconds},
                    {"speedup_cpu", all_terms_cpu_rate / ref_cpu_rate}};
  M["no_templates"] = {{"candidates_per_cpu_s", solved_cpu_rate},
                       {"cpu_seconds", solved.cpu_seconds},
                       {"speedup_cpu", solved_cpu_rate / ref_cpu_rate}};
  M["templated_share"] = double(keep1.templated) / double(std::max<uint64_t>(c.cand, 1));
  M["span_templates"] = keep1.templates;
  M["max_score_difference"] = a.maxdiff;
  M["term_mismatches"] = a.term_mismatch;
  M["identical_across_threads"] = fast.identical;
  M["per_candidate"] = per_candidate_json(per_candidate_stats(c, setup, one, bricks));
  // If a candidate cost only its words at the machine's popcount rate:
  const double limit = mach.popcount_words_per_s / std::max(M["per_candidate"]["words"].get<double>(), 1.0);
  M["word_limit_candidates_per_s"] = limit;
  M["fraction_of_word_limit"] = rate1.cpu / limit;
  if (!g_opt.quiet)
    std::fprintf(stderr, "bench:   %-28s ref %8.0f c/s, fast %9.0f c/s/thread, x%.0f (every term x%.0f), max diff %g%s\n",
                 m.name.c_str(), ref_rate, rate1.best, rate1.best / ref_rate, all_terms_cpu_rate / ref_cpu_rate,
                 a.maxdiff, a.term_mismatch ? " TERMS DIFFER" : "");
  return M;
}

json memory_json(const Config& c, const BrickIndex& bricks, const ScoringMemory& mem, uint64_t fixed_rss) {
  const PreparedTarget& T = c.target;
  const size_t ns = T.surface.voxels.size();
  const uint64_t surface_bytes = ns * (sizeof(Index3) + sizeof(uint64_t) + sizeof(Vec3));
  const uint64_t base = T.grid.bytes() + mem.map_bytes + surface_bytes + fixed_rss;
  return {{"grid_bytes", T.grid.bytes()},
          {"brick_index_bytes", bricks.bytes()},
          {"surface_bytes", surface_bytes},
          {"map_bytes", mem.map_bytes},
          {"fixed_overhead_bytes", fixed_rss},
          {"peak_rss_scoring_bytes", mem.peak},
          {"peak_rss_prepare_bytes", c.prepare_peak},
          {"budget_bytes", uint64_t(1.5 * double(base))},
          {"ratio_to_grid_map_fixed", double(mem.peak) / double(base)},
          {"within_budget", double(mem.peak) <= 1.5 * double(base)},
          {"bytes_per_surface_voxel",
           double(mem.peak > fixed_rss ? mem.peak - fixed_rss : 0) / double(std::max<size_t>(ns, 1))},
          {"heap_bytes_held_per_sweep", mem.heap}};
}

// One configuration (target x gripper x leaf W/div), every metric.
json run_config(const PluginRegistry& reg, const std::string& source,
                const std::string& gripper_name, int div, const std::vector<SelectedMetric>& all_metrics,
                uint64_t fixed_rss, const Machine& mach, bool& agree) {
  json J;
  const Config c = prepare_config(reg, source, gripper_name, div, J);
  const BrickIndex bricks = c.target.grid.visit([](const auto& g) { return BrickIndex(g); });
  ScoringMemory mem;
  json metrics = json::array();
  for (const SelectedMetric& m : all_metrics) metrics.push_back(bench_metric(c, m, bricks, mach, mem, agree));
  J["metrics"] = metrics;
  J["memory"] = memory_json(c, bricks, mem, fixed_rss);
  return J;
}

// ---- printing ------------------------------------------------------------------
std::string si(double v) { return si_text(v, true); }

void print_table(const json& doc) {
  const json& mc = doc["machine"];
  std::printf("graspmap bench: %d hardware threads; one thread popcounts %.2f G words/s from L1, %.2f G words/s streaming from memory\n",
              mc["hardware_threads"].get<int>(), mc["popcount_words_per_s"].get<double>() / 1e9,
              mc["memory_words_per_s"].get<double>() / 1e9);
  std::printf("load average (1, 5, 15 min) at the start %s, at the end %s: other processes share these cores\n",
              mc.value("loadavg_start", std::string("?")).c_str(), mc.value("loadavg_end", std::string("?")).c_str());
  std::printf("candidates per second on one thread, per CPU second (the reference on its sample, the fast path on all\n"
              "candidates, median of %d); speedup = their ratio; all terms = the same with the score floor off (every\n"
              "collision and ray counted, one thread); settled = share of candidates the floor stopped early;\n"
              "solved = the speedup without span templates (every box solved row by row, one thread);\n"
              "templ = share of candidates counted through a span template (their normal shared by many voxels);\n"
              "2t = wall-clock rate per thread with two threads (best),\n"
              "scale = two-thread over one-thread wall-clock throughput (median over repetitions of back-to-back pairs);\n"
              "w/cand = 64-bit words read per candidate; "
              "limit = the one-thread rate as a share of popcount rate / words per candidate\n\n",
              doc["repeat"].get<int>());
  std::printf("%-22s %-13s %-5s %-28s %9s %7s %9s %10s %8s %9s %8s %7s %6s %10s %7s %9s %6s %6s\n", "target",
              "gripper", "leaf", "metric", "cand", "ref n", "ref c/s", "fast c/s", "speedup", "all terms", "settled",
              "solved", "templ", "2t c/s/t", "scale", "max diff", "w/cand", "limit");
  for (const json& r : doc["runs"]) {
    if (r.contains("skipped")) {
      std::printf("%-22s skipped: %s\n", r["target"].get<std::string>().c_str(), r["skipped"].get<std::string>().c_str());
      continue;
    }
    for (const json& m : r["metrics"]) {
      double f1 = 0, f2 = 0, sc = 0;
      for (const json& f : m["fast"]) {
        if (f["threads"] == 1) f1 = f["candidates_per_cpu_s"];
        if (f["threads"] == 2) {
          f2 = f["candidates_per_s_per_thread_best"];
          sc = f.value("scaling_paired_median", f.value("scaling_best", 0.0));
        }
      }
      std::printf("%-22s %-13s %-5s %-28s %9s %7s %9s %10s %7.0fx %8.0fx %7.0f%% %6.0fx %5.0f%% %10s %6.2fx %9.2g %6.0f %5.0f%%\n",
                  r["target"].get<std::string>().substr(0, 22).c_str(), r["gripper"].get<std::string>().c_str(),
                  div_name(r["leaf_div"]).c_str(),
                  (std::to_string(m["metric_id"].get<int>()) + " " + m["metric"].get<std::string>()).c_str(),
                  si(r["candidates"]).c_str(), si(m["reference"]["candidates"]).c_str(),
                  si(m["reference"]["candidates_per_cpu_s"]).c_str(), si(f1).c_str(),
                  m["speedup_cpu"].get<double>(), m["all_terms"]["speedup_cpu"].get<double>(),
                  100 * m["settled_share"].get<double>(), m["no_templates"]["speedup_cpu"].get<double>(),
                  100 * m["templated_share"].get<double>(), f2 > 0 ? si(f2).c_str() : "-", sc,
                  m["max_score_difference"].get<double>(), m["per_candidate"]["words"].get<double>(),
                  100 * m["fraction_of_word_limit"].get<double>());
    }
  }
  std::printf("\n%-22s %-13s %-5s %9s %9s %9s %9s %9s %11s %6s %9s %9s %9s\n", "memory", "gripper", "leaf", "surface",
              "grid", "bricks", "map", "fixed", "peak score", "ratio", "B/surf", "run peak", "heap held");
  for (const json& r : doc["runs"]) {
    if (r.contains("skipped")) continue;
    const json& M = r["memory"];
    auto mib = [](const json& v) { return format_bytes(v.get<uint64_t>()); };
    std::printf("%-22s %-13s %-5s %9s %9s %9s %9s %9s %11s %5.2fx %9.0f %9s %9s\n",
                r["target"].get<std::string>().substr(0, 22).c_str(), r["gripper"].get<std::string>().c_str(),
                div_name(r["leaf_div"]).c_str(), si(r["surface_voxels"]).c_str(), mib(M["grid_bytes"]).c_str(),
                mib(M["brick_index_bytes"]).c_str(), mib(M["map_bytes"]).c_str(), mib(M["fixed_overhead_bytes"]).c_str(),
                mib(M["peak_rss_scoring_bytes"]).c_str(), M["ratio_to_grid_map_fixed"].get<double>(),
                M["bytes_per_surface_voxel"].get<double>(), mib(r["run_peak_rss_bytes"]).c_str(),
                mib(M["heap_bytes_held_per_sweep"]).c_str());
  }
  std::printf("\nwhole run: peak RSS %s; every score agrees: %s\n", format_bytes(doc["run_peak_rss_bytes"]).c_str(),
              doc["agree"].get<bool>() ? "yes (largest difference 0)" : "NO");
}

std::vector<int> parse_ints(const std::string& s, const char* what) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      int x = std::stoi(item, &used);
      if (used != item.size() || x < 1) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (...) {
      throw std::runtime_error(std::string(what) + ": '" + item + "' is not a positive integer");
    }
  }
  if (v.empty()) throw std::runtime_error(std::string(what) + " is empty");
  return v;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) v.push_back(item);
  return v;
}

std::string g_divs = "8,16,32", g_threads = "1,2", g_grippers = "simple,robotiq-2f85";

}  // namespace

CLI::App* add_bench_command(CLI::App& app) {
  BenchOptions& o = g_opt;
  auto* c = app.add_subcommand("bench", "reference vs fast path: rates, speed-ups, scaling, memory (docs/performance.md)");
  c->add_option("--target", o.targets,
                "target (repeatable; default: builtin:satellite, builtin:box:0.3x0.2x0.1, builtin:cylinder:0.1:0.3, "
                "and Cassini from ../shared/data/cassini when a reader for it exists)");
  c->add_option("--gripper", g_grippers, "gripper presets, comma separated")->capture_default_str();
  c->add_option("--leaf-div", g_divs, "leaf sizes as W/N, comma separated N")->capture_default_str();
  c->add_option("--metric", o.metrics, "metrics, comma separated")->capture_default_str();
  c->add_option("--sample", o.sample, "reference-path candidates (an evenly spaced sample; all when fewer)")
      ->capture_default_str();
  c->add_option("--threads", g_threads, "fast-path thread counts, comma separated")->capture_default_str();
  c->add_option("--rolls", o.rolls, "rolls per voxel")->capture_default_str();
  c->add_option("--max-candidates", o.max_candidates, "fast path on an evenly spaced subset of this many (0 = all)")
      ->capture_default_str();
  c->add_option("--repeat", o.repeat, "fast-path repetitions per thread count (best and median reported)")
      ->capture_default_str();
  c->add_option("--plugin-dir", o.plugin_dirs, "extra plugin folder, searched first (repeatable)");
  add_layout_flags(c, o.layout, o.max_memory);
  c->add_option("--json-out", o.json_out, "also write the JSON document to this file");
  c->add_flag("--json", o.json, "print JSON instead of the table");
  c->add_flag("--smoke", o.smoke, "a few seconds: two small solids, W/8, both grippers, metrics 1,4,7 (CI)");
  c->add_flag("--no-cassini", o.no_cassini, "leave Cassini out of the default targets");
  c->add_flag("--quiet", o.quiet, "no progress lines on stderr");
  return c;
}

int run_bench() {
  BenchOptions& o = g_opt;
  o.divs = parse_ints(g_divs, "--leaf-div");
  o.threads = parse_ints(g_threads, "--threads");
  o.grippers = split(g_grippers);
  if (o.rolls < 1 || o.rolls > 255) throw std::runtime_error("--rolls must be 1 to 255");
  if (o.sample < 1) throw std::runtime_error("--sample must be at least 1");
  if (o.smoke) {
    if (o.targets.empty()) o.targets = {"builtin:box:0.12x0.1x0.08", "builtin:cylinder:0.05:0.1"};
    o.divs = {8};
    o.metrics = "1,4,7";
    o.sample = std::min(o.sample, 240u);
    o.repeat = 1;
  }
  set_memory_budget(o.max_memory, "--max-memory");
  PluginRegistry reg;
  reg.discover(o.plugin_dirs);
  report_plugin_notes(reg, o.quiet);
  std::vector<SelectedMetric> metrics = select_metrics(reg, o.metrics, {});
  json doc;
  std::vector<std::string> targets = o.targets;
  std::vector<std::string> skipped;
  if (targets.empty()) {
    targets = {"builtin:satellite", "builtin:box:0.3x0.2x0.1", "builtin:cylinder:0.1:0.3"};
    const char* env = std::getenv("GRASPMAP_SHARED_DATA");
    const std::string cassini = std::string(env ? env : "../shared/data") + "/cassini/Cassini_NASA_model.obj";
    if (!o.no_cassini && access(cassini.c_str(), R_OK) == 0) {
      try {
        reg.reader_for(cassini, "");
        targets.push_back(cassini);
      } catch (const std::exception&) {
        skipped.push_back(cassini);
      }
    }
  }
  if (!o.quiet) std::fprintf(stderr, "bench: measuring the machine's popcount and memory throughput\n");
  Machine mach = measure_machine();
  malloc_trim(0);
  // The machine probe's 256 MiB are left out of the run's peak.
  reset_hwm();
  g_run_peak = 0;
  const uint64_t fixed = rss_bytes();
  doc["machine"] = {{"hardware_threads", resolve_threads(0)},
                    {"loadavg_start", loadavg()},
                    {"popcount_words_per_s", mach.popcount_words_per_s},
                    {"memory_words_per_s", mach.memory_words_per_s}};
  doc["rolls"] = o.rolls;
  doc["repeat"] = o.repeat;
  doc["sample"] = o.sample;
  doc["fixed_overhead_bytes"] = fixed;
  doc["command"] = "graspmap bench";
  json runs = json::array();
  for (const std::string& s : skipped)
    runs.push_back({{"target", s}, {"skipped", "no reader for its format is registered (graspmap plugins)"}});
  bool agree = true;
  for (const std::string& t : targets)
    for (const std::string& g : o.grippers)
      for (int d : o.divs) {
        json r = run_config(reg, t, g, d, metrics, fixed, mach, agree);
        g_run_peak = std::max(g_run_peak, hwm_bytes());
        r["run_peak_rss_bytes"] = g_run_peak;
        runs.push_back(r);
      }
  doc["runs"] = runs;
  doc["agree"] = agree;
  doc["machine"]["loadavg_end"] = loadavg();
  g_run_peak = std::max(g_run_peak, hwm_bytes());
  doc["run_peak_rss_bytes"] = g_run_peak;
  if (!o.json_out.empty()) {
    std::ofstream f(o.json_out);
    f << doc.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write '" + o.json_out + "'");
  }
  if (o.json)
    std::printf("%s\n", doc.dump(2).c_str());
  else
    print_table(doc);
  if (!agree) {
    std::fprintf(stderr, "graspmap: error: the fast and the reference path disagree (see max diff / term mismatches)\n");
    return 1;
  }
  return 0;
}

}  // namespace graspmap::app
