#include "simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>

#include <omp.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "checkpoint.h"
#include "field_output.h"
#include "image_packing.h"
#include "mpi_text.h"
#include "packing.h"
#include "particle_file.h"
#include "particle_output.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

lbm::BoundaryType boundaryType(const std::string& t) {
  if (t == "periodic") return lbm::BoundaryType::Periodic;
  if (t == "pressure") return lbm::BoundaryType::Pressure;
  if (t == "velocity") return lbm::BoundaryType::Velocity;
  return lbm::BoundaryType::Wall;
}

// Inward unit normal of each side, as (x, y).
constexpr std::array<std::array<int, 2>, 4> inwardNormal = {{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};

// Calls fn(k, u_n) for the local nodes of the first layer along a side of the domain (this
// rank must touch it), with k the node in m and u_n its outward normal velocity.
template <class Fn>
void forEachSideNode(lbm::Side side, const lbm::MacroscopicFields& m, Fn&& fn) {
  const int s = int(side);
  const bool vertical = s < 2;
  const int along = vertical ? m.ny : m.nx;
  for (int a = 0; a < along; ++a) {
    const int x = vertical ? (s == 0 ? 0 : m.nx - 1) : a;
    const int y = vertical ? a : (s == 2 ? 0 : m.ny - 1);
    const std::size_t k = m.at(x, y);
    fn(k, -(m.ux[k] * inwardNormal[s][0] + m.uy[k] * inwardNormal[s][1]));
  }
}

// The owned particles of every rank, gathered on all ranks and sorted by id.
std::vector<Particle> gatherOwned(const DemEngine& engine, MPI_Comm comm) {
  std::vector<double> mine;
  for (const Particle& q : engine.particles()) {
    if (!q.ghost) mine.insert(mine.end(), {double(q.id), q.x, q.y, q.radius, q.vx, q.vy, q.omega});
  }
  int size = 1;
  MPI_Comm_size(comm, &size);
  int count = int(mine.size());
  std::vector<int> counts(size), displs(size);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  int total = 0;
  for (int r = 0; r < size; ++r) displs[r] = total, total += counts[r];
  std::vector<double> all(total);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, comm);
  std::vector<Particle> out(total / 7);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double* v = &all[7 * k];
    out[k] = {long(v[0]), v[1], v[2], v[3], v[4], v[5], v[6], false};
  }
  std::sort(out.begin(), out.end(), [](const Particle& a, const Particle& b) { return a.id < b.id; });
  return out;
}

// OpenMP threads per rank: the case's parallel.threads, else OMP_NUM_THREADS, else the cores
// of the node shared among the ranks on it (so that ranks x threads fills the node, no more).
int chooseThreads(int requested, MPI_Comm comm) {
  if (requested > 0) return requested;
  if (const char* env = std::getenv("OMP_NUM_THREADS"); env && *env) return omp_get_max_threads();
  MPI_Comm node;
  MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int local = 1;
  MPI_Comm_size(node, &local);
  MPI_Comm_free(&node);
  return std::max(1, omp_get_num_procs() / local);
}

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = long(seconds + 0.5);
  return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
}

// Writes text to path through a temporary file renamed into place.
void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace

Simulation::Simulation(const CaseConfig& config, MPI_Comm comm)
    : config_(config),
      units_(lbm::Units::fromInput(
          {config.domain.dx, config.fluid.rho, config.fluid.nu, config.fluid.dt, config.fluid.tau})) {
  const std::string& file = config.sourceFile;
  threads_ = chooseThreads(config.parallel.threads, comm);
  omp_set_num_threads(threads_);
  const std::array<bool, 2> periodic = {config.sides[0].type == "periodic",
                                        config.sides[2].type == "periodic"};
  try {
    decomposition_ = std::make_unique<lbm::Decomposition>(comm, config.domain.nx, config.domain.ny,
                                                          periodic, config.parallel.grid);
  } catch (const std::invalid_argument& e) {
    throw InputError(file, "parallel.grid", e.what());
  }

  lbm::FluidParameters p;
  p.collision = config.fluid.collision == "trt" ? lbm::CollisionModel::Trt : lbm::CollisionModel::Bgk;
  p.tau = units_.tau();
  p.magic = config.fluid.magic;
  // Body-force density rho_0 g in lattice units (rho_0 = 1).
  p.force = {units_.accelerationToLattice(config.fluid.bodyAcceleration[0]),
             units_.accelerationToLattice(config.fluid.bodyAcceleration[1])};

  auto checkSpeed = [&](const std::string& key, std::array<double, 2> v) {
    const double lu = units_.velocityToLattice(std::hypot(v[0], v[1]));
    if (lu > 0.3) {
      throw InputError(file, key, fmt::format(
          "[{}, {}] m/s is {:.3g} in lattice units, above the 0.3 the scheme tolerates; "
          "reduce fluid.dt (or tau) or domain.dx", v[0], v[1], lu));
    }
    if (lu > 0.1) {
      warnings_.push_back(fmt::format(
          "{}: {} = [{}, {}] m/s is {:.3g} in lattice units (above 0.1: compressibility errors "
          "of order Ma^2 = {:.2g})", file, key, v[0], v[1], lu, lu * lu * 3.0));
    }
  };
  checkSpeed("fluid.initial_velocity", config.fluid.initialVelocity);
  for (int s = 0; s < 4; ++s) {
    const SideConfig& side = config.sides[s];
    lbm::SideCondition& c = p.sides[s];
    c.type = boundaryType(side.type);
    c.velocity = {units_.velocityToLattice(side.velocity[0]), units_.velocityToLattice(side.velocity[1])};
    c.density = units_.pressureToLatticeDensity(side.pressure);
    c.profile = side.profile == "parabolic" ? lbm::Profile::Parabolic : lbm::Profile::Uniform;
    if (side.type == "wall" || side.type == "velocity") {
      checkSpeed(fmt::format("boundary.{}.velocity", lbm::sideName(lbm::Side(s))), side.velocity);
    }
    if (side.type == "pressure" && !(c.density > 0.1 && c.density < 1.9)) {
      throw InputError(file, fmt::format("boundary.{}.pressure", lbm::sideName(lbm::Side(s))), fmt::format(
          "{} Pa is a lattice density of {:.4g}; the weakly compressible scheme needs it close to "
          "1 (pressure differences well below rho c_s^2 = {:.4g} Pa)", side.pressure, c.density,
          units_.pressureToSI(2.0)));
    }
  }
  setUpIrrigation(p);
  const double u = units_.velocityToLattice(characteristicSpeed());
  if (u > 0.1) {
    warnings_.push_back(fmt::format(
        "{}: the estimated flow speed {:.3g} m/s is {:.3g} in lattice units (above 0.1)", file,
        characteristicSpeed(), u));
  }

  solver_ = std::make_unique<lbm::FluidSolver>(*decomposition_, p);
  initialise();
  setUpParticles();
}

// The irrigation rate Q [mL/s] as the section's inflow: the superficial velocity over the
// column's circular cross-section, U = Q / (pi D^2 / 4), or over the slab the 2D model stands
// for, U = Q / (width depth); the target is the flux per unit depth U * (inlet length).
void Simulation::setUpIrrigation(lbm::FluidParameters& p) {
  if (!config_.irrigation.rate) return;
  const auto& ir = config_.irrigation;
  for (lbm::Side side : lbm::allSides) {
    if (ir.side == lbm::sideName(side)) inletSide_ = int(side);
  }
  outletSide_ = inletSide_ ^ 1;
  const double q = *ir.rate * 1e-6;  // m^3/s
  const double across = inletSide_ < 2 ? config_.domain.height : config_.domain.width;
  irrigationVelocity_ = ir.mapping == "superficial" ? q / (M_PI * ir.columnDiameter * ir.columnDiameter / 4.0)
                                                    : q / (across * config_.domain.depth);
  const double u = units_.velocityToLattice(irrigationVelocity_);
  targetFlux_ = u * (across / config_.domain.dx);
  lbm::SideCondition& in = p.sides[inletSide_];
  if (ir.inlet == "velocity") {
    in.velocity = {u * inwardNormal[inletSide_][0], u * inwardNormal[inletSide_][1]};
  } else {
    // First guess of the inlet pressure: Kozeny-Carman for a bed of the fluid-seen porosity, or
    // plane Poiseuille between the side walls without particles (lattice units, rho = 1).
    const double length = (inletSide_ < 2 ? config_.domain.width : config_.domain.height) / config_.domain.dx;
    const double width = across / config_.domain.dx;
    double gradient = 12.0 * units_.nuLattice() * u / (width * width);
    if (!config_.particles.file.empty() || !config_.dem.deck.empty()) {
      const double porosity = 0.45, d = 10.0 * 1e-3 * 0.8 / config_.domain.dx;  // a bed of 8-12 mm beads
      gradient = 180.0 * units_.nuLattice() * u * (1 - porosity) * (1 - porosity) / (porosity * porosity * porosity * d * d);
    }
    in.density = 1.0 + gradient * length / lbm::d2q9::cs2;
  }
}

