// The wrench metric's hulls per candidate (docs/metrics.md 8): the L1 and
// the L-infinity epsilon of a flat squeeze, contacts on the faces x = -/+
// 4.5 h (normals along x, a ny x nz patch a face, less `drop` contacts), m
// cone edges. Arguments: ny, nz, drop, m.
//
//   build/bench/graspmap_wrench_cost --benchmark_filter='Linf/2/1/0/8'
#include <benchmark/benchmark.h>

#include <vector>

#include "wrench_contacts.hpp"

namespace {

test::WrenchContacts squeeze(const benchmark::State& state) {
  const int ny = int(state.range(0)), nz = int(state.range(1));
  test::WrenchContacts c;
  c.com = {0.001, 0.002, -0.001};
  for (uint32_t side = 0; side < 2; ++side)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) c.add(side, side ? 4 : -5, j - ny / 2, k - nz / 2, side ? -1.0 : 1.0);
  c.list.resize(c.list.size() - size_t(state.range(2)));
  return c;
}

void L1(benchmark::State& state) {
  const test::WrenchContacts c = squeeze(state);
  const std::vector<double> w = c.wrenches(0.5, uint32_t(state.range(3)), 0.1);
  for (auto _ : state) {
    std::vector<double> points = w;
    benchmark::DoNotOptimize(wrench::ferrari_canny_epsilon(points));
  }
  state.counters["contacts"] = double(c.list.size());
}

void Linf(benchmark::State& state) {
  const test::WrenchContacts c = squeeze(state);
  const uint32_t edges = uint32_t(state.range(3));
  const std::vector<double> w = c.wrenches(0.5, edges, 0.1);
  for (auto _ : state) benchmark::DoNotOptimize(wrench::linf_epsilon(w, edges));
  state.counters["contacts"] = double(c.list.size());
}

// 4 contacts of 8 edges (the L-infinity limit), 6 of 4, 8 of 3; and 16 of 8
// (robotiq-2f85's most at 1 cm) for L1 only.
#define GRASPMAP_SQUEEZES ->Args({2, 1, 0, 8})->Args({3, 1, 0, 4})->Args({2, 2, 0, 3})
BENCHMARK(L1) GRASPMAP_SQUEEZES->Args({4, 2, 0, 8})->Unit(benchmark::kMillisecond);
BENCHMARK(Linf) GRASPMAP_SQUEEZES->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
