#pragma once
// The divergence stop: every 100 steps the moments are checked for NaN, a non-positive
// density or a lattice speed above 0.3; the populations that passed last are kept (with the
// side conditions), so that a run that blows up writes the last good state, not the wreck.

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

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

  // onFailure(step) writes what the run keeps of the last good state, restored at `step`, and
  // returns the text that says where it went.
  HealthCheck(const CaseConfig& config, lbm::FluidSolver& solver,
              std::function<std::string(long)> onFailure);

  void afterStep(long step) {
    if (step % kEvery == 0) check();
  }
  // Checks now (collective); throws RunFailure after restoring the last good state and calling
  // onFailure.
  void check();

 private:
  // A message naming the step, node, position and quantity; empty when all is well.
  std::string divergence() const;

  const CaseConfig& config_;
  lbm::FluidSolver& solver_;
  std::function<std::string(long)> onFailure_;
  lbm::MacroscopicFields m_;
  std::vector<double> lastGood_;
  long lastGoodStep_;
  lbm::SideConditions lastGoodSides_;
};

}  // namespace lbdem::coupling