double Simulation::outwardFlux(lbm::Side side, const lbm::MacroscopicFields& m) const {
  double flux = 0.0;
  if (decomposition_->touches(side)) {
    forEachSideNode(side, m, [&](std::size_t k, double un) {
      (void)k;
      flux += un;
    });
  }
  MPI_Allreduce(MPI_IN_PLACE, &flux, 1, MPI_DOUBLE, MPI_SUM, decomposition_->comm());
  return flux;
}

// What lbdem sets for every deck (liggghts_inputs/README.md), then the deck's own variables.
LiggghtsSetup Simulation::demSetup(const std::string& deck, const fs::path& log,
                                   const std::vector<std::pair<std::string, double>>& own) const {
  const auto& d = config_.dem;
  LiggghtsSetup setup;
  setup.deck = deck;
  setup.logFile = log.string();
  setup.variables = {{"dt_dem", d.dt},           {"xmin", 0.0},
                     {"xmax", config_.domain.width}, {"ymin", 0.0},
                     {"ymax", config_.domain.height}, {"rho_p", d.density},
                     {"young", d.young},         {"poisson", d.poisson},
                     {"restitution", d.restitution}, {"friction", d.friction},
                     {"gx", d.gravity[0]},       {"gy", d.gravity[1]}};
  setup.variables.insert(setup.variables.end(), own.begin(), own.end());
  return setup;
}

// Checks a bed against the domain and the lattice: inside, clear of the walls, seen by the
// fluid as a disk of at least 2 cells. `source` names the file in messages.
void Simulation::checkParticles(const std::vector<Particle>& particles, const std::string& source,
                                double wallOverlap) const {
  const double w = config_.domain.width, h = config_.domain.height, dx = config_.domain.dx;
  const bool periodicX = config_.sides[0].type == "periodic", periodicY = config_.sides[2].type == "periodic";
  const double rh = config_.particles.hydraulicRadiusRatio;
  for (const Particle& q : particles) {
    const std::string where = fmt::format("particle {}", q.id);
    if (q.x < 0 || q.x > w || q.y < 0 || q.y > h) {
      throw InputError(source, where, fmt::format("centre ({}, {}) m lies outside the domain [0, {}] x [0, {}] m", q.x, q.y, w, h));
    }
    const double r = (1.0 - wallOverlap) * q.radius;
    if ((!periodicX && (q.x - r < 0 || q.x + r > w)) || (!periodicY && (q.y - r < 0 || q.y + r > h))) {
      throw InputError(source, where, fmt::format("the disk at ({}, {}) m of radius {} m overlaps a wall of the domain", q.x, q.y, q.radius));
    }
    if (2.0 * rh * q.radius < 2.0 * dx) {
      throw InputError(source, where, fmt::format(
          "the fluid sees a disk of diameter {:.4g} m (R_h = {} times the radius {} m), under 2 lattice cells of {} m; "
          "refine domain.dx", 2.0 * rh * q.radius, rh, q.radius, dx));
    }
    const double lu = units_.velocityToLattice(std::hypot(q.vx, q.vy) + std::abs(q.omega) * q.radius);
    if (lu > 0.3) {
      throw InputError(source, where, fmt::format("its surface speed is {:.3g} in lattice units, above 0.3", lu));
    }
  }
}

void Simulation::setUpParticles() {
  const bool dem = !config_.dem.deck.empty();
  const bool packing = !config_.packing.source.empty();
  if (config_.particles.file.empty() && !dem && !packing) return;
  auto checkDeck = [&](const std::string& deck, const char* key) {
    try {
      LiggghtsEngine::checkDeck(deck);
    } catch (const std::invalid_argument& e) {
      throw InputError(config_.sourceFile, key, e.what());
    }
  };
  if (packing && config_.packing.source == "liggghts") checkDeck(config_.packing.deck, "packing.deck");
  if (packing && config_.packing.source == "file") checkParticles(readParticleFile(config_.packing.file), config_.packing.file);
  if (packing && config_.packing.source == "image") {
    // Identify the disks now, so that `lbdem check` refuses an unreadable or empty image too.
    ImagePackingOptions o;
    o.image = config_.packing.image;
    o.pixelSize = config_.packing.pixelSize;
    o.threshold = config_.packing.threshold;
    o.solidIsDark = config_.packing.solidIsDark;
    o.method = config_.packing.method;
    if (packingFromImage(o).particles.empty()) {
      throw InputError(config_.sourceFile, "packing.image", fmt::format("{}: no particle found in the image", o.image));
    }
  }
  if (!config_.particles.file.empty()) {
    fileParticles_ = readParticleFile(config_.particles.file);
    checkParticles(fileParticles_, config_.particles.file);
  }
  if (dem) {
    checkDeck(config_.dem.deck, "dem.deck");
    // N = dt_LBM / dt_DEM DEM steps per lattice step, a whole number.
    const double ratio = units_.dt() / config_.dem.dt;
    demSubSteps_ = int(std::lround(ratio));
    if (demSubSteps_ < 1 || std::abs(ratio - demSubSteps_) > 1e-6 * ratio) {
      throw InputError(config_.sourceFile, "dem.dt", fmt::format(
          "the lattice time step {:.6g} s is {:.6g} DEM time steps of {:.6g} s; it must be a whole number "
          "(e.g. dem.dt = {:.6g} s)", units_.dt(), ratio, config_.dem.dt, units_.dt() / std::max(1L, std::lround(std::ceil(ratio)))));
    }
  } else if (!packing) {
    engine_ = std::make_unique<PrescribedEngine>(fileParticles_, units_.dt(), config_.particles.motion == "prescribed");
  }
  solids_ = std::make_unique<lbm::SolidField>(*decomposition_, solver_->lattice());
  lbm::ImmersedBoundaryParameters ib;
  ib.solidOperator = config_.particles.solidOperator == "superposition" ? lbm::SolidOperator::Superposition
                                                                         : lbm::SolidOperator::NobleTorczynski;
  ib.weighting = config_.particles.weighting == "fraction" ? lbm::SolidWeighting::Fraction
                                                           : lbm::SolidWeighting::TauDependent;
  if (engine_) mapParticles();
  solver_->setSolids(solids_.get(), ib);
}

void Simulation::preparePacking(const std::filesystem::path& outDir) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto& pk = config_.packing;
  const double w = config_.domain.width, h = config_.domain.height, rh = config_.particles.hydraulicRadiusRatio;
  const bool root = decomposition_->rank() == 0;
  std::vector<Particle> bed;
  std::unique_ptr<LiggghtsEngine> pour;
  auto gather = [&]() { bed = gatherOwned(*pour, decomposition_->comm()); };
  if (pk.source == "liggghts") {
    const LiggghtsSetup setup = demSetup(pk.deck, outDir / "liggghts_packing.log", pk.variables);
    if (root) fmt::print("packing: pouring with {} (log in {})\n", pk.deck, setup.logFile);
    pour = std::make_unique<LiggghtsEngine>(decomposition_->comm(), setup);
    gather();
  } else if (pk.source == "file") {
    bed = readParticleFile(pk.file);
  } else {
    ImagePackingOptions o;
    o.image = pk.image;
    o.pixelSize = pk.pixelSize;
    o.threshold = pk.threshold;
    o.solidIsDark = pk.solidIsDark;
    o.method = pk.method;
    bed = packingFromImage(o).particles;
  }
  if (bed.empty()) throw InputError(config_.sourceFile, "packing", "the packing has no particles");

  // Porosity control: scale the radii about the fixed centres; where they grew, let the DEM
  // push the overlapping disks apart for relax_time, and measure again.
  const double factor = pk.porosityOf == "hydraulic" ? rh : 1.0;
  if (pk.targetPorosity) {
    // Growing radii make the bed swell as the DEM pushes the disks apart, so a few rounds
    // are needed; each round closes most of the gap.
    for (int it = 0; it < 20; ++it) {
      const double n = bedPorosity(bed, factor, w, h);
      if (std::abs(n - *pk.targetPorosity) < 1e-3) break;
      const double s = porosityScale(n, *pk.targetPorosity);
      packingReport_.scale *= s;
      ++packingReport_.iterations;
      for (Particle& q : bed) q.radius *= s;
      if (pour && s > 1.0) {
        for (const Particle& q : bed) {
          pour->command(fmt::format("set atom {} diameter {:.17g} density {:.17g}", q.id, 2.0 * q.radius, config_.dem.density));
        }
        pour->advance(std::max(1, int(std::lround(pk.relaxTime / config_.dem.dt))));
        gather();
      }
    }
  }
  pour.reset();
  for (Particle& q : bed) q.vx = q.vy = q.omega = 0.0;
  packingReport_.count = bed.size();
  packingReport_.porosityContact = bedPorosity(bed, 1.0, w, h);
  packingReport_.porosityHydraulic = bedPorosity(bed, rh, w, h);
  if (root) {
    writeParticleFile((outDir / "packing.csv").string(), bed);
    fmt::print("packing: {} disks, porosity {:.4f} of the contact radii, {:.4f} seen by the fluid (R_h = {}){}\n",
               bed.size(), packingReport_.porosityContact, packingReport_.porosityHydraulic, rh,
               pk.targetPorosity ? fmt::format(", target {:.4f} ({}), radii scaled by {:.4f}", *pk.targetPorosity,
                                               pk.porosityOf, packingReport_.scale)
                                 : std::string());
  }
  // A settled bed presses into the walls by its contact deformation (a few % of a radius).
  checkParticles(bed, (outDir / "packing.csv").string(), 0.05);
  fileParticles_ = bed;
  packingReport_.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (config_.dem.deck.empty()) {
    engine_ = std::make_unique<PrescribedEngine>(fileParticles_, units_.dt(), false);
    mapParticles();
  }
}

