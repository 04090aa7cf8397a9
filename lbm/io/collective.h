#pragma once
// Agreement among the ranks of a collective write (internal to lbdem_io): every rank calls
// agree() at the same points, so that a failure on one rank stops all of them there instead of
// leaving the others waiting in the next collective call.
#include <mpi.h>

#include <string>

#include "checked_write.h"

namespace lbdem::io::detail {

// Throws WriteError on every rank when any rank reports failure, with the message of the
// lowest failing rank on all of them (so that rank 0 can print it as the run's one line).
inline void agree(MPI_Comm comm, const std::string& localError, const char* writer) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int failing = localError.empty() ? size : rank;
  MPI_Allreduce(MPI_IN_PLACE, &failing, 1, MPI_INT, MPI_MIN, comm);
  if (failing == size) return;
  std::string message = localError;
  int length = int(message.size());
  MPI_Bcast(&length, 1, MPI_INT, failing, comm);
  message.resize(std::size_t(length));
  MPI_Bcast(message.data(), length, MPI_CHAR, failing, comm);
  if (message.empty()) message = std::string(writer) + ": output failed";
  throw WriteError(message);
}

}  // namespace lbdem::io::detail
