#include "tracer_test.h"

#include <fmt/format.h>
#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "advection_diffusion.h"
#include "block_slabs.h"
#include "choices.h"
#include "field_output.h"
#include "flow_statistics.h"
#include "health_check.h"
#include "output_folder.h"
#include "signal_guard.h"
#include "thread_governor.h"
#include "transport_exchange.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

// What rank 0 found wrong, told to every rank so that all throw alike.
struct Outcome {
  int status = 0;  // 0 fine, 1 a failure of the run
  std::string message;
};

void share(Outcome& o, MPI_Comm comm) {
  MPI_Bcast(&o.status, 1, MPI_INT, 0, comm);
  int length = int(o.message.size());
  MPI_Bcast(&length, 1, MPI_INT, 0, comm);
  o.message.resize(std::size_t(length));
  MPI_Bcast(o.message.data(), length, MPI_CHAR, 0, comm);
}

// A value every rank must hold alike (the loop counts follow from it): rank 0's.
double same(double v, MPI_Comm comm) {
  MPI_Bcast(&v, 1, MPI_DOUBLE, 0, comm);
  return v;
}

double sum(double v, MPI_Comm comm) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, comm);
  return v;
}

// Nodes the fastest pore speed crosses per tracer step: the default step's, and the most a
// given tracer.time_step may take (coupling/case/case_validate.cpp assumes the same default).
constexpr double kDefaultCrossing = 0.1;

// The time step, the grid Peclet number and their limits (the same on every rank: `fastest` is a
// global maximum). Throws InputError naming the key.
void chooseTimeStep(const CaseConfig& c, double fastest, TracerResult& r) {
  const auto& t = c.tracer;
  const double dx = c.domain.dx, flowDt = c.units.dt();
  // Default: the step in which the fastest pore speed crosses 0.1 node, the most a given step may
  // (the flow is frozen, so the solute's step is not the flow's). The grid Peclet number does not
  // depend on it; at one Peclet number the lattice's diffusivity and speed both grow with the
  // step, and so do its time-discretisation errors: the column's breakthrough (grid Peclet 8)
  // moved by +0.018 % in mean residence time, -0.006 % in the ADE's Peclet number and -0.002 % in
  // the mobile fraction from 0.05 node per step to 0.1, +0.08 % in the mean at 0.2, +0.31 % at 0.4.
  r.timeStep = t.timeStep.value_or(fastest > 0.0 ? kDefaultCrossing / fastest * flowDt : flowDt);
  r.gridPeclet = c.units.velocityToSI(fastest) * dx / t.diffusivity;
  if (r.gridPeclet > t.maxGridPeclet) {
    throw InputError(
        c.sourceFile, "tracer.diffusivity",
        fmt::format("{} m^2/s is not resolved by this lattice: its grid Peclet number (largest "
                    "pore speed {:.3g} m/s x dx / D) is {:.3g}, above tracer.max_grid_peclet = "
                    "{:g} (the fronts would overshoot: docs/verification.md); the smallest "
                    "diffusivity this dx resolves is {:.3g} m^2/s, or refine domain.dx to {:.3g} m",
                    t.diffusivity, c.units.velocityToSI(fastest), r.gridPeclet, t.maxGridPeclet,
                    c.units.velocityToSI(fastest) * dx / t.maxGridPeclet,
                    dx * t.maxGridPeclet / r.gridPeclet));
  }
  const double crossing = fastest * r.timeStep / flowDt;
  if (t.timeStep && crossing > kDefaultCrossing) {
    throw InputError(c.sourceFile, "tracer.time_step",
                     fmt::format("{} s: the largest pore speed would cross {:.3g} nodes per "
                                 "tracer step (at most 0.1); use at most {:.3g} s",
                                 r.timeStep, crossing, 0.1 / fastest * flowDt));
  }
}

