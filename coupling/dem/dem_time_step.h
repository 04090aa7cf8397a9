#pragma once
// The DEM time step against the Rayleigh time step of the case's particles: the time a Rayleigh
// (surface) wave takes to cross a particle of radius r,
//   T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766),   G = E / (2 (1 + nu)),
// (the estimate LIGGGHTS' fix check/timestep/gran uses), taken for the smallest particle, where
// it is shortest. An explicit DEM step stays stable and transmits the contact forces through the
// packing while it is a fraction of T_R: Li, Xu & Thornton (2005, Powder Technol. 160, 219-228)
// give 0.2 T_R for dense packings (coordination number 4 and more, what a settled bed is) and
// 0.4 T_R for loose ones. lbdem check and run print the ratio and warn above 0.2.

#include <optional>
#include <string>
#include <vector>

#include "case_config.h"
#include "dem_engine.h"

namespace lbdem::coupling {

constexpr double kDenseRayleighFraction = 0.2;  // Li, Xu & Thornton (2005), coordination >= 4

// T_R [s] of a particle of radius r [m], density rho [kg/m^3], Young's modulus E [Pa] and
// Poisson's ratio nu.
double rayleighTimeStep(double radius, double density, double young, double poisson);

struct DemTimeStep {
  double radius = 0.0;    // the smallest particle's [m]
  std::string from;       // where that radius came from (the particle file, a deck variable)
  double rayleigh = 0.0;  // T_R [s]
  double fraction = 0.0;  // dem.dt / T_R
};

// For a case whose particles LIGGGHTS moves or pours (a DEM deck, packing.source = "liggghts"):
// the smallest radius of the bed, or, before a pour, of the deck variables that give sizes
// (dmin, d, rmin, r, radius, diameter); none where the case has no DEM or no size is known.
std::optional<DemTimeStep> demTimeStep(const CaseConfig& config, const std::vector<Particle>& bed);

// The line lbdem check prints ("DEM: ..."), and the warning above kDenseRayleighFraction (empty
// when below it).
std::string describeDemTimeStep(const CaseConfig& config, const DemTimeStep& t);
std::string demTimeStepWarning(const CaseConfig& config, const DemTimeStep& t);

}  // namespace lbdem::coupling
