#pragma once
// The steady-state stop: every window the relative change of the fluid's velocity field since
// the last check, sqrt(sum w |u - u_prev|^2 / sum w |u|^2), each node weighted by its fluid
// fraction w = 1 - eps (inside a disk the populations keep a reversed non-equilibrium part that
// never relaxes and says nothing about the flow), reduced over ranks. The field is the mean of
// two consecutive steps: a period-2 oscillation of the staggered momentum, which periodic and
// pressure sides conserve and solids keep exciting, carries no flow and would otherwise stall
// the check at its amplitude.

#include "case_config.h"
#include "checkpoint.h"
#include "coupler.h"
#include "fluid_solver.h"
#include "irrigation.h"

namespace lbdem::coupling {

class SteadyCheck {
 public:
  SteadyCheck(const CaseConfig& config, lbm::FluidSolver& solver, const Coupler& coupler,
              const Irrigation& irrigation);

  long window() const { return window_; }  // [steps]
  // Keeps the field one step before a check, and checks at whole windows (collective).
  void afterStep(long step);
  // The change is below run.steady_tolerance (a positive one) and an irrigation's outlet flux
  // has settled on its target.
  bool converged() const { return converged_; }
  double residual() const { return residual_; }  // the last check's value (infinite before)

  void save(io::CheckpointContents& c) const;
  void restore(const io::CheckpointReader& reader, int nx, int ny, int nz = 1);

 private:
  double change();

  const CaseConfig& config_;
  lbm::FluidSolver& solver_;
  const Coupler& coupler_;
  const Irrigation& irrigation_;
  long window_ = 200;
  double residual_;
  bool converged_ = false;
  lbm::MacroscopicFields m_, previous_, half_;
  std::vector<double> fluidWeight_;
  // The checkpoint's 2- or 3-component arrays of previous_ and half_ (kept alive while written).
  mutable std::vector<double> savedPrevious_, savedHalf_;
};

}  // namespace lbdem::coupling
