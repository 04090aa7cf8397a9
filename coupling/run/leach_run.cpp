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

#include "block_slabs.h"
#include "choices.h"
#include "field_output.h"
#include "flow_statistics.h"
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

// The time step and the grid Peclet numbers (the same on every rank: `fastest` is a global
// maximum). Throws InputError naming the key.
double chooseTimeStep(const CaseConfig& c, double fastest, LeachResult& r) {
  const auto& l = c.leach;
  const double dx = c.domain.dx, flowDt = c.units.dt();
  const double dt = l.timeStep.value_or(fastest > 0.0 ? kCrossing / fastest * flowDt : flowDt);
  const double speed = c.units.velocityToSI(fastest);
  for (const auto& [key, d] : {std::pair{"reagent_diffusivity", *l.reagentDiffusivity},
                               {"product_diffusivity", *l.productDiffusivity}}) {
    const double peclet = speed * dx / d;
    r.gridPeclet = std::max(r.gridPeclet, peclet);
    if (peclet <= l.maxGridPeclet) continue;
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
      "the start (reagent_consumed = reagent_in - reagent_out); porosity, permeability and bed "
      "height are the bed's, which a shrinking core keeps\n"
      "time_s,time_days,extraction,effluent_product_mol_per_m3,effluent_reagent_mol_per_m3,"
      "reagent_in_mol,reagent_out_mol,reagent_consumed_mol,product_out_mol,mineral_dissolved_mol,"
      "porosity,permeability_m2,bed_height_m,solute_steps\n",
      lbm::sideName(lbm::Side(int(*c.leach.side) ^ 1)), amount);
}

std::string csvRow(const leach::LeachPoint& p, const LeachResult& r) {
  return fmt::format(
      "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},"
      "{:.6g},{:.6g},{}\n",
      p.time, p.time / kSecondsPerDay, p.extraction, p.effluentProduct, p.effluentReagent,
      p.reagentIn, p.reagentOut, p.reagentIn - p.reagentOut, p.productOut, p.mineralDissolved,
      r.porosity, r.permeability, r.bedHeight, p.solveSteps);
}

