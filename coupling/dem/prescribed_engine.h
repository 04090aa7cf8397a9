#pragma once
// Particles without DEM: a bed that stays fixed, or moves with its prescribed velocities
// (rigid translation and rotation at constant speed): after n steps a centre is at
// x_0 + v n dt exactly, whatever the steps were grouped into. The loads are kept for output only.

#include <vector>

#include "dem_engine.h"

namespace lbdem::coupling {

class PrescribedEngine : public DemEngine {
 public:
  // dt: the time advanced per step [s]; moving: whether positions follow the velocities
  // (otherwise the velocities are those of the solid surface only, e.g. a spinning fixed disk).
  PrescribedEngine(std::vector<Particle> particles, double dt, bool moving);

  std::vector<Particle> particles() const override { return particles_; }
  void setHydrodynamicLoads(const std::vector<HydrodynamicLoad>& loads) override { loads_ = loads; }
  void advance(int steps) override;
  double timestep() const override { return dt_; }
  bool replicated() const override { return true; }
  bool moves() const override { return moving_; }
  long long stepCount() const override { return steps_; }
  const std::vector<HydrodynamicLoad>& loads() const { return loads_; }

 private:
  std::vector<Particle> initial_, particles_;
  std::vector<HydrodynamicLoad> loads_;
  long steps_ = 0;
  double dt_;
  bool moving_;
};

}  // namespace lbdem::coupling
