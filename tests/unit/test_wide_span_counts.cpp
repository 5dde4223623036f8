// The AVX-512 count of a span template's rows (wide_span_counts.hpp): the
// same counts, and the same stop at the cap, as a bit-by-bit count of the
// same rows; and a sweep gives the same bits with it and without it.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "graspmap/metric_set.hpp"
#include "graspmap/span_template.hpp"
#include "graspmap/sweep.hpp"
#include "graspmap/target.hpp"
#include "graspmap/wide_span_counts.hpp"
#include "plugin_test_util.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

// Restores the processor's choice at the end of a test.
struct WideCountOn {
  bool on;
  explicit WideCountOn(bool want) : on(set_wide_span_count(want)) {}
  ~WideCountOn() { set_wide_span_count(true); }
};

// The count of rows [r0, r1) one centre at a time, stopping after the row
// that brings it to cap: wide_span_count's contract, written out.
uint32_t count_by_bits(const std::vector<SpanRow>& rs, uint32_t r0, uint32_t r1, const uint64_t* at_v, int64_t sj,
                       int64_t sk, int64_t x0, bool flip, uint32_t n, uint32_t cap) {
  for (uint32_t r = r0; r < r1; ++r) {
    const SpanRow& s = rs[r];
    const uint64_t* row = at_v + s.dj * sj + s.dk * sk;
    const int64_t a = flip ? x0 - s.c : x0 + s.a, c = flip ? x0 - s.a : x0 + s.c;
    for (int64_t i = a; i <= c; ++i) n += uint32_t((row[i >> 6] >> (i & 63)) & 1u);
    if (n >= cap) break;
  }
  return n;
}

}  // namespace

// Random words, random rows around a voxel in the middle of a grid of 5
// words a row (spans of one word, two, and up to five), mirrored or not,
// every length of run (the tails of eight), with and without a cap.
TEST(WideSpanCount, CountsAndStopsAsTheBitsDo) {
  const WideSpanCount wide = wide_span_count();
  if (!wide) GTEST_SKIP() << "no AVX-512 VPOPCNTQ on this processor (or GRASPMAP_NO_AVX512)";
  std::mt19937_64 rng(21);
  const int64_t wpr = 5, ny = 40, nz = 30;
  std::vector<uint64_t> words(size_t(wpr * ny * nz));
  for (uint64_t& w : words) w = rng() & rng();  // a quarter of the bits set
  const int64_t vj = 20, vk = 15, vi = 160;
  const uint64_t* at_v = words.data() + vk * ny * wpr + vj * wpr;
  uint64_t checked = 0, stopped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const bool flip = trial % 2 == 1, swap = trial % 3 == 0;
    const int64_t sj0 = (trial % 5 < 2 ? -1 : 1) * wpr, sk0 = (trial % 7 < 3 ? -1 : 1) * ny * wpr;
    const int64_t sj = swap ? sk0 : sj0, sk = swap ? sj0 : sk0;
    const uint32_t count = uint32_t(rng() % 40);
    std::vector<SpanRow> rs(count);
    for (SpanRow& s : rs) {
      // Offsets within +-12 rows and layers; a span [a, c] with |a|, |c| <
      // vi, inside the row from x0 = vi either way round.
      s.dj = int16_t(int(rng() % 25) - 12);
      s.dk = int16_t(int(rng() % 25) - 12);
      const int len = trial % 4 == 0 ? int(rng() % 300) : int(rng() % 70);
      const int a = int(rng() % uint64_t(2 * vi - 1 - len)) - int(vi - 1);
      s.a = int16_t(a);
      s.c = int16_t(a + len);
    }
    const uint32_t r0 = count ? uint32_t(rng() % (count / 2 + 1)) : 0;
    const uint32_t have = uint32_t(rng() % 50);
    const uint32_t caps[3] = {UINT32_MAX, have + 1 + uint32_t(rng() % 400), have + 1};
    for (uint32_t cap : caps) {
      const uint32_t want = count_by_bits(rs, r0, count, at_v, sj, sk, vi, flip, have, cap);
      const uint32_t got = wide(rs.data(), r0, count, at_v, sj, sk, vi, flip, have, cap);
      ASSERT_EQ(got, want) << "trial " << trial << " cap " << cap;
      stopped += cap != UINT32_MAX && want >= cap;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1200u);
  EXPECT_GT(stopped, 200u);  // the stop inside a batch of eight is exercised
}

// A sweep over random boxes (faces and corners in every orientation the
// templates map) with M1 and M7, wide counts on and off: the same bits of
// every score and term, at one and two threads.
TEST(WideSpanCount, SweepIsTheSameWithTheBaselineCount) {
  if (!wide_span_count()) GTEST_SKIP() << "no AVX-512 VPOPCNTQ on this processor (or GRASPMAP_NO_AVX512)";
  const Gripper g = gripper_preset("robotiq-2f85", 0.01);
  PreparedTarget t = prepare_target(test::random_boxes(7, 40), g, 0, NormalParams{}, 2);
  std::vector<uint32_t> voxels(t.surface.voxels.size());
  for (uint32_t i = 0; i < voxels.size(); ++i) voxels[i] = i;
  for (const char* list : {"1", "7"}) {
    SCOPED_TRACE(list);
    const std::vector<SelectedMetric> metrics = select_metrics(test::builtin_registry(), list, {});
    const ProbeSetup setup = make_probe_setup(g, t.leaf, metric_needs(metrics));
    SweepOptions o;
    o.threads = 1;
    SweepResult base;
    {
      const WideCountOn off(false);
      ASSERT_FALSE(off.on);
      base = run_sweep(t.grid, t.surface, setup, metrics, voxels, o);
    }
    ASSERT_GT(base.templated, base.candidates() / 8);
    for (int threads : {1, 2}) {
      o.threads = threads;
      const SweepResult wide = run_sweep(t.grid, t.surface, setup, metrics, voxels, o);
      ASSERT_EQ(wide.terms.size(), base.terms.size());
      for (size_t q = 0; q < base.terms.size(); ++q) ASSERT_TRUE(wide.terms[q] == base.terms[q]) << q;
      ASSERT_EQ(wide.settled, base.settled);
      for (size_t m = 0; m < metrics.size(); ++m)
        ASSERT_EQ(std::memcmp(wide.scores[m].data(), base.scores[m].data(), base.scores[m].size() * 8), 0);
    }
  }
}
