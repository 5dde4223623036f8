// The ranks' MPI side (mpi_ranks.hpp): every MPI call of graspmap, built
// into the module graspmap_mpi.so where CMake found MPI.
#include "mpi_ranks.hpp"

#include <mpi.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "graspmap/core/cancel.hpp"

namespace graspmap::ranks_internal {

namespace {

using Clock = std::chrono::steady_clock;

struct RankState {
  bool active = false;  // MPI_Init_thread called, MPI_Finalize not yet
  int rank = 0, size = 1;
  Clock::time_point block_end;      // this rank's phase ended (before the agreement)
  std::vector<uint64_t> block_voxels;
  std::vector<double> block_seconds, block_cpu_seconds;
  double gather_seconds = 0;
};
RankState g_ranks;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Every rank's block of n items as MPI_Gatherv's counts and displacements.
std::pair<std::vector<int>, std::vector<int>> block_counts(uint64_t n, int P) {
  std::vector<int> counts(static_cast<size_t>(P)), displs(static_cast<size_t>(P));
  for (int p = 0; p < P; ++p) {
    auto [b, e] = block_of(n, p, P);
    counts[size_t(p)] = int(e - b);
    displs[size_t(p)] = int(b);
  }
  return {counts, displs};
}

// Completes a non-blocking collective without spinning: a rank that is done
// early sleeps in 1 ms steps while the others score or write (they may share
// its cores; Open MPI's blocking calls busy-poll).
void wait_gently(MPI_Request& req) {
  int done = 0;
  MPI_Test(&req, &done, MPI_STATUS_IGNORE);
  while (!done) {
    struct timespec ms{0, 1000000};
    nanosleep(&ms, nullptr);
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
  }
}

void start_mpi() {
  int provided = 0;  // only the main thread calls MPI; OpenMP threads score
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  g_ranks.active = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_ranks.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_ranks.size);
}

void stop_mpi() {
  if (!g_ranks.active) return;
  g_ranks.active = false;
  MPI_Request req;  // the other ranks wait here, asleep, while rank 0 writes
  MPI_Ibarrier(MPI_COMM_WORLD, &req);
  wait_gently(req);
  MPI_Finalize();
}

PhaseOutcome on_all_ranks_mpi(const std::function<void()>& phase,
                              const std::function<std::string(const std::exception&)>& error_line) {
  enum { kOk = 0, kInterrupted = 1, kError = 2 };  // the worst one wins
  int outcome = kOk;
  std::string message;
  try {
    phase();
  } catch (const Interrupted&) {
    outcome = kInterrupted;
  } catch (const std::exception& e) {
    outcome = kError;
    message = error_line(e);
  }
  g_ranks.block_end = Clock::now();
  int worst = kOk;
  MPI_Request req;  // the ranks done first wait for the slowest block here
  MPI_Iallreduce(&outcome, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD, &req);
  wait_gently(req);
  if (worst == kOk) return {};
  int mine = outcome == worst ? g_ranks.rank : g_ranks.size, first = 0;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (worst == kInterrupted) return {3, ""};
  int len = g_ranks.rank == first ? int(std::min<size_t>(message.size(), 4096)) : 0;
  MPI_Bcast(&len, 1, MPI_INT, first, MPI_COMM_WORLD);
  std::string text(size_t(len), '\0');
  if (g_ranks.rank == first) text = message.substr(0, size_t(len));
  MPI_Bcast(text.data(), len, MPI_CHAR, first, MPI_COMM_WORLD);
  PhaseOutcome failed{1, ""};
  if (g_ranks.rank == 0)
    failed.error = (first > 0 ? "rank " + std::to_string(first) + " of " + std::to_string(g_ranks.size) + ": " : "") + text;
  return failed;
}

void gather_blocks_mpi(SweepResult& r, const std::vector<uint32_t>& voxels) {
  static_assert(std::is_trivially_copyable_v<ProbeTerms>, "probe terms travel as bytes");
  const auto t0 = Clock::now();
  const int P = g_ranks.size;
  const uint32_t R = r.rolls;
  const bool root = g_ranks.rank == 0;
  auto [counts, displs] = block_counts(voxels.size(), P);
  // One element is one voxel's R rolls, so counts stay small for any target.
  MPI_Datatype terms_t, scores_t;
  MPI_Type_contiguous(int(R * sizeof(ProbeTerms)), MPI_BYTE, &terms_t);
  MPI_Type_contiguous(int(R), MPI_DOUBLE, &scores_t);
  MPI_Type_commit(&terms_t);
  MPI_Type_commit(&scores_t);
  const int mine = counts[size_t(g_ranks.rank)];
  // With --depths every array holds one block per depth (SweepResult):
  // each block is gathered into its own block of the whole.
  const uint32_t D = r.depth_blocks();
  const size_t block = size_t(mine) * R, whole = voxels.size() * R;
  TermsVector terms(root ? whole * D : 0);
  for (uint32_t d = 0; d < D; ++d)
    MPI_Gatherv(r.terms.data() + d * block, mine, terms_t, terms.data() + (root ? d * whole : 0), counts.data(),
                displs.data(), terms_t, 0, MPI_COMM_WORLD);
  std::vector<std::vector<double>> scores(r.scores.size());
  for (size_t m = 0; m < r.scores.size(); ++m) {
    scores[m].resize(root ? whole * D : 0);
    for (uint32_t d = 0; d < D; ++d)
      MPI_Gatherv(r.scores[m].data() + d * block, mine, scores_t, scores[m].data() + (root ? d * whole : 0),
                  counts.data(), displs.data(), scores_t, 0, MPI_COMM_WORLD);
  }
  // A metric's own terms, R x its term count per voxel: agreed over the
  // ranks, since a rank with an empty block holds none.
  std::vector<std::vector<double>> metric_terms(r.metric_terms.size());
  for (size_t m = 0; m < r.metric_terms.size(); ++m) {
    const uint64_t here = r.voxels.empty() ? 0 : r.metric_terms[m].size() / r.voxels.size();
    uint64_t per_voxel = 0;
    MPI_Allreduce(&here, &per_voxel, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD);
    if (per_voxel == 0) continue;
    MPI_Datatype metric_terms_t;
    MPI_Type_contiguous(int(per_voxel), MPI_DOUBLE, &metric_terms_t);
    MPI_Type_commit(&metric_terms_t);
    metric_terms[m].resize(root ? voxels.size() * per_voxel : 0);
    MPI_Gatherv(r.metric_terms[m].data(), mine, metric_terms_t, metric_terms[m].data(), counts.data(),
                displs.data(), metric_terms_t, 0, MPI_COMM_WORLD);
    MPI_Type_free(&metric_terms_t);
  }
  MPI_Type_free(&terms_t);
  MPI_Type_free(&scores_t);
  int threads = 0;
  double cpu = 0, setup = 0;
  std::vector<double> seconds(root ? size_t(P) : 0), cpu_seconds(root ? size_t(P) : 0);
  MPI_Reduce(&r.threads, &threads, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&r.cpu_seconds, &cpu, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&r.seconds_setup, &setup, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  MPI_Gather(&r.seconds, 1, MPI_DOUBLE, seconds.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  MPI_Gather(&r.cpu_seconds, 1, MPI_DOUBLE, cpu_seconds.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (!root) return;
  r.voxels = voxels;
  r.terms = std::move(terms);
  r.scores = std::move(scores);
  r.metric_terms = std::move(metric_terms);
  r.settled.clear();  // per block, not gathered: nothing downstream reads it
  r.templated = r.templates = 0;  // likewise (each rank plans its own templates)
  r.threads = threads;
  r.cpu_seconds = cpu;
  r.seconds_setup = setup;
  r.seconds += since(g_ranks.block_end);  // waiting for the slowest block, and the gather
  g_ranks.block_voxels.assign(counts.begin(), counts.end());
  g_ranks.block_seconds = seconds;
  g_ranks.block_cpu_seconds = cpu_seconds;
  g_ranks.gather_seconds = since(t0);
}

void gather_block_bytes_mpi(const void* mine, void* all, uint64_t n, size_t item_bytes) {
  const int P = g_ranks.size;
  if (n > uint64_t(INT_MAX) || item_bytes > size_t(INT_MAX))
    throw std::runtime_error("--backend mpi: " + std::to_string(n) + " items are more than one gather can count");
  const auto [counts, displs] = block_counts(n, P);
  MPI_Datatype item_t;
  MPI_Type_contiguous(int(item_bytes), MPI_BYTE, &item_t);
  MPI_Type_commit(&item_t);
  MPI_Gatherv(mine, counts[size_t(g_ranks.rank)], item_t, all, counts.data(), displs.data(), item_t, 0,
              MPI_COMM_WORLD);
  MPI_Type_free(&item_t);
}

int sum_on_root_mpi(int value) {
  int sum = 0;
  MPI_Reduce(&value, &sum, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
  return g_ranks.rank == 0 ? sum : value;
}

double max_on_root_mpi(double value) {
  double most = 0;
  MPI_Reduce(&value, &most, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  return g_ranks.rank == 0 ? most : value;
}

std::string summary_mpi() {
  if (g_ranks.rank != 0 || g_ranks.block_seconds.empty()) return "";
  uint64_t vmin = UINT64_MAX, vmax = 0;
  double smin = 1e300, smax = 0, cmin = 1e300, cmax = 0;
  for (size_t p = 0; p < g_ranks.block_seconds.size(); ++p) {
    vmin = std::min(vmin, g_ranks.block_voxels[p]);
    vmax = std::max(vmax, g_ranks.block_voxels[p]);
    smin = std::min(smin, g_ranks.block_seconds[p]);
    smax = std::max(smax, g_ranks.block_seconds[p]);
    cmin = std::min(cmin, g_ranks.block_cpu_seconds[p]);
    cmax = std::max(cmax, g_ranks.block_cpu_seconds[p]);
  }
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "ranks    %d (MPI): %llu..%llu voxels per rank, blocks scored in %.3f..%.3f s (CPU %.3f..%.3f s), "
                "gather %.3f s",
                g_ranks.size, (unsigned long long)vmin, (unsigned long long)vmax, smin, smax, cmin, cmax,
                g_ranks.gather_seconds);
  return buf;
}

const MpiRanks kMpiRanks = {
    start_mpi,
    stop_mpi,
    [] { return g_ranks.active; },
    [] { return g_ranks.rank; },
    [] { return g_ranks.size; },
    on_all_ranks_mpi,
    gather_blocks_mpi,
    gather_block_bytes_mpi,
    sum_on_root_mpi,
    max_on_root_mpi,
    summary_mpi,
};

}  // namespace

}  // namespace graspmap::ranks_internal

extern "C" const graspmap::ranks_internal::MpiRanks* graspmap_mpi_ranks(void) {
  return &graspmap::ranks_internal::kMpiRanks;
}
