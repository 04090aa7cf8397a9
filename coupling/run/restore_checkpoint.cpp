// Restoring a run from a checkpoint (restoreCheckpoint): the lattice and the loop's state, the
// bed (LIGGGHTS from its restart file, a packed or prescribed bed), the solid field as it was
// mapped, the loads of the last step and a tracer test's or a leach's state.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "checkpoint.h"
#include "checkpoint_detail.h"
#include "engine_factory.h"
#include "mpi_text.h"
#include "particle_exchange.h"
#include "particle_file.h"
#include "run_checkpoint.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;
using namespace detail;

namespace {

// solid_mapped.csv: where each disk (sphere) was when its cells were last computed (lattice
// units): x,y,r,container in 2D, x,y,z,r,container in 3D.
std::vector<lbm::Disk> readMappedDisks(const fs::path& checkpoint, int dimension) {
  std::vector<lbm::Disk> mapped;
  std::ifstream in(checkpoint / "solid_mapped.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'x') continue;
    lbm::Disk d;
    int container = 0;
    const bool read =
        dimension == 3
            ? std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%d", &d.x, &d.y, &d.z, &d.r, &container) ==
                  5
            : std::sscanf(line.c_str(), "%lf,%lf,%lf,%d", &d.x, &d.y, &d.r, &container) == 4;
    if (!read || container < 0 || container > int(lbm::Container::Cylinder)) {
      throw InputError((checkpoint / "solid_mapped.csv").string(), "--restart",
                       fmt::format("unreadable line \"{}\"", line));
    }
    d.container = lbm::Container(container);
    mapped.push_back(d);
  }
  return mapped;
}

// A coupled restart: LIGGGHTS after the deck must be where it was when it wrote the file: at
// the same DEM step (state.json's dem_step), with the bed of particles.csv (written with 17
// digits, so equality is exact). Anything else means the deck did not read ${restart_file},
// or changed the bed after it. Collective; throws InputError.
void checkRestoredDem(const fs::path& checkpoint, const std::vector<Particle>& bed,
                      long long demStep, const std::string& deck, int dimension, MPI_Comm comm) {
  std::string error;
  long long saved = -1;
  if (isRoot(comm)) {
    try {
      std::ifstream in(checkpoint / "state.json");
      saved = nlohmann::json::parse(in).at("dem_step").get<long long>();
    } catch (const std::exception& e) {
      error =
          fmt::format("state.json: no dem_step, LIGGGHTS' step at the checkpoint ({})", e.what());
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(checkpoint.string(), "--restart", error);
  MPI_Bcast(&saved, 1, MPI_LONG_LONG, 0, comm);
  const std::string hint = fmt::format(
      "with restarting = 1 the deck ({}) must read the checkpoint's state with `read_restart "
      "${{restart_file}}` instead of creating its box and atoms, and then run no DEM steps and "
      "change no atom (liggghts_inputs/README.md)",
      deck);
  if (demStep != saved) {
    throw InputError(checkpoint.string(), "--restart",
                     fmt::format("LIGGGHTS is at DEM step {} after the deck, the checkpoint's "
                                 "LIGGGHTS was at step {}: {}",
                                 demStep, saved, hint));
  }
  std::vector<Particle> kept;
  if (fs::exists(checkpoint / "particles.csv")) {
    kept = readParticleFile((checkpoint / "particles.csv").string(), dimension);
  }
  if (kept.size() != bed.size()) {
    throw InputError(checkpoint.string(), "--restart",
                     fmt::format("LIGGGHTS holds {} particles after the deck, particles.csv {}: {}",
                                 bed.size(), kept.size(), hint));
  }
  for (std::size_t k = 0; k < bed.size(); ++k) {
    const Particle &a = bed[k], &b = kept[k];
    if (a.id != b.id || a.x != b.x || a.y != b.y || a.radius != b.radius || a.vx != b.vx ||
        a.vy != b.vy || a.omega != b.omega || a.z != b.z || a.vz != b.vz || a.omegaX != b.omegaX ||
        a.omegaY != b.omegaY) {
      throw InputError(
          checkpoint.string(), "--restart",
          fmt::format("particle {} after the deck: id {}, centre ({:.17g}, {:.17g}) m, r {:.17g} "
                      "m, v ({:.17g}, {:.17g}) m/s, omega {:.17g} rad/s; particles.csv: id {}, "
                      "({:.17g}, {:.17g}), {:.17g}, ({:.17g}, {:.17g}), {:.17g}: {}",
                      k + 1, a.id, a.x, a.y, a.radius, a.vx, a.vy, a.omega, b.id, b.x, b.y,
                      b.radius, b.vx, b.vy, b.omega, hint));
    }
  }
}

// The lattice part: the populations, the side conditions, the loop's state and a tracer
// test's populations; returns the checkpoint's step.
long restoreLattice(const CaseConfig& config, const fs::path& checkpoint, RunState s,
                    RestoredRun& restored) {
  const MPI_Comm comm = s.solver.decomposition().comm();
  const lbm::Box& box = s.solver.decomposition().local();
  const lbm::Units& u = config.units;
  io::CheckpointReader reader(comm, checkpoint / "lattice.h5", gridOf(config), box);
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"dx", u.dx()}, {"tau", u.tau()}, {"nu", u.nu()}}) {
    const double stored = reader.number(name);
    if (std::abs(stored - value) > 1e-12 * std::abs(value)) {
      throw InputError(checkpoint.string(), "--restart",
                       fmt::format("the checkpoint has {} = {:.10g} (lattice units for tau), the "
                                   "case {:.10g}: a checkpoint of another case",
                                   name, stored, value));
    }
  }
  if ((reader.number("particles") > 0) != s.coupler.hasParticles()) {
    throw InputError(checkpoint.string(), "--restart",
                     s.coupler.hasParticles() ? "the case has particles, the checkpoint none"
                                              : "the checkpoint has particles, the case none");
  }
  // The precision the populations were stored in must be the run's: a single-precision
  // checkpoint holds f_i - w_i rounded to float, a double one f_i, and a restart continues
  // that state bit for bit. A checkpoint without the record is double (written before single
  // precision existed).
  const std::string saved = reader.has(kPrecisionKey) ? reader.text(kPrecisionKey) : "double";
  const lbm::Precision precision = s.solver.precision();
  if (saved != lbm::precisionName(precision)) {
    throw InputError(
        (checkpoint / "lattice.h5").string(), "fluid.precision",
        fmt::format("the checkpoint's populations are in \"{}\" precision, the case's "
                    "fluid.precision is \"{}\": a restart continues the stored state bit for "
                    "bit, so it runs in the precision it was written in (set fluid.precision = "
                    "\"{}\", or start afresh without --restart)",
                    saved, lbm::precisionName(precision), saved));
  }
  const long step = long(reader.number("step"));
  // One direction at a time (no second copy of the lattice); the first read checks that the
  // array is there with the lattice's shape, before any population is replaced.
  const int q = s.solver.velocities();
  const char* array = populationArray(precision);
  s.solver.restorePopulations(step, [&reader, q, array](int i, double* values) {
    reader.arrayComponent(array, q, i, values);
  });
  const bool threeD = config.domain.threeD();
  for (int index = 0; index < 2 * config.domain.dimension; ++index) {
    const lbm::Side side = lbm::Side(index);
    lbm::SideCondition sc = s.solver.parameters().sides[index];
    const std::string name = lbm::sideName(side);
    sc.density = reader.number("side_" + name + "_density");
    sc.velocity = {reader.number("side_" + name + "_velocity_x"),
                   reader.number("side_" + name + "_velocity_y"),
                   threeD ? reader.number("side_" + name + "_velocity_z") : 0.0};
    s.solver.setSide(side, sc);
  }
  s.irrigation.restore(reader);
  s.steady.restore(reader, box.nx, box.ny, box.nz);
  s.massStart = reader.number("mass_start");
  s.packing.count = std::size_t(reader.number("packing_count"));
  s.packing.porosityContact = reader.number("packing_porosity_contact");
  s.packing.porosityHydraulic = reader.number("packing_porosity_hydraulic");
  s.packing.scale = reader.number("packing_scale");
  restored.converged = reader.has("steady_converged") && reader.number("steady_converged") > 0.0;
  if (reader.hasArray("tracer_populations")) {
    restored.tracer.emplace();
    restored.tracer->step = long(reader.number("tracer_step"));
    restored.tracer->populations =
        reader.array("tracer_populations", config.domain.threeD() ? 7 : 5);
  }
  if (reader.hasArray("leach_reagent_populations")) {
    const int q = config.domain.threeD() ? 7 : 5;
    restored.leach.emplace();
    restored.leach->step = long(reader.number("leach_step"));
    restored.leach->reagentPopulations = reader.array("leach_reagent_populations", q);
    restored.leach->productPopulations = reader.array("leach_product_populations", q);
  }
  return step;
}