// E(t), its moments and the fits from the sampled curve, and breakthrough.csv (rank 0).
void analyse(const CaseConfig& c, lbm::Side outlet, long pulse, const std::vector<double>& times,
             const std::vector<double>& concentration, const fs::path& out, TracerResult& r,
             Outcome& outcome) {
  const auto& t = c.tracer;
  // E(t): a pulse's curve over its area; a step's, the derivative of F = C / C_0.
  std::vector<double> e(concentration.size(), 0.0);
  if (t.injection == TracerInjection::Pulse) {
    const double area = curveMoments(times, concentration).area;
    for (std::size_t k = 0; k < e.size(); ++k) e[k] = concentration[k] / area;
  } else {
    for (std::size_t k = 0; k < e.size(); ++k) {
      const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(e.size() - 1, k + 1);
      e[k] = b > a ? (concentration[b] - concentration[a]) / (times[b] - times[a]) : 0.0;
    }
  }
  if (times.size() >= 8) {
    r.moments = curveMoments(times, e);
    if (t.injection == TracerInjection::Pulse) {
      // The response to a pulse of length T is E convolved with it: its mean is later by T / 2,
      // its variance larger by T^2 / 12.
      const double length = double(pulse) * r.timeStep;
      r.moments.mean -= 0.5 * length;
      r.moments.variance -= length * length / 12.0;
    }
    r.advectionDispersion = fitAdvectionDispersion(times, e);
    r.mobileImmobile = fitMobileImmobile(times, e);
    r.dispersion = r.length * r.length / (r.advectionDispersion.peclet * r.advectionDispersion.tau);
    const ModelFit& mim = r.mobileImmobile;
    if (std::isfinite(mim.residual) && mim.mobileFraction < 0.999) {
      r.exchangeRate = mim.omega * r.darcyFlux / r.length;
    }
  }
  std::ostringstream csv;
  csv << "# lbdem tracer test: the flux-weighted concentration leaving through the "
      << choiceName(outlet) << " side, relative to tracer.concentration, and E(t) [1/s]\n"
      << "time_s,outlet_concentration,E_per_s\n";
  for (std::size_t k = 0; k < times.size(); ++k) {
    csv << fmt::format("{:.9g},{:.9g},{:.9g}\n", times[k], concentration[k], e[k]);
  }
  try {
    writeAtomically(out / "breakthrough.csv", csv.str());
  } catch (const std::exception& error) {
    outcome = {1, error.what()};
  }
}

