#pragma once
// SIGINT and SIGTERM during a run: while a guard lives they only set a flag that the run loop
// reads after each step; the run then writes a checkpoint and ends with 128 + the signal.

#include <mpi.h>

namespace lbdem::coupling {

class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
  // The signal received on any rank since construction (0 if none). Collective.
  static int received(MPI_Comm comm);

 private:
  void (*previousInt_)(int);
  void (*previousTerm_)(int);
};

}  // namespace lbdem::coupling