// Starts LIGGGHTS (collective): the case's parameters as deck variables, the deck, then the
// disks of the particle file, if any, as atoms of type 1.
void Simulation::startDem(const std::filesystem::path& outDir) {
  auto engine = std::make_unique<LiggghtsEngine>(
      decomposition_->comm(), demSetup(config_.dem.deck, outDir / "liggghts.log", config_.dem.variables));
  if (!fileParticles_.empty()) {
    long tag = 0;
    for (const Particle& q : engine->particles()) tag = std::max(tag, q.id);
    MPI_Allreduce(MPI_IN_PLACE, &tag, 1, MPI_LONG, MPI_MAX, decomposition_->comm());
    for (const Particle& q : fileParticles_) {
      ++tag;
      engine->command(fmt::format("create_atoms 1 single {:.17g} {:.17g} 0 units box", q.x, q.y));
      engine->command(fmt::format("set atom {} diameter {:.17g} density {:.17g} vx {:.17g} vy {:.17g} omegaz {:.17g}",
                                  tag, 2.0 * q.radius, config_.dem.density, q.vx, q.vy, q.omega));
    }
    engine->advance(0);
  }
  engine_ = std::move(engine);
  mapParticles();
  checkParticles(particles_, config_.dem.deck, 0.05);
}

// The bed every rank puts on its lattice: a prescribed bed as it is; LIGGGHTS' owned particles
// gathered from all ranks and sorted by id, so that every rank maps every disk that may cover
// its block and the loads can be summed over ranks by position in the list.
void Simulation::gatherParticles() {
  if (engine_->replicated()) {
    particles_ = engine_->particles();
    return;
  }
  particles_ = gatherOwned(*engine_, decomposition_->comm());
}

void Simulation::setDisksFromParticles() {
  const double dx = config_.domain.dx, rh = config_.particles.hydraulicRadiusRatio;
  disks_.resize(particles_.size());
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    const Particle& q = particles_[k];
    disks_[k] = {q.x / dx, q.y / dx, rh * q.radius / dx, units_.velocityToLattice(q.vx),
                 units_.velocityToLattice(q.vy), q.omega * units_.dt()};
  }
}

void Simulation::mapParticles() {
  gatherParticles();
  setDisksFromParticles();
  const double remap = config_.particles.remapDistance ? *config_.particles.remapDistance / config_.domain.dx : 1e-3;
  solids_->build(disks_, remap);
}

// Hands the loads of the last lattice step to the DEM: each owned particle its total over all
// ranks, ghost copies nothing (LIGGGHTS adds ghosts onto owners).
void Simulation::passLoadsToDem(const std::vector<HydrodynamicLoad>& loads) {
  if (engine_->replicated()) {
    engine_->setHydrodynamicLoads(loads);
    return;
  }
  const std::vector<Particle> local = engine_->particles();
  std::vector<HydrodynamicLoad> out(local.size());
  for (std::size_t k = 0; k < local.size(); ++k) {
    if (local[k].ghost) continue;
    const auto it = std::lower_bound(particles_.begin(), particles_.end(), local[k].id,
                                     [](const Particle& p, long id) { return p.id < id; });
    if (it != particles_.end() && it->id == local[k].id) out[k] = loads[std::size_t(it - particles_.begin())];
  }
  engine_->setHydrodynamicLoads(out);
}

std::vector<HydrodynamicLoad> Simulation::hydrodynamicLoads() const {
  const auto& local = solver_->diskLoads();
  std::vector<double> sums(3 * particles_.size(), 0.0);
  for (std::size_t k = 0; k < local.size() && k < particles_.size(); ++k) {
    sums[3 * k] = local[k].fx;
    sums[3 * k + 1] = local[k].fy;
    sums[3 * k + 2] = local[k].torque;
  }
  MPI_Allreduce(MPI_IN_PLACE, sums.data(), int(sums.size()), MPI_DOUBLE, MPI_SUM, decomposition_->comm());
  std::vector<HydrodynamicLoad> loads(particles_.size());
  for (std::size_t k = 0; k < loads.size(); ++k) {
    loads[k] = {units_.forcePerDepthToSI(sums[3 * k]), units_.forcePerDepthToSI(sums[3 * k + 1]),
                units_.torquePerDepthToSI(sums[3 * k + 2])};
  }
  return loads;
}

// Equilibrium at the initial velocity. Between two opposite pressure sides the density starts
// on the straight line between them: starting from a uniform density instead excites the
// lattice's staggered momentum, sum over nodes of (-1)^(x + t) j_x, which streaming, collision,
// bounce-back and Zou-He pressure nodes all conserve, so it would never decay (a period-2
// oscillation of a few % in a pressure-driven channel).
void Simulation::initialise() {
  const lbm::Box& box = decomposition_->local();
  const auto& sides = solver_->parameters().sides;
  lbm::MacroscopicFields m;
  m.resize(box.nx, box.ny);
  const double ux = units_.velocityToLattice(config_.fluid.initialVelocity[0]);
  const double uy = units_.velocityToLattice(config_.fluid.initialVelocity[1]);
  const int n[2] = {config_.domain.nx, config_.domain.ny};
  for (int y = 0; y < box.ny; ++y) {
    for (int x = 0; x < box.nx; ++x) {
      double rho = 1.0;
      const int global[2] = {box.x0 + x, box.y0 + y};
      for (int axis = 0; axis < 2; ++axis) {
        const auto& low = sides[2 * axis];
        const auto& high = sides[2 * axis + 1];
        if (low.type == lbm::BoundaryType::Pressure && high.type == lbm::BoundaryType::Pressure) {
          const double s = double(global[axis]) / (n[axis] - 1);
          rho += (1.0 - s) * (low.density - 1.0) + s * (high.density - 1.0);
        }
      }
      const std::size_t k = m.at(x, y);
      m.rho[k] = rho;
      m.ux[k] = ux;
      m.uy[k] = uy;
    }
  }
  solver_->initialiseEquilibrium(m);
}

double Simulation::characteristicSpeed() const {
  double u = std::hypot(config_.fluid.initialVelocity[0], config_.fluid.initialVelocity[1]);
  for (const auto& side : config_.sides) u = std::max(u, std::hypot(side.velocity[0], side.velocity[1]));
  u = std::max(u, irrigationVelocity_);  // the superficial velocity; pores run faster
  // Plane Poiseuille peak between walls a distance h apart: G h^2 / (8 rho nu), G the driving
  // force density (body force, or pressure drop per length). A bed resists far more: no
  // estimate then.
  if (!config_.particles.file.empty()) return u;
  const double h = std::min(config_.domain.width, config_.domain.height);
  const double g = std::hypot(config_.fluid.bodyAcceleration[0], config_.fluid.bodyAcceleration[1]);
  u = std::max(u, g * h * h / (8.0 * units_.nu()));
  for (int axis = 0; axis < 2; ++axis) {
    const double dp = std::abs(config_.sides[2 * axis].pressure - config_.sides[2 * axis + 1].pressure);
    const double length = axis == 0 ? config_.domain.width : config_.domain.height;
    const double across = axis == 0 ? config_.domain.height : config_.domain.width;
    u = std::max(u, dp / length * across * across / (8.0 * units_.rho() * units_.nu()));
  }
  return u;
}

std::string Simulation::describe() const {
  const double u = characteristicSpeed();
  const double l = std::min(config_.domain.width, config_.domain.height);
  const auto grid = decomposition_->grid();
  return fmt::format(
      "{}\nlattice: {} x {} nodes ({:.6g} m x {:.6g} m, 2D per {:g} m of depth), {} rank(s) as "
      "{} x {} with {} thread(s) each, {} collision\nestimates: speed {:.4g} m/s, Mach {:.3g}, Reynolds {:.4g} (on {:.4g} m)",
      units_.describe(), config_.domain.nx, config_.domain.ny, config_.domain.width,
      config_.domain.height, config_.domain.depth, decomposition_->size(), grid[0], grid[1], threads_,
      config_.fluid.collision == "trt" ? fmt::format("TRT (magic {:g})", config_.fluid.magic) : "BGK",
      u, units_.mach(u), units_.reynolds(u, l), l);
}

