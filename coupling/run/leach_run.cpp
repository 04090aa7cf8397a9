#include "leach_run.h"

#include <fmt/format.h>
#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "bed_builder.h"
#include "block_slabs.h"
#include "choices.h"
#include "field_output.h"
#include "flow_statistics.h"
#include "grade_spread.h"
#include "health_check.h"
#include "output_folder.h"
#include "particle_output.h"
#include "signal_guard.h"
#include "thread_governor.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

constexpr double kSecondsPerDay = 86400.0;
// Nodes the fastest pore speed crosses per solute step: the default step's, and the most a given
// leach.time_step may take. The tracer's default is 0.1 (its fronts); a steady field needs fewer
// steps to settle the longer the step, and the scheme's equilibrium stays positive to 0.3 (the
// backward population w (1 - u / cs2) + u^2 / 2 of D2Q5 and D3Q7): the column's first leach step
// moved by ... from 0.1 to 0.25 (docs/verification.md).
constexpr double kCrossing = 0.25, kMostCrossing = 0.3;
// A shrinking particle whose hydraulic radius falls below this many nodes (the smallest disk or
// sphere the bed check lets the fluid resolve) leaves the bed with the effluent, as fines.
constexpr double kFinesCells = 2.0;

// The time step and the grid Peclet numbers (the same on every rank: `fastest` is a global
// maximum). Throws InputError naming the key.
// settled: the flow of a bed the DEM settled since the leach began (a shrinking particle's), whose
// pore speeds have grown: its grid Peclet number above the limit is a warning on stderr (rank 0),
// not a refusal, the leach being under way.
double chooseTimeStep(const CaseConfig& c, double fastest, LeachResult& r, bool settled,
                      bool root) {
  const auto& l = c.leach;
  const double dx = c.domain.dx, flowDt = c.units.dt();
  const double dt = l.timeStep.value_or(fastest > 0.0 ? kCrossing / fastest * flowDt : flowDt);
  const double speed = c.units.velocityToSI(fastest);
  for (const auto& [key, d] : {std::pair{"reagent_diffusivity", *l.reagentDiffusivity},
                               {"product_diffusivity", *l.productDiffusivity}}) {
    const double peclet = speed * dx / d;
    r.gridPeclet = std::max(r.gridPeclet, peclet);
    if (peclet <= l.maxGridPeclet) continue;
    if (settled) {
      if (root) {
        fmt::print(stderr,
                   "lbdem: warning: leach.{}: {} m^2/s: the settled bed's largest pore speed "
                   "{:.3g} m/s raises its grid Peclet number to {:.3g}, above "
                   "leach.max_grid_peclet = {:g} (fronts may overshoot; {:.3g} m^2/s would "
                   "resolve them)\n",
                   key, d, speed, peclet, l.maxGridPeclet, speed * dx / l.maxGridPeclet);
      }
      continue;
    }
    throw InputError(
        c.sourceFile, fmt::format("leach.{}", key),
        fmt::format("{} m^2/s is not resolved by this lattice: its grid Peclet number (largest "
                    "pore speed {:.3g} m/s x dx / D) is {:.3g}, above leach.max_grid_peclet = "
                    "{:g} (the fronts would overshoot: docs/verification.md); the smallest "
                    "diffusivity this dx resolves is {:.3g} m^2/s, or refine domain.dx to {:.3g} m",
                    d, speed, peclet, l.maxGridPeclet, speed * dx / l.maxGridPeclet,
                    dx * l.maxGridPeclet / peclet));
  }
  const double crossing = fastest * dt / flowDt;
  if (l.timeStep && crossing > kMostCrossing) {
    throw InputError(c.sourceFile, "leach.time_step",
                     fmt::format("{} s: the largest pore speed would cross {:.3g} nodes per "
                                 "solute step (at most {:g}); use at most {:.3g} s",
                                 dt, crossing, kMostCrossing, kMostCrossing / fastest * flowDt));
  }
  return dt;
}

leach::LeachingLaw leachingLaw(const CaseConfig& c) {
  const auto& l = c.leach;
  leach::MineralProperties m;
  m.molarDensity = l.molarDensityValue();
  m.stoichiometry = l.stoichiometry;
  m.rateConstant = *l.rateConstant;
  m.shellDiffusivity = l.shellDiffusivity.value_or(0.0);
  return leach::LeachingLaw(c.domain.threeD() ? leach::Geometry::Sphere : leach::Geometry::Cylinder,
                            l.model == LeachModel::ShrinkingCore
                                ? leach::ParticleModel::ShrinkingCore
                                : leach::ParticleModel::ShrinkingParticle,
                            m);
}

