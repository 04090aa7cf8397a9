#pragma once
// Checkpoints of a run: OUT/checkpoint_<step>/ with lattice.h5 (populations, the steady
// check's fields, side conditions, the loop's state, the resolved case), particles.csv,
// solid_mapped.csv (where each disk was when its cells were last computed), LIGGGHTS' own
// liggghts.restart for a coupled run (settle_liggghts.restart, the pour's, for a shrinking-particle
// leach), and state.json, written last, with the size and
// checksum (64-bit FNV-1a) of every other file and a digest of the inputs that define the
// state (the resolved case less the keys that may change, the bed, image and deck files).
// Written under a temporary name, flushed to the disk (fsync of every file and the folder)
// and renamed when complete, the two newest kept. A restart repeats the uninterrupted run
// bitwise. state.json carries the checksum of its own contents too (`state_fnv1a64`).
//
// During a tracer test the checkpoints are checkpoint_<step>_tracer_<tracer step>/: the same
// files (the flow as it ended) and the test's state, its solute populations in lattice.h5
// ("tracer_populations") and tracer.json (its step, every block's counts through the sides,
// the curve sampled so far and the [tracer] keys it runs). loads.csv holds the particles' loads
// of the last step, which a restart with nothing left to run reports. During a leach they are
// checkpoint_<step>_leach_<leach step>/, written after every leach step: the flow as it ended,
// the two solute lattices in lattice.h5 ("leach_reagent_populations", "leach_product_populations")
// and leach.json (its step, every block's counts, the leach's state: the cores, the curve so far,
// the [leach] keys it runs).

#include <mpi.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "bed_builder.h"
#include "case_config.h"
#include "coupler.h"
#include "fluid_solver.h"
#include "irrigation.h"
#include "leach_run.h"
#include "steady_check.h"
#include "tracer_test.h"

namespace lbdem::coupling {

// The parts of a run a checkpoint holds.
struct RunState {
  lbm::FluidSolver& solver;
  Coupler& coupler;
  Irrigation& irrigation;
  SteadyCheck& steady;
  PackingReport& packing;
  double& massStart;
  // The LIGGGHTS a shrinking-particle leach settles its bed on (none: null or empty), whose own
  // restart file settle_liggghts.restart the checkpoints hold.
  std::unique_ptr<LiggghtsEngine>* settle = nullptr;
};

class RunCheckpoints {
 public:
  RunCheckpoints(const CaseConfig& config, RunState state, std::filesystem::path outDir);

  long every() const { return every_; }  // [steps], 0: at the end only
  bool due(long step) const { return every_ > 0 && step % every_ == 0; }  // afterStep writes
  void afterStep(long step) const {
    if (due(step)) write();
  }
  // A checkpoint of the current state, with a tracer test's or a leach's where one is under
  // way (collective); returns its folder. Throws std::runtime_error.
  std::filesystem::path write(const TracerProgress* tracer = nullptr,
                              const LeachProgress* leach = nullptr) const;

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

// What a restart continues from beside the state restored into RunState.
struct RestoredRun {
  long step = 0;           // the flow's step
  bool converged = false;  // the steady check had stopped the flow when it was written
  std::optional<TracerProgress> tracer;  // a tracer test under way
  std::optional<LeachProgress> leach;    // a leach under way
  std::vector<HydrodynamicLoad> loads;   // on each particle at `step` (empty: not recorded)
};

// Restores the lattice, the loop's state and the bed (collective): LIGGGHTS from the
// checkpoint's restart file (its log in outDir), a packed bed from its particles.csv, a
// prescribed bed moved on by its formula from fileBed; then the solid field as it was, and a
// tracer test's state. Throws InputError for a checkpoint of another case.
RestoredRun restoreCheckpoint(const CaseConfig& config, const std::filesystem::path& checkpoint,
                              RunState state, const std::vector<Particle>& fileBed,
                              const std::filesystem::path& outDir);

}  // namespace lbdem::coupling