void Simulation::prepareOutputDir(const RunOptions& o) const {
  const MPI_Comm comm = decomposition_->comm();
  std::string error;
  if (isRoot(comm)) {
    std::error_code ec;
    // Continuing a run in its own folder: its outputs stay and go on.
    auto same = [](const fs::path& a, const fs::path& b) {
      std::error_code ignore;
      return fs::exists(a) && fs::exists(b) && fs::equivalent(a, b, ignore);
    };
    const bool continuing = !o.restart.empty() && (same(o.outDir, o.restart) || same(o.outDir, o.restart.parent_path()));
    if (!continuing && fs::exists(o.outDir / "summary.json") && !o.overwrite) {
      error = fmt::format("{}: holds an earlier run (summary.json); choose another --out or pass "
                          "--overwrite", o.outDir.string());
    } else if (!continuing) {
      fs::create_directories(o.outDir, ec);
      if (ec) error = fmt::format("{}: cannot create the output folder: {}", o.outDir.string(), ec.message());
      if (error.empty() && o.overwrite) {
        for (const auto& entry : fs::directory_iterator(o.outDir)) {
          const std::string n = entry.path().filename().string();
          if (n.rfind("fields", 0) == 0 || n.rfind("particles", 0) == 0 || n.rfind("checkpoint_", 0) == 0 ||
              n == "summary.json") {
            fs::remove_all(entry.path(), ec);
          }
        }
      }
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(config_.sourceFile, "--out", error);
}

namespace {
// Restart helpers, defined with the checkpoints below.
void restoreSolidField(const fs::path& checkpoint, const std::vector<lbm::Disk>& disks, lbm::SolidField& solids);
void checkRestoredDem(const fs::path& checkpoint, const std::vector<Particle>& bed, long long demStep,
                      const std::string& deck, MPI_Comm comm);
}  // namespace

RunResult Simulation::run(const RunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const MPI_Comm comm = decomposition_->comm();
  const bool root = isRoot(comm);
  const bool restart = !options.restart.empty();
  const fs::path checkpoint = restart ? findCheckpoint(options.restart) : fs::path();
  prepareOutputDir(options);
  if (!config_.dem.deck.empty()) {
    // Checkpoints hold LIGGGHTS' restart file, which LIGGGHTS must be able to name.
    try {
      LiggghtsEngine::checkRestartPath((options.outDir / "checkpoint_00000000.tmp" / "liggghts.restart").string());
    } catch (const std::invalid_argument& e) {
      throw InputError(config_.sourceFile, "--out", fmt::format("{} (the checkpoints of a run coupled to LIGGGHTS "
                                                                "go there): choose another output folder", e.what()));
    }
  }
  long restartStep = -1;
  if (restart) {
    restartStep = restoreCheckpoint(checkpoint);
    if (!config_.dem.deck.empty()) {
      // Coupled to LIGGGHTS: the deck runs with restarting = 1 and reads the checkpoint's
      // liggghts.restart instead of making its bed (liggghts_inputs/README.md); no atoms come
      // from a particle file or a packing. Then lbdem's copy of the bed, checked against the
      // checkpoint's, and the solid field as it was.
      LiggghtsSetup setup = demSetup(config_.dem.deck, options.outDir / "liggghts.log", config_.dem.variables);
      setup.restartFile = fs::absolute(checkpoint / "liggghts.restart").lexically_normal().string();
      std::unique_ptr<LiggghtsEngine> engine;
      try {
        engine = std::make_unique<LiggghtsEngine>(comm, setup);
      } catch (const std::invalid_argument& e) {
        throw InputError(checkpoint.string(), "--restart", e.what());
      }
      const long long demStep = engine->step();
      engine_ = std::move(engine);
      gatherParticles();
      checkRestoredDem(checkpoint, particles_, demStep, config_.dem.deck, comm);
      setDisksFromParticles();
      restoreSolidField(checkpoint, disks_, *solids_);
    }
    if (root && !options.quiet) {
      fmt::print("restart: restarted from step {} (t = {:.6g} s) of {}\n", restartStep, restartStep * units_.dt(),
                 checkpoint.string());
    }
  } else {
    if (!config_.packing.source.empty() && fileParticles_.empty()) preparePacking(options.outDir);
    if (!config_.dem.deck.empty() && !engine_) startDem(options.outDir);
  }

  const lbm::Box& box = decomposition_->local();
  const io::GridGeometry grid{config_.domain.nx, config_.domain.ny, config_.domain.dx};
  std::unique_ptr<io::VtkSeries> vtk;
  std::unique_ptr<io::Hdf5Fields> hdf5;
  if (config_.output.vtk) vtk = std::make_unique<io::VtkSeries>(comm, options.outDir, "fields", grid, box);
  if (config_.output.hdf5) hdf5 = std::make_unique<io::Hdf5Fields>(comm, options.outDir, "fields", grid, box);

  const double dt = units_.dt();
  long totalSteps = config_.run.maxSteps;
  if (config_.run.endTime) totalSteps = std::min(totalSteps, long(std::ceil(*config_.run.endTime / dt - 1e-9)));
  // At least 2 steps: the check averages the last two.
  const long window = config_.run.steadyWindow ? std::max(2L, long(std::lround(*config_.run.steadyWindow / dt))) : 200;
  const long outputEvery = config_.output.interval ? std::max(1L, long(std::lround(*config_.output.interval / dt))) : 0;
  const long checkpointEvery =
      config_.run.checkpointInterval ? std::max(1L, long(std::lround(*config_.run.checkpointInterval / dt))) : 0;
  const double nodes = double(config_.domain.nx) * config_.domain.ny;

  lbm::MacroscopicFields m;
  lbm::MacroscopicFields& previous = loop_.previous;
  lbm::MacroscopicFields& half = loop_.half;
  std::vector<double> velocity, speed, pressure, density, solid;
  std::unique_ptr<io::ParticleSeries> particleSeries;
  if (root && engine_ && config_.output.vtk) {
    particleSeries = std::make_unique<io::ParticleSeries>(options.outDir, "particles");
  }
  if (restart) {  // the series go on listing what the run wrote before
    if (vtk) vtk->resume(restartStep * dt);
    if (particleSeries) particleSeries->resume(restartStep * dt);
  }
  auto writeFields = [&](long step) {
    solver_->computeMoments(m);
    const std::size_t n = m.rho.size();
    solid = solids_ ? solids_->fractionField() : std::vector<double>(n, 0.0);
    velocity.resize(3 * n);
    speed.resize(n);
    pressure.resize(n);
    density.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double ux = units_.velocityToSI(m.ux[k]), uy = units_.velocityToSI(m.uy[k]);
      velocity[3 * k] = ux;
      velocity[3 * k + 1] = uy;
      velocity[3 * k + 2] = 0.0;
      speed[k] = std::hypot(ux, uy);
      pressure[k] = units_.pressureToSI(m.rho[k]);
      density[k] = units_.densityToSI(m.rho[k]);
    }
    const std::vector<io::CellField> fields = {{"velocity", 3, velocity.data(), "m/s"},
                                               {"speed", 1, speed.data(), "m/s"},
                                               {"pressure", 1, pressure.data(), "Pa (gauge)"},
                                               {"density", 1, density.data(), "kg/m^3"},
                                               {"solid_fraction", 1, solid.data(), "1"}};
    if (vtk) vtk->write(step, step * dt, fields);
    if (engine_) {
      const auto loads = hydrodynamicLoads();
      if (particleSeries) {
        std::vector<io::ParticleRow> rows;
        for (std::size_t k = 0; k < particles_.size(); ++k) {
          const Particle& q = particles_[k];
          rows.push_back({q.id, q.x, q.y, q.radius, q.radius * config_.particles.hydraulicRadiusRatio, q.vx, q.vy,
                          q.omega, loads[k].fx, loads[k].fy, loads[k].torque});
        }
        particleSeries->write(step, step * dt, rows);
      }
    }
    if (hdf5) hdf5->write(step, step * dt, fields, {{"dt", dt}, {"tau", units_.tau()}, {"nu", units_.nu()}});
  };

  // Relative change of the fluid's velocity field since the last check, each node weighted by
  // its fluid fraction (inside a disk the populations keep a reversed non-equilibrium part that
  // never relaxes and says nothing about the flow), reduced over ranks. The field is the mean of
  // two consecutive steps: a period-2 oscillation of the staggered momentum, which periodic and
  // pressure sides conserve and solids keep exciting, carries no flow and would otherwise stall
  // the check at its amplitude.
  std::vector<double> fluidWeight;
  auto residual = [&]() {
    solver_->computeMoments(m);
    if (solids_ && (fluidWeight.empty() || dynamicParticles())) {
      fluidWeight = solids_->fractionField();
      for (double& w : fluidWeight) w = 1.0 - w;
    }
    for (std::size_t k = 0; k < m.ux.size(); ++k) {
      m.ux[k] = 0.5 * (m.ux[k] + half.ux[k]);
      m.uy[k] = 0.5 * (m.uy[k] + half.uy[k]);
    }
    double sums[2] = {0.0, 0.0};
    const bool first = previous.rho.empty();
    for (std::size_t k = 0; k < m.ux.size(); ++k) {
      const double px = first ? 0.0 : previous.ux[k], py = first ? 0.0 : previous.uy[k];
      const double w = fluidWeight.empty() ? 1.0 : fluidWeight[k];
      sums[0] += w * ((m.ux[k] - px) * (m.ux[k] - px) + (m.uy[k] - py) * (m.uy[k] - py));
      sums[1] += w * (m.ux[k] * m.ux[k] + m.uy[k] * m.uy[k]);
    }
    MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, comm);
    previous = m;
    return sums[1] > 0.0 ? std::sqrt(sums[0] / sums[1]) : (first ? 1.0 : 0.0);
  };

  if (root && !options.quiet) {
    fmt::print("{}\nrunning up to {} steps ({:.6g} s), steady when the relative change of u over {} "
               "steps < {:g}; output in {}\n", describe(), totalSteps, totalSteps * dt, window,
               config_.run.steadyTolerance, options.outDir.string());
    std::fflush(stdout);
  }
  if (!restart) {
    loop_.massStart = solver_->totalMass();
    if (outputEvery > 0) writeFields(0);
  }

  // The pressure inlet of an irrigation: every `controlEvery` steps the outlet flux is
  // measured and the inlet's gauge pressure scaled towards the target (Darcy: flux ~ pressure
  // drop), by 0.7 of the step that would reach it.
  const bool controlled = inletSide_ >= 0 && config_.irrigation.inlet == "pressure";
  long controlEvery = 0;
  if (controlled) {
    const double length = outletSide_ < 2 ? config_.domain.nx : config_.domain.ny;
    controlEvery = config_.irrigation.controlInterval
                       ? std::max(2L, long(std::lround(*config_.irrigation.controlInterval / dt)))
                       : long(std::ceil(2.0 * length * std::sqrt(3.0)));
  }
  if (!restart) {
    loop_.fluxError = controlled ? std::numeric_limits<double>::infinity() : 0.0;
    loop_.pressureUpdates = 0;
    loop_.residual = std::numeric_limits<double>::infinity();
  }
  double& fluxError = loop_.fluxError;
  int& pressureUpdates = loop_.pressureUpdates;
  auto controlInlet = [&]() {
    solver_->computeMoments(m);
    const double flux = outwardFlux(lbm::Side(outletSide_), m);
    const double ratio = flux / targetFlux_;
    fluxError = std::abs(ratio - 1.0);
    if (fluxError < 0.5 * config_.irrigation.tolerance) return;
    lbm::SideCondition in = solver_->parameters().sides[inletSide_];
    const double gauge = in.density - 1.0;
    in.density = 1.0 + (ratio > 0.05 ? gauge * (1.0 + 0.7 * (1.0 / ratio - 1.0)) : 2.0 * gauge);
    if (!(in.density < 1.5)) {
      throw std::runtime_error(fmt::format(
          "the irrigation's pressure inlet needs more than {:.4g} Pa to reach {:.4g} m^2/s; the bed is too tight "
          "for this rate at this lattice (reduce irrigation.rate or fluid.dt)", units_.pressureToSI(1.5), targetFlux()));
    }
    solver_->setSide(lbm::Side(inletSide_), in);
    ++pressureUpdates;
  };

  // Divergence: every `checkEvery` steps the moments are checked; the populations that passed
  // last are kept (with the side conditions), so that a run that blows up writes the last
  // good state, not the wreck.
  constexpr long checkEvery = 100;
  std::vector<double> lastGood;
  solver_->populations(lastGood);
  long lastGoodStep = solver_->stepCount();
  lbm::SideConditions lastGoodSides = solver_->parameters().sides;
  auto checkHealth = [&]() {
    solver_->computeMoments(m);
    const std::string problem = divergence(m);
    if (problem.empty()) {
      solver_->populations(lastGood);
      lastGoodStep = solver_->stepCount();
      lastGoodSides = solver_->parameters().sides;
      return;
    }
    solver_->restorePopulations(lastGood, lastGoodStep);
    for (lbm::Side side : lbm::allSides) solver_->setSide(side, lastGoodSides[int(side)]);
    writeFields(lastGoodStep);
    const bool exactState = !engine_ || engine_->replicated();
    if (exactState) writeCheckpoint(options.outDir);
    throw RunFailure(fmt::format("{}; the last good state (step {}, t = {:.6g} s) is in {} (fields_{:08d}.*{}); a "
                                 "smaller time step (fluid.dt), a larger tau or a lower speed may help",
                                 problem, lastGoodStep, lastGoodStep * dt, options.outDir.string(), lastGoodStep,
                                 exactState ? fmt::format(", checkpoint_{:08d}", lastGoodStep) : ""));
  };

  // SIGINT and SIGTERM: the current step is finished, a checkpoint written, and the run ends
  // with 128 + the signal's number.
  const SignalGuard signals;

  RunResult r;
  r.residual = loop_.residual;
  r.restartedFrom = restartStep;
  const auto start = Clock::now();
  auto lastProgress = start;
  double steppingSeconds = 0.0;
  while (solver_->stepCount() < totalSteps) {
    const auto t0 = Clock::now();
    solver_->step();
    const auto t1 = Clock::now();
    lbmSeconds_ += std::chrono::duration<double>(t1 - t0).count();
    if (dynamicParticles()) {
      passLoadsToDem(hydrodynamicLoads());
      engine_->advance(demSubSteps_);
      const auto t2 = Clock::now();
      demSeconds_ += std::chrono::duration<double>(t2 - t1).count();
      mapParticles();
      mapSeconds_ += std::chrono::duration<double>(Clock::now() - t2).count();
    }
    steppingSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
    const long step = solver_->stepCount();
    if (step % checkEvery == 0) checkHealth();
    if ((step + 1) % window == 0) solver_->computeMoments(half);
    if (controlled && step % controlEvery == 0) controlInlet();
    if (step % window == 0 && step >= window) {
      r.residual = loop_.residual = residual();
      if (config_.run.steadyTolerance > 0.0 && r.residual < config_.run.steadyTolerance &&
          fluxError < config_.irrigation.tolerance) {
        r.converged = true;
      }
    }
    if (outputEvery > 0 && step % outputEvery == 0) writeFields(step);
    if (checkpointEvery > 0 && step % checkpointEvery == 0) writeCheckpoint(options.outDir);
    if (r.converged) break;
    r.signal = SignalGuard::received(comm);
    if (r.signal) break;
    // Rank 0 decides when to print; the others do not need to know.
    if (root && !options.quiet) {
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - lastProgress).count() >= config_.run.progressInterval) {
        lastProgress = now;
        const double elapsed = std::chrono::duration<double>(now - start).count();
        const double mlups = nodes * step / steppingSeconds / 1e6;
        fmt::print("step {:>9}/{}  t = {:.6g} s  {:.1f} MLUPS  residual {:.3g}  ETA {}\n", step,
                   totalSteps, step * dt, mlups, r.residual,
                   formatDuration(elapsed / step * (totalSteps - step)));
        std::fflush(stdout);
      }
    }
  }
  r.steps = solver_->stepCount();
  r.time = r.steps * dt;
  r.wallTime = std::chrono::duration<double>(Clock::now() - start).count();
  r.mlups = steppingSeconds > 0 ? nodes * r.steps / steppingSeconds / 1e6 : 0.0;
  {
    double parts[3] = {lbmSeconds_, mapSeconds_, demSeconds_};
    MPI_Allreduce(MPI_IN_PLACE, parts, 3, MPI_DOUBLE, MPI_MAX, comm);
    r.lbmSeconds = parts[0];
    r.mapSeconds = parts[1];
    r.demSeconds = parts[2];
  }
  r.massChange = solver_->totalMass() / loop_.massStart - 1.0;
  loop_.residual = r.residual;
  checkHealth();
  if (outputEvery == 0 || r.steps % outputEvery != 0) writeFields(r.steps);
  if (checkpointEvery == 0 || r.steps % checkpointEvery != 0) writeCheckpoint(options.outDir);

  // Speeds over the fluid (each node weighted by its fluid fraction 1 - eps; the maximum over
  // nodes not wholly covered) and fluxes, from the final moments.
  solver_->computeMoments(m);
  // weighted speed, fluid area; per side: outward volume flux, mass flux / rho_0, mean density
  double stats[14] = {};
  double maxSpeed = 0.0;
  for (int y = 0; y < m.ny; ++y) {
    for (int x = 0; x < m.nx; ++x) {
      const std::size_t k = m.at(x, y);
      const double fluid = solids_ ? 1.0 - solids_->fraction(x, y) : 1.0;
      const double s = units_.velocityToSI(std::hypot(m.ux[k], m.uy[k]));
      stats[0] += fluid * s;
      stats[1] += fluid;
      if (fluid > 0.0) maxSpeed = std::max(maxSpeed, s);
    }
  }
  for (lbm::Side side : lbm::allSides) {
    const int s = int(side);
    if (!decomposition_->touches(side) || config_.sides[s].type == "periodic") continue;
    const double nodes = s < 2 ? config_.domain.ny : config_.domain.nx;
    forEachSideNode(side, m, [&](std::size_t k, double un) {
      stats[2 + s] += units_.velocityToSI(un) * config_.domain.dx;
      stats[6 + s] += units_.velocityToSI(un) * config_.domain.dx * m.rho[k];  // mass flux / rho_0
      stats[10 + s] += m.rho[k] / nodes;
    });
  }
  MPI_Allreduce(MPI_IN_PLACE, stats, 14, MPI_DOUBLE, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, &maxSpeed, 1, MPI_DOUBLE, MPI_MAX, comm);
  r.meanSpeed = stats[1] > 0 ? stats[0] / stats[1] : 0.0;
  r.maxSpeed = maxSpeed;
  // The speed distribution over the fluid area (Figs. 10 and 12): 100 bins from 0 to the
  // maximum, each node counted with its fluid fraction; the mode is the fullest bin's centre.
  {
    constexpr int bins = 100;
    std::vector<double> histogram(bins, 0.0);
    const double width = maxSpeed > 0 ? maxSpeed / bins : 1.0;
    for (int y = 0; y < m.ny; ++y) {
      for (int x = 0; x < m.nx; ++x) {
        const std::size_t k = m.at(x, y);
        const double fluid = solids_ ? 1.0 - solids_->fraction(x, y) : 1.0;
        const double sp = units_.velocityToSI(std::hypot(m.ux[k], m.uy[k]));
        histogram[std::min(bins - 1, int(sp / width))] += fluid;
      }
    }
    MPI_Allreduce(MPI_IN_PLACE, histogram.data(), bins, MPI_DOUBLE, MPI_SUM, comm);
    const int mode = int(std::max_element(histogram.begin(), histogram.end()) - histogram.begin());
    r.modeSpeed = (mode + 0.5) * width;
  }
  for (int s = 0; s < 4; ++s) {
    r.outwardFlux[s] = stats[2 + s];
    r.outwardMassFlux[s] = stats[6 + s];
    r.sidePressure[s] = units_.pressureToSI(stats[10 + s]);
  }

  r.particles = particles_;
  if (inletSide_ >= 0) r.inletPressure = units_.pressureToSI(solver_->parameters().sides[inletSide_].density);
  r.pressureUpdates = pressureUpdates;
  if (engine_) r.loads = hydrodynamicLoads();
  if (root) writeSummary(options, r);
  if (root && !options.quiet) {
    fmt::print("done: {} steps, {:.6g} s simulated, {} wall, {:.1f} MLUPS, {} (residual {:.3g}); "
               "max speed {:.4g} m/s, mean {:.4g} m/s\n", r.steps, r.time, formatDuration(r.wallTime),
               r.mlups, r.converged ? "steady" : "not steady", r.residual, r.maxSpeed, r.meanSpeed);
    if (dynamicParticles()) {
      const double n = double(std::max(1L, r.steps));
      fmt::print("per lattice step: LBM {:.3f} ms, mapping {:.3f} ms, DEM {:.3f} ms ({} DEM steps)\n",
                 1e3 * lbmSeconds_ / n, 1e3 * mapSeconds_ / n, 1e3 * demSeconds_ / n, demSubSteps_);
    }
    fmt::print("checkpoint: {}{}\n", (options.outDir / fmt::format("checkpoint_{:08d}", r.steps)).string(),
               r.signal ? fmt::format(" (stopped by signal {}; continue with --restart {})", r.signal,
                                      options.outDir.string())
                        : "");
  }
  return r;
}