std::string csvHeader(const CaseConfig& c) {
  const bool threeD = c.domain.threeD();
  const char* amount = threeD ? "mol" : "mol per metre of depth";
  return fmt::format(
      "# lbdem leach: each row a quasi-steady step's end; the effluent's concentrations are "
      "flow-weighted over the {} side (the step's steady fields, mol/m^3); amounts in {} since "
      "the start (reagent_consumed = reagent_in - reagent_out); {}\n"
      "time_s,time_days,extraction,effluent_product_mol_per_m3,effluent_reagent_mol_per_m3,"
      "reagent_in_mol,reagent_out_mol,reagent_consumed_mol,product_out_mol,mineral_dissolved_mol,"
      "porosity,permeability_m2,bed_height_m,solute_steps,particles,mineral_in_fines_mol\n",
      lbm::sideName(lbm::Side(int(*c.leach.side) ^ 1)), amount,
      c.leach.model == LeachModel::ShrinkingParticle
          ? "porosity, permeability, bed height and particles are the bed's once the DEM has "
            "settled it after the step and the flow is solved again on it; the particles that "
            "shrank below 2 nodes of hydraulic radius left it as fines, with the mineral they "
            "held (not dissolved)"
          : "porosity, permeability and bed height are the bed's, which a shrinking core keeps");
}

std::string csvRow(const leach::LeachPoint& p, const LeachResult& r, std::size_t particles) {
  return fmt::format(
      "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},"
      "{:.6g},{:.6g},{},{},{:.9g}\n",
      p.time, p.time / kSecondsPerDay, p.extraction, p.effluentProduct, p.effluentReagent,
      p.reagentIn, p.reagentOut, p.reagentIn - p.reagentOut, p.productOut, p.mineralDissolved,
      r.porosity, r.permeability, r.bedHeight, p.solveSteps, particles, r.finesMineral);
}

// The bed's figures the curve reports beside the leach: its height (the particles' extent along
// the flow), its porosity (of the contact radii, packing.h) and the flow's pressure drop.
void bedFigures(const CaseConfig& c, const lbm::Decomposition& d, lbm::FluidSolver& solver,
                const lbm::SolidField* solids, const std::vector<Particle>& bed, LeachResult& r) {
  const lbm::Side inlet = *c.leach.side, outlet = lbm::Side(int(inlet) ^ 1);
  const FlowStatistics flow = flowStatistics(c, d, solver, solids);
  r.pressureDrop = flow.sidePressure[std::size_t(inlet)] - flow.sidePressure[std::size_t(outlet)];
  const int axis = lbm::axisOf(outlet);
  double low = 0.0, high = 0.0;
  for (std::size_t k = 0; k < bed.size(); ++k) {
    const Particle& p = bed[k];
    const double at = axis == 0 ? p.x : axis == 1 ? p.y : p.z;
    low = k == 0 ? at - p.radius : std::min(low, at - p.radius);
    high = k == 0 ? at + p.radius : std::max(high, at + p.radius);
  }
  r.bedHeight = high - low;
}

// A settling bed's figures in a checkpoint's leach (LeachProgress::settling), and back: the one
// place that orders them.
std::vector<double> settlingFigures(const LeachResult& r) {
  return {double(r.fines),     r.finesMineral,   double(r.resettles), r.startPorosity,
          r.startPermeability, r.startBedHeight, r.initialMineral};
}
void restoreSettlingFigures(const std::vector<double>& b, LeachResult& r) {
  if (b.size() != 7) throw RunFailure("the leach's checkpoint: no settling bed's figures");
  r.fines = long(b[0]);
  r.finesMineral = b[1];
  r.resettles = long(b[2]);
  r.startPorosity = b[3];
  r.startPermeability = b[4];
  r.startBedHeight = b[5];
  r.initialMineral = b[6];
}

