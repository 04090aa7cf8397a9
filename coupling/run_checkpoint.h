#pragma once
// Checkpoints of a run: OUT/checkpoint_<step>/ with lattice.h5 (populations, the steady
// check's fields, side conditions, the loop's state, the resolved case), particles.csv,
// solid_mapped.csv (where each disk was when its cells were last computed), LIGGGHTS' own
// liggghts.restart for a coupled run, and state.json, written last, with the size and
// checksum (64-bit FNV-1a) of every other file and a digest of the inputs that define the
// state (the resolved case less the keys that may change, the bed, image and deck files).
// Written under a temporary name, flushed to the disk (fsync of every file and the folder)
// and renamed when complete, the two newest kept. A restart repeats the uninterrupted run
// bitwise.

#include <mpi.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "bed_builder.h"
#include "case_config.h"
#include "coupler.h"
#include "fluid_solver.h"
#include "irrigation.h"
#include "steady_check.h"

namespace lbdem::coupling {

// The parts of a run a checkpoint holds.
struct RunState {
  lbm::FluidSolver& solver;
  Coupler& coupler;
  Irrigation& irrigation;
  SteadyCheck& steady;
  PackingReport& packing;
  double& massStart;
};

class RunCheckpoints {
 public:
  RunCheckpoints(const CaseConfig& config, RunState state, std::filesystem::path outDir);

  long every() const { return every_; }  // [steps], 0: at the end only
  void afterStep(long step) const {
    if (every_ > 0 && step % every_ == 0) write();
  }
  // A checkpoint of the current state (collective); throws std::runtime_error.
  void write() const;

 private:
  const CaseConfig& config_;
  RunState state_;
  std::filesystem::path outDir_;
  long every_ = 0;
  nlohmann::json inputs_;  // root: the inputs that define the state (state.json "inputs")
};

// The newest complete checkpoint under `from` (a run folder or a checkpoint folder), on every
// rank; throws InputError for --restart when there is none, or it is incomplete or of another
// format (collective).
std::filesystem::path findCheckpoint(const std::filesystem::path& from, MPI_Comm comm);

// Restores the lattice, the loop's state and the bed (collective): LIGGGHTS from the
// checkpoint's restart file (its log in outDir), a packed bed from its particles.csv, a
// prescribed bed moved on by its formula from fileBed; then the solid field as it was. Returns
// the checkpoint's step. Throws InputError for a checkpoint of another case.
long restoreCheckpoint(const CaseConfig& config, const std::filesystem::path& checkpoint,
                       RunState state, const std::vector<Particle>& fileBed,
                       const std::filesystem::path& outDir);

}  // namespace lbdem::coupling