namespace {

volatile std::sig_atomic_t receivedSignal = 0;

extern "C" void onSignal(int number) { receivedSignal = number; }

}  // namespace

SignalGuard::SignalGuard() {
  receivedSignal = 0;
  previousInt_ = std::signal(SIGINT, onSignal);
  previousTerm_ = std::signal(SIGTERM, onSignal);
}

SignalGuard::~SignalGuard() {
  std::signal(SIGINT, previousInt_);
  std::signal(SIGTERM, previousTerm_);
}

int SignalGuard::received(MPI_Comm comm) {
  int number = receivedSignal;
  MPI_Allreduce(MPI_IN_PLACE, &number, 1, MPI_INT, MPI_MAX, comm);
  return number;
}

std::string Simulation::divergence(const lbm::MacroscopicFields& m) const {
  const lbm::Box& box = decomposition_->local();
  // This rank's first bad node: (global index, rho, ux, uy), -1 when none.
  double bad[4] = {-1.0, 0.0, 0.0, 0.0};
  for (int y = 0; y < m.ny && bad[0] < 0; ++y) {
    for (int x = 0; x < m.nx; ++x) {
      const std::size_t k = m.at(x, y);
      const double rho = m.rho[k], ux = m.ux[k], uy = m.uy[k];
      if (!(std::isfinite(rho) && std::isfinite(ux) && std::isfinite(uy) && rho > 0.0 && ux * ux + uy * uy <= 0.09)) {
        bad[0] = double(box.x0 + x) + double(config_.domain.nx) * double(box.y0 + y);
        bad[1] = rho;
        bad[2] = ux;
        bad[3] = uy;
        break;
      }
    }
  }
  int size = 1;
  MPI_Comm_size(decomposition_->comm(), &size);
  std::vector<double> all(4 * std::size_t(size));
  MPI_Allgather(bad, 4, MPI_DOUBLE, all.data(), 4, MPI_DOUBLE, decomposition_->comm());
  for (int r = 0; r < size; ++r) {
    const double* b = &all[4 * std::size_t(r)];
    if (b[0] < 0) continue;
    const long node = long(b[0]);
    const int gx = int(node % config_.domain.nx), gy = int(node / config_.domain.nx);
    const double rho = b[1], speed = std::hypot(b[2], b[3]);
    std::string what;
    if (!std::isfinite(rho) || !std::isfinite(speed)) {
      what = fmt::format("the {} is not a number ({})", std::isfinite(rho) ? "velocity" : "density",
                         std::isfinite(rho) ? fmt::format("u = ({}, {})", b[2], b[3]) : fmt::format("rho = {}", rho));
    } else if (!(rho > 0.0)) {
      what = fmt::format("the density is {:.6g} (lattice units), not positive", rho);
    } else {
      what = fmt::format("the lattice speed is {:.4g} ({:.4g} m/s), above 0.3", speed, units_.velocityToSI(speed));
    }
    return fmt::format("the run diverged at step {} (t = {:.6g} s): {} at node ({}, {}) (x = {:.6g} m, y = {:.6g} m)",
                       solver_->stepCount(), solver_->stepCount() * units_.dt(), what, gx, gy,
                       (gx + 0.5) * config_.domain.dx, (gy + 0.5) * config_.domain.dx);
  }
  return {};
}

