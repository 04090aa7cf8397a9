#pragma once
// What a run reports of its flow (summary.json, the irrigation control): speeds over the fluid
// and the volume and mass fluxes through each side. The speed distribution itself (Figs. 10
// and 12) is the report's (postprocess/lbdem_post/distribution.py), computed from the fields.

#include <array>

#include "case_config.h"
#include "decomposition.h"
#include "fluid_solver.h"
#include "solid_field.h"

namespace lbdem::coupling {

struct FlowStatistics {
  // Over the fluid: each node weighted by its fluid fraction 1 - eps; the maximum over nodes
  // not wholly covered [m/s].
  double maxSpeed = 0.0, meanSpeed = 0.0;
  // Per side, from the first layer of nodes along it; exactly 0 for a wall (bounce-back: no link
  // flux by construction) and for a periodic side.
  std::array<double, lbm::kSides> outwardFlux{};      // per side [m^2/s per unit depth; 3D m^3/s]
  std::array<double, lbm::kSides> outwardMassFlux{};  // per side, divided by rho_0 [m^2/s]
  std::array<double, lbm::kSides> sidePressure{};     // mean gauge pressure along a side [Pa]
};

// Collective; m: the moments of the local block, solids: none without particles.
FlowStatistics flowStatistics(const CaseConfig& config, const lbm::Decomposition& decomposition,
                              const lbm::MacroscopicFields& m, const lbm::SolidField* solids);
// The same from the solver's current state, a slab of a few layers at a time (along z in 3D,
// y in 2D), without the moments of the whole block: the values of the overload above to
// rounding. Collective (the solver's halo exchange).
FlowStatistics flowStatistics(const CaseConfig& config, const lbm::Decomposition& decomposition,
                              lbm::FluidSolver& solver, const lbm::SolidField* solids);

// Outward volume flux through one side in lattice units (nodes x lattice velocity), summed over
// the first layer of nodes along it and over ranks (collective).
double outwardLatticeFlux(const lbm::Decomposition& decomposition, lbm::Side side,
                          const lbm::MacroscopicFields& m);

}  // namespace lbdem::coupling
