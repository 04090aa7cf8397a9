#include "simulation.h"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "coarse_start.h"
#include "dem_time_step.h"
#include "engine_factory.h"
#include "flow_statistics.h"
#include "lattice_setup.h"
#include "mpi_text.h"
#include "output_folder.h"
#include "particle_exchange.h"
#include "particle_file.h"
#include "progress.h"
#include "run_checkpoint.h"
#include "run_output.h"
#include "run_summary.h"
#include "signal_guard.h"
#include "steady_check.h"
#include "thread_governor.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

// Units, lattice size, ranks, Mach and Reynolds estimates, memory.
std::string describeCase(const CaseConfig& config, const lbm::Decomposition& decomposition,
                         int threads, const MemoryEstimate& memory,
                         const std::vector<Particle>& bed) {
  const lbm::Units& units = config.units;
  const BedShape shape = bedShape(config, bed);
  const double u = speedEstimate(config, bed.empty() ? nullptr : &shape);
  const auto& d = config.domain;
  const double l =
      d.threeD() ? std::min({d.width, d.height, d.depth}) : std::min(d.width, d.height);
  const auto grid = decomposition.grid3();
  const std::string lattice =
      d.threeD()
          ? fmt::format(
                "lattice: D3Q19, {} x {} x {} nodes ({:.6g} m x {:.6g} m x {:.6g} m), {} "
                "rank(s) as {} x {} x {}",
                d.nx, d.ny, d.nz, d.width, d.height, d.depth, decomposition.size(), grid[0],
                grid[1], grid[2])
          : fmt::format(
                "lattice: {} x {} nodes ({:.6g} m x {:.6g} m, 2D per {:g} m of depth), {} "
                "rank(s) as {} x {}",
                d.nx, d.ny, d.width, d.height, d.depth, decomposition.size(), grid[0], grid[1]);
  std::string wall =
      d.cylinderDiameter
          ? fmt::format(
                "wall: a cylinder {:.6g} m across ({:.4g} nodes) along z about the box's axis, "
                "the solid outside it partially saturated cells\n",
                *d.cylinderDiameter, *d.cylinderDiameter / d.dx)
          : std::string();
  if (config.hasVoxelBed())
    wall += fmt::format(
        "bed: the voxels of {} ({}), each cell's solid fraction the solid volume of the voxels "
        "in it; no particles\n",
        config.packing.image,
        config.packing.levels == VoxelLevels::Threshold
            ? (config.packing.threshold
                   ? fmt::format("solid above grey level {:g}", *config.packing.threshold)
                   : std::string("solid above Otsu's grey level"))
            : std::string("each grey level its voxel's solid fraction"));
  // The tracer test's grid Peclet number is known only from the flow's pore speeds; at the
  // estimated speed it is a first guess (pores run faster than a superficial speed).
  const auto& t = config.tracer;
  const std::string tracer =
      t.enabled
          ? fmt::format(
                "tracer: a {} of {:g}{} at the {} side once the flow has ended, D = {:g} "
                "m^2/s, grid Peclet number about {:.3g} at the estimated speed (the run "
                "refuses above tracer.max_grid_peclet = {:g}, from the pore speeds it "
                "reaches)\n",
                choiceName(t.injection), t.concentration,
                t.injection == TracerInjection::Pulse ? fmt::format(" for {:g} s", t.pulseDuration)
                                                      : std::string(),
                t.side ? choiceName(*t.side) : "?", t.diffusivity, u * d.dx / t.diffusivity,
                t.maxGridPeclet)
          : std::string();
  const auto demStep = demTimeStep(config, bed);
  const std::string dem = demStep ? describeDemTimeStep(config, *demStep) + "\n" : std::string();
  std::string start;
  if (const int levels = config.run.coarseLevels.value_or(0); levels > 0) {
    std::string lattices;
    CaseConfig coarse = config;
    for (int l = 1; l <= levels; ++l) {
      coarse = coarserCase(coarse);
      lattices +=
          fmt::format(l == 1 ? "{} nodes" : ", itself started from {}", coarse.domain.sizeText());
    }
    start = fmt::format(
        "start: from the steady flow of the same case on {} (run.coarse_levels = {}; 0 starts "
        "from rest)\n",
        lattices, levels);
  }
  return fmt::format(
      "{}\n{} with {} thread(s) each, {} collision{}{}\n{}{}estimates{}: speed {:.4g} m/s, Mach "
      "{:.3g}, Reynolds {:.4g} (on {:.4g} m)\n{}{}",
      units.describe(d.dimension), lattice, threads,
      config.fluid.collision == lbm::CollisionModel::Trt
          ? fmt::format("TRT (magic {:g})", config.fluid.magic)
          : "BGK",
      config.fluid.equilibrium == lbm::EquilibriumModel::Incompressible
          ? " with the incompressible equilibrium"
          : "",
      config.fluid.precision == lbm::Precision::Single
          ? ", populations in single precision (f_i - w_i as float, arithmetic in double)"
          : "",
      wall, start,
      config.hasParticles() && bed.empty()
          ? " (the bed is made by the run: from the prescribed and superficial speeds only)"
      : config.hasVoxelBed() ? " (a clear box's: the bed of voxels is not counted)"
                             : "",
      u, units.mach(u), units.reynolds(u, l), l, tracer + dem, describeMemory(memory));
}

