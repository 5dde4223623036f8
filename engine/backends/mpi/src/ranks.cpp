// `plan --backend mpi` (ranks.hpp): the launcher's environment, the block
// rule and one rank. Where CMake found MPI, ranks_start opens the module
// graspmap_mpi.so (mpi_ranks.hpp, ranks_mpi.cpp: every MPI call) for
// --backend mpi under a launcher, and every call below goes to it while MPI
// runs; without MPI the same functions describe one rank.
#include "graspmap/backends/mpi/ranks.hpp"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "graspmap/build_module.hpp"
#include "mpi_ranks.hpp"

namespace graspmap {

namespace {

// The MPI module's table once ranks_start opened it; null for one rank.
const ranks_internal::MpiRanks* g_mpi = nullptr;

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

bool mpi_active() { return g_mpi && g_mpi->active(); }
int mpi_rank() { return mpi_active() ? g_mpi->rank() : 0; }
int mpi_size() { return mpi_active() ? g_mpi->size() : 1; }
bool mpi_root() { return mpi_rank() == 0; }

std::pair<uint64_t, uint64_t> block_of(uint64_t n, int r, int p) {
  const uint64_t q = n / uint64_t(p), m = n % uint64_t(p), ur = uint64_t(r);
  return {ur * q + std::min(ur, m), (ur + 1) * q + std::min(ur + 1, m)};
}

std::vector<uint32_t> my_block(const std::vector<uint32_t>& voxels) {
  if (!mpi_active()) return voxels;
  if (voxels.size() > uint64_t(INT_MAX))  // MPI counts are int (the gather counts voxels)
    throw std::runtime_error("--backend mpi: " + std::to_string(voxels.size()) +
                             " candidate voxels are more than one gather can count; use --roi");
  auto [b, e] = block_of(voxels.size(), mpi_rank(), mpi_size());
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
  g_mpi = reinterpret_cast<const ranks_internal::MpiRanks* (*)()>(
      open_build_module("graspmap_mpi.so", "--backend mpi", "graspmap_mpi_ranks"))();
  g_mpi->start();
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
  if (mpi_active()) g_mpi->stop();
}

PhaseOutcome on_all_ranks(const std::function<void()>& phase,
                          const std::function<std::string(const std::exception&)>& error_line) {
  if (mpi_active()) return g_mpi->on_all_ranks(phase, error_line);
  phase();
  return {};
}

void gather_blocks(SweepResult& r, const std::vector<uint32_t>& voxels) {
  if (mpi_active()) g_mpi->gather_blocks(r, voxels);
}

std::pair<uint64_t, uint64_t> my_block_of(uint64_t n) {
  return mpi_active() ? block_of(n, mpi_rank(), mpi_size()) : std::pair<uint64_t, uint64_t>{0, n};
}

void gather_block_bytes(const void* mine, void* all, uint64_t n, size_t item_bytes) {
  if (mpi_active()) return g_mpi->gather_block_bytes(mine, all, n, item_bytes);
  if (n) std::memcpy(all, mine, n * item_bytes);
}

int sum_on_root(int value) { return mpi_active() ? g_mpi->sum_on_root(value) : value; }

double max_on_root(double value) { return mpi_active() ? g_mpi->max_on_root(value) : value; }

std::string ranks_summary() { return mpi_active() ? g_mpi->summary() : ""; }

}  // namespace graspmap