// loads.csv: the loads on each particle at the checkpoint's step (none where it has none).
std::vector<HydrodynamicLoad> readLoads(const fs::path& checkpoint, std::size_t particles) {
  std::vector<HydrodynamicLoad> loads;
  std::ifstream in(checkpoint / "loads.csv");
  if (!in) return loads;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'f') continue;
    HydrodynamicLoad l;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &l.fx, &l.fy, &l.fz, &l.torqueX,
                    &l.torqueY, &l.torque) != 6) {
      throw std::runtime_error(
          fmt::format("{}: unreadable line \"{}\"", (checkpoint / "loads.csv").string(), line));
    }
    loads.push_back(l);
  }
  if (loads.size() != particles) {
    throw std::runtime_error(fmt::format("{}: {} loads for {} particles",
                                         (checkpoint / "loads.csv").string(), loads.size(),
                                         particles));
  }
  return loads;
}

// A phase's state file (tracer.json, leach.json), read by the root and broadcast (collective);
// InputError naming the checkpoint where it is missing or unreadable.
nlohmann::json readPhaseState(const fs::path& file, const char* what, MPI_Comm comm) {
  std::string text, error;
  if (isRoot(comm)) {
    std::ifstream in(file);
    std::ostringstream all;
    all << in.rdbuf();
    text = all.str();
    if (!in) error = fmt::format("{}: missing or unreadable ({})", file.string(), what);
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(file.parent_path().string(), "--restart", error);
  text = broadcast(text, comm);
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(file.string(), "--restart", fmt::format("not {} ({})", what, e.what()));
  }
}

