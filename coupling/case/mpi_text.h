#pragma once
// Two collective helpers of the driver: whether this is rank 0 of a communicator, and one
// rank's text (rank 0's unless said) on every rank (errors found by the rank that touches the
// file system, paths).

#include <mpi.h>

#include <string>

namespace lbdem::coupling {

inline bool isRoot(MPI_Comm comm) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  return rank == 0;
}

// Collective: returns rank `root`'s `text` (rank 0's by default) on every rank.
inline std::string broadcast(std::string text, MPI_Comm comm, int root = 0) {
  int length = int(text.size());
  MPI_Bcast(&length, 1, MPI_INT, root, comm);
  text.resize(std::size_t(length));
  MPI_Bcast(text.data(), length, MPI_CHAR, root, comm);
  return text;
}

}  // namespace lbdem::coupling
