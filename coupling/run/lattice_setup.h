#pragma once
// The lattice of a case, made the same way for the run and for its coarse start
// (coarse_start.h): the rank grid, the fluid's parameters in lattice units, and the first
// state of the populations.

#include <mpi.h>

#include <memory>

#include "case_config.h"
#include "decomposition.h"
#include "fluid_solver.h"

namespace lbdem::coupling {

// The rank grid of the case over `comm`; a grid that does not fit the ranks is an InputError
// on parallel.grid.
std::unique_ptr<lbm::Decomposition> makeDecomposition(const CaseConfig& config, MPI_Comm comm);

// The fluid's parameters in lattice units: collision, relaxation, body-force density rho_0 g
// (rho_0 = 1), the side conditions as the case gives them.
lbm::FluidParameters fluidParameters(const CaseConfig& config);

// The fluid solver of `decomposition`, or none where any rank cannot allocate its block: every
// rank learns it alike, so that the caller says so in one line and none is left waiting in a
// collective. Collective.
std::unique_ptr<lbm::FluidSolver> allocateSolver(const lbm::Decomposition& decomposition,
                                                 const lbm::FluidParameters& parameters);

// Every node at the equilibrium of the initial velocity. Between two opposite pressure sides
// the density starts on the straight line between them: starting from a uniform density
// instead excites the lattice's staggered momentum, sum over nodes of (-1)^(x + t) j_x, which
// streaming, collision, bounce-back and Zou-He pressure nodes all conserve, so it would never
// decay (a period-2 oscillation of a few % in a pressure-driven channel).
void initialiseFluid(const CaseConfig& config, const lbm::Decomposition& decomposition,
                     lbm::FluidSolver& solver);

// The last step of a run: run.end_time's, at most run.max_steps.
long lastStep(const CaseConfig& config);

}  // namespace lbdem::coupling
