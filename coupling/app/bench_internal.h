#pragma once
// What the parts of lbdem bench share (bench.cpp, bench_bandwidth.cpp, bench_solute.cpp): the
// slowest rank's wall time, the resident set of /proc/self/status, the memory bandwidth's
// figures and the solute lattice's row.

#include <mpi.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "bench.h"
#include "precision.h"
#include "solid_field.h"

namespace lbdem::coupling::detail {

using Clock = std::chrono::steady_clock;

// Wall time of fn() on the slowest rank, all ranks starting together.
template <class Fn>
double timed(MPI_Comm comm, Fn&& fn) {
  MPI_Barrier(comm);
  const auto t0 = Clock::now();
  fn();
  double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  MPI_Allreduce(MPI_IN_PLACE, &seconds, 1, MPI_DOUBLE, MPI_MAX, comm);
  return seconds;
}

// A size line of /proc/self/status ("VmHWM:" the peak resident set since the last
// resetPeakRss(), "VmRSS:" the current one) [bytes].
double statusBytes(const std::string& field);
double peakRss();
double currentRss();
// Linux: writing 5 to clear_refs resets VmHWM to the current RSS.
void resetPeakRss();

struct Bandwidth {
  int threads = 1;
  double copy = 0, triad = 0, update = 0;  // bytes per second, all ranks together
  double best() const { return std::max({copy, triad, update}); }
};

// Copy a = b and triad a = b + s c with non-temporal stores, and an in-place update
// a = s a + t with ordinary stores (the access of the in-place lattice update: each line read,
// then written back), each the best of 5, over arrays of `n` doubles per rank (every rank at
// once: the figure is the machine's, for this many ranks).
Bandwidth measureBandwidth(MPI_Comm comm, int threads, std::size_t n);

// The solute lattice alone (D2Q5 in 2D, D3Q7 in 3D) in a periodic box of n nodes split over the
// ranks as the flow's is, with the nodes whose centre lies in a disk or sphere of `bed` solid
// (none: pure fluid), under a uniform velocity (its value changes nothing in the time of a
// step), D = 0.01: its MLUPS (all nodes, solid ones included, as the fluid rows count them)
// and the bytes a step moves per node (lbm::AdvectionDiffusion::bytesPerUpdate). The row's
// precision is that of the populations (single: stored as float).
// Defined for lbm::D2Q5 and lbm::D3Q7 (bench_solute.cpp).
template <class L>
BenchRow measureSolute(MPI_Comm comm, std::array<int, 3> n, int threads, double seconds,
                       const std::vector<lbm::Disk>& bed,
                       lbm::Precision precision = lbm::Precision::Double);

}  // namespace lbdem::coupling::detail
