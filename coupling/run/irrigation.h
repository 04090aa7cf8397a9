#pragma once
// The irrigation of a leaching column (paper section 4) on the lattice: the inflow the case's
// rate maps to (validate() computes U once: case_config.h), the inlet side's first condition,
// and for a pressure inlet the control that adjusts its pressure until the outlet carries the
// target flux U * (inlet length) per unit depth.

#include <vector>

#include "case_config.h"
#include "checkpoint.h"
#include "dem_engine.h"
#include "fluid_solver.h"

namespace lbdem::coupling {

class Irrigation {
 public:
  explicit Irrigation(const CaseConfig& config);

  bool active() const { return active_; }
  // The pressure inlet adjusted by afterStep().
  bool controlled() const { return controlled_; }
  lbm::Side inlet() const { return inlet_; }
  lbm::Side outlet() const { return lbm::Side(int(inlet_) ^ 1); }
  double targetFluxSI() const;  // [m^2/s per unit depth; 3D m^3/s], 0 when inactive

  // The inlet's condition at the start: the velocity inlet at U; the pressure inlet at a first
  // guess, Kozeny-Carman for the bed (its porosity seen by the fluid and its specific-surface
  // diameter 4 A / P of the hydraulic disks), or plane Poiseuille between the side walls
  // without one. Lattice units.
  lbm::SideCondition startingInlet(const std::vector<Particle>& bed) const;

  // Every control interval (default: 4 sound crossings of the domain along the flow) the
  // outlet flux is measured and the inlet's gauge pressure scaled towards the target (Darcy:
  // flux ~ pressure drop), by 0.7 of the step that would reach it. Collective.
  void afterStep(long step, lbm::FluidSolver& solver);

  // |outlet flux / target - 1| at the last control (0 without control, infinite before).
  double fluxError() const { return fluxError_; }
  // Whether the outlet flux is within irrigation.tolerance of the target.
  bool settled() const { return fluxError_ < config_.irrigation.tolerance; }
  int pressureUpdates() const { return pressureUpdates_; }

  void save(io::CheckpointContents& c) const;
  void restore(const io::CheckpointReader& reader);

 private:
  const CaseConfig& config_;
  bool active_ = false, controlled_ = false;
  lbm::Side inlet_ = lbm::Side::Top;
  double targetFlux_ = 0.0;  // lattice units
  long controlEvery_ = 0;
  double fluxError_ = 0.0;
  int pressureUpdates_ = 0;
  lbm::MacroscopicFields moments_;
};

}  // namespace lbdem::coupling