template <class L>
std::optional<LeachResult> run(const CaseConfig& c, const lbm::Decomposition& d,
                               lbm::FluidSolver& solver, const lbm::SolidField* solids,
                               const std::vector<Particle>& bed, LeachResult r, const fs::path& out,
                               bool print, const LeachCheckpoints& checkpoints, int& signal) {
  constexpr int D = L::D;
  const auto& l = c.leach;
  const MPI_Comm comm = d.comm();
  const lbm::Box& box = d.local();
  const double dx = c.domain.dx, flowDt = c.units.dt();
  const std::size_t nodes = std::size_t(box.cells());
  const auto wallStart = std::chrono::steady_clock::now();

  // The frozen flow on this block, read a slab at a time.
  std::array<std::vector<double>, D> u = blockVelocity<D>(solver, nodes);
  // The particles as the solute lattice sees them (global node coordinates: node i's centre is
  // at (i + 1/2) dx), and the nodes they cover; the solid the fluid saw covering the rest (the
  // column's wall) is the walls'.
  const double rh = c.particles.hydraulicRadiusRatio;
  std::vector<leach::LatticeParticle> particles;
  std::vector<leach::LeachingParticle> states;
  for (const Particle& p : bed) {
    particles.push_back(
        {p.x / dx - 0.5, p.y / dx - 0.5, D == 3 ? p.z / dx - 0.5 : 0.0, rh * p.radius / dx});
    states.push_back(leach::LeachingLaw::fresh(rh * p.radius));
  }
  std::vector<std::uint8_t> walls(nodes, 0);
  double fastest = 0.0;
  {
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
            covered[std::size_t((x - box.x0) + box.nx * ((y - box.y0) + box.ny * (z - box.z0)))] =
                1;
          }
        }
      }
    }
    for (std::size_t k = 0; k < nodes; ++k) {
      walls[k] = eps[k] >= 0.5 && !covered[k];
      if (eps[k] >= 0.5 || covered[k]) continue;
      double uu = 0.0;
      for (int a = 0; a < D; ++a) uu += u[std::size_t(a)][k] * u[std::size_t(a)][k];
      fastest = std::max(fastest, std::sqrt(uu));
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, &fastest, 1, MPI_DOUBLE, MPI_MAX, comm);  // exact
  r.timeStep = chooseTimeStep(c, fastest, r);
  const double toLeach = r.timeStep / flowDt;  // flow lattice velocity -> solute lattice
  for (auto& component : u)
    for (double& v : component) v *= toLeach;

  const lbm::Side inlet = *l.side, outlet = lbm::Side(int(inlet) ^ 1);
  std::array<lbm::TransportSide, lbm::kSides> sides{};
  for (int s = 0; s < 2 * D; ++s) {
    if (c.sides[std::size_t(s)].type == lbm::BoundaryType::Periodic)
      sides[std::size_t(s)].type = lbm::TransportSideType::Periodic;
  }
  sides[int(inlet)] = {lbm::TransportSideType::Concentration, *l.reagentConcentration};
  sides[int(outlet)].type = lbm::TransportSideType::Outflow;
  leach::LeachSettings s;
  s.dx = dx;
  s.dt = r.timeStep;
  s.reagentDiffusivity = *l.reagentDiffusivity;
  s.productDiffusivity = *l.productDiffusivity;
  s.inletReagent = *l.reagentConcentration;
  s.productPerMineral = l.productPerMineral;
  s.conversionStep = l.conversionStep;
  s.steadyTolerance = l.steadyTolerance;
  s.precision = c.fluid.precision;
  const leach::LeachingLaw law = leachingLaw(c);
  r.molarDensity = law.mineral().molarDensity;
  std::optional<leach::QuasiSteadyLeach<L>> leach;
  int failed = 0;
  try {
    leach.emplace(d, sides, std::move(u), std::move(particles), std::move(states), law, s, walls);
  } catch (const std::bad_alloc&) {
    failed = 1;
  } catch (const std::invalid_argument& e) {
    throw RunFailure(fmt::format("the leach: {}", e.what()));
  }
  MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
  if (failed) throw RunFailure("the leach: out of memory for the solute lattices");
  // The team as the flow's (thread_governor.h): an automatic one leaves a core that another
  // process keeps busy; nothing the leach computes depends on the team.
  ThreadGovernor governor(omp_get_max_threads(), chooseTeam(c.parallel.threads, comm).automatic);
  leach->setAfterWindow([&governor] { governor.afterStep(); });
  r.initialMineral = leach->initialMineral();
  r.carrier = leach->carrierFit();
  r.flowRate = leach->outletFlow() * std::pow(dx, D) / r.timeStep;
  r.darcyFlux = r.flowRate / crossSection(c, lbm::axisOf(outlet));
  r.permeability = r.pressureDrop > 0.0
                       ? r.darcyFlux * c.units.rho() * c.units.nu() *
                             d.globalSize(lbm::axisOf(outlet)) * dx / r.pressureDrop
                       : 0.0;

  // Outputs: the curve (rank 0), the species' fields and the particles' conversion.
  const bool root = d.rank() == 0;
  std::string csv = csvHeader(c) + csvRow(leach->point(), r);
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
    std::vector<io::ParticleScalar> extra = {
        {"conversion", "1", {}}, {"core_radius", "m", {}}, {"surface_reagent", "mol/m^3", {}}};
    for (std::size_t k = 0; k < bed.size(); ++k) {
      const Particle& q = bed[k];
      const leach::LeachingParticle& p = leach->particles()[k];
      io::ParticleRow row;
      row.id = q.id;
      row.x = q.x;
      row.y = q.y;
      row.z = q.z;
      row.radius = q.radius;
      row.hydraulicRadius = p.radius;
      rows.push_back(row);
      extra[0].values.push_back(leach->law().conversion(p));
      extra[1].values.push_back(p.coreRadius);
      extra[2].values.push_back(leach->surfaceReagent()[k]);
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
    return p;
  };

  if (print && checkpoints.resume) {
    fmt::print("leach: continuing from leach step {} (t = {:.6g} days) of the checkpoint\n",
               r.leachSteps, leach->point().time / kSecondsPerDay);
    std::fflush(stdout);
  } else if (print) {
    fmt::print(
        "leach: {} of {:g} mol/m^3 at the {} side for {:.4g} days ({:.4g} s), {} particles of "
        "{:.4g} mol/m^3 mineral ({:.4g} mol{} in all); D = {:g} and {:g} m^2/s (grid Peclet "
        "{:.3g}), solute step {:.4g} s on {} ({} rank{}), conversion step {:g}; the flow's volume "
        "balance on the solute's nodes fitted from {:.2g} to {:.2g} of its largest speed\n",
        "reagent", *l.reagentConcentration, lbm::sideName(inlet), *l.duration / kSecondsPerDay,
        *l.duration, bed.size(), r.molarDensity, r.initialMineral, D == 3 ? "" : "/m",
        *l.reagentDiffusivity, *l.productDiffusivity, r.gridPeclet, r.timeStep, L::name, d.size(),
        d.size() > 1 ? "s" : "", l.conversionStep, r.carrier.before, r.carrier.after);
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
    csv += csvRow(p, r);
    writeCurve();
    const bool last = !(p.time < end);
    if (last || long(p.time / *l.duration * double(snapshots)) > written) {
      written = long(p.time / *l.duration * double(snapshots));
      snapshot(r.leachSteps);
    }
    if (print &&
        (last ||
         std::chrono::duration<double>(std::chrono::steady_clock::now() - lastPrint).count() >
             c.run.progressInterval)) {
      lastPrint = std::chrono::steady_clock::now();
      fmt::print(
          "leach: step {:>4}  t = {:8.4g} days  extraction {:.4f}  effluent product {:.4g} and "
          "reagent {:.4g} mol/m^3  ({} solute steps)\n",
          r.leachSteps, p.time / kSecondsPerDay, p.extraction, p.effluentProduct, p.effluentReagent,
          p.solveSteps);
      std::fflush(stdout);
    }
    // Each leach step is a checkpoint's worth (a steady solve of both lattices); a signal stops
    // the leach after it.
    if (checkpoints.write) checkpoints.write(progress());
    if (last) break;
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
                                    const LeachCheckpoints& checkpoints, int& signal) {
  signal = 0;
  LeachResult r;
  r.duration = *config.leach.duration;
  r.porosity = porosity;
  const lbm::Side inlet = *config.leach.side, outlet = lbm::Side(int(inlet) ^ 1);
  const FlowStatistics flow = flowStatistics(config, decomposition, solver, solids);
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
  if (config.domain.threeD()) {
    return run<lbm::D3Q7>(config, decomposition, solver, solids, bed, r, outDir, print, checkpoints,
                          signal);
  }
  return run<lbm::D2Q5>(config, decomposition, solver, solids, bed, r, outDir, print, checkpoints,
                        signal);
}

}  // namespace lbdem::coupling