// The nodes of this block the fluid saw as solid (eps >= 1/2) that no leaching particle covers
// (the column's wall: no particle takes up reagent through a link from it), into walls; returns
// the fastest speed (lattice units) of this block's nodes that neither covers.
template <int D>
double wallsAndFastest(const lbm::Box& box, const std::vector<leach::LatticeParticle>& particles,
                       const lbm::SolidField* solids, const std::array<std::vector<double>, D>& u,
                       std::vector<std::uint8_t>& walls) {
  const std::size_t nodes = std::size_t(box.cells());
  const std::vector<double> eps =
      solids ? solids->fractionField() : std::vector<double>(nodes, 0.0);
  std::vector<std::uint8_t> covered(nodes, 0);
  for (const auto& p : particles) {
    const int lo[3] = {int(std::floor(p.x - p.r)), int(std::floor(p.y - p.r)),
                       D == 3 ? int(std::floor(p.z - p.r)) : 0};
    const int hi[3] = {int(std::ceil(p.x + p.r)), int(std::ceil(p.y + p.r)),
                       D == 3 ? int(std::ceil(p.z + p.r)) : 0};
    for (int z = std::max(lo[2], box.z0); z <= std::min(hi[2], box.z0 + box.nz - 1); ++z) {
      for (int y = std::max(lo[1], box.y0); y <= std::min(hi[1], box.y0 + box.ny - 1); ++y) {
        for (int x = std::max(lo[0], box.x0); x <= std::min(hi[0], box.x0 + box.nx - 1); ++x) {
          const double dz = D == 3 ? z - p.z : 0.0;
          if ((x - p.x) * (x - p.x) + (y - p.y) * (y - p.y) + dz * dz > p.r * p.r) continue;
          covered[std::size_t((x - box.x0) + box.nx * ((y - box.y0) + box.ny * (z - box.z0)))] = 1;
        }
      }
    }
  }
  walls.assign(nodes, 0);
  double fastest = 0.0;
  for (std::size_t k = 0; k < nodes; ++k) {
    walls[k] = eps[k] >= 0.5 && !covered[k];
    if (eps[k] >= 0.5 || covered[k]) continue;
    double uu = 0.0;
    for (int a = 0; a < D; ++a) uu += u[std::size_t(a)][k] * u[std::size_t(a)][k];
    fastest = std::max(fastest, std::sqrt(uu));
  }
  return fastest;
}

