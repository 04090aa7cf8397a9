#pragma once
// The divergence stop: every 100 steps, and before every output and checkpoint, the moments are
// checked for NaN, a non-positive density or a lattice speed above 0.3, a slab of the block at a
// time (no copy of the populations or of the moments is kept). Every state the run writes has
// passed the check, so the last fields and checkpoint written before a blow-up are the last good
// state, and the failure names them; the wreck itself is not written.

#include <functional>
#include <stdexcept>
#include <string>

#include "case_config.h"
#include "fluid_solver.h"

namespace lbdem::coupling {

// A run that cannot go on (divergence): the message names the step, the place and the
// quantity; the last good state has been written. lbdem exits with status 1.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class HealthCheck {
 public:
  static constexpr long kEvery = 100;  // steps between checks

  // lastGood() says where the last good state written is (or that none was), for the failure's
  // message.
  HealthCheck(const CaseConfig& config, lbm::FluidSolver& solver,
              std::function<std::string()> lastGood);

  void afterStep(long step) {
    if (step % kEvery == 0) check();
  }
  // Checks now (collective); throws RunFailure naming the divergence and the last good state.
  void check();

 private:
  // A message naming the step, node, position and quantity; empty when all is well.
  std::string divergence();

  const CaseConfig& config_;
  lbm::FluidSolver& solver_;
  std::function<std::string()> lastGood_;
};

}  // namespace lbdem::coupling
