#pragma once
// The tracer test of a run (a [tracer] section; issue 19): once the flow has ended, a passive
// solute enters at the inlet side as a pulse or a step and is carried by the frozen velocity
// field through the pore space (lbm/advection_diffusion.h; the nodes covered to eps >= 1/2 are
// solid, zero flux through them), leaving through the opposite side. Its breakthrough curve
// (the flux-weighted outlet concentration) goes to breakthrough.csv, and its residence time
// distribution, moments, the hydraulic residence time (pore volume / flow rate) and the fitted
// advection-dispersion and mobile-immobile models (coupling/residence_time.h) to summary.json.
//
// 2D; the solute lattice runs on rank 0 on the gathered field. Refuses (InputError naming
// tracer.diffusivity or tracer.time_step) a diffusivity whose grid Peclet number, largest pore
// speed x dx / D, exceeds tracer.max_grid_peclet (the lattice does not resolve it: its fronts
// overshoot, docs/verification.md), and a time step in which the fastest pore speed crosses
// more than 0.1 node.

#include <filesystem>
#include <optional>

#include "case_config.h"
#include "decomposition.h"
#include "macroscopic_fields.h"
#include "residence_time.h"
#include "solid_field.h"

namespace lbdem::coupling {

struct TracerResult {
  double diffusivity = 0.0;      // [m^2/s]
  double timeStep = 0.0;         // [s]
  double duration = 0.0;         // [s] of tracer time
  double gridPeclet = 0.0;       // largest pore speed x dx / D
  double flowRate = 0.0;         // through the outlet [m^2/s per unit depth]
  double poreVolume = 0.0;       // [m^2 per unit depth]
  double hydraulicTime = 0.0;    // pore volume / flow rate [s]
  double injected = 0.0;         // solute in [concentration x m^2 per unit depth]
  double recovered = 0.0;        // share of the injected solute that left through the outlet
  ResidenceTimeMoments moments;  // of E(t) [s, s^2]
  ModelFit advectionDispersion, mobileImmobile;
  double dispersion = 0.0;  // longitudinal dispersion coefficient of the ADE fit, L^2 / (Pe tau)
  double length = 0.0;      // inlet to outlet [m]
};

// Collective. m: the local block's moments at the end of the flow; solids: none without
// particles. Writes outDir/breakthrough.csv (rank 0) and returns the figures on every rank.
TracerResult runTracerTest(const CaseConfig& config, const lbm::Decomposition& decomposition,
                           const lbm::MacroscopicFields& m, const lbm::SolidField* solids,
                           const std::filesystem::path& outDir, bool print);

}  // namespace lbdem::coupling
