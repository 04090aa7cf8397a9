#pragma once
// The tracer test of a run (a [tracer] section; issue 19): once the flow has ended, a passive
// solute enters at the inlet side as a pulse or a step and is carried by the frozen velocity
// field through the pore space (lbm/advection_diffusion.h, D2Q5 in 2D and D3Q7 in 3D; the nodes
// covered to eps >= 1/2 are solid, zero flux through them), leaving through the opposite side.
// Its breakthrough curve (the flux-weighted outlet concentration) goes to breakthrough.csv, the
// concentration field to tracer.pvd and tracer_<step>.h5 (tracer.snapshots of them over the
// duration, and the last), and its residence time distribution, moments, the hydraulic
// residence time (pore volume / flow rate) and the fitted advection-dispersion and
// mobile-immobile models (coupling/run/residence_time.h) to summary.json.
//
// The solute lattice is split over the ranks as the flow's is (each rank its own block, the
// faces exchanged each step: lbm/transport_exchange.h), so any number of ranks gives the same
// populations; the curve's sums over the ranks differ from one rank's in round-off. Refuses
// (InputError naming tracer.diffusivity or tracer.time_step) a diffusivity whose grid Peclet
// number, largest pore speed x dx / D, exceeds tracer.max_grid_peclet (the lattice does not
// resolve it: its fronts overshoot, docs/verification.md), and a time step in which the fastest
// pore speed crosses more than 0.1 node; the default step is the one in which it crosses 0.1.

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "case_config.h"
#include "decomposition.h"
#include "fluid_solver.h"
#include "residence_time.h"
#include "solid_field.h"

namespace lbdem::coupling {

struct TracerResult {
  double diffusivity = 0.0;  // [m^2/s]
  double timeStep = 0.0;     // [s]
  double duration = 0.0;     // [s] of tracer time
  double gridPeclet = 0.0;   // largest pore speed x dx / D
  double flowRate = 0.0;     // through the outlet [m^3/s; m^2/s per unit depth in 2D]
  double poreVolume = 0.0;   // sum of (1 - eps) dx^3 [m^3; m^2 per unit depth in 2D]
  // The solute lattice's own pore space, the nodes below eps 1/2 (a staircase of the solid
  // surface: 208 nodes per layer for 201.06 of a cylinder 16 nodes across, +3.4 %).
  double solutePoreVolume = 0.0;
  double hydraulicTime = 0.0;    // pore volume / flow rate [s]
  double injected = 0.0;         // solute in [concentration x m^3; x m^2 per unit depth in 2D]
  double recovered = 0.0;        // share of the injected solute that left through the outlet
  ResidenceTimeMoments moments;  // of E(t) [s, s^2]
  ModelFit advectionDispersion, mobileImmobile;
  double dispersion = 0.0;  // longitudinal dispersion coefficient of the ADE fit, L^2 / (Pe tau)
  double darcyFlux = 0.0;   // q, the flow rate over the section across the flow [m/s]
  // The mobile-immobile fit's exchange rate alpha = omega q / L [1/s]; 0 where beta is 1 (no
  // immobile liquid) or there is no fit.
  double exchangeRate = 0.0;
  double length = 0.0;  // inlet to outlet [m]
};

// A tracer test under way, as a checkpoint holds it (coupling/run/run_checkpoint.h): with the
// frozen flow, which the checkpoint holds too, it continues the test bitwise.
struct TracerProgress {
  long step = 0;                    // tracer steps taken
  std::vector<double> populations;  // this block's solute populations, node by node (Q each)
  // Written in place of populations (empty then): population(i, values) puts direction i of
  // every node, so that a checkpoint holds no copy of the solute lattice.
  std::function<void(int, double*)> population;
  // This block's solute through each side (lbm::AdvectionDiffusion::sideCounts).
  std::array<double, 4 * lbm::kSides> counts{};
  std::vector<double> times, concentration;  // the breakthrough curve sampled so far
  double before = 0.0;                       // the outlet's net count at the last sample
  std::string keys;                          // the [tracer] section it runs (tracerKeys)
};

// The [tracer] section of the resolved case as TOML lines: a checkpoint's tracer test is
// continued only by a case with the same (another one starts anew on the flow).
std::string tracerKeys(const CaseConfig& config);

// How the run keeps the test's state: every `interval` seconds of tracer time (0: never; at
// least one tracer step) and when SIGINT or SIGTERM stops it, `write` (collective) is given the
// progress; `resume` continues one.
struct TracerCheckpoints {
  const TracerProgress* resume = nullptr;
  double interval = 0.0;  // [s]
  std::function<void(const TracerProgress&)> write;
};

// Collective. solver: the flow at its end (read a slab at a time); solids: none without
// particles or wall. Writes outDir/breakthrough.csv (rank 0) and the concentration fields
// (collectively, as output.vtk and output.hdf5 choose), and returns the figures on every rank.
// A signal (SignalGuard) stops it after its step: then the progress goes to checkpoints.write,
// `signal` is set to its number and the result is empty.
std::optional<TracerResult> runTracerTest(const CaseConfig& config,
                                          const lbm::Decomposition& decomposition,
                                          lbm::FluidSolver& solver, const lbm::SolidField* solids,
                                          const std::filesystem::path& outDir, bool print,
                                          const TracerCheckpoints& checkpoints, int& signal);

}  // namespace lbdem::coupling