// The precision warnings of a case with a bed (validate() gives a case without one its own): at
// the speed estimated from the bed where it is known, with a controlled inlet's first pressure
// for that bed among the density deviations.
std::vector<std::string> bedPrecisionWarnings(const CaseConfig& config,
                                              const std::vector<Particle>& bed) {
  if (!config.hasParticles() || config.fluid.precision != lbm::Precision::Single) return {};
  const BedShape shape = bedShape(config, bed);
  const double speed = speedEstimate(config, bed.empty() ? nullptr : &shape);
  double density = densityDeviation(config);
  const Irrigation irrigation(config);
  if (irrigation.controlled() && !bed.empty())
    density = std::max(density, std::abs(irrigation.startingInlet(bed).density - 1.0));
  return precisionWarnings(config, speed, density);
}

}  // namespace

Simulation::Simulation(const CaseConfig& config, MPI_Comm comm)
    : config_(config), irrigation_(config_) {
  const TeamChoice threads = chooseTeam(config_.parallel.threads, comm);
  threads_ = threads.count;
  automaticThreads_ = threads.automatic;
  omp_set_num_threads(threads_);
  decomposition_ = makeDecomposition(config_, comm);
  std::uint64_t stackVoxels = 0;
  fileBed_ = readBed(config_, &config_.warnings, &stackVoxels);
  memory_ = estimateMemory(config_, *decomposition_, fileBed_.size(), stackVoxels);
  checkMemory(config_, memory_);
  if (!fileBed_.empty()) {
    const BedShape shape = bedShape(config_, fileBed_);
    const std::string w = speedWarning(config_, speedEstimate(config_, &shape));
    if (!w.empty()) config_.warnings.push_back(w);
  }
  if (const auto dem = demTimeStep(config_, fileBed_)) {
    const std::string w = demTimeStepWarning(config_, *dem);
    if (!w.empty()) config_.warnings.push_back(w);
  }
  for (std::string& w : bedPrecisionWarnings(config_, fileBed_))
    config_.warnings.push_back(std::move(w));
  lbm::FluidParameters p = fluidParameters(config_);
  if (irrigation_.active()) p.sides[int(irrigation_.inlet())] = irrigation_.startingInlet(fileBed_);
  solver_ = allocateSolver(*decomposition_, p);
  if (!solver_) {
    throw RunFailure(fmt::format(
        "{}: cannot allocate the lattice of {} nodes (out of memory; {}); increase domain.dx",
        config_.sourceFile, config_.domain.sizeText(), describeMemory(memory_)));
  }
  initialiseFluid(config_, *decomposition_, *solver_);
  coupler_ = std::make_unique<Coupler>(config_, *solver_);
  const bool prescribed = config_.dem.deck.empty() && config_.packing.source == PackingSource::None;
  if (prescribed && !fileBed_.empty()) coupler_->attach(makeEngine(config_, comm, fileBed_, {}));
}

