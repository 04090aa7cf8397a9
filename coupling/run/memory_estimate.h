#pragma once
// What a run of a case will allocate, estimated before anything is allocated, and the memory the
// process may use: `lbdem check` prints the estimate, `check` and `run` refuse (exit 2) a case
// whose estimate exceeds what is available. Bytes per node (halo nodes included) of the largest of
// a run's phases, the figures of docs/case_keys.md#limits-estimates-and-warnings (measured in
// docs/performance.md#memory-per-node): the flow (one copy of the populations, 8 bytes each, 4
// in single precision; the steady check's fields, a bed's solid field and line lists, an output's
// transient), the tracer test (the flow's less the output, and the solute lattice), and a coarse
// start (the fine lattice and bed beside the coarse lattices); plus 1 KiB per particle and 90 MiB
// for the libraries, per rank.

#include <mpi.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "case_config.h"
#include "decomposition.h"

namespace lbdem::coupling {

struct MemoryEstimate {
  double bytesPerNode = 0;            // of the kernel and the run's working fields
  double nodesPerRank = 0;            // the largest rank's block, halo included
  int ranks = 1;                      // ranks sharing this node's memory
  double perRank = 0;                 // bytes of the largest rank
  double total = 0;                   // bytes of the ranks on one node (the fullest node)
  std::array<int, 3> block{0, 0, 1};  // the largest block's nodes along x, y, z (halo excluded)
  int decompositionRanks = 1;         // ranks of the whole decomposition
  // The memory available to the process (availableMemory(), the smallest over the ranks) and
  // where that figure comes from (MemoryLimit::source); none when it cannot be read.
  std::optional<double> available;
  std::string availableSource;
};

// The bytes per node of a case's kernel and working fields (the figures above), its coarse
// start's lattices included for `coarseLevels` levels, on a decomposition of `ranks` ranks.
double bytesPerNode(const CaseConfig& config, int coarseLevels, int ranks);

// The estimate for this decomposition and the memory available (collective over its
// communicator); `particles` is the bed's particle count (0 without one), `stackVoxels` the
// voxels of a bed of voxels' stack (0 without one), which every rank reads whole while it lays
// its block's solid: kStackBytesPerVoxel each, counted as if held throughout.
inline constexpr double kStackBytesPerVoxel = 5.0;  // the levels as float, the reader's bytes
MemoryEstimate estimateMemory(const CaseConfig& config, const lbm::Decomposition& decomposition,
                              std::size_t particles, std::uint64_t stackVoxels = 0);

// The bytes of the largest rank of a decomposition of `ranks` ranks split as `grid` (ranks along
// x, y, z; z 1 in 2D), estimateMemory's perRank without a communicator: the largest block of
// the balanced split, its halo included, and `particles` particles.
double estimatePerRank(const CaseConfig& config, std::array<int, 3> grid, std::size_t particles,
                       int ranks);

// The memory the process may use [bytes] and where the figure comes from.
struct MemoryLimit {
  double bytes = 0;
  // "memory.max of the cgroup /sys/fs/cgroup/job_12 (1.07 GB, 3.2 MB of it already in use)",
  // "MemAvailable of /proc/meminfo"
  std::string source;
};

// The memory the process may use: the tightest of the memory cgroups that hold it (its own
// cgroup, named in PROC/self/cgroup, and every ancestor up to the hierarchy's root: cgroup v2's
// memory.max and memory.high under CGROUP (or CGROUP/unified), cgroup v1's memory.limit_in_bytes
// under CGROUP/memory, each less what the cgroup already uses other than the page cache and this
// process itself) and MemAvailable of PROC/meminfo; none when neither can be read. The roots
// are parameters for the tests; a run reads /proc and /sys/fs/cgroup.
std::optional<MemoryLimit> availableMemory(const std::filesystem::path& proc = "/proc",
                                           const std::filesystem::path& cgroup = "/sys/fs/cgroup");

// Refuses (InputError on domain.dx) an estimate above the available memory, naming the
// estimate, the memory available and where that figure comes from, and the finest domain.dx
// that would fit and that the case takes (the domain's lengths whole multiples of it; the case
// validated with it).
void checkMemory(const CaseConfig& config, const MemoryEstimate& estimate);

// "memory: an estimated 1.2 GB (320 bytes per node ...); 23.2 GB available (MemAvailable of
// /proc/meminfo)".
std::string describeMemory(const MemoryEstimate& estimate);

// "1.23 GB" (decimal units).
std::string formatBytes(double bytes);

}  // namespace lbdem::coupling
