#pragma once
// What the disk-overlap and solid-field tests share: pi, and a line printed once (world rank 0)
// with a measured figure, for the record of worst errors.
#include <mpi.h>

#include <cstdio>

namespace lbdem::test {

inline constexpr double pi = 3.14159265358979323846;

inline void note(const char* what, double value) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) std::printf("    [measured] %s: %.3e\n", what, value);
}

}  // namespace lbdem::test