void Simulation::writeSummary(const RunOptions& options, const RunResult& r) const {
  using nlohmann::json;
  json boundaries = json::object();
  double inlet = 0.0, outlet = 0.0;
  for (int s = 0; s < 4; ++s) {
    json b = {{"type", config_.sides[s].type}};
    if (config_.sides[s].type != "periodic") {
      b["outward_flux_m2_per_s"] = r.outwardFlux[s];
      b["outward_mass_flux_kg_per_m_s"] = r.outwardMassFlux[s] * units_.rho();
      b["mean_pressure_pa"] = r.sidePressure[s];
      if (config_.sides[s].type == "pressure" || config_.sides[s].type == "velocity") {
        if (r.outwardFlux[s] < 0) inlet -= r.outwardFlux[s]; else outlet += r.outwardFlux[s];
      }
    }
    boundaries[lbm::sideName(lbm::Side(s))] = b;
  }
  const auto grid = decomposition_->grid();
  json summary = {
      {"case", config_.sourceFile},
      {"note", "SI units; 2D quantities are per unit depth (fluxes m^2/s, forces N/m)"},
      {"steps", r.steps},
      {"physical_time_s", r.time},
      {"wall_time_s", r.wallTime},
      {"mlups", r.mlups},
      {"converged", r.converged},
      {"residual", std::isfinite(r.residual) ? json(r.residual) : json(nullptr)},
      {"lattice", {{"nx", config_.domain.nx}, {"ny", config_.domain.ny}}},
      {"parallel", {{"ranks", decomposition_->size()}, {"grid", {grid[0], grid[1]}}, {"threads", threads_}}},
      {"units",
       {{"dx_m", units_.dx()}, {"dt_s", units_.dt()}, {"tau", units_.tau()}, {"nu_m2_per_s", units_.nu()},
        {"rho_kg_per_m3", units_.rho()}, {"derived", units_.derived()},
        {"lattice_speed_m_per_s", units_.latticeSpeed()}, {"depth_m", config_.domain.depth}}},
      {"collision", config_.fluid.collision},
      {"max_speed_m_per_s", r.maxSpeed},
      {"mean_speed_m_per_s", r.meanSpeed},
      {"mode_speed_m_per_s", r.modeSpeed},
      {"speed_statistics", "over the fluid: nodes weighted by their fluid fraction; mode of 100 bins up to the maximum"},
      {"boundaries", boundaries},
      {"inlet_flux_m2_per_s", inlet},
      {"outlet_flux_m2_per_s", outlet},
      {"relative_mass_change", r.massChange},
  };
  if (!config_.packing.source.empty()) {
    json packing = {{"source", config_.packing.source}, {"particles", packingReport_.count},
                    {"porosity_contact", packingReport_.porosityContact},
                    {"porosity_hydraulic", packingReport_.porosityHydraulic},
                    {"porosity_definition", "1 - disk area / area of the band from the bottom to the top of the highest disk"},
                    {"radius_scale", packingReport_.scale}, {"wall_time_s", packingReport_.seconds},
                    {"file", (options.outDir / "packing.csv").string()}};
    if (config_.packing.targetPorosity) {
      packing["target_porosity"] = *config_.packing.targetPorosity;
      packing["porosity_of"] = config_.packing.porosityOf;
    }
    summary["packing"] = packing;
  }
  if (inletSide_ >= 0) {
    summary["irrigation"] = {
        {"rate_ml_per_s", *config_.irrigation.rate},
        {"mapping", config_.irrigation.mapping},
        {"column_diameter_m", config_.irrigation.columnDiameter},
        {"superficial_velocity_m_per_s", irrigationVelocity_},
        {"inlet", config_.irrigation.inlet},
        {"inlet_side", lbm::sideName(lbm::Side(inletSide_))},
        {"target_flux_m2_per_s", targetFlux()},
        {"outlet_flux_m2_per_s", r.outwardFlux[outletSide_]},
        {"relative_flux_error", r.outwardFlux[outletSide_] / targetFlux() - 1.0},
        {"inlet_pressure_pa", r.inletPressure},
        {"pressure_updates", r.pressureUpdates}};
  }
  const long steps = std::max(1L, r.steps);
  if (r.restartedFrom >= 0) summary["restarted_from_step"] = r.restartedFrom;
  if (r.signal) summary["stopped_by_signal"] = r.signal;
  summary["timing_ms_per_step"] = {{"lbm", 1e3 * lbmSeconds_ / steps}, {"mapping", 1e3 * mapSeconds_ / steps},
                                   {"dem", 1e3 * demSeconds_ / steps}};
  if (!config_.dem.deck.empty()) {
    summary["dem"] = {{"deck", config_.dem.deck}, {"dt_s", config_.dem.dt}, {"substeps_per_lattice_step", demSubSteps_},
                      {"log", (options.outDir / "liggghts.log").string()}};
  }
  if (engine_) {
    json particles = json::array();
    for (std::size_t k = 0; k < r.particles.size(); ++k) {
      const Particle& q = r.particles[k];
      particles.push_back({{"id", q.id}, {"position_m", {q.x, q.y}}, {"radius_m", q.radius},
                           {"hydraulic_radius_m", q.radius * config_.particles.hydraulicRadiusRatio},
                           {"velocity_m_per_s", {q.vx, q.vy}}, {"omega_rad_per_s", q.omega},
                           {"force_N_per_m", {r.loads[k].fx, r.loads[k].fy}},
                           {"torque_N", r.loads[k].torque}});
    }
    summary["particles"] = particles;
    if (!config_.particles.file.empty()) summary["particle_file"] = config_.particles.file;
    summary["immersed_boundary"] = {{"solid_operator", config_.particles.solidOperator},
                                    {"weighting", config_.particles.weighting},
                                    {"hydraulic_radius_ratio", config_.particles.hydraulicRadiusRatio},
                                    {"force_sign", "force and torque the fluid exerts on the particle"}};
  }
  writeAtomically(options.outDir / "summary.json", summary.dump(2) + "\n");
}


