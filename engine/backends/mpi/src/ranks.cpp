// `plan --backend mpi`: every MPI call of graspmap (ranks.hpp). Compiled with
// GRASPMAP_HAVE_MPI when CMake found MPI (engine/backends/mpi/CMakeLists.txt);
// without it the same functions describe one rank.
#include "graspmap/backends/mpi/ranks.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include <time.h>

#include "graspmap/core/cancel.hpp"

#if GRASPMAP_HAVE_MPI
#include <mpi.h>
#endif

namespace graspmap {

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

int env_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  long x = std::strtol(v, &end, 10);
  return (*end || x < 0 || x > INT_MAX) ? -1 : int(x);
}

// Open MPI, MPICH / Intel MPI (Hydra, PMI), MVAPICH.
const char* const kRankVars[] = {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "MV2_COMM_WORLD_RANK"};
const char* const kSizeVars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "MV2_COMM_WORLD_SIZE"};

[[maybe_unused]] double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

#if GRASPMAP_HAVE_MPI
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
#endif

}  // namespace

int launcher_rank() {
  for (const char* v : kRankVars)
    if (int r = env_int(v); r >= 0) return r;
  return -1;
}

int launcher_size() {
  for (const char* v : kSizeVars)
    if (int n = env_int(v); n >= 0) return n;
  return 0;
}

int mpi_rank() { return g_ranks.rank; }
int mpi_size() { return g_ranks.size; }
bool mpi_root() { return g_ranks.rank == 0; }
bool mpi_active() { return g_ranks.active; }

std::pair<uint64_t, uint64_t> block_of(uint64_t n, int r, int p) {
  const uint64_t q = n / uint64_t(p), m = n % uint64_t(p), ur = uint64_t(r);
  return {ur * q + std::min(ur, m), (ur + 1) * q + std::min(ur + 1, m)};
}

std::vector<uint32_t> my_block(const std::vector<uint32_t>& voxels) {
  if (!g_ranks.active) return voxels;
  if (voxels.size() > uint64_t(INT_MAX))  // MPI counts are int (the gather counts voxels)
    throw std::runtime_error("--backend mpi: " + std::to_string(voxels.size()) +
                             " candidate voxels are more than one gather can count; use --roi");
  auto [b, e] = block_of(voxels.size(), g_ranks.rank, g_ranks.size);
  return std::vector<uint32_t>(voxels.begin() + b, voxels.begin() + e);
}

std::string ranks_start(const std::string& backend) {
  const int n = launcher_size();
  if (backend != "mpi") {
    if (n > 1)
      throw std::runtime_error("started by an MPI launcher as " + std::to_string(n) + " ranks with --backend " +
                               backend + ": every rank would score every candidate and write the same files; "
                               "add --backend mpi");
    return "";
  }
#if GRASPMAP_HAVE_MPI
  if (n <= 0) return "--backend mpi outside an MPI launcher (mpirun): running as one rank";
  int provided = 0;  // only the main thread calls MPI; OpenMP threads score
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  g_ranks.active = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_ranks.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_ranks.size);
  return "";
#else
  if (n > 1)
    throw std::runtime_error("--backend mpi: this graspmap was built without MPI (install libopenmpi-dev, "
                             "then rebuild), so its " + std::to_string(n) +
                             " ranks cannot share the work");
  return "--backend mpi: this graspmap was built without MPI; running as one rank";
#endif
}

void ranks_stop() {
#if GRASPMAP_HAVE_MPI
  if (g_ranks.active) {
    g_ranks.active = false;
    MPI_Request req;  // the other ranks wait here, asleep, while rank 0 writes
    MPI_Ibarrier(MPI_COMM_WORLD, &req);
    wait_gently(req);
    MPI_Finalize();
  }
#endif
}

PhaseOutcome on_all_ranks(const std::function<void()>& phase,
                          const std::function<std::string(const std::exception&)>& error_line) {
  if (!g_ranks.active) {
    phase();
    return {};
  }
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
#if GRASPMAP_HAVE_MPI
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
#else
  return {outcome == kOk ? -1 : (outcome == kInterrupted ? 3 : 1), message};  // not reached: active needs MPI
#endif
}

void gather_blocks(SweepResult& r, const std::vector<uint32_t>& voxels) {
#if GRASPMAP_HAVE_MPI
  if (!g_ranks.active) return;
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
#else
  (void)r;
  (void)voxels;
#endif
}

std::pair<uint64_t, uint64_t> my_block_of(uint64_t n) {
  return g_ranks.active ? block_of(n, g_ranks.rank, g_ranks.size) : std::pair<uint64_t, uint64_t>{0, n};
}

void gather_block_bytes(const void* mine, void* all, uint64_t n, size_t item_bytes) {
#if GRASPMAP_HAVE_MPI
  if (g_ranks.active) {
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
    return;
  }
#endif
  if (n) std::memcpy(all, mine, n * item_bytes);
}

int sum_on_root(int value) {
#if GRASPMAP_HAVE_MPI
  if (g_ranks.active) {
    int sum = 0;
    MPI_Reduce(&value, &sum, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
    return g_ranks.rank == 0 ? sum : value;
  }
#endif
  return value;
}

double max_on_root(double value) {
#if GRASPMAP_HAVE_MPI
  if (g_ranks.active) {
    double most = 0;
    MPI_Reduce(&value, &most, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    return g_ranks.rank == 0 ? most : value;
  }
#endif
  return value;
}

std::string ranks_summary() {
  if (!g_ranks.active || !mpi_root() || g_ranks.block_seconds.empty()) return "";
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

}  // namespace graspmap
