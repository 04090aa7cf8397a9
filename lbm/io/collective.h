#pragma once
// Agreement among the ranks of a collective write (internal to lbdem_io): every rank calls
// agree() at the same points, so that a failure on one rank stops all of them there instead of
// leaving the others waiting in the next collective call.
#include <mpi.h>

#include <stdexcept>
#include <string>

namespace lbdem::io::detail {

// Throws on every rank when any rank reports failure: this rank's message where it failed,
// "<writer>: output failed on another rank" elsewhere.
inline void agree(MPI_Comm comm, const std::string& localError, const char* writer) {
  int ok = localError.empty() ? 1 : 0;
  int allOk = 0;
  MPI_Allreduce(&ok, &allOk, 1, MPI_INT, MPI_LAND, comm);
  if (!allOk) {
    throw std::runtime_error(
        localError.empty() ? std::string(writer) + ": output failed on another rank" : localError);
  }
}

}  // namespace lbdem::io::detail