// This rank's part of every block's counts (j["counts"], n per block, j["ranks"] blocks): its own
// block's on as many ranks as wrote them, else the totals on the root and zeros elsewhere (the
// sums over the ranks are what the solutes use). Throws std::runtime_error for another size.
std::vector<double> blockCounts(const nlohmann::json& j, std::size_t n, MPI_Comm comm) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  const auto counts = j.at("counts").get<std::vector<double>>();
  const int saved = j.at("ranks").get<int>();
  if (saved < 1 || counts.size() != n * std::size_t(saved))
    throw std::runtime_error("counts of another size");
  std::vector<double> mine(n, 0.0);
  if (saved == ranks) {
    for (std::size_t k = 0; k < n; ++k) mine[k] = counts[std::size_t(rank) * n + k];
  } else if (rank == 0) {
    for (std::size_t k = 0; k < counts.size(); ++k) mine[k % n] += counts[k];
  }
  return mine;
}

// tracer.json: the rest of a tracer test's state (collective).
void restoreTracer(const fs::path& checkpoint, MPI_Comm comm, TracerProgress& t) {
  const fs::path file = checkpoint / "tracer.json";
  const char* what = "a tracer test's state";
  const nlohmann::json j = readPhaseState(file, what, comm);
  try {
    if (j.at("step").get<long>() != t.step) throw std::runtime_error("another tracer step");
    const std::vector<double> counts = blockCounts(j, t.counts.size(), comm);
    std::copy(counts.begin(), counts.end(), t.counts.begin());
    t.times = j.at("times_s").get<std::vector<double>>();
    t.concentration = j.at("concentration").get<std::vector<double>>();
    if (t.times.size() != t.concentration.size()) throw std::runtime_error("a curve cut short");
    t.before = j.at("before").get<double>();
    t.keys = j.at("keys").get<std::string>();
  } catch (const std::exception& e) {
    throw InputError(file.string(), "--restart", fmt::format("not {} ({})", what, e.what()));
  }
}