// The test on the solute lattice L (D2Q5 in 2D, D3Q7 in 3D), each rank its own block.
template <class L>
std::optional<TracerResult> run(const CaseConfig& c, const lbm::Decomposition& d,
                                lbm::FluidSolver& solver, const lbm::SolidField* solids,
                                double outletFlux, const fs::path& out, bool print,
                                const TracerCheckpoints& checkpoints, int& signal) {
  constexpr int D = L::D;
  const auto& t = c.tracer;
  const MPI_Comm comm = d.comm();
  const lbm::Box& box = d.local();
  const double dx = c.domain.dx, flowDt = c.units.dt();
  const std::size_t nodes = std::size_t(box.cells());

  // The frozen flow on this block, read a slab at a time (no field of the moments is kept):
  // its velocity, and the nodes covered to eps >= 1/2, which are solid.
  std::array<std::vector<double>, D> u = blockVelocity<D>(solver, nodes);
  std::vector<std::uint8_t> solid(nodes, 0);
  // Lattice speed of the flow; pore volume in nodes, sum (1 - eps), and the solute's own, the
  // nodes below eps 1/2.
  double fastest = 0.0, pores = 0.0, solutePores = 0.0;
  {
    const std::vector<double> eps =
        solids ? solids->fractionField() : std::vector<double>(nodes, 0.0);
    for (std::size_t k = 0; k < nodes; ++k) {
      solid[k] = eps[k] >= 0.5;
      pores += 1.0 - eps[k];
      solutePores += solid[k] ? 0.0 : 1.0;
      double uu = 0.0;
      for (int a = 0; a < D; ++a) uu += u[std::size_t(a)][k] * u[std::size_t(a)][k];
      if (!solid[k]) fastest = std::max(fastest, std::sqrt(uu));
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, &fastest, 1, MPI_DOUBLE, MPI_MAX, comm);
  pores = same(sum(pores, comm), comm);
  solutePores = same(sum(solutePores, comm), comm);
  outletFlux = same(outletFlux, comm);

  TracerResult r;
  r.diffusivity = t.diffusivity;
  chooseTimeStep(c, fastest, r);
  const double toTracer = r.timeStep / flowDt;  // flow lattice velocity -> tracer lattice
  const lbm::Side inlet = *t.side;
  const lbm::Side outlet = lbm::Side(int(inlet) ^ 1);
  // The outlet's volume flux per tracer step (nodes x lattice speed along the outward normal),
  // as summary.json's outlet flux counts it.
  const double flux = outletFlux * toTracer;
  if (!(flux > 0.0)) {
    throw RunFailure(
        fmt::format("the tracer test needs a flow out through the {} side; the "
                    "flow there is {:.3g} (lattice units)",
                    choiceName(outlet), flux));
  }
  const double cell = std::pow(dx, D);  // a node's volume (area per unit depth in 2D)
  r.flowRate = flux * cell / r.timeStep;
  r.poreVolume = pores * cell;
  r.solutePoreVolume = solutePores * cell;
  r.hydraulicTime = r.poreVolume / r.flowRate;
  r.length = d.globalSize(lbm::axisOf(outlet)) * dx;
  r.darcyFlux = r.flowRate / crossSection(c, lbm::axisOf(outlet));
  r.duration = t.duration.value_or(3.0 * r.hydraulicTime);
  if (!(r.duration / r.timeStep <= 1e11)) {
    throw InputError(c.sourceFile, t.duration ? "tracer.duration" : "tracer.time_step",
                     fmt::format("{:g} s of tracer time in steps of {:g} s is {:.3g} steps, more "
                                 "than the 1e11 a run can take",
                                 r.duration, r.timeStep, r.duration / r.timeStep));
  }
  const long steps = std::max(1L, long(std::llround(r.duration / r.timeStep)));
  if (t.duration && steps < 2) {  // check refuses what it can see; the flow's step shows here
    throw InputError(c.sourceFile, "tracer.duration",
                     fmt::format("{} s is under two tracer steps of {:.6g} s (the fastest pore "
                                 "speed crossing 0.1 node; the breakthrough curve needs two "
                                 "samples): use at least {:.6g} s",
                                 *t.duration, r.timeStep, 2.0 * r.timeStep));
  }
  const long pulse = std::max(1L, long(std::llround(t.pulseDuration / r.timeStep)));
  const long every = std::max(1L, steps / 2000);  // samples of the curve
  // Snapshot k of n at the first step at or past k steps / n, the last at the end (n = 0: that
  // one only).
  const long snapshots = std::max(1L, long(t.snapshots));
  const long checkpointEvery =
      checkpoints.interval > 0.0
          ? std::max(1L, long(std::llround(checkpoints.interval / r.timeStep)))
          : 0;

  lbm::TransportParameters p;
  p.diffusivity = t.diffusivity * r.timeStep / (dx * dx);
  p.precision = c.fluid.precision;  // the solute's populations stored as the fluid's are
  if (d.touches(inlet))
    p.sides[int(inlet)] = {lbm::TransportSideType::Concentration, t.concentration};
  if (d.touches(outlet)) p.sides[int(outlet)].type = lbm::TransportSideType::Outflow;
  lbm::markNeighbourSides(d, p.sides);  // the faces between blocks, periodic axes included
  std::optional<lbm::AdvectionDiffusion<L>> solute;
  int failed = 0;
  try {
    solute.emplace(std::array<int, 3>{box.nx, box.ny, box.nz}, p);
    for (auto& component : u)
      for (double& v : component) v *= toTracer;
    solute->setVelocity(std::move(u));
    solute->setSolid(solid);
  } catch (const std::bad_alloc&) {
    failed = 1;
  }
  MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
  if (failed) throw RunFailure("the tracer test: out of memory for the solute lattice");
  lbm::TransportExchange<L> exchange(d);
  exchange.shareSolid(*solute);
  std::vector<double> times, concentration;
  double before = 0.0;
  long first = 0;  // the first step to take
  if (const TracerProgress* resume = checkpoints.resume) {
    solute->restore(resume->populations, resume->counts, resume->step);
    times = resume->times;
    concentration = resume->concentration;
    before = resume->before;
    first = resume->step;
  }
  // The state a checkpoint keeps after `done` steps.
  auto progress = [&](long done) {
    TracerProgress p;
    p.step = done;
    p.population = [&solute](int i, double* values) { solute->population(i, values); };
    p.counts = solute->sideCounts();
    p.times = times;
    p.concentration = concentration;
    p.before = before;
    p.keys = tracerKeys(c);
    return p;
  };

  // The concentration fields (tracer.pvd / tracer_<step>.h5), time since the injection began.
  io::GridGeometry grid{c.domain.nx, c.domain.ny, dx};
  grid.nz = c.domain.nz;
  std::unique_ptr<io::VtkSeries> vtk;
  std::unique_ptr<io::Hdf5Fields> hdf5;
  if (c.output.vtk) {
    vtk = std::make_unique<io::VtkSeries>(comm, out, "tracer", grid, box);
    if (first > 0) vtk->resume(double(first) * r.timeStep);
  }
  if (c.output.hdf5) hdf5 = std::make_unique<io::Hdf5Fields>(comm, out, "tracer", grid, box);
  std::vector<double> field;
  auto snapshot = [&](long step) {
    field = solute->concentration();
    const std::vector<io::CellField> fields = {
        {"concentration", 1, field.data(), "as tracer.concentration"}};
    const double time = double(step) * r.timeStep;
    if (vtk) vtk->write(step, time, fields);
    if (hdf5) {
      hdf5->write(step, time, fields,
                  {{"tracer_time_step", r.timeStep}, {"diffusivity", t.diffusivity}});
    }
  };

  if (print) {
    fmt::print(
        "tracer: {} of {:g} at the {} side, D = {:g} m^2/s (grid Peclet {:.3g}), {} steps of "
        "{:g} s on {} ({} rank{}); hydraulic residence time {:.4g} s\n",
        choiceName(t.injection), t.concentration, choiceName(inlet), t.diffusivity, r.gridPeclet,
        steps, r.timeStep, L::name, d.size(), d.size() > 1 ? "s" : "", r.hydraulicTime);
    if (first > 0) {
      fmt::print("tracer: continuing from step {} (t = {:.6g} s) of the checkpoint\n", first,
                 double(first) * r.timeStep);
    }
    std::fflush(stdout);
  }
  // The team as the flow's (thread_governor.h): an automatic one leaves a core that another
  // process keeps busy (the column's tracer, 173 000 steps, took 3.5 minutes on a team of 2
  // beside other processes, where one thread takes about 30 s); nothing the test computes
  // depends on the team.
  ThreadGovernor governor(omp_get_max_threads(), chooseTeam(c.parallel.threads, comm).automatic);
  times.reserve(std::size_t(steps / every));
  concentration.reserve(std::size_t(steps / every));
  auto lastPrint = std::chrono::steady_clock::now();
  for (long step = first; step < steps; ++step) {
    if (print &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - lastPrint).count() >
            c.run.progressInterval) {
      lastPrint = std::chrono::steady_clock::now();
      fmt::print("tracer: step {:>9}/{}  t = {:.6g} s\n", step, steps, step * r.timeStep);
      std::fflush(stdout);
    }
    const bool on = t.injection == TracerInjection::Step || step < pulse;
    solute->setSideConcentration(inlet, on ? t.concentration : 0.0);
    exchange.step(*solute);
    governor.afterStep();
    if ((step + 1) % every == 0) {
      const double left = sum(solute->outflow()[int(outlet)] - solute->inflow()[int(outlet)], comm);
      times.push_back((step + 1 - 0.5 * every) * r.timeStep);
      concentration.push_back((left - before) / (every * flux) / t.concentration);
      before = left;
    }
    if ((step + 1) * snapshots / steps != step * snapshots / steps) snapshot(step + 1);
    // A signal stops the test after its step (as it stops the flow), with a checkpoint.
    const long done = step + 1;
    if (done == steps) break;
    signal = SignalGuard::received(comm);
    if (signal) {
      if (checkpoints.write) checkpoints.write(progress(done));
      return std::nullopt;
    }
    if (checkpoints.write && checkpointEvery > 0 && done % checkpointEvery == 0) {
      checkpoints.write(progress(done));
    }
  }
  // The test's end is kept too: a restart from it has nothing left to step.
  if (checkpoints.write && first < steps) checkpoints.write(progress(steps));
  // Net amounts: in through the inlet (less what diffused back out there), out through the
  // outlet (less what its zero-gradient closure let back in).
  const double in = sum(solute->inflow()[int(inlet)] - solute->outflow()[int(inlet)], comm);
  const double left = sum(solute->outflow()[int(outlet)] - solute->inflow()[int(outlet)], comm);
  r.injected = in * cell;
  r.recovered = in > 0.0 ? left / in : 0.0;

  Outcome outcome;
  if (d.rank() == 0) {
    try {
      analyse(c, outlet, pulse, times, concentration, out, r, outcome);
    } catch (const std::bad_alloc&) {
      outcome = {1, "the tracer test: out of memory"};
    }
  }
  share(outcome, comm);
  if (outcome.status == 1) throw RunFailure(outcome.message);
  MPI_Bcast(&r, int(sizeof(TracerResult)), MPI_BYTE, 0, comm);
  return r;
}

}  // namespace

std::string tracerKeys(const CaseConfig& config) { return tomlSection(config, "tracer"); }

std::optional<TracerResult> runTracerTest(const CaseConfig& config,
                                          const lbm::Decomposition& decomposition,
                                          lbm::FluidSolver& solver, const lbm::SolidField* solids,
                                          const std::filesystem::path& outDir, bool print,
                                          const TracerCheckpoints& checkpoints, int& signal) {
  signal = 0;
  // The flow's outlet flux in its lattice units (the first layer of nodes, summed over ranks).
  const lbm::Side outlet = lbm::Side(int(*config.tracer.side) ^ 1);
  lbm::MacroscopicFields layer;
  solver.computeMoments(layer, sideLayer(decomposition, outlet));
  const double outletFlux = outwardLatticeFlux(decomposition, outlet, layer);
  if (config.domain.threeD()) {
    return run<lbm::D3Q7>(config, decomposition, solver, solids, outletFlux, outDir, print,
                          checkpoints, signal);
  }
  return run<lbm::D2Q5>(config, decomposition, solver, solids, outletFlux, outDir, print,
                        checkpoints, signal);
}

}  // namespace lbdem::coupling
