#pragma once
// What the coupled-run tests (test_coupled.cpp in 2D, test_coupled3d.cpp in 3D) share: the world
// rank and size, a case run quietly into a folder, and a run on every rank beside the same case
// on rank 0 alone (the trajectories the rank tests compare).
#include <mpi.h>

#include <filesystem>

#include "case_config.h"
#include "simulation.h"

namespace lbdem::test {

inline int worldRank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

inline int worldSize() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

inline coupling::RunResult runQuietly(coupling::Simulation& simulation,
                                      const std::filesystem::path& outDir) {
  coupling::RunOptions o;
  o.outDir = outDir;
  o.quiet = true;
  return simulation.run(o);
}

inline coupling::RunResult runQuietly(const coupling::CaseConfig& config, MPI_Comm comm,
                                      const std::filesystem::path& outDir) {
  coupling::Simulation simulation(config, comm);
  return runQuietly(simulation, outDir);
}

// The case on MPI_COMM_WORLD (into dir/world) and, on rank 0, on MPI_COMM_SELF (dir/self; the
// other ranks' `self` is empty). Collective; removes dir at the end.
struct WorldAndSelf {
  coupling::RunResult world, self;
};
inline WorldAndSelf runOnWorldAndSelf(const coupling::CaseConfig& config,
                                      const std::filesystem::path& dir) {
  WorldAndSelf r;
  r.world = runQuietly(config, MPI_COMM_WORLD, dir / "world");
  if (worldRank() == 0) r.self = runQuietly(config, MPI_COMM_SELF, dir / "self");
  MPI_Barrier(MPI_COMM_WORLD);
  if (worldRank() == 0) std::filesystem::remove_all(dir);
  return r;
}

}  // namespace lbdem::test
