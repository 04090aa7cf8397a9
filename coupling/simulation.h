#pragma once
// One run of a case: builds the units, the decomposition and the fluid solver from the case,
// steps to the end time or to steady state, and writes fields, summary and progress.

#include <array>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <mpi.h>

#include "case_config.h"
#include "decomposition.h"
#include "fluid_solver.h"
#include "liggghts_engine.h"
#include "prescribed_engine.h"
#include "solid_field.h"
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

// A run that cannot go on (divergence): the message names the step, the place and the
// quantity; the last good state has been written. lbdem exits with status 1.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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
  double residual = 0.0;  // last relative change of u over the steady window
  double maxSpeed = 0.0, meanSpeed = 0.0;           // [m/s]
  double modeSpeed = 0.0;                           // the speed distribution's peak [m/s]
  std::array<double, 4> outwardFlux{0, 0, 0, 0};    // per side [m^2/s per unit depth]
  std::array<double, 4> outwardMassFlux{0, 0, 0, 0};  // per side, divided by rho [m^2/s]
  std::array<double, 4> sidePressure{0, 0, 0, 0};   // mean gauge pressure along each side [Pa]
  double massChange = 0.0;                          // relative change of total mass
  std::vector<Particle> particles;                  // final state
  double inletPressure = 0.0;                       // irrigation: the final inlet pressure [Pa]
  int pressureUpdates = 0;                          // irrigation: pressure inlet adjustments
  std::vector<HydrodynamicLoad> loads;              // on each particle, last step [N/m, N]
  int signal = 0;                                   // SIGINT or SIGTERM that stopped the run
  long restartedFrom = -1;                          // the checkpoint's step, or -1
};

// While alive, SIGINT and SIGTERM only set a flag that the run loop reads after each step.
class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
  // The signal received on any rank since construction (0 if none). Collective.
  static int received(MPI_Comm comm);

 private:
  void (*previousInt_)(int);
  void (*previousTerm_)(int);
};

class Simulation {
 public:
  // Throws InputError for what the case file cannot ask for (e.g. a lattice speed above 0.3).
  Simulation(const CaseConfig& config, MPI_Comm comm);

  // Warnings found while setting up (printed by the caller), e.g. lattice speed above 0.1.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Units, lattice size, ranks, Mach and Reynolds estimates.
  std::string describe() const;

  RunResult run(const RunOptions& options);

  const lbm::Units& units() const { return units_; }
  lbm::FluidSolver& solver() { return *solver_; }
  const lbm::Decomposition& decomposition() const { return *decomposition_; }
  const CaseConfig& config() const { return config_; }
  // Irrigation: the inflow's superficial velocity [m/s] and the target flux per unit depth
  // [m^2/s] (0 without irrigation).
  double irrigationVelocity() const { return irrigationVelocity_; }
  double targetFlux() const { return units_.fluxPerDepthToSI(targetFlux_); }
  // DEM steps per lattice step (1 without DEM).
  int demSubSteps() const { return demSubSteps_; }
  // Particle bed (empty without particles) and the solid field the fluid sees.
  const std::vector<Particle>& particles() const { return particles_; }
  const lbm::SolidField* solids() const { return solids_.get(); }
  // Hydrodynamic loads of the last step, summed over ranks (collective), SI per unit depth.
  std::vector<HydrodynamicLoad> hydrodynamicLoads() const;

 private:
  void initialise();
  void setUpIrrigation(lbm::FluidParameters& p);
  // Outward volume flux through one side [lattice units: nodes x lattice velocity], reduced.
  double outwardFlux(lbm::Side side, const lbm::MacroscopicFields& m) const;
  void setUpParticles();
  // wallOverlap: the fraction of a radius a disk may press into a wall (DEM contact).
  void checkParticles(const std::vector<Particle>& particles, const std::string& source,
                      double wallOverlap = 0.0) const;
  void startDem(const std::filesystem::path& outDir);
  LiggghtsSetup demSetup(const std::string& deck, const std::filesystem::path& log,
                         const std::vector<std::pair<std::string, double>>& own) const;
  // Makes the bed of [packing] (pour, file or image; then the porosity), writes packing.csv.
  void preparePacking(const std::filesystem::path& outDir);
  void gatherParticles();
  // Puts the particles on the lattice (disks of R_h times the contact radius).
  void mapParticles();
  // disks_ from particles_: lattice units, radius R_h times the contact radius.
  void setDisksFromParticles();
  void passLoadsToDem(const std::vector<HydrodynamicLoad>& loads);
  // Whether the particles move during the run (LIGGGHTS, or a prescribed moving bed).
  bool dynamicParticles() const {
    return engine_ && (!engine_->replicated() || static_cast<const PrescribedEngine&>(*engine_).moving());
  }
  double characteristicSpeed() const;  // [m/s], for the Mach and Reynolds estimates
  void prepareOutputDir(const RunOptions& options) const;
  // Checkpoints: OUT/checkpoint_<step>/ with lattice.h5 (populations, the steady check's
  // fields, side conditions, the run loop's state, the case), particles.csv and
  // solid_mapped.csv; written under a temporary name and renamed when complete, the two
  // newest kept.
  void writeCheckpoint(const std::filesystem::path& outDir) const;
  // Finds the newest complete checkpoint under `from`; throws InputError when there is none
  // or it is incomplete, of another format or of another case.
  std::filesystem::path findCheckpoint(const std::filesystem::path& from) const;
  // Restores the lattice, the loop state and (beds without LIGGGHTS) the particles and solid
  // field; returns the checkpoint's step. A coupled run restarts LIGGGHTS in run().
  long restoreCheckpoint(const std::filesystem::path& checkpoint);
  // NaN, non-positive density or a lattice speed above 0.3 anywhere: a message naming the
  // step, node, position and quantity (empty when all is well). Collective.
  std::string divergence(const lbm::MacroscopicFields& m) const;
  void writeSummary(const RunOptions& options, const RunResult& result) const;

  CaseConfig config_;
  lbm::Units units_;
  std::unique_ptr<lbm::Decomposition> decomposition_;
  std::unique_ptr<lbm::FluidSolver> solver_;
  std::vector<std::string> warnings_;
  std::unique_ptr<DemEngine> engine_;
  std::vector<Particle> fileParticles_;  // from the particle file
  std::vector<Particle> particles_;      // the bed on the lattice now, by id
  int demSubSteps_ = 1;                  // DEM steps per lattice step
  int threads_ = 1;                      // OpenMP threads per rank
  // Irrigation: inlet and outlet sides, target outward flux at the outlet (lattice units).
  int inletSide_ = -1, outletSide_ = -1;
  double targetFlux_ = 0.0, irrigationVelocity_ = 0.0;
  double lbmSeconds_ = 0, mapSeconds_ = 0, demSeconds_ = 0;  // wall time of each part
  struct PackingReport {
    std::size_t count = 0;
    double porosityContact = 1, porosityHydraulic = 1, scale = 1;
    int iterations = 0;
    double seconds = 0;
  } packingReport_;
  std::unique_ptr<lbm::SolidField> solids_;
  std::vector<lbm::Disk> disks_;
  // The run loop's state besides the lattice and the particles (what a checkpoint carries).
  struct LoopState {
    double fluxError = 0.0;   // irrigation: |outlet flux / target - 1| at the last control
    int pressureUpdates = 0;  // irrigation: adjustments of the inlet pressure so far
    double residual = 0.0;    // the steady check's last value
    double massStart = 0.0;   // total mass at step 0
    lbm::MacroscopicFields previous, half;  // the steady check's last field; the field one step before a check
  } loop_;
};

}  // namespace lbdem::coupling
