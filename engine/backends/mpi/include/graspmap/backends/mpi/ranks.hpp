// `plan --backend mpi` (docs/cli.md, README "Across several machines"): the
// ranks an MPI launcher started, the block of candidate voxels each scores,
// the agreement on errors and the gather onto rank 0. All MPI calls live in
// the module graspmap_mpi.so (src/mpi_ranks.hpp), built only when CMake found
// MPI and opened by ranks_start; without MPI, or outside a launcher, this is
// one rank and every call below is a no-op.
// It wraps the single-process sweep: each rank runs run_sweep (sweep.hpp)
// on its block, and the gather makes rank 0's SweepResult the one a single
// process would have.
//
// Block rule: n candidate voxels (in voxel order, after --roi) over P ranks;
// rank r scores the contiguous block [r*q + min(r, m), (r+1)*q + min(r+1, m))
// with q = n / P, m = n % P: the first m ranks get one voxel more. Rank 0
// gathers the blocks in rank order (MPI_Gatherv), so its arrays are exactly
// those of one process, and it alone reduces the map, picks the best grasps
// and writes.
#pragma once

#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "graspmap/sweep.hpp"

namespace graspmap {

// A launcher's rank and size from its environment (Open MPI, MPICH/Hydra,
// MVAPICH), before MPI is initialised; size 0 when no launcher started us.
int launcher_rank();
int launcher_size();

// Called once the command line is parsed, for `plan` and `simulate`: initialises MPI
// when `backend` is "mpi" and a launcher started this process. Throws (one
// line) for a request that cannot be honoured: --backend mpi under a launcher
// with several ranks in a build without MPI, or another backend under a
// launcher with several ranks (every rank would write the same files).
// Outside a launcher, --backend mpi runs as one rank: the returned note
// says so ("" when there is nothing to say).
std::string ranks_start(const std::string& backend);
// MPI_Finalize when ranks_start initialised MPI (main, on every exit path).
void ranks_stop();

int mpi_rank();      // 0 without MPI
int mpi_size();      // 1 without MPI
bool mpi_root();     // mpi_rank() == 0
bool mpi_active();   // MPI is initialised (possibly with one rank)

// [begin, end) of rank r's block of n items (the rule above).
std::pair<uint64_t, uint64_t> block_of(uint64_t n, int r, int p);
// This rank's block of `voxels`.
std::vector<uint32_t> my_block(const std::vector<uint32_t>& voxels);

// How a phase ended on every rank: `status` -1 when every rank succeeded,
// else the exit status (1 error, 3 interrupted); `error`, on rank 0 for
// status 1, is the line of the lowest rank that failed ("rank R of P: "
// prefixed when R > 0).
struct PhaseOutcome {
  int status = -1;
  std::string error;
};

// Runs `phase` on every rank. Without MPI: just runs it (exceptions pass).
// With MPI, an exception on any rank ends every rank: the ranks agree on the
// outcome (MPI_Allreduce) and every rank returns it. `error_line` words a
// failure (an Interrupted is an interruption, not an error).
PhaseOutcome on_all_ranks(const std::function<void()>& phase,
                          const std::function<std::string(const std::exception&)>& error_line);

// After a successful on_all_ranks(): rank 0 receives every block's terms and scores
// in rank order, so `r` holds exactly the single-process arrays over `voxels`;
// threads and CPU time are summed over ranks, `seconds` is rank 0's from the
// start of its block to the end of the gather. Other ranks keep their block.
void gather_blocks(SweepResult& r, const std::vector<uint32_t>& voxels);

// This rank's block [begin, end) of n items (the rule above); all of them
// without MPI. `simulate --backend mpi` splits its trials so.
std::pair<uint64_t, uint64_t> my_block_of(uint64_t n);

// After a successful on_all_ranks(): rank 0 receives every rank's block of
// the n items (block_of's split, `mine` this rank's), `item_bytes` bytes
// each, in rank order into `all` (room for n items); other ranks' `all` is
// untouched. Without MPI, `mine` is all of them and is copied.
void gather_block_bytes(const void* mine, void* all, uint64_t n, size_t item_bytes);
template <class T>
std::vector<T> gather_block_items(const std::vector<T>& mine, uint64_t n) {
  static_assert(std::is_trivially_copyable_v<T>, "items travel as bytes");
  std::vector<T> all(mpi_root() ? n : 0);
  gather_block_bytes(mine.data(), all.data(), n, sizeof(T));
  return all;
}
// On rank 0, the sum and the maximum of a value over the ranks (the value
// itself without MPI); other ranks get their own value back.
int sum_on_root(int value);
double max_on_root(double value);

// "ranks    P (MPI): voxels per rank, block seconds and CPU seconds (least..most),
// gather seconds" on rank 0
// after gather_blocks(), for the summary; "" without MPI.
std::string ranks_summary();

}  // namespace graspmap
