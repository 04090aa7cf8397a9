#include "tracer_test.h"

#include <fmt/format.h>
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include "advection_diffusion.h"
#include "choices.h"
#include "flow_statistics.h"
#include "health_check.h"
#include "output_folder.h"

namespace lbdem::coupling {

namespace {

// The whole domain's lattice velocity and solid fraction on rank 0 (x + nx y), from each rank's
// block.
struct GlobalField {
  std::vector<double> ux, uy, eps;
};

GlobalField gather(const CaseConfig& c, const lbm::Decomposition& d,
                   const lbm::MacroscopicFields& m, const lbm::SolidField* solids) {
  const lbm::Box& box = d.local();
  const std::size_t n = std::size_t(box.nx) * std::size_t(box.ny);
  const std::vector<double> eps = solids ? solids->fractionField() : std::vector<double>(n, 0.0);
  std::vector<double> local(3 * n);
  for (int y = 0; y < box.ny; ++y) {
    for (int x = 0; x < box.nx; ++x) {
      const std::size_t k = std::size_t(x) + std::size_t(box.nx) * std::size_t(y);
      local[3 * k] = m.ux[m.at(x, y, 0)];
      local[3 * k + 1] = m.uy[m.at(x, y, 0)];
      local[3 * k + 2] = eps[k];
    }
  }
  int ranks = 1, rank = 0;
  MPI_Comm_size(d.comm(), &ranks);
  MPI_Comm_rank(d.comm(), &rank);
  const int mine[4] = {box.x0, box.y0, box.nx, box.ny};
  std::vector<int> boxes(rank == 0 ? 4 * std::size_t(ranks) : 0);
  MPI_Gather(mine, 4, MPI_INT, boxes.data(), 4, MPI_INT, 0, d.comm());
  std::vector<int> counts, offsets;
  std::vector<double> all;
  if (rank == 0) {
    counts.resize(std::size_t(ranks));
    offsets.resize(std::size_t(ranks));
    int total = 0;
    for (int r = 0; r < ranks; ++r) {
      counts[std::size_t(r)] = 3 * boxes[4 * std::size_t(r) + 2] * boxes[4 * std::size_t(r) + 3];
      offsets[std::size_t(r)] = total;
      total += counts[std::size_t(r)];
    }
    all.resize(std::size_t(total));
  }
  MPI_Gatherv(local.data(), int(local.size()), MPI_DOUBLE, all.data(), counts.data(),
              offsets.data(), MPI_DOUBLE, 0, d.comm());
  GlobalField g;
  if (rank != 0) return g;
  const std::size_t nx = std::size_t(c.domain.nx), size = nx * std::size_t(c.domain.ny);
  g.ux.assign(size, 0.0);
  g.uy.assign(size, 0.0);
  g.eps.assign(size, 0.0);
  for (int r = 0; r < ranks; ++r) {
    const int* b = &boxes[4 * std::size_t(r)];
    const double* v = all.data() + offsets[std::size_t(r)];
    for (int y = 0; y < b[3]; ++y) {
      for (int x = 0; x < b[2]; ++x) {
        const std::size_t k = std::size_t(x) + std::size_t(b[2]) * std::size_t(y);
        const std::size_t to = std::size_t(b[0] + x) + nx * std::size_t(b[1] + y);
        g.ux[to] = v[3 * k];
        g.uy[to] = v[3 * k + 1];
        g.eps[to] = v[3 * k + 2];
      }
    }
  }
  return g;
}

// What rank 0 found wrong, told to every rank so that all throw alike.
struct Outcome {
  int status = 0;  // 0 fine, 1 a failure of the run, 2 a bad input
  std::string key, message;
};

void share(Outcome& o, MPI_Comm comm) {
  MPI_Bcast(&o.status, 1, MPI_INT, 0, comm);
  for (std::string* s : {&o.key, &o.message}) {
    int length = int(s->size());
    MPI_Bcast(&length, 1, MPI_INT, 0, comm);
    s->resize(std::size_t(length));
    MPI_Bcast(s->data(), length, MPI_CHAR, 0, comm);
  }
}

// The test on rank 0.
TracerResult runOnRoot(const CaseConfig& c, const GlobalField& g, double outletFlux,
                       const std::filesystem::path& out, bool print, Outcome& outcome) {
  const auto& t = c.tracer;
  const int nx = c.domain.nx, ny = c.domain.ny;
  const double dx = c.domain.dx, flowDt = c.units.dt();
  TracerResult r;
  r.diffusivity = t.diffusivity;
  const std::size_t nodes = std::size_t(nx) * std::size_t(ny);
  std::vector<std::uint8_t> solid(nodes, 0);
  double fastest = 0.0, pores = 0.0;  // lattice speed of the flow; pore volume in nodes
  for (std::size_t k = 0; k < nodes; ++k) {
    solid[k] = g.eps[k] >= 0.5;
    pores += 1.0 - g.eps[k];
    if (!solid[k]) fastest = std::max(fastest, std::hypot(g.ux[k], g.uy[k]));
  }
  // Default: the step in which the fastest pore speed crosses 0.05 node.
  r.timeStep = t.timeStep.value_or(fastest > 0.0 ? 0.05 / fastest * flowDt : flowDt);
  const double toTracer = r.timeStep / flowDt;  // flow lattice velocity -> tracer lattice
  r.gridPeclet = c.units.velocityToSI(fastest) * dx / t.diffusivity;
  if (r.gridPeclet > t.maxGridPeclet) {
    outcome = {2, "tracer.diffusivity",
               fmt::format("{} m^2/s is not resolved by this lattice: its grid Peclet number "
                           "(largest pore speed {:.3g} m/s x dx / D) is {:.3g}, above "
                           "tracer.max_grid_peclet = {:g} (the fronts would overshoot: "
                           "docs/verification.md); the smallest diffusivity this dx resolves is "
                           "{:.3g} m^2/s, or refine domain.dx to {:.3g} m",
                           t.diffusivity, c.units.velocityToSI(fastest), r.gridPeclet,
                           t.maxGridPeclet, c.units.velocityToSI(fastest) * dx / t.maxGridPeclet,
                           dx * t.maxGridPeclet / r.gridPeclet)};
    return r;
  }
  if (fastest * toTracer > 0.1) {
    outcome = {2, "tracer.time_step",
               fmt::format("{} s: the largest pore speed would cross {:.3g} nodes per tracer "
                           "step (at most 0.1); use at most {:.3g} s",
                           r.timeStep, fastest * toTracer, 0.1 / fastest * flowDt)};
    return r;
  }
  lbm::TransportParameters p;
  p.diffusivity = t.diffusivity * r.timeStep / (dx * dx);
  const lbm::Side inlet = *t.side;
  const lbm::Side outlet = lbm::Side(int(inlet) ^ 1);
  for (int s = 0; s < lbm::kSides; ++s) {
    if (c.sides[std::size_t(s)].type == lbm::BoundaryType::Periodic) {
      p.sides[std::size_t(s)].type = lbm::TransportSideType::Periodic;
    }
  }
  p.sides[int(inlet)] = {lbm::TransportSideType::Concentration, t.concentration};
  p.sides[int(outlet)].type = lbm::TransportSideType::Outflow;
  lbm::AdvectionDiffusion<lbm::D2Q5> solute({nx, ny, 1}, p);
  std::array<std::vector<double>, 2> u{g.ux, g.uy};
  for (auto& component : u) {
    for (double& v : component) v *= toTracer;
  }
  solute.setVelocity(u);
  solute.setSolid(solid);
  solute.setConcentration(std::vector<double>(nodes, 0.0));

  // The outlet's volume flux per tracer step (nodes x lattice speed along the outward normal),
  // as summary.json's outlet flux counts it.
  const int axis = int(outlet) / 2;
  const double flux = outletFlux * toTracer;
  if (!(flux > 0.0)) {
    outcome = {1, "",
               fmt::format("the tracer test needs a flow out through the {} side; the "
                           "flow there is {:.3g} (lattice units)",
                           choiceName(outlet), flux)};
    return r;
  }
  r.flowRate = flux * dx * dx / r.timeStep;
  r.poreVolume = pores * dx * dx;
  r.hydraulicTime = r.poreVolume / r.flowRate;
  r.length = (axis == 0 ? nx : ny) * dx;
  r.duration = t.duration.value_or(3.0 * r.hydraulicTime);
  const long steps = std::max(1L, long(std::llround(r.duration / r.timeStep)));
  const long pulse = std::max(1L, long(std::llround(t.pulseDuration / r.timeStep)));
  const long every = std::max(1L, steps / 2000);  // samples of the curve
  if (print) {
    fmt::print(
        "tracer: {} of {:g} at the {} side, D = {:g} m^2/s (grid Peclet {:.3g}), "
        "{} steps of {:g} s; hydraulic residence time {:.4g} s\n",
        choiceName(t.injection), t.concentration, choiceName(inlet), t.diffusivity, r.gridPeclet,
        steps, r.timeStep, r.hydraulicTime);
    std::fflush(stdout);
  }
  std::vector<double> times, concentration;
  double before = 0.0;
  auto lastPrint = std::chrono::steady_clock::now();
  for (long step = 0; step < steps; ++step) {
    if (print &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - lastPrint).count() >
            c.run.progressInterval) {
      lastPrint = std::chrono::steady_clock::now();
      fmt::print("tracer: step {:>9}/{}  t = {:.6g} s\n", step, steps, step * r.timeStep);
      std::fflush(stdout);
    }
    const bool on = t.injection == TracerInjection::Step || step < pulse;
    solute.setSideConcentration(inlet, on ? t.concentration : 0.0);
    solute.step();
    if ((step + 1) % every == 0) {
      const double left = solute.outflow()[int(outlet)] - solute.inflow()[int(outlet)];
      times.push_back((step + 1 - 0.5 * every) * r.timeStep);
      concentration.push_back((left - before) / (every * flux) / t.concentration);
      before = left;
    }
  }
  // Net amounts: in through the inlet (less what diffused back out there), out through the
  // outlet (less what its zero-gradient closure let back in).
  const double in = solute.inflow()[int(inlet)] - solute.outflow()[int(inlet)];
  r.injected = in * dx * dx;
  const double left = solute.outflow()[int(outlet)] - solute.inflow()[int(outlet)];
  r.recovered = in > 0.0 ? left / in : 0.0;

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
    outcome = {1, "", error.what()};
  }
  return r;
}

}  // namespace

TracerResult runTracerTest(const CaseConfig& config, const lbm::Decomposition& decomposition,
                           const lbm::MacroscopicFields& m, const lbm::SolidField* solids,
                           const std::filesystem::path& outDir, bool print) {
  const MPI_Comm comm = decomposition.comm();
  const GlobalField g = gather(config, decomposition, m, solids);
  // The flow's outlet flux in its lattice units (the first layer of nodes, summed over ranks).
  const lbm::Side outlet = lbm::Side(int(*config.tracer.side) ^ 1);
  const double outletFlux = outwardLatticeFlux(decomposition, outlet, m);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  Outcome outcome;
  TracerResult r;
  if (rank == 0) {
    try {
      r = runOnRoot(config, g, outletFlux, outDir, print, outcome);
    } catch (const std::bad_alloc&) {
      outcome = {1, "", "the tracer test: out of memory"};
    }
  }
  share(outcome, comm);
  if (outcome.status == 2) throw InputError(config.sourceFile, outcome.key, outcome.message);
  if (outcome.status == 1) throw RunFailure(outcome.message);
  MPI_Bcast(&r, int(sizeof(TracerResult)), MPI_BYTE, 0, comm);
  return r;
}

}  // namespace lbdem::coupling