std::string checkCase(const CaseConfig& config, MPI_Comm comm, std::vector<std::string>& warnings) {
  warnings = config.warnings;
  const int threads = chooseTeam(config.parallel.threads, comm).count;
  const auto decomposition = makeDecomposition(config, comm);
  std::uint64_t stackVoxels = 0;
  std::vector<Particle> bed = readBed(config, &warnings, &stackVoxels);
  const MemoryEstimate memory = estimateMemory(config, *decomposition, bed.size(), stackVoxels);
  checkMemory(config, memory);
  if (bed.empty() && config.packing.source == PackingSource::File)
    bed = readParticleFile(config.packing.file,
                           config.domain.dimension);  // the bed before any porosity target
  if (!bed.empty()) {
    const BedShape shape = bedShape(config, bed);
    const std::string w = speedWarning(config, speedEstimate(config, &shape));
    if (!w.empty()) warnings.push_back(w);
  }
  if (const auto dem = demTimeStep(config, bed)) {
    const std::string w = demTimeStepWarning(config, *dem);
    if (!w.empty()) warnings.push_back(w);
  }
  for (std::string& w : bedPrecisionWarnings(config, bed)) warnings.push_back(std::move(w));
  return describeCase(config, *decomposition, threads, memory, bed);
}

Simulation::~Simulation() = default;

// A new run's bed: the packing made (or the particle file), the DEM started on it, and a
// pressure inlet's first guess taken again from the bed as made.
void Simulation::startBed(const fs::path& outDir) {
  const MPI_Comm comm = decomposition_->comm();
  std::vector<Particle> bed = fileBed_;
  if (config_.packsParticles())
    bed = makePacking(config_, comm, outDir, packing_,
                      config_.leach.settles() ? &settleEngine_ : nullptr);
  if (!config_.dem.deck.empty()) {
    coupler_->attach(makeEngine(config_, comm, bed, outDir));
    checkBed(config_, coupler_->particles(), config_.dem.deck, 0.05);
  } else if (!coupler_->engine() && coupler_->hasParticles()) {
    coupler_->attach(makeEngine(config_, comm, bed, outDir));
  }
  if (irrigation_.controlled()) {
    solver_->setSide(irrigation_.inlet(), irrigation_.startingInlet(coupler_->particles()));
    initialiseFluid(config_, *decomposition_, *solver_);
  }
}

std::string Simulation::describe() const {
  return describeCase(config_, *decomposition_, threads_, memory_,
                      coupler_->particles().empty() ? fileBed_ : coupler_->particles());
}

void Simulation::printStart(const RunOptions& o, const fs::path& checkpoint, long restartStep,
                            long totalSteps, long window) const {
  const double dt = config_.units.dt();
  if (restartStep >= 0) {
    fmt::print("restart: restarted from step {} (t = {:.6g} s) of {}\n", restartStep,
               restartStep * dt, checkpoint.string());
  }
  const std::string stop =
      config_.run.steadyTolerance > 0.0
          ? fmt::format("steady when the relative change of u over {} steps < {:g}", window,
                        config_.run.steadyTolerance)
          : std::string("no steady-state stop (run.steady_tolerance = 0)");
  fmt::print("{}\nrunning up to {} steps ({:.6g} s), {}; output in {}\n", describe(), totalSteps,
             totalSteps * dt, stop, o.outDir.string());
  std::fflush(stdout);
}

