#pragma once
// The bed as every rank sees it, and the loads handed back: LIGGGHTS owns each particle on one
// rank (with ghost copies on others), while each rank's lattice needs every disk that may
// cover its block, in one order shared by all ranks.

#include <mpi.h>

#include <vector>

#include "dem_engine.h"

namespace lbdem::coupling {

// The particles of every rank (owned ones only; a replicated engine's own list), on all ranks,
// sorted by id (collective).
std::vector<Particle> gatherBed(const DemEngine& engine, MPI_Comm comm);

// Each owned particle of the engine's last particles() call gets the load of the same id in
// `bed` (loads[k] for bed[k]); ghost copies get nothing (LIGGGHTS adds ghosts onto owners).
std::vector<HydrodynamicLoad> loadsForEngine(const DemEngine& engine,
                                             const std::vector<Particle>& bed,
                                             const std::vector<HydrodynamicLoad>& loads);

}  // namespace lbdem::coupling