// ---- Checkpoints -------------------------------------------------------------------------

namespace {

constexpr int kCheckpointFormat = io::kCheckpointFormat;

// Interleaves (ux, uy) of a field, for the checkpoint's 2-component arrays.
std::vector<double> velocityPairs(const lbm::MacroscopicFields& m) {
  std::vector<double> v(2 * m.ux.size());
  for (std::size_t k = 0; k < m.ux.size(); ++k) {
    v[2 * k] = m.ux[k];
    v[2 * k + 1] = m.uy[k];
  }
  return v;
}

void setVelocityPairs(lbm::MacroscopicFields& m, int nx, int ny, const std::vector<double>& v) {
  m.resize(nx, ny);
  for (std::size_t k = 0; k < m.ux.size(); ++k) {
    m.ux[k] = v[2 * k];
    m.uy[k] = v[2 * k + 1];
  }
}

// The text rank 0 has, on every rank.
// solid_mapped.csv: where each disk was when its cells were last computed (lattice units).
std::vector<lbm::Disk> readMappedDisks(const fs::path& checkpoint) {
  std::vector<lbm::Disk> mapped;
  std::ifstream in(checkpoint / "solid_mapped.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'x') continue;
    lbm::Disk d;
    int container = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%d", &d.x, &d.y, &d.r, &container) != 4) {
      throw InputError((checkpoint / "solid_mapped.csv").string(), "--restart", fmt::format("unreadable line \"{}\"", line));
    }
    d.container = container != 0;
    mapped.push_back(d);
  }
  return mapped;
}

// The tail of every restart with particles: the solid field as it was at the checkpoint, for
// the disks of the bed as restored, its cells those computed where solid_mapped.csv says (not
// where the disks are now).
void restoreSolidField(const fs::path& checkpoint, const std::vector<lbm::Disk>& disks, lbm::SolidField& solids) {
  const std::vector<lbm::Disk> mapped = readMappedDisks(checkpoint);
  if (mapped.size() != disks.size()) {
    throw InputError(checkpoint.string(), "--restart",
                     fmt::format("solid_mapped.csv has {} disks, the bed {}", mapped.size(), disks.size()));
  }
  solids.restore(mapped, disks);
}

