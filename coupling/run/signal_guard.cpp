#include "signal_guard.h"

#include <csignal>

namespace lbdem::coupling {

namespace {

volatile std::sig_atomic_t receivedSignal = 0;

extern "C" void onSignal(int number) { receivedSignal = number; }

}  // namespace

SignalGuard::SignalGuard() {
  receivedSignal = 0;
  previousInt_ = std::signal(SIGINT, onSignal);
  previousTerm_ = std::signal(SIGTERM, onSignal);
}

SignalGuard::~SignalGuard() {
  std::signal(SIGINT, previousInt_);
  std::signal(SIGTERM, previousTerm_);
}

int SignalGuard::received(MPI_Comm comm) {
  int number = receivedSignal;
  MPI_Allreduce(MPI_IN_PLACE, &number, 1, MPI_INT, MPI_MAX, comm);
  return number;
}

}  // namespace lbdem::coupling