// The schedule: each lattice step is the coupler's (particles on the lattice, collide and
// stream, loads to the DEM, its sub-steps); then the observers act, each when its interval
// says: the health check, the irrigation's control, the steady check, output, checkpoints.
RunResult Simulation::run(const RunOptions& o) {
  const MPI_Comm comm = decomposition_->comm();
  const bool restart = !o.restart.empty();
  const fs::path checkpoint = restart ? findCheckpoint(o.restart, comm) : fs::path();
  prepareOutputFolder(config_, o.outDir, o.overwrite, o.restart, comm);
  checkDemOutput(config_, o.outDir);
  SteadyCheck steady(config_, *solver_, *coupler_, irrigation_);
  const bool settling = config_.leach.settles();
  const RunState state{*solver_,
                       *coupler_,
                       irrigation_,
                       steady,
                       packing_,
                       massStart_,
                       settling ? &settleEngine_ : nullptr};
  RunResult r;
  RestoredRun restored;
  if (restart && settling && !fs::is_regular_file(checkpoint / "settle_liggghts.restart")) {
    throw InputError(checkpoint.string(), "--restart",
                     "no settle_liggghts.restart: the checkpoint holds no state of the LIGGGHTS "
                     "that settles a shrinking-particle bed (written by a run of another "
                     "leach.model, or by an lbdem that did not save it); run the case anew");
  }
  if (restart) {
    restored = restoreCheckpoint(config_, checkpoint, state, fileBed_, o.outDir);
    r.restartedFrom = restored.step;
    if (settling) {
      settleEngine_ = restartSettleEngine(config_, decomposition_->comm(), checkpoint, o.outDir);
    }
  } else {
    startBed(o.outDir);
  }
  RunOutput output(config_, *solver_, *coupler_, o.outDir, r.restartedFrom);
  const RunCheckpoints checkpoints(config_, state, o.outDir);
  // The last state written, each checked first: its step (-1: none yet) and its files.
  long lastWritten = -1;
  std::string lastWrittenFiles;
  if (restart) {
    lastWritten = restored.step;
    lastWrittenFiles = checkpoint.string();
  }
  auto written = [&](long step, bool fields, bool checkpoint) {
    if (!fields && !checkpoint) return;
    lastWritten = step;
    lastWrittenFiles = fmt::format(
        "{} ({}{}{})", o.outDir.string(), fields ? fmt::format("fields_{:08d}.*", step) : "",
        fields && checkpoint ? ", " : "", checkpoint ? fmt::format("checkpoint_{:08d}", step) : "");
  };
  HealthCheck health(config_, *solver_, [&] {
    if (lastWritten < 0) {
      return std::string(
          "no state was written before it (output.interval and run.checkpoint_interval write "
          "states as the run goes)");
    }
    return fmt::format("the last good state (step {}, t = {:.6g} s) is in {}", lastWritten,
                       lastWritten * config_.units.dt(), lastWrittenFiles);
  });
  const long totalSteps = lastStep(config_);
  const bool print = isRoot(comm) && !o.quiet;
  Progress progress(double(config_.domain.cells()), totalSteps, config_.units.dt(),
                    config_.run.progressInterval, print, std::max(0L, r.restartedFrom));
  if (print) printStart(o, checkpoint, r.restartedFrom, totalSteps, steady.window());
  const SignalGuard signals;
  ThreadGovernor governor(threads_, automaticThreads_);
  if (!restart && *config_.run.coarseLevels > 0) {
    r.coarseStart = startFromCoarse(config_, coupler_->particles(), *solver_, governor, print);
    r.signal = r.coarseStart->signal;
    progress = Progress(double(config_.domain.cells()), totalSteps, config_.units.dt(),
                        config_.run.progressInterval, print);
  }
  if (!restart) {
    massStart_ = solver_->totalMass();
    if (output.every() > 0) {
      output.write(0);
      written(0, true, false);
    }
  }

  // A flow the steady check had stopped stays stopped (unless run.steady_tolerance is now below
  // its residual): the restart goes on with what followed it, the tracer test.
  const double tolerance = config_.run.steadyTolerance;
  const bool flowDone =
      restart && restored.converged && tolerance > 0.0 && steady.residual() < tolerance;
  while (!flowDone && !r.signal && solver_->stepCount() < totalSteps) {
    const auto t0 = std::chrono::steady_clock::now();
    coupler_->step();
    progress.stepping(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const long step = solver_->stepCount();
    governor.afterStep();
    // What is written has passed the health check.
    const bool fields = output.due(step), saved = checkpoints.due(step);
    if (fields || saved) {
      health.check();
    } else {
      health.afterStep(step);
    }
    irrigation_.afterStep(step, *solver_);
    steady.afterStep(step);
    output.afterStep(step);
    checkpoints.afterStep(step);
    written(step, fields, saved);
    if (steady.converged()) break;
    r.signal = SignalGuard::received(comm);
    if (r.signal) break;
    progress.afterStep(step, steady.residual());
  }
  r.converged = flowDone || steady.converged();
  r.residual = steady.residual();
  r.fewestThreads = governor.fewest();
  omp_set_num_threads(threads_);  // the tracer test and what follows with the whole team
  r.wallTime = progress.wallSeconds();
  r.mlups = progress.mlups(solver_->stepCount());
  health.check();
  const long last = solver_->stepCount();
  // A restart that took no step has its flow's fields and checkpoint already in place (and
  // its loads in the checkpoint: the solver holds none before its first step).
  int stepped = 1;
  if (restart && last == r.restartedFrom && isRoot(comm)) {
    std::error_code ec;
    stepped = !fs::equivalent(fs::path(checkpoint).parent_path(), o.outDir, ec);
  }
  MPI_Bcast(&stepped, 1, MPI_INT, 0, comm);  // the writes below are collective
  if (!stepped) restoredLoads_ = restored.loads;
  r.lastCheckpoint = checkpoint;
  if (stepped && (output.every() == 0 || last % output.every() != 0)) output.write(last);
  if (stepped && (checkpoints.every() == 0 || last % checkpoints.every() != 0)) {
    r.lastCheckpoint = checkpoints.write();
  }
  if (config_.tracer.enabled && !r.signal) {
    // The checkpoint's tracer test goes on where the flow is the one it ran on, with the same
    // [tracer] keys; otherwise a new one starts on the flow.
    TracerCheckpoints tracerCheckpoints;
    if (restored.tracer && last == r.restartedFrom) {
      if (restored.tracer->keys == tracerKeys(config_)) {
        tracerCheckpoints.resume = &*restored.tracer;
      } else if (print) {
        fmt::print(
            "restart: the checkpoint's tracer test ran with other [tracer] keys; a new tracer "
            "test starts on its flow\n");
      }
    }
    if (config_.run.checkpointInterval)
      tracerCheckpoints.interval = *config_.run.checkpointInterval;
    tracerCheckpoints.write = [&](const TracerProgress& p) {
      r.lastCheckpoint = checkpoints.write(&p);
    };
    r.tracer = runTracerTest(config_, *decomposition_, *solver_, coupler_->solids(), o.outDir,
                             print, tracerCheckpoints, r.signal);
  }
  if (config_.leach.enabled && !r.signal) {
    // The checkpoint's leach goes on where the flow is the one it ran on, with the same [leach]
    // keys; otherwise a new one starts on the flow. Each leach step writes a checkpoint.
    LeachCheckpoints leachCheckpoints;
    if (restored.leach && last == r.restartedFrom) {
      if (restored.leach->keys == leachKeys(config_)) {
        leachCheckpoints.resume = &*restored.leach;
      } else if (print) {
        fmt::print(
            "restart: the checkpoint's leach ran with other [leach] keys; a new leach starts on "
            "its flow\n");
      }
    }
    leachCheckpoints.write = [&](const LeachProgress& p) {
      r.lastCheckpoint = checkpoints.write(nullptr, &p);
    };
    SettleBed settle;
    if (settling) {
      settle = [&](const std::vector<Particle>& shrunk, int& signal) {
        return settleBed(shrunk, health, print, signal);
      };
    }
    r.leach =
        runLeach(config_, *decomposition_, *solver_, coupler_->solids(), coupler_->particles(),
                 packing_.porosityContact, o.outDir, print, leachCheckpoints, settle, r.signal);
    // The flow on the last settled bed.
    if (settling) output.write(solver_->stepCount());
  }
  return finish(o, r);
}

std::vector<Particle> Simulation::settleBed(const std::vector<Particle>& shrunk,
                                            HealthCheck& health, bool print, int& signal) {
  const MPI_Comm comm = decomposition_->comm();
  if (!settleEngine_) throw RunFailure("the leach: no LIGGGHTS to settle the shrinking bed on");
  LiggghtsEngine& dem = *settleEngine_;
  std::set<long> kept;
  for (const Particle& q : shrunk) kept.insert(q.id);
  std::string gone;
  for (const Particle& q : gatherBed(dem, comm))
    if (!kept.count(q.id)) gone += fmt::format(" {}", q.id);
  if (!gone.empty()) {
    // compress no: the ids stay the particles' own.
    dem.command("group lbdem_fines id" + gone);
    dem.command("delete_atoms group lbdem_fines compress no");
    dem.command("group lbdem_fines delete");
  }
  for (const Particle& q : shrunk) {
    dem.command(fmt::format("set atom {} diameter {:.17g} density {:.17g}", q.id, 2.0 * q.radius,
                            config_.dem.density));
  }
  const auto t0 = std::chrono::steady_clock::now();
  dem.advance(int(std::max(1L, std::lround(config_.leach.settleTime / dem.timestep()))));
  const double demSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<Particle> bed = gatherBed(dem, comm);
  double fastest = 0.0;
  for (Particle& q : bed) {
    fastest = std::max(fastest, std::hypot(q.vx, q.vy, q.vz));
    q.vx = q.vy = q.vz = q.omega = q.omegaX = q.omegaY = 0.0;
  }
  coupler_->attach(makeEngine(config_, comm, bed, {}));
  SteadyCheck steady(config_, *solver_, *coupler_, irrigation_);
  const long first = solver_->stepCount(), most = lastStep(config_);
  const auto t1 = std::chrono::steady_clock::now();
  while (solver_->stepCount() - first < most) {
    coupler_->step();
    const long step = solver_->stepCount();
    health.afterStep(step);
    irrigation_.afterStep(step, *solver_);
    steady.afterStep(step);
    if (steady.converged()) break;
    signal = SignalGuard::received(comm);
    if (signal) break;
  }
  health.check();
  if (print) {
    fmt::print(
        "leach: the bed settled ({} particles, {:.3g} s of DEM alone in {:.1f} s, largest speed "
        "left {:.2g} m/s); the flow {} after {} steps ({:.1f} s, residual {:.3g})\n",
        bed.size(), config_.leach.settleTime, demSeconds, fastest,
        steady.converged() ? "steady" : "NOT steady", solver_->stepCount() - first,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count(),
        steady.residual());
    std::fflush(stdout);
  }
  return bed;
}

// The run's figures (flow statistics, timings, the bed), summary.json and the closing lines.
RunResult Simulation::finish(const RunOptions& o, RunResult r) {
  const MPI_Comm comm = decomposition_->comm();
  r.steps = solver_->stepCount();
  r.time = r.steps * config_.units.dt();
  double parts[3] = {coupler_->lbmSeconds(), coupler_->mapSeconds(), coupler_->demSeconds()};
  MPI_Allreduce(MPI_IN_PLACE, parts, 3, MPI_DOUBLE, MPI_MAX, comm);
  r.lbmSeconds = parts[0];
  r.mapSeconds = parts[1];
  r.demSeconds = parts[2];
  r.massChange = solver_->totalMass() / massStart_ - 1.0;
  const FlowStatistics flow =
      flowStatistics(config_, *decomposition_, *solver_, coupler_->solids());
  r.maxSpeed = flow.maxSpeed;
  r.meanSpeed = flow.meanSpeed;
  r.outwardFlux = flow.outwardFlux;
  r.outwardMassFlux = flow.outwardMassFlux;
  r.sidePressure = flow.sidePressure;
  r.particles = coupler_->particles();
  if (irrigation_.active()) {
    r.inletPressure =
        config_.units.pressureToSI(solver_->parameters().sides[int(irrigation_.inlet())].density);
  }
  r.pressureUpdates = irrigation_.pressureUpdates();
  if (coupler_->engine()) {
    // A restart that took no step reports the loads its checkpoint recorded (on the root).
    int recorded = restoredLoads_ && restoredLoads_->size() == coupler_->particles().size();
    MPI_Bcast(&recorded, 1, MPI_INT, 0, comm);
    r.loads = recorded ? *restoredLoads_ : coupler_->loads();
  }
  const bool root = isRoot(comm);
  if (root) {
    writeSummary(o.outDir, {config_, *decomposition_, threads_, *coupler_, irrigation_, packing_},
                 r);
  }
  if (!root) return r;  // --quiet leaves out the start and the progress lines, not the result
  fmt::print(
      "{}: {} steps, {:.6g} s simulated, {} wall, {:.1f} MLUPS, {} (residual {:.3g}); "
      "max speed {:.4g} m/s, mean {:.4g} m/s\n",
      r.signal ? fmt::format("stopped by signal {}", r.signal) : std::string("done"), r.steps,
      r.time, formatDuration(r.wallTime), r.mlups, r.converged ? "steady" : "not steady",
      r.residual, r.maxSpeed, r.meanSpeed);
  if (r.fewestThreads > 0 && r.fewestThreads < threads_) {
    fmt::print(
        "threads: as few as {} of the {} per rank while other processes held cores (the team "
        "leaves a busy core alone: parallel.threads fixes it)\n",
        r.fewestThreads, threads_);
  }
  if (coupler_->moves()) {
    const double n = double(std::max(1L, r.steps));
    fmt::print("per lattice step: LBM {:.3f} ms, mapping {:.3f} ms, DEM {:.3f} ms ({} DEM steps)\n",
               1e3 * coupler_->lbmSeconds() / n, 1e3 * coupler_->mapSeconds() / n,
               1e3 * coupler_->demSeconds() / n, config_.dem.subSteps);
  }
  if (r.tracer) {
    const TracerResult& t = *r.tracer;
    const ModelFit& mim = t.mobileImmobile;
    const std::string mobileImmobile =
        std::isfinite(mim.residual)
            ? fmt::format("beta {:.3f}, {} (residual {:.2g})", mim.mobileFraction,
                          mim.mobileFraction < 0.999
                              ? fmt::format("omega {:.3g}, exchange rate {:.3g} 1/s", mim.omega,
                                            t.exchangeRate)
                              : std::string("omega undetermined"),
                          mim.residual)
            : std::string(
                  "none (the model overflows at the advection-dispersion fit's "
                  "parameters: a curve cut short? see tracer.duration)");
    // A figure a curve without solute out cannot give (summary.json writes null): "none".
    auto figure = [](double v, const char* form) {
      return std::isfinite(v) ? fmt::format(fmt::runtime(form), v) : std::string("none");
    };
    fmt::print(
        "tracer: mean residence time {} against the hydraulic {:.4g} s ({}); recovered "
        "{:.4f}; ADE fit Pe {}, D_L {} (residual {}); mobile-immobile fit {}: {}\n",
        figure(t.moments.mean, "{:.4g} s"), t.hydraulicTime,
        figure(t.moments.mean / t.hydraulicTime, "{:.3f}"), t.recovered,
        figure(t.advectionDispersion.peclet, "{:.3g}"), figure(t.dispersion, "{:.3g} m^2/s"),
        figure(t.advectionDispersion.residual, "{:.2g}"), mobileImmobile,
        (o.outDir / "breakthrough.csv").string());
    if (t.recovered < 0.95) {
      fmt::print(
          "tracer: warning: only {:.3g} of the injected solute left within tracer.duration = {:g} "
          "s: the moments and fits describe a curve cut short (lengthen tracer.duration)\n",
          t.recovered, t.duration);
    }
  }
  if (r.leach) {
    const LeachResult& l = *r.leach;
    fmt::print(
        "leach: extraction {:.4f} after {:.4g} days ({} leach steps, {} solute steps, {:.0f} s); "
        "effluent product {:.4g} mol/m^3; balances: reagent {:.2g}, product {:.2g}; "
        "permeability {:.4g} m^2: {}\n",
        l.last.extraction, l.last.time / 86400.0, l.leachSteps, l.solveSteps, l.wallTime,
        l.last.effluentProduct, l.reagentBalance, l.productBalance, l.permeability,
        (o.outDir / "recovery.csv").string());
  }
  fmt::print("checkpoint: {}{}\n", r.lastCheckpoint.string(),
             r.signal ? fmt::format(" (stopped by signal {}; continue with --restart {})", r.signal,
                                    o.outDir.string())
                      : "");
  return r;
}

}  // namespace lbdem::coupling