template <class L>
std::optional<LeachResult> run(const CaseConfig& c, const lbm::Decomposition& d,
                               lbm::FluidSolver& solver, const lbm::SolidField* solids,
                               std::vector<Particle> bed, LeachResult r, const fs::path& out,
                               bool print, const LeachCheckpoints& checkpoints,
                               const SettleBed& settle, int& signal) {
  constexpr int D = L::D;
  const auto& l = c.leach;
  const MPI_Comm comm = d.comm();
  const lbm::Box& box = d.local();
  const double dx = c.domain.dx, flowDt = c.units.dt();
  const std::size_t nodes = std::size_t(box.cells());
  const auto wallStart = std::chrono::steady_clock::now();
  const double rh = c.particles.hydraulicRadiusRatio;
  const leach::LeachingLaw law = leachingLaw(c);
  r.molarDensity = law.mineral().molarDensity;
  const lbm::Side inlet = *l.side, outlet = lbm::Side(int(inlet) ^ 1);
  std::array<lbm::TransportSide, lbm::kSides> sides{};
  for (int s = 0; s < 2 * D; ++s) {
    if (c.sides[std::size_t(s)].type == lbm::BoundaryType::Periodic)
      sides[std::size_t(s)].type = lbm::TransportSideType::Periodic;
  }
  sides[int(inlet)] = {lbm::TransportSideType::Concentration, *l.reagentConcentration};
  sides[int(outlet)].type = lbm::TransportSideType::Outflow;
  // The team as the flow's (thread_governor.h): an automatic one leaves a core that another
  // process keeps busy; nothing the leach computes depends on the team.
  ThreadGovernor governor(omp_get_max_threads(), chooseTeam(c.parallel.threads, comm).automatic);

  // The leach on the flow of now and the bed (every particle, SI, by id) with its particles'
  // states: the frozen flow on this block, read a slab at a time; the particles as the solute
  // lattice sees them (global node coordinates: node i's centre is at (i + 1/2) dx, the radius
  // the state's), and the nodes they cover; the solid the fluid saw covering the rest (the
  // column's wall) is the walls'.
  std::optional<leach::QuasiSteadyLeach<L>> leach;
  auto start = [&](const std::vector<Particle>& particlesNow,
                   std::vector<leach::LeachingParticle> states) {
    std::array<std::vector<double>, D> u = blockVelocity<D>(solver, nodes);
    std::vector<leach::LatticeParticle> particles;
    for (std::size_t k = 0; k < particlesNow.size(); ++k) {
      const Particle& p = particlesNow[k];
      particles.push_back(
          {p.x / dx - 0.5, p.y / dx - 0.5, D == 3 ? p.z / dx - 0.5 : 0.0, states[k].radius / dx});
    }
    std::vector<std::uint8_t> walls;
    double fastest = wallsAndFastest<D>(box, particles, solids, u, walls);
    MPI_Allreduce(MPI_IN_PLACE, &fastest, 1, MPI_DOUBLE, MPI_MAX, comm);  // exact
    r.gridPeclet = 0.0;
    r.timeStep = chooseTimeStep(c, fastest, r, leach.has_value(), d.rank() == 0);
    leach::LeachSettings s;
    s.dx = dx;
    s.reagentDiffusivity = *l.reagentDiffusivity;
    s.productDiffusivity = *l.productDiffusivity;
    s.inletReagent = *l.reagentConcentration;
    s.productPerMineral = l.productPerMineral;
    s.conversionStep = l.conversionStep;
    s.steadyTolerance = l.steadyTolerance;
    s.precision = c.fluid.precision;
    if (settle) s.floorRadius = kFinesCells * dx;
    // The carrier fitted to conserve volume (conserving_carrier.h) runs faster than the flow
    // where it squeezes through a gap of a node or two (a particle on the outlet, two almost
    // touching): the step is shortened until the fitted carrier's fastest node crosses at most
    // kMostCrossing nodes per step too (a few percent shorter each time: the fit is almost linear
    // in the speed), and a given leach.time_step whose carrier does not is refused.
    for (int attempt = 0;; ++attempt) {
      s.dt = r.timeStep;
      const double toLeach = r.timeStep / flowDt;  // flow lattice velocity -> solute lattice
      std::array<std::vector<double>, D> carrier = u;
      for (auto& component : carrier)
        for (double& v : component) v *= toLeach;
      int failed = 0;
      try {
        leach.reset();
        leach.emplace(d, sides, std::move(carrier), particles, states, law, s, walls);
      } catch (const std::bad_alloc&) {
        failed = 1;
      } catch (const std::invalid_argument& e) {
        throw RunFailure(fmt::format("the leach: {}", e.what()));
      }
      MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
      if (failed) throw RunFailure("the leach: out of memory for the solute lattices");
      const double crossing = leach->carrierFit().speedAfter;
      if (crossing <= kMostCrossing) break;
      if (l.timeStep) {
        throw InputError(c.sourceFile, "leach.time_step",
                         fmt::format("{} s: the flow fitted to conserve volume on the solute's "
                                     "nodes would cross {:.3g} nodes per solute step in its "
                                     "narrowest gaps (at most {:g}); use at most {:.3g} s",
                                     *l.timeStep, crossing, kMostCrossing,
                                     0.95 * kMostCrossing / crossing * r.timeStep));
      }
      if (attempt == 5) {
        throw RunFailure(
            fmt::format("the leach: the carrier fitted to conserve volume still "
                        "crosses {:.3g} nodes per solute step at a step of {:.4g} s",
                        crossing, r.timeStep));
      }
      r.timeStep *= 0.95 * kMostCrossing / crossing;
    }
    leach->setAfterWindow([&governor] { governor.afterStep(); });
    r.carrier = leach->carrierFit();
    r.flowRate = leach->outletFlow() * std::pow(dx, D) / r.timeStep;
    r.darcyFlux = r.flowRate / crossSection(c, lbm::axisOf(outlet));
    r.permeability = r.pressureDrop > 0.0
                         ? r.darcyFlux * c.units.rho() * c.units.nu() *
                               d.globalSize(lbm::axisOf(outlet)) * dx / r.pressureDrop
                         : 0.0;
  };
  if (settle && checkpoints.resume) {
    // A settling bed's leach goes on with the particles it had, as they had shrunk.
    std::vector<leach::LeachingParticle> states;
    try {
      states = leach::QuasiSteadyLeach<L>::statesIn(checkpoints.resume->state);
    } catch (const std::invalid_argument& e) {
      throw RunFailure(fmt::format("the leach's checkpoint: {}", e.what()));
    }
    if (states.size() != bed.size()) {
      throw RunFailure(fmt::format("the leach's checkpoint: {} particles leaching, the bed {}",
                                   states.size(), bed.size()));
    }
    start(bed, std::move(states));
  } else {
    std::vector<leach::LeachingParticle> states;
    // A spread of grades gives each particle its own molar density about the case's.
    for (const Particle& p : bed) {
      const double own =
          l.gradeSpread > 0.0
              ? r.molarDensity * leach::gradeFactor(l.gradeSpread, std::uint64_t(l.gradeSeed), p.id)
              : 0.0;
      states.push_back(leach::LeachingLaw::fresh(rh * p.radius, own));
    }
    start(bed, std::move(states));
  }
  r.initialMineral = leach->initialMineral();
  r.startPorosity = r.porosity;
  r.startPermeability = r.permeability;
  r.startBedHeight = r.bedHeight;

  // Outputs: the curve (rank 0), the species' fields and the particles' conversion.
  const bool root = d.rank() == 0;
  std::string csv = csvHeader(c) + csvRow(leach->point(), r, bed.size());
  io::GridGeometry grid{c.domain.nx, c.domain.ny, dx};
  grid.nz = c.domain.nz;
  std::unique_ptr<io::VtkSeries> vtk;
  std::unique_ptr<io::Hdf5Fields> hdf5;
  std::unique_ptr<io::ParticleSeries> particleSeries;
  if (c.output.vtk) vtk = std::make_unique<io::VtkSeries>(comm, out, "leach", grid, box);
  if (c.output.hdf5) hdf5 = std::make_unique<io::Hdf5Fields>(comm, out, "leach", grid, box);
  if (root && (c.output.vtk || c.output.hdf5)) {
    particleSeries = std::make_unique<io::ParticleSeries>(out, "leach_particles", D);
  }
  auto snapshot = [&](long step) {
    const std::vector<double> reagent = leach->reagentField(), product = leach->productField();
    const std::vector<io::CellField> fields = {{"reagent", 1, reagent.data(), "mol/m^3"},
                                               {"product", 1, product.data(), "mol/m^3"}};
    const double time = leach->point().time;
    if (vtk) vtk->write(step, time, fields);
    if (hdf5) {
      hdf5->write(step, time, fields,
                  {{"leach_time_step", r.timeStep}, {"extraction", leach->point().extraction}});
    }
    if (!particleSeries) return;
    std::vector<io::ParticleRow> rows;
    std::vector<io::ParticleScalar> extra = {{"conversion", "1", {}},
                                             {"core_radius", "m", {}},
                                             {"surface_reagent", "mol/m^3", {}},
                                             {"molar_density", "mol/m^3", {}}};
    for (std::size_t k = 0; k < bed.size(); ++k) {
      const Particle& q = bed[k];
      const leach::LeachingParticle& p = leach->particles()[k];
      io::ParticleRow row;
      row.id = q.id;
      row.x = q.x;
      row.y = q.y;
      row.z = q.z;
      row.radius = p.radius / rh;  // the contact radius as leached
      row.hydraulicRadius = p.radius;
      rows.push_back(row);
      extra[0].values.push_back(leach->law().conversion(p));
      extra[1].values.push_back(p.coreRadius);
      extra[2].values.push_back(leach->surfaceReagent()[k]);
      extra[3].values.push_back(p.molarDensity > 0.0 ? p.molarDensity : r.molarDensity);
    }
    particleSeries->write(step, time, rows, extra);
  };
  auto writeCurve = [&] {
    if (root) writeAtomically(out / "recovery.csv", csv);
  };

  // A checkpoint's leach goes on from its state: the lattices, the cores, the curve so far and
  // the snapshots' series up to its time.
  long written = 0;  // snapshots written so far
  if (const LeachProgress* resume = checkpoints.resume) {
    try {
      leach->restore(resume->state, resume->reagentPopulations, resume->productPopulations,
                     resume->counts);
    } catch (const std::invalid_argument& e) {
      throw RunFailure(fmt::format("the leach's checkpoint: {}", e.what()));
    }
    r.leachSteps = resume->step;
    r.solveSteps = resume->solveSteps;
    if (settle) {
      restoreSettlingFigures(resume->settling, r);
      r.porosity = bedPorosityOf(c, bed, 1.0);
      leach->setInitialMineral(r.initialMineral);
    }
    csv = resume->csv;
    written = resume->written;
    const double time = leach->point().time;
    if (vtk) vtk->resume(time);
    if (particleSeries) particleSeries->resume(time);
  }
  auto progress = [&] {
    LeachProgress p;
    p.step = r.leachSteps;
    p.solveSteps = r.solveSteps;
    p.population = [&](int lattice, int i, double* values) {
      (lattice == 0 ? leach->reagentLattice() : leach->productLattice()).population(i, values);
    };
    for (const auto* lattice : {&leach->reagentLattice(), &leach->productLattice()}) {
      const auto sides = lattice->sideCounts();
      const auto reactions = lattice->reactionCounts();
      p.counts.insert(p.counts.end(), sides.begin(), sides.end());
      p.counts.insert(p.counts.end(), reactions.begin(), reactions.end());
      p.counts.push_back(double(lattice->stepCount()));
    }
    p.state = leach->state();
    p.csv = csv;
    p.written = written;
    p.keys = leachKeys(c);
    if (settle) p.settling = settlingFigures(r);
    return p;
  };

  if (print && checkpoints.resume) {
    fmt::print("leach: continuing from leach step {} (t = {:.6g} days) of the checkpoint\n",
               r.leachSteps, leach->point().time / kSecondsPerDay);
    std::fflush(stdout);
  } else if (print) {
    fmt::print(
        "leach: {} of {:g} mol/m^3 at the {} side for {:.4g} days ({:.4g} s), {} particles of "
        "{:.4g} mol/m^3 mineral{} ({:.4g} mol{} in all); D = {:g} and {:g} m^2/s (grid Peclet "
        "{:.3g}), solute step {:.4g} s on {} ({} rank{}), conversion step {:g}; the flow's volume "
        "balance on the solute's nodes fitted from {:.2g} to {:.2g} of its largest speed{}\n",
        "reagent", *l.reagentConcentration, lbm::sideName(inlet), *l.duration / kSecondsPerDay,
        *l.duration, bed.size(), r.molarDensity,
        l.gradeSpread > 0.0
            ? fmt::format(
                  " on average (lognormal over the particles, coefficient of variation {:g})",
                  l.gradeSpread)
            : std::string(),
        r.initialMineral, D == 3 ? "" : "/m", *l.reagentDiffusivity, *l.productDiffusivity,
        r.gridPeclet, r.timeStep, L::name, d.size(), d.size() > 1 ? "s" : "", l.conversionStep,
        r.carrier.before, r.carrier.after,
        settle ? fmt::format("; the particles shrink, and after every leach step the DEM settles "
                             "the bed for {:g} s and the flow is solved again on it",
                             l.settleTime)
               : std::string());
    std::fflush(stdout);
  }
  writeCurve();
  auto lastPrint = std::chrono::steady_clock::now();
  const long snapshots = std::max(1L, long(l.snapshots));
  // A rest under 1e-6 of the duration (a step that a core's cap stopped just short of the end)
  // is not stepped: it would take a whole steady solve for seconds of a leach of days.
  const double end = *l.duration * (1.0 - 1e-6);
  while (leach->point().time < end) {
    leach::LeachPoint p;
    try {
      p = leach->advance(*l.duration);
    } catch (const std::invalid_argument& e) {
      // The surface sinks take more than the lattice can per step (surfaceSinks).
      throw InputError(c.sourceFile, "leach.rate_constant",
                       fmt::format("{} m/s: {} (at the solute step {:.4g} s: a smaller "
                                   "leach.time_step or rate constant lowers it in proportion)",
                                   *l.rateConstant, e.what(), r.timeStep));
    } catch (const std::runtime_error& e) {
      throw RunFailure(fmt::format("the leach: {}", e.what()));
    }
    ++r.leachSteps;
    r.solveSteps += p.solveSteps;
    const bool last = !(p.time < end);
    if (last || long(p.time / *l.duration * double(snapshots)) > written) {
      written = long(p.time / *l.duration * double(snapshots));
      snapshot(r.leachSteps);
    }
    if (settle) {
      // The particles as they have shrunk (contact radius = the leached radius / R_h); one under
      // kFinesCells of hydraulic radius (the smallest the fluid resolves, checkBed) leaves the
      // bed with the effluent as fines, with the mineral it still holds. The DEM settles the
      // rest, and the leach goes on from where it stands on the new bed's flow.
      std::vector<Particle> shrunk;
      std::vector<leach::LeachingParticle> kept;
      std::vector<double> surface;
      for (std::size_t k = 0; k < bed.size(); ++k) {
        const leach::LeachingParticle& q = leach->particles()[k];
        if (q.radius <= kFinesCells * dx * (1.0 + 1e-9)) {
          r.fines += 1;
          r.finesMineral += law.mineralHeld(q);
          continue;
        }
        Particle shrinking = bed[k];
        shrinking.radius = q.radius / rh;
        shrunk.push_back(shrinking);
        kept.push_back(q);
        surface.push_back(leach->surfaceReagent()[k]);
      }
      const leach::LeachPoint at = leach->point();
      const double span = leach->lastSpan();
      std::vector<Particle> settled = settle(shrunk, signal);
      if (settled.size() != shrunk.size()) {
        throw RunFailure(
            fmt::format("the leach: the DEM settled {} of the {} particles (the "
                        "rest left the domain)",
                        settled.size(), shrunk.size()));
      }
      bed = std::move(settled);
      r.porosity = bedPorosityOf(c, bed, 1.0);
      bedFigures(c, d, solver, solids, bed, r);
      r.resettles += 1;
      start(bed, std::move(kept));
      leach->continueFrom(at, r.initialMineral, span, surface);
    }
    csv += csvRow(p, r, bed.size());
    writeCurve();
    if (print &&
        (last ||
         std::chrono::duration<double>(std::chrono::steady_clock::now() - lastPrint).count() >
             c.run.progressInterval)) {
      lastPrint = std::chrono::steady_clock::now();
      fmt::print(
          "leach: step {:>4}  t = {:8.4g} days  extraction {:.4f}  effluent product {:.4g} and "
          "reagent {:.4g} mol/m^3  ({} solute steps){}\n",
          r.leachSteps, p.time / kSecondsPerDay, p.extraction, p.effluentProduct, p.effluentReagent,
          p.solveSteps,
          settle ? fmt::format("; bed {:.4g} m high, porosity {:.4f}, permeability {:.4g} m^2, {} "
                               "particles",
                               r.bedHeight, r.porosity, r.permeability, bed.size())
                 : std::string());
      std::fflush(stdout);
    }
    // Each leach step is a checkpoint's worth (a steady solve of both lattices, and a settling
    // bed's settling and flow); a signal stops the leach after it.
    if (checkpoints.write) checkpoints.write(progress());
    if (last || signal) break;
    signal = SignalGuard::received(comm);
    if (signal) break;
  }
  r.last = leach->point();
  const leach::LeachPoint& e = r.last;
  const double sigma = l.stoichiometry, released = l.productPerMineral * e.mineralDissolved;
  r.reagentBalance = e.reagentIn > 0.0
                         ? (e.reagentIn - e.reagentOut - sigma * e.mineralDissolved) / e.reagentIn
                         : 0.0;
  r.productBalance = released > 0.0 ? (e.productOut - e.productIn - released) / released : 0.0;
  r.wallTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  MPI_Bcast(&r.wallTime, 1, MPI_DOUBLE, 0, comm);
  return r;
}

}  // namespace

std::string leachKeys(const CaseConfig& config) { return tomlSection(config, "leach"); }

std::optional<LeachResult> runLeach(const CaseConfig& config,
                                    const lbm::Decomposition& decomposition,
                                    lbm::FluidSolver& solver, const lbm::SolidField* solids,
                                    const std::vector<Particle>& bed, double porosity,
                                    const std::filesystem::path& outDir, bool print,
                                    const LeachCheckpoints& checkpoints, const SettleBed& settle,
                                    int& signal) {
  signal = 0;
  LeachResult r;
  r.duration = *config.leach.duration;
  r.porosity = porosity;
  bedFigures(config, decomposition, solver, solids, bed, r);
  if (config.domain.threeD()) {
    return run<lbm::D3Q7>(config, decomposition, solver, solids, bed, r, outDir, print, checkpoints,
                          settle, signal);
  }
  return run<lbm::D2Q5>(config, decomposition, solver, solids, bed, r, outDir, print, checkpoints,
                        settle, signal);
}

}  // namespace lbdem::coupling
