#pragma once
// The leach of a run (a [leach] section; issue 38): once the flow has ended (and the tracer test,
// where there is one), a reagent fed at the inlet side is carried by the frozen velocity field
// through the pore space and dissolves the mineral held in the particles, quasi-steadily
// (coupling/leach/quasi_steady_leach.h): the reagent's and the product's fields are brought to
// steady state on the cores of the step's start, the cores advance over a step in which no
// particle's conversion grows by more than leach.conversion_step, and so on to leach.duration.
// The particles are the ones the fluid sees (particles.hydraulic_radius_ratio x the contact
// radius): their nodes are the solute's solid, the fluid nodes linked into them their surface.
// A shrinking core keeps the bed as it is, so the flow, its porosity and permeability hold over
// the leach. Shrinking particles shrink with their cores: after every leach step the DEM settles
// the shrunken bed under gravity (alone, for leach.settle_time), the fluid sees the settled bed,
// its flow is solved again to steady state from where it was, and the leach goes on from where
// it stood on the new flow.
//
// Writes recovery.csv (rank 0, rewritten after every leach step, so that a run stopped by a
// signal keeps its curve so far), the species' fields (leach.pvd, leach_<step>.h5: leach.snapshots
// of them over the duration, and the last) and the particles' conversion (leach_particles.pvd),
// and returns the figures for summary.json on every rank. Refuses (InputError naming the key) a
// diffusivity whose grid Peclet number exceeds leach.max_grid_peclet, a time step in which the
// fastest pore speed crosses more than 0.1 node, and a rate constant whose surface sinks take
// more than half a node's reagent per step.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "case_config.h"
#include "decomposition.h"
#include "dem_engine.h"
#include "fluid_solver.h"
#include "quasi_steady_leach.h"
#include "solid_field.h"

namespace lbdem::coupling {

struct LeachResult {
  double timeStep = 0.0;      // [s] per solute step
  double gridPeclet = 0.0;    // largest pore speed x dx / D, of the smaller diffusivity
  leach::CarrierFit carrier;  // the flow's volume balance on the solute's nodes, before and after
  double duration = 0.0;      // [s] asked
  double molarDensity = 0.0;  // rhoB [mol/m^3 of particle]
  // Amounts in mol (3D) or mol per metre of depth (2D), as leach::LeachPoint's.
  double initialMineral = 0.0;
  leach::LeachPoint last;  // where the leach ended
  long leachSteps = 0;
  long solveSteps = 0;  // solute steps of both lattices, over the whole leach
  // The balances over the leach, relative: (reagent in - out - sigma x dissolved) / in, and
  // (product out + what diffused back into the feed - released) / released.
  double reagentBalance = 0.0, productBalance = 0.0;
  double flowRate = 0.0;      // [m^3/s; m^2/s per unit depth in 2D] through the outlet
  double darcyFlux = 0.0;     // q [m/s], the flow rate over the section
  double pressureDrop = 0.0;  // [Pa] mean inlet minus mean outlet pressure
  double permeability = 0.0;  // Darcy's, q mu L / dp [m^2], L the domain's length along the flow
  double porosity = 0.0;      // the bed's (the packing's, of the contact radii)
  double bedHeight = 0.0;     // [m] the particles' extent along the flow
  // A shrinking particle's bed (leach.model = "shrinking_particle"): the figures above are the
  // last settled bed's, these the bed's before the leach; the settlings; the particles that left
  // the bed as fines (under 2 nodes of hydraulic radius) and the mineral they took with them.
  double startPorosity = 0.0, startPermeability = 0.0, startBedHeight = 0.0;
  long resettles = 0;
  long fines = 0;
  double finesMineral = 0.0;
  double wallTime = 0.0;  // [s]
};

// A leach under way, as a checkpoint holds it (run_checkpoint.h): the leach steps taken, this
// block's solute lattices and the leach's own state (QuasiSteadyLeach::state, restore), the
// curve so far and the [leach] keys it runs.
struct LeachProgress {
  long step = 0;        // leach steps taken
  long solveSteps = 0;  // solute steps over them
  // Written: population(lattice, i, values) puts direction i of every node of lattice 0 (the
  // reagent) or 1 (the product). Restored: the populations node by node.
  std::function<void(int, int, double*)> population;
  std::vector<double> reagentPopulations, productPopulations;
  std::vector<double> counts;  // this block's (QuasiSteadyLeach::restore)
  std::vector<double> state;   // QuasiSteadyLeach::state
  std::string csv;             // recovery.csv so far
  long written = 0;            // snapshots written
  std::string keys;            // the [leach] section it runs (leachKeys)
  // A settling bed's figures so far (LeachResult): the fines, their mineral, the settlings, and
  // the bed's porosity, permeability and height at the start; empty for a shrinking core.
  std::vector<double> settling;
};

// The [leach] section of the resolved case as TOML lines: a checkpoint's leach goes on only in a
// case with the same (another one starts anew on the flow).
std::string leachKeys(const CaseConfig& config);

// After every leach step and when a signal stops the leach, `write` (collective) is given the
// progress; `resume` continues one.
struct LeachCheckpoints {
  const LeachProgress* resume = nullptr;
  std::function<void(const LeachProgress&)> write;
};

// A shrinking-particle leach's bed between its steps (collective): handed the particles as they
// have shrunk (SI contact radii, by id; one missing has left the bed), the DEM settles them and
// the flow is solved again on the settled bed, which it returns (every particle on every rank,
// by id). Sets `signal` where a signal stopped the flow's solve.
using SettleBed = std::function<std::vector<Particle>(const std::vector<Particle>&, int& signal)>;

// Collective. solver: the flow at its end (read a slab at a time); solids: none without
// particles or wall; bed: the run's particles (SI, every one on every rank); porosity: the bed's.
// settle: a shrinking particle's (empty for a shrinking core, whose bed stays as it is), called
// after every leach step. A signal (SignalGuard) stops it after its leach step, with a
// checkpoint: `signal` is set to its number, and the figures so far are returned.
std::optional<LeachResult> runLeach(const CaseConfig& config,
                                    const lbm::Decomposition& decomposition,
                                    lbm::FluidSolver& solver, const lbm::SolidField* solids,
                                    const std::vector<Particle>& bed, double porosity,
                                    const std::filesystem::path& outDir, bool print,
                                    const LeachCheckpoints& checkpoints, const SettleBed& settle,
                                    int& signal);

}  // namespace lbdem::coupling