// A coupled restart: LIGGGHTS after the deck must be where it was when it wrote the file: at
// the same DEM step (state.json's dem_step), with the bed of particles.csv (written with 17
// digits, so equality is exact). Anything else means the deck did not read ${restart_file},
// or changed the bed after it. Collective; throws InputError.
void checkRestoredDem(const fs::path& checkpoint, const std::vector<Particle>& bed, long long demStep,
                      const std::string& deck, MPI_Comm comm) {
  std::string error;
  long long saved = -1;
  if (isRoot(comm)) {
    try {
      std::ifstream in(checkpoint / "state.json");
      saved = nlohmann::json::parse(in).at("dem_step").get<long long>();
    } catch (const std::exception& e) {
      error = fmt::format("state.json: no dem_step, LIGGGHTS' step at the checkpoint ({})", e.what());
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(checkpoint.string(), "--restart", error);
  MPI_Bcast(&saved, 1, MPI_LONG_LONG, 0, comm);
  const std::string hint = fmt::format(
      "with restarting = 1 the deck ({}) must read the checkpoint's state with `read_restart ${{restart_file}}` "
      "instead of creating its box and atoms, and then run no DEM steps and change no atom (liggghts_inputs/README.md)",
      deck);
  if (demStep != saved) {
    throw InputError(checkpoint.string(), "--restart",
                     fmt::format("LIGGGHTS is at DEM step {} after the deck, the checkpoint's LIGGGHTS was at step {}: {}",
                                 demStep, saved, hint));
  }
  std::vector<Particle> kept;
  if (fs::exists(checkpoint / "particles.csv")) kept = readParticleFile((checkpoint / "particles.csv").string());
  if (kept.size() != bed.size()) {
    throw InputError(checkpoint.string(), "--restart",
                     fmt::format("LIGGGHTS holds {} particles after the deck, particles.csv {}: {}", bed.size(), kept.size(), hint));
  }
  for (std::size_t k = 0; k < bed.size(); ++k) {
    const Particle &a = bed[k], &b = kept[k];
    if (a.id != b.id || a.x != b.x || a.y != b.y || a.radius != b.radius || a.vx != b.vx || a.vy != b.vy ||
        a.omega != b.omega) {
      throw InputError(checkpoint.string(), "--restart", fmt::format(
          "particle {} after the deck: id {}, centre ({:.17g}, {:.17g}) m, r {:.17g} m, v ({:.17g}, {:.17g}) m/s, "
          "omega {:.17g} rad/s; particles.csv: id {}, ({:.17g}, {:.17g}), {:.17g}, ({:.17g}, {:.17g}), {:.17g}: {}",
          k + 1, a.id, a.x, a.y, a.radius, a.vx, a.vy, a.omega, b.id, b.x, b.y, b.radius, b.vx, b.vy, b.omega, hint));
    }
  }
}

}  // namespace

void Simulation::writeCheckpoint(const fs::path& outDir) const {
  const MPI_Comm comm = decomposition_->comm();
  const bool root = isRoot(comm);
  const long step = solver_->stepCount();
  const fs::path done = outDir / fmt::format("checkpoint_{:08d}", step);
  const fs::path tmp = outDir / fmt::format("checkpoint_{:08d}.tmp", step);
  std::string error;
  if (root) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    fs::create_directories(tmp, ec);
    if (ec) error = fmt::format("cannot create {}: {}", tmp.string(), ec.message());
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw std::runtime_error(error);

  std::vector<double> f;
  solver_->populations(f);
  const std::vector<double> previous = velocityPairs(loop_.previous), half = velocityPairs(loop_.half);
  io::CheckpointContents c;
  c.arrays.push_back({"populations", lbm::d2q9::Q, f.data(), "lattice units"});
  if (!loop_.previous.ux.empty()) c.arrays.push_back({"previous_velocity", 2, previous.data(), "lattice units"});
  if (!loop_.half.ux.empty()) c.arrays.push_back({"half_velocity", 2, half.data(), "lattice units"});
  c.numbers = {{"step", double(step)},
               {"time", step * units_.dt()},
               {"dx", units_.dx()},
               {"tau", units_.tau()},
               {"nu", units_.nu()},
               {"flux_error", loop_.fluxError},
               {"pressure_updates", loop_.pressureUpdates},
               {"residual", loop_.residual},
               {"mass_start", loop_.massStart},
               {"particles", double(particles_.size())},
               {"packing_count", double(packingReport_.count)},
               {"packing_porosity_contact", packingReport_.porosityContact},
               {"packing_porosity_hydraulic", packingReport_.porosityHydraulic},
               {"packing_scale", packingReport_.scale}};
  for (lbm::Side side : lbm::allSides) {
    const lbm::SideCondition& sc = solver_->parameters().sides[int(side)];
    const std::string name = lbm::sideName(side);
    c.numbers["side_" + name + "_density"] = sc.density;
    c.numbers["side_" + name + "_velocity_x"] = sc.velocity[0];
    c.numbers["side_" + name + "_velocity_y"] = sc.velocity[1];
  }
  c.texts = {{"case", toToml(config_)}, {"case_file", config_.sourceFile}};
  const io::GridGeometry grid{config_.domain.nx, config_.domain.ny, config_.domain.dx};
  io::writeCheckpointFile(comm, tmp / "lattice.h5", grid, decomposition_->local(), c);

  // The DEM's own state: LIGGGHTS writes its restart file (collective; a prescribed bed has
  // none). It re-initialises LIGGGHTS, which then goes on as a run started from the file
  // would (LiggghtsEngine::writeRestart).
  const auto* liggghts = dynamic_cast<const LiggghtsEngine*>(engine_.get());
  const bool demRestart = engine_ && engine_->writeRestart((tmp / "liggghts.restart").string());

  if (root) {
    try {
      if (!particles_.empty()) writeParticleFile((tmp / "particles.csv").string(), particles_);
      if (solids_) {
        std::string text = "# lbdem: where each disk was when its cells were last computed (lattice units)\nx,y,r,container\n";
        for (const lbm::Disk& d : solids_->mappedDisks()) {
          text += fmt::format("{:.17g},{:.17g},{:.17g},{}\n", d.x, d.y, d.r, d.container ? 1 : 0);
        }
        writeAtomically(tmp / "solid_mapped.csv", text);
      }
      nlohmann::json state = {{"format", kCheckpointFormat},
                          {"step", step},
                          {"time_s", step * units_.dt()},
                          {"case", config_.sourceFile},
                          {"ranks", decomposition_->size()},
                          {"files", {"lattice.h5", "particles.csv", "solid_mapped.csv"}}};
      if (demRestart) {
        state["files"].push_back("liggghts.restart");
        state["dem_substeps"] = demSubSteps_;
        if (liggghts) state["dem_step"] = liggghts->step();  // LIGGGHTS' step counter
      }
      writeAtomically(tmp / "state.json", state.dump(2) + "\n");
      std::error_code ec;
      fs::remove_all(done, ec);
      fs::rename(tmp, done, ec);
      if (ec) throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", tmp.string(), done.string(), ec.message()));
      // Keep the two newest complete checkpoints.
      std::vector<fs::path> all;
      for (const auto& entry : fs::directory_iterator(outDir)) {
        const std::string n = entry.path().filename().string();
        if (entry.is_directory() && n.rfind("checkpoint_", 0) == 0 && entry.path().extension() != ".tmp" &&
            fs::is_regular_file(entry.path() / "state.json") && fs::is_regular_file(entry.path() / "lattice.h5")) {
          all.push_back(entry.path());
        }
      }
      std::sort(all.begin(), all.end());
      for (std::size_t k = 0; k + 2 < all.size(); ++k) fs::remove_all(all[k], ec);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw std::runtime_error("checkpoint: " + error);
}

fs::path Simulation::findCheckpoint(const fs::path& from) const {
  const MPI_Comm comm = decomposition_->comm();
  std::string found, error;
  if (isRoot(comm)) {
    auto complete = [](const fs::path& p) {
      return fs::is_regular_file(p / "state.json") && fs::is_regular_file(p / "lattice.h5");
    };
    if (!fs::is_directory(from)) {
      error = "no such folder";
    } else if (complete(from)) {
      found = from.string();
    } else if (fs::exists(from / "state.json") || fs::exists(from / "lattice.h5") ||
               from.filename().string().rfind("checkpoint_", 0) == 0) {
      error = fmt::format("an incomplete checkpoint: {} is missing (a run killed while writing it?)",
                          fs::exists(from / "state.json") ? "lattice.h5" : "state.json");
    } else {
      std::vector<fs::path> all;
      for (const auto& entry : fs::directory_iterator(from)) {
        const std::string n = entry.path().filename().string();
        if (entry.is_directory() && n.rfind("checkpoint_", 0) == 0 && entry.path().extension() != ".tmp") {
          all.push_back(entry.path());
        }
      }
      std::sort(all.rbegin(), all.rend());
      for (const fs::path& p : all) {
        if (complete(p)) {
          found = p.string();
          break;
        }
      }
      if (found.empty()) {
        error = all.empty() ? "holds no checkpoint (checkpoint_<step>/ folders; write them with run.checkpoint_interval, "
                              "or they are written at the end of every run)"
                            : fmt::format("holds no complete checkpoint ({} lacks state.json or lattice.h5)",
                                          all.front().filename().string());
      }
    }
    if (error.empty()) {
      try {
        std::ifstream in(fs::path(found) / "state.json");
        const nlohmann::json state = nlohmann::json::parse(in);
        const int format = state.at("format").get<int>();
        if (format != kCheckpointFormat) {
          error = fmt::format("{}: checkpoint format {}; this lbdem reads format {}", found, format, kCheckpointFormat);
        }
      } catch (const std::exception& e) {
        error = fmt::format("{}/state.json: unreadable ({})", found, e.what());
      }
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(from.string(), "--restart", error);
  return broadcast(found, comm);
}

long Simulation::restoreCheckpoint(const fs::path& checkpoint) {
  const MPI_Comm comm = decomposition_->comm();
  const io::GridGeometry grid{config_.domain.nx, config_.domain.ny, config_.domain.dx};
  const lbm::Box& box = decomposition_->local();
  long step = 0;
  try {
    io::CheckpointReader reader(comm, checkpoint / "lattice.h5", grid, box);
    for (const auto& [name, value] : {std::pair<const char*, double>{"dx", units_.dx()},
                                      {"tau", units_.tau()},
                                      {"nu", units_.nu()}}) {
      const double stored = reader.number(name);
      if (std::abs(stored - value) > 1e-12 * std::abs(value)) {
        throw InputError(checkpoint.string(), "--restart",
                         fmt::format("the checkpoint has {} = {:.10g} (lattice units for tau), the case {:.10g}: a "
                                     "checkpoint of another case", name, stored, value));
      }
    }
    if ((reader.number("particles") > 0) != bool(solids_)) {
      throw InputError(checkpoint.string(), "--restart",
                       solids_ ? "the case has particles, the checkpoint none" : "the checkpoint has particles, the case none");
    }
    step = long(reader.number("step"));
    solver_->restorePopulations(reader.array("populations", lbm::d2q9::Q), step);
    for (lbm::Side side : lbm::allSides) {
      lbm::SideCondition sc = solver_->parameters().sides[int(side)];
      const std::string name = lbm::sideName(side);
      sc.density = reader.number("side_" + name + "_density");
      sc.velocity = {reader.number("side_" + name + "_velocity_x"), reader.number("side_" + name + "_velocity_y")};
      solver_->setSide(side, sc);
    }
    loop_.fluxError = reader.number("flux_error");
    loop_.pressureUpdates = int(reader.number("pressure_updates"));
    loop_.residual = reader.number("residual");
    loop_.massStart = reader.number("mass_start");
    loop_.previous = {};
    loop_.half = {};
    if (reader.hasArray("previous_velocity")) {
      setVelocityPairs(loop_.previous, box.nx, box.ny, reader.array("previous_velocity", 2));
    }
    if (reader.hasArray("half_velocity")) setVelocityPairs(loop_.half, box.nx, box.ny, reader.array("half_velocity", 2));
    packingReport_.count = std::size_t(reader.number("packing_count"));
    packingReport_.porosityContact = reader.number("packing_porosity_contact");
    packingReport_.porosityHydraulic = reader.number("packing_porosity_hydraulic");
    packingReport_.scale = reader.number("packing_scale");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(checkpoint.string(), "--restart", e.what());
  }

  // The particles: a packed bed from the checkpoint's particle file; a prescribed bed moved on
  // by its formula; then the solid field as it was (the positions its cells were computed at).
  // A run coupled to LIGGGHTS goes on in run(), which starts LIGGGHTS from the checkpoint's
  // liggghts.restart (its log belongs in the output folder) and then does the same.
  if (!solids_) return step;
  if (!config_.dem.deck.empty()) {
    if (!fs::is_regular_file(checkpoint / "liggghts.restart")) {
      throw InputError(checkpoint.string(), "--restart",
                       "no liggghts.restart: the checkpoint holds no state of LIGGGHTS (written by an lbdem "
                       "that did not save it), so a run coupled to LIGGGHTS (dem.deck) cannot continue from it");
    }
    return step;
  }
  if (!config_.packing.source.empty()) {
    fileParticles_ = readParticleFile((checkpoint / "particles.csv").string());
    engine_ = std::make_unique<PrescribedEngine>(fileParticles_, units_.dt(), false);
  } else if (engine_) {
    engine_->advance(int(step) * demSubSteps_);
  }
  gatherParticles();
  setDisksFromParticles();
  restoreSolidField(checkpoint, disks_, *solids_);
  return step;
}

}  // namespace lbdem::coupling
