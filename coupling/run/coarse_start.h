#pragma once
// Grid sequencing for the runs to steady state (run.coarse_levels): the case's flow is first
// brought to steady state on a lattice twice as coarse, dx doubled at the same tau, so dt four
// times as long (a quarter of the steps over a quarter of the nodes in 2D, an eighth in 3D),
// itself started the same way from a coarser one where the case asks for more levels. Its
// density and velocity, interpolated linearly between node centres and converted through SI
// units, give the fine lattice its first equilibrium populations, and its pressure sides (the
// irrigation's controlled inlet) their pressures. The slow part of the transient, the viscous
// relaxation of the flow at the scale of the column, is done on the cheap lattice; the fine
// lattice removes what differs between the two steady flows (mostly at the pore scale, which
// relaxes quickly), and stops by its own steady check: the steady state it ends in is its
// own, not the coarse one.

#include <mpi.h>

#include <vector>

#include "case_config.h"
#include "dem_engine.h"
#include "fluid_solver.h"
#include "thread_governor.h"

namespace lbdem::coupling {

struct CoarseStart {
  int levels = 0;              // lattices run before the case's own
  int nx = 0, ny = 0, nz = 1;  // the finest of them
  double dx = 0.0;             // its spacing [m]
  long steps = 0;              // its steps
  long coarserSteps = 0;       // the steps of the levels below it
  double wallSeconds = 0.0;    // of all the levels
  bool converged = false;      // the finest of them reached run.steady_tolerance
  double residual = 0.0;       // its last relative change of u over the steady window
  double inletPressure = 0.0;  // the controlled inlet's pressure it ended with [Pa]
  int signal = 0;              // SIGINT or SIGTERM that ended it (the run then stops at once)
};

// The case on the lattice one level coarser: dx doubled, the node counts halved, the same nu
// and tau (dt four times as long), run.coarse_levels one fewer, no tracer test. Requires
// coarseStartObstacle(fine, 1) to be empty.
CaseConfig coarserCase(const CaseConfig& fine);

// The flow `flow` of a lattice of `coarse` (coarserCase(fine), split by `from`) on the block of
// `to` of the lattice of `fine`: density and velocity interpolated linearly (exact for linear
// fields) and converted through SI. Collective over `from`.
lbm::MacroscopicFields interpolateFlow(const CaseConfig& coarse, const lbm::Decomposition& from,
                                       const lbm::MacroscopicFields& flow, const CaseConfig& fine,
                                       const lbm::Decomposition& to);

// Runs the coarse start of `fine` (run.coarse_levels > 0, a new run) with the fixed bed the
// fine run maps, to steady state or run.end_time, and sets `solver` (the fine lattice, made
// from `fine`) to its flow; `governor` sets the OpenMP team as in the run. Progress lines on rank 0
// when `print`. Collective. Throws InputError where the coarse lattice cannot be split over the
// ranks, RunFailure where it cannot be allocated or diverges.
CoarseStart startFromCoarse(const CaseConfig& fine, const std::vector<Particle>& bed,
                            lbm::FluidSolver& solver, ThreadGovernor& governor, bool print);

}  // namespace lbdem::coupling
