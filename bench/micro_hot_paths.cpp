// Micro-benchmarks of the hot operations: a row-span popcount, the region and
// body counts of one posed box, one jaw-ray walk, one whole candidate per
// metric family, with and without the score floor and span templates, and
// the build of one span template, the first touch of fresh memory, and the
// target's preparation: the surface extraction and the normals of every
// surface voxel. Run: ./build/bench/graspmap_micro (Google Benchmark flags apply).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <sys/mman.h>

#include <cmath>
#include <random>
#include <string>

#include "graspmap/huge_page_allocator.hpp"
#include "graspmap/normals.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/scoring.h"
#include "graspmap/surface.hpp"
#include "graspmap/core/voxel_set.hpp"

using namespace graspmap;

namespace {

// A 0.6 m sphere with a 4 cm rod through it at h = W/8 of the robotiq-2f85.
struct Scene {
  double h = 0.0835 / 8;
  Gripper gripper = gripper_preset("robotiq-2f85", 0.0835 / 8);
  OccupancyGrid grid;
  Surface surface;
  BrickIndex bricks;
  std::vector<Frame> frames;
  std::vector<uint32_t> voxel;  // the surface voxel of each frame
  Scene() {
    VoxelSet set;
    set.leaf = h;
    for (int k = -40; k <= 40; ++k)
      for (int j = -40; j <= 40; ++j)
        for (int i = -40; i <= 40; ++i) {
          Vec3 p = voxel_centre(Index3{i, j, k}, h);
          bool in = p.x * p.x + p.y * p.y + p.z * p.z < 0.3 * 0.3 || (p.x * p.x + p.y * p.y < 0.02 * 0.02);
          if (in) set.boxes.push_back({{i, j, k}, {1, 1, 1}});
        }
    grid = build_grid(set, int32_t(std::ceil(gripper.reach() / h)) + 2);
    surface = extract_surface(grid);
    estimate_normals(grid, surface, NormalParams{});
    bricks = BrickIndex(grid);
    std::mt19937 rng(1);
    for (int c = 0; c < 4096; ++c) {
      uint32_t v = uint32_t(rng() % surface.voxels.size());
      frames.push_back(candidate_frame(voxel_centre(surface.voxels[v], h), surface.normals[v], 0, uint32_t(c % 4), 4));
      voxel.push_back(v);
    }
  }
};

Scene& scene() {
  static Scene s;
  return s;
}

void BM_RowSpanPopcount(benchmark::State& st) {
  Scene& s = scene();
  const GridShape& g = s.grid.shape();
  int32_t j = g.min.j + int32_t(g.ny / 2), k = g.min.k + int32_t(g.nz / 2);
  int32_t i0 = g.min.i + 3, len = int32_t(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(s.grid.count_span(i0, i0 + len - 1, j, k));
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_RowSpanPopcount)->Arg(8)->Arg(64)->Arg(200);

void BM_PosedBoxCounts(benchmark::State& st) {
  Scene& s = scene();
  ProbeSetup setup = make_probe_setup(s.gripper, s.h, st.range(0) ? GM_NEEDS_REGION | GM_NEEDS_BODY : GM_NEEDS_REGION);
  gm_probes p;
  size_t c = 0;
  const BrickIndex* bricks = st.range(1) ? &s.bricks : nullptr;
  for (auto _ : st) {
    probe_fast(s.grid, s.surface, setup, s.frames[c++ & 4095], p, nullptr, FastProbeOptions(bricks));
    benchmark::DoNotOptimize(p.region_occupied + p.collisions);
  }
  st.SetItemsProcessed(st.iterations());
  st.SetLabel(std::string(st.range(0) ? "region + body" : "region only") +
              (st.range(1) ? ", brick index" : ", no brick index"));
}
BENCHMARK(BM_PosedBoxCounts)->Args({0, 1})->Args({1, 0})->Args({1, 1});

void BM_JawRay(benchmark::State& st) {
  Scene& s = scene();
  GridAccessor acc(s.grid);
  auto occ = [&](int32_t i, int32_t j, int32_t k) { return acc.occupied(i, j, k); };
  const double W = s.gripper.width;
  size_t c = 0;
  for (auto _ : st) {
    const Frame& f = s.frames[c++ & 4095];
    RayHit r = walk_segment(frame_point(f, -W / 2, 0.01, 0), frame_point(f, W / 2, 0.01, 0), s.h, occ);
    benchmark::DoNotOptimize(r.t);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_JawRay);

void BM_Candidate(benchmark::State& st) {
  Scene& s = scene();
  const bool rays = st.range(0) != 0;
  ProbeSetup setup = make_probe_setup(s.gripper, s.h, uint32_t(GM_NEEDS_REGION | GM_NEEDS_BODY) | (rays ? uint32_t(GM_NEEDS_RAYS) : 0u));
  std::vector<gm_ray> buf(setup.rays() + 1);
  std::vector<double> scratch(setup.rays() + 2);
  // With the score floor (what plan runs) or with every term counted.
  SelectedMetric m;
  m.gpu_formula = rays ? GM_GPU_THESIS_M7 : GM_GPU_THESIS_M1;
  m.values = rays ? std::vector<double>{1, 10, 100, 5, 0.5, 0.5} : std::vector<double>{1, 10};
  const ScoreFloor floor(std::vector<SelectedMetric>{m});
  const ScoreFloor* fl = st.range(1) ? &floor : nullptr;
  // Through span templates: each of 256 frames' own (built before the
  // timing), as a candidate whose normal many voxels share is counted.
  const bool templ = st.range(2) != 0;
  std::vector<SpanTemplate> tpl(templ ? 256 : 0);
  std::vector<uint8_t> ok(tpl.size());
  for (size_t q = 0; q < tpl.size(); ++q)
    ok[q] = build_span_template(setup.boxes, s.frames[q].x, s.frames[q].y, s.frames[q].z, Vec3{0, 0, 0}, 1e-11, tpl[q]);
  const size_t mask = templ ? 255 : 4095;
  gm_probes p;
  size_t c = 0;
  for (auto _ : st) {
    const size_t q = c++ & mask;
    FastProbeOptions o(&s.bricks);
    o.floor = fl;
    o.through(templ && ok[q] ? &tpl[q] : nullptr, s.surface.voxels[s.voxel[q]]);
    probe_fast(s.grid, s.surface, setup, s.frames[q], p, buf.data(), o);
    double score = rays ? gm_composite(0.5, gm_m1(&p, 1, 10), gm_m5(&p, s.gripper.width, 10, 100, 5, 0.5, scratch.data()))
                        : gm_m1(&p, 1, 10);
    benchmark::DoNotOptimize(score);
  }
  st.SetItemsProcessed(st.iterations());
  st.SetLabel(std::string(rays ? "metric 7 (superimposition+coplanarity)" : "metric 1 (superimposition)") +
              (fl ? ", score floor" : ", every term") + (templ ? ", span template" : ""));
}
BENCHMARK(BM_Candidate)
    ->Args({0, 0, 0})
    ->Args({0, 1, 0})
    ->Args({1, 0, 0})
    ->Args({1, 1, 0})
    ->Args({0, 1, 1})
    ->Args({1, 1, 1});

// One span template (region and every body box of robotiq-2f85 at W/8):
// what a normal shared by few voxels would cost to template.
void BM_SpanTemplateBuild(benchmark::State& st) {
  const bool early = st.range(0) != 0;
  Scene& s = scene();
  const ProbeSetup setup = make_probe_setup(s.gripper, s.h, uint32_t(GM_NEEDS_REGION | GM_NEEDS_BODY));
  SpanTemplate t;
  size_t c = 0;
  for (auto _ : st) {
    const Frame& f = s.frames[c++ & 4095];
    benchmark::DoNotOptimize(build_span_template(setup.boxes, f.x, f.y, f.z, Vec3{0, 0, 0}, 1e-11, t, early));
  }
  st.SetItemsProcessed(st.iterations());
  st.SetLabel(early ? "the region and the jaws (a sweep's first build)" : "every part");
}
BENCHMARK(BM_SpanTemplateBuild)->Arg(0)->Arg(1);

// The first touch of fresh memory, per 4 KiB: a fresh 1 MiB mapping of small
// pages (as a sweep's arrays take from malloc) against one from
// HugePageAllocator (2 MiB pages where the kernel grants them). Why a sweep's
// terms and its templates' plan live in huge pages: on this project's
// virtual machines a small page's first touch costs about 15 us.
void BM_FirstTouch(benchmark::State& st) {
  const bool huge = st.range(0) != 0;
  constexpr size_t kBytes = size_t(1) << 20;
  HugePageAllocator<char> alloc;
  for (auto _ : st) {
    char* p = nullptr;
    if (huge) {
      p = alloc.allocate(kBytes);
    } else {
      p = static_cast<char*>(mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
      madvise(p, kBytes, MADV_NOHUGEPAGE);
    }
    for (size_t i = 0; i < kBytes; i += 4096) p[i] = 1;
    benchmark::DoNotOptimize(p);
    st.PauseTiming();  // the release is not the first touch
    if (huge)
      alloc.deallocate(p, kBytes);
    else
      munmap(p, kBytes);
    st.ResumeTiming();
  }
  st.SetItemsProcessed(st.iterations() * int64_t(kBytes / 4096));
  st.SetLabel(huge ? "huge pages, per 4 KiB" : "small pages, per 4 KiB");
}
BENCHMARK(BM_FirstTouch)->Arg(0)->Arg(1);

// The preparation of the scene's target on one thread: its surface voxels
// (per occupied voxel of the grid), and the normals of all of them (per
// surface voxel) at the default radius and a larger one.
void BM_Surface(benchmark::State& st) {
  Scene& s = scene();
  for (auto _ : st) benchmark::DoNotOptimize(extract_surface(s.grid).voxels.size());
  st.SetItemsProcessed(st.iterations() * int64_t(s.grid.count_all()));
  st.SetLabel("per occupied voxel");
}
BENCHMARK(BM_Surface)->Unit(benchmark::kMillisecond);

void BM_Normals(benchmark::State& st) {
  Scene& s = scene();
  Surface surface = s.surface;
  NormalParams p;
  p.radius = int(st.range(0));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  for (auto _ : st) {
    estimate_normals(s.grid, surface, p);
    benchmark::DoNotOptimize(surface.normals.data());
  }
  omp_set_num_threads(threads);
  st.SetItemsProcessed(st.iterations() * int64_t(surface.voxels.size()));
  st.SetLabel("per surface voxel, one thread, radius " + std::to_string(p.radius));
}
BENCHMARK(BM_Normals)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
