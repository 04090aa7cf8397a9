#pragma once
// One run of a case: sets up the decomposition, the fluid, the bed and the DEM from a validated
// case, then runs the coupling schedule (coupler.h) with its observers (irrigation control,
// steady and health checks, output, checkpoints, progress) to the end time or steady state.

#include <mpi.h>

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bed_builder.h"
#include "case_config.h"
#include "coarse_start.h"
#include "coupler.h"
#include "decomposition.h"
#include "fluid_solver.h"
#include "health_check.h"
#include "irrigation.h"
#include "leach_run.h"
#include "memory_estimate.h"
#include "solid_field.h"
#include "tracer_test.h"
#include "units.h"

namespace lbdem::coupling {

struct RunOptions {
  std::filesystem::path outDir;
  bool overwrite = false;  // replace an earlier run's outputs in outDir
  bool quiet = false;      // no progress lines
  // Continue from the newest complete checkpoint in this folder (a run folder, or one
  // checkpoint_<step> folder); the outputs go on in outDir.
  std::filesystem::path restart;
};

struct RunResult {
  long steps = 0;
  double time = 0.0;      // simulated [s]
  double wallTime = 0.0;  // [s]
  double mlups = 0.0;
  // Wall time spent in the LBM steps, the mapping of the particles and the DEM (reduced: the
  // slowest rank's) [s].
  double lbmSeconds = 0.0, mapSeconds = 0.0, demSeconds = 0.0;
  bool converged = false;
  double residual = 0.0;                              // last relative change of u over the window
  double maxSpeed = 0.0, meanSpeed = 0.0;             // [m/s]
  std::array<double, lbm::kSides> outwardFlux{};      // per side [m^2/s per unit depth; 3D m^3/s]
  std::array<double, lbm::kSides> outwardMassFlux{};  // per side, divided by rho [m^2/s]
  std::array<double, lbm::kSides> sidePressure{};     // mean gauge pressure along each side [Pa]
  double massChange = 0.0;                            // relative change of total mass
  std::vector<Particle> particles;                    // final state
  double inletPressure = 0.0;                         // irrigation: the final inlet pressure [Pa]
  int pressureUpdates = 0;                            // irrigation: pressure inlet adjustments
  std::vector<HydrodynamicLoad> loads;                // on each particle, last step [N/m, N]
  int signal = 0;                                     // SIGINT or SIGTERM that stopped the run
  long restartedFrom = -1;                            // the checkpoint's step, or -1
  std::filesystem::path lastCheckpoint;               // the newest checkpoint of the run
  std::optional<TracerResult> tracer;                 // the tracer test, where the case has one
  std::optional<LeachResult> leach;                   // the leach, where the case has one
  std::optional<CoarseStart> coarseStart;             // where the run started from one
  int fewestThreads = 0;  // the smallest OpenMP team the run stepped with (thread_governor.h)
};

// What `lbdem check` does: the case's bed, decks and rank grid checked as a run would check
// them, and the run's memory estimated and refused when it exceeds what is available, all
// without allocating the lattice (collective). Returns the description a run prints (units,
// lattice, ranks, estimates, memory); `warnings` gets the case's and the bed's (overlapping
// disks). Throws InputError.
std::string checkCase(const CaseConfig& config, MPI_Comm comm, std::vector<std::string>& warnings);

class Simulation {
 public:
  // A case as loadCase() returns it (validated). Throws InputError for what the case's files
  // cannot give (an unreadable particle file, a deck lbdem refuses, a rank grid that does not
  // fit the ranks, a run whose memory estimate exceeds the memory available: checkCase's
  // checks, before anything large is allocated); RunFailure when an allocation fails anyway.
  Simulation(const CaseConfig& config, MPI_Comm comm);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Warnings found in the case (printed by the caller), e.g. lattice speed above 0.1.
  const std::vector<std::string>& warnings() const { return config_.warnings; }
  // Units, lattice size, ranks, Mach and Reynolds estimates, memory.
  std::string describe() const;

  RunResult run(const RunOptions& options);

  const lbm::Units& units() const { return config_.units; }
  lbm::FluidSolver& solver() { return *solver_; }
  const lbm::Decomposition& decomposition() const { return *decomposition_; }
  const CaseConfig& config() const { return config_; }
  // Irrigation: the inflow's superficial velocity [m/s] and the target flux per unit depth
  // [m^2/s] (0 without irrigation).
  double irrigationVelocity() const { return config_.irrigation.velocity; }
  double targetFlux() const { return irrigation_.targetFluxSI(); }
  // DEM steps per lattice step (1 without DEM).
  int demSubSteps() const { return config_.dem.subSteps; }
  // Particle bed (empty without particles) and the solid field the fluid sees.
  const std::vector<Particle>& particles() const { return coupler_->particles(); }
  const lbm::SolidField* solids() const { return coupler_->solids(); }
  // Hydrodynamic loads of the last step, summed over ranks (collective), SI per unit depth.
  std::vector<HydrodynamicLoad> hydrodynamicLoads() const { return coupler_->loads(); }

 private:
  // Makes the bed and starts the DEM of a new run.
  void startBed(const std::filesystem::path& outDir);
  // A shrinking-particle leach's bed after a leach step (SettleBed, leach_run.h): the particles'
  // radii (and those gone) set in the pour's LIGGGHTS, leach.settle_time of DEM alone, the
  // settled bed put on the lattice, and the flow solved again to steady state from where it was
  // (the health check, the irrigation's control and the steady check as in the run, no
  // outputs), for at most the run's own steps. Collective.
  std::vector<Particle> settleBed(const std::vector<Particle>& shrunk, HealthCheck& health,
                                  bool print, int& signal);
  void printStart(const RunOptions& options, const std::filesystem::path& checkpoint,
                  long restartStep, long totalSteps, long window) const;
  RunResult finish(const RunOptions& options, RunResult r);

  CaseConfig config_;
  int threads_ = 1;  // OpenMP threads per rank
  // Whether the thread count is the automatic one (thread_governor.h: the team then leaves
  // cores that other processes hold).
  bool automaticThreads_ = false;
  std::unique_ptr<lbm::Decomposition> decomposition_;
  std::unique_ptr<lbm::FluidSolver> solver_;
  Irrigation irrigation_;
  std::unique_ptr<Coupler> coupler_;
  std::vector<Particle> fileBed_;  // particles.file's bed (empty without one)
  // The pour's LIGGGHTS, kept for a shrinking-particle leach to settle its bed (bed_builder.h).
  std::unique_ptr<LiggghtsEngine> settleEngine_;
  PackingReport packing_;
  MemoryEstimate memory_;
  double massStart_ = 0.0;  // total mass at step 0
  // A restart that took no step: the loads its checkpoint recorded (the root's; empty where it
  // recorded none).
  std::optional<std::vector<HydrodynamicLoad>> restoredLoads_;
};

}  // namespace lbdem::coupling