// leach.json: the rest of a leach's state (collective; on another number of ranks the leach goes
// on to round-off, not to the bit).
void restoreLeach(const fs::path& checkpoint, MPI_Comm comm, LeachProgress& l) {
  const fs::path file = checkpoint / "leach.json";
  const char* what = "a leach's state";
  const nlohmann::json j = readPhaseState(file, what, comm);
  try {
    if (j.at("step").get<long>() != l.step) throw std::runtime_error("another leach step");
    const std::size_t per = leach::QuasiSteadyLeach<lbm::D2Q5>::kCountsPerLattice;
    l.counts = blockCounts(j, 2 * per, comm);
    // Each lattice's step count (its last count) is every block's own, not a sum.
    const auto counts = j.at("counts").get<std::vector<double>>();
    l.counts[per - 1] = counts[per - 1];
    l.counts[2 * per - 1] = counts[2 * per - 1];
    l.solveSteps = j.at("solve_steps").get<long>();
    l.state = j.at("state").get<std::vector<double>>();
    l.csv = j.at("recovery_csv").get<std::string>();
    l.written = j.at("snapshots_written").get<long>();
    l.keys = j.at("keys").get<std::string>();
    if (j.contains("settling")) l.settling = j.at("settling").get<std::vector<double>>();
  } catch (const std::exception& e) {
    throw InputError(file.string(), "--restart", fmt::format("not {} ({})", what, e.what()));
  }
}

}  // namespace

RestoredRun restoreCheckpoint(const CaseConfig& config, const fs::path& checkpoint, RunState state,
                              const std::vector<Particle>& fileBed, const fs::path& outDir) {
  RestoredRun restored;
  try {
    restored.step = restoreLattice(config, checkpoint, state, restored);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(checkpoint.string(), "--restart", e.what());
  }
  const long step = restored.step;
  if (restored.tracer)
    restoreTracer(checkpoint, state.solver.decomposition().comm(), *restored.tracer);
  if (restored.leach)
    restoreLeach(checkpoint, state.solver.decomposition().comm(), *restored.leach);
  if (!state.coupler.hasParticles()) {
    checkInputs(config, checkpoint, state.solver.decomposition().comm());
    return restored;
  }

  // The bed, then the solid field as it was (the positions its cells were computed at, not
  // where the disks are now).
  const MPI_Comm comm = state.solver.decomposition().comm();
  std::unique_ptr<DemEngine> engine;
  if (!config.dem.deck.empty()) {
    if (!fs::is_regular_file(checkpoint / "liggghts.restart")) {
      throw InputError(checkpoint.string(), "--restart",
                       "no liggghts.restart: the checkpoint holds no state of LIGGGHTS (written "
                       "by an lbdem that did not save it), so a run coupled to LIGGGHTS "
                       "(dem.deck) cannot continue from it");
    }
    engine = restartEngine(config, comm, checkpoint, outDir);
  } else if (config.packing.source != PackingSource::None) {
    engine = makeEngine(
        config, comm,
        readParticleFile((checkpoint / "particles.csv").string(), config.domain.dimension), outDir);
  } else {
    engine = makeEngine(config, comm, fileBed, outDir);
    engine->advance(int(step) * config.dem.subSteps);
  }
  if (!config.dem.deck.empty()) {
    checkRestoredDem(checkpoint, gatherBed(*engine, comm), engine->stepCount(), config.dem.deck,
                     config.domain.dimension, comm);
  }
  try {
    state.coupler.attachRestored(std::move(engine),
                                 readMappedDisks(checkpoint, config.domain.dimension));
  } catch (const std::invalid_argument& e) {
    throw InputError(checkpoint.string(), "--restart", e.what());
  }
  checkInputs(config, checkpoint, comm);
  std::string error;
  if (isRoot(comm)) {
    try {
      restored.loads = readLoads(checkpoint, state.coupler.particles().size());
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(checkpoint.string(), "--restart", error);
  return restored;
}

}  // namespace lbdem::coupling
