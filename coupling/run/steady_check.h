#pragma once
// The steady-state stop: every window the relative change of the fluid's velocity field since
// the last check, sqrt(sum w |u - u_prev|^2 / sum w |u|^2), each node weighted by its fluid
// fraction w = 1 - eps (inside a disk the populations keep a reversed non-equilibrium part that
// never relaxes and says nothing about the flow), reduced over ranks. The field is the mean of
// two consecutive steps: a period-2 oscillation of the staggered momentum, which periodic and
// pressure sides conserve and solids keep exciting, carries no flow and would otherwise stall
// the check at its amplitude.
// Memory: the check keeps the last checked field (double) and, for the one step between the
// half-way field and the check, the half-way field's difference from it in single precision;
// that difference is of the size of the change measured, so its rounding (2^-24 of it) stays far
// below any tolerance. The current field is computed a slab at a time (block_slabs.h): 20 bytes
// per node in 2D, 36 in 3D.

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
  // The half-way field's step: its difference from the last checked field.
  void keepHalf();
  double change();
  // The fluid weights 1 - eps of the nodes of a slab (local coordinates), into weight_.
  void slabWeights(const lbm::Box& slab);

  const CaseConfig& config_;
  lbm::FluidSolver& solver_;
  const Coupler& coupler_;
  const Irrigation& irrigation_;
  long window_ = 200;
  double residual_;
  bool converged_ = false;
  int components_;
  // The last checked field and the half-way field less it, interleaved (components_ per node);
  // empty before the first check and outside the step between the half-way field and the check.
  std::vector<double> previous_;
  std::vector<float> half_;
  std::vector<double> weight_;  // one slab's fluid weights
};

}  // namespace lbdem::coupling
