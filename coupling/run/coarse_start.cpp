#include "coarse_start.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "coupler.h"
#include "engine_factory.h"
#include "health_check.h"
#include "irrigation.h"
#include "lattice_setup.h"
#include "mpi_text.h"
#include "progress.h"
#include "signal_guard.h"
#include "steady_check.h"

namespace lbdem::coupling {

namespace {

// Linear interpolation along one axis from n coarse nodes to the 2n fine ones: fine node i (its
// centre at (i + 1/2) dx) sits at coarse coordinate (i - 1/2) / 2, between coarse nodes lo and
// hi with weight w on hi. Beyond the outermost coarse centres (the first and last fine node of a
// closed axis) the line through the two outermost nodes is extended (w = -1/4 or 5/4), which
// puts the node next to a no-slip wall at half the speed of its coarse neighbour, as a linear
// profile has it; a periodic axis wraps.
struct Stencil {
  int lo, hi;
  double w;
};
Stencil stencil(int i, int n, bool periodic) {
  const double at = 0.5 * (i - 0.5);
  const int lo = int(std::floor(at));
  if (periodic) return {(lo + n) % n, (lo + 1) % n, at - lo};
  const int first = std::clamp(lo, 0, n - 2);
  return {first, first + 1, at - first};
}

// The fine block's value of a coarse global field (x fastest, then y, then z).
class Interpolation {
 public:
  Interpolation(const lbm::Decomposition& coarse, const lbm::Decomposition& fine) {
    const lbm::Box& b = fine.local();
    const int start[3] = {b.x0, b.y0, b.z0}, count[3] = {b.nx, b.ny, b.nz};
    for (int axis = 0; axis < fine.dimension(); ++axis) {
      n_[axis] = coarse.globalSize(axis);
      for (int i = 0; i < count[axis]; ++i) {
        axes_[axis].push_back(stencil(start[axis] + i, n_[axis], coarse.periodicAxis(axis)));
      }
    }
    if (fine.dimension() == 2) axes_[2] = {{0, 0, 0.0}};
  }

  void apply(const std::vector<double>& global, std::vector<double>& out) const {
    const std::size_t nx = std::size_t(n_[0]), nxy = nx * std::size_t(n_[1]);
    std::size_t k = 0;
    for (const Stencil& z : axes_[2]) {
      for (const Stencil& y : axes_[1]) {
        const std::size_t rows[4] = {z.lo * nxy + y.lo * nx, z.lo * nxy + y.hi * nx,
                                     z.hi * nxy + y.lo * nx, z.hi * nxy + y.hi * nx};
        const double weights[4] = {(1 - z.w) * (1 - y.w), (1 - z.w) * y.w, z.w * (1 - y.w),
                                   z.w * y.w};
        for (const Stencil& x : axes_[0]) {
          double v = 0.0;
          for (int r = 0; r < 4; ++r) {
            v += weights[r] * ((1 - x.w) * global[rows[r] + x.lo] + x.w * global[rows[r] + x.hi]);
          }
          out[k++] = v;
        }
      }
    }
  }

 private:
  int n_[3] = {1, 1, 1};
  std::vector<Stencil> axes_[3];
};

// Every rank's copy of a coarse field (collective over the coarse decomposition).
std::vector<double> everywhere(const lbm::Decomposition& d, const std::vector<double>& local) {
  std::vector<double> global = d.gather(local);
  global.resize(std::size_t(d.globalCells()));
  MPI_Bcast(global.data(), int(global.size()), MPI_DOUBLE, 0, d.comm());
  return global;
}

}  // namespace

lbm::MacroscopicFields interpolateFlow(const CaseConfig& coarse, const lbm::Decomposition& from,
                                       const lbm::MacroscopicFields& flow, const CaseConfig& fine,
                                       const lbm::Decomposition& to) {
  const lbm::Box& box = to.local();
  lbm::MacroscopicFields f;
  f.resize(box.nx, box.ny, box.nz);
  const Interpolation interpolate(from, to);
  const lbm::Units &cu = coarse.units, &fu = fine.units;
  interpolate.apply(everywhere(from, flow.rho), f.rho);
  for (double& rho : f.rho) rho = fu.pressureToLatticeDensity(cu.pressureToSI(rho));
  std::vector<double>* fine3[3] = {&f.ux, &f.uy, &f.uz};
  const std::vector<double>* coarse3[3] = {&flow.ux, &flow.uy, &flow.uz};
  for (int a = 0; a < fine.domain.dimension; ++a) {
    interpolate.apply(everywhere(from, *coarse3[a]), *fine3[a]);
    for (double& u : *fine3[a]) u = fu.velocityToLattice(cu.velocityToSI(u));
  }
  return f;
}

CaseConfig coarserCase(const CaseConfig& fine) {
  CaseConfig c = fine;
  c.domain.dx = 2.0 * fine.domain.dx;
  c.domain.nx = fine.domain.nx / 2;
  c.domain.ny = fine.domain.ny / 2;
  if (fine.domain.threeD()) c.domain.nz = fine.domain.nz / 2;
  c.fluid.nu = fine.units.nu();
  c.fluid.tau = fine.units.tau();
  c.fluid.dt.reset();
  c.units = lbm::Units::fromInput({c.domain.dx, fine.fluid.rho, c.fluid.nu, {}, c.fluid.tau});
  c.run.coarseLevels = std::max(0, fine.run.coarseLevels.value_or(1) - 1);
  c.tracer.enabled = false;
  return c;
}

CoarseStart startFromCoarse(const CaseConfig& fine, const std::vector<Particle>& bed,
                            lbm::FluidSolver& solver, ThreadGovernor& governor, bool print) {
  const auto began = std::chrono::steady_clock::now();
  const CaseConfig c = coarserCase(fine);
  const MPI_Comm comm = solver.decomposition().comm();
  std::unique_ptr<lbm::Decomposition> decomposition;
  try {
    decomposition = makeDecomposition(c, comm);
  } catch (const InputError& e) {
    throw InputError(fine.sourceFile, "run.coarse_levels",
                     fmt::format("{}: the coarse start's lattice of {} nodes does not split over "
                                 "these ranks ({}); set it to 0",
                                 *fine.run.coarseLevels, c.domain.sizeText(), e.what()));
  }
  Irrigation irrigation(c);
  lbm::FluidParameters p = fluidParameters(c);
  if (irrigation.active()) p.sides[int(irrigation.inlet())] = irrigation.startingInlet(bed);
  const std::unique_ptr<lbm::FluidSolver> coarse = allocateSolver(*decomposition, p);
  if (!coarse) {
    throw RunFailure(fmt::format(
        "{}: cannot allocate the coarse start's lattice of {} nodes (out of memory); set "
        "run.coarse_levels = 0",
        fine.sourceFile, c.domain.sizeText()));
  }
  initialiseFluid(c, *decomposition, *coarse);
  Coupler coupler(c, *coarse);
  if (!bed.empty()) coupler.attach(makeEngine(c, comm, bed, {}));

  CoarseStart r;
  if (*c.run.coarseLevels > 0) {
    const CoarseStart below = startFromCoarse(c, bed, *coarse, governor, print);
    r.coarserSteps = below.steps + below.coarserSteps;
    r.levels = below.levels;
    r.signal = below.signal;
  }
  ++r.levels;
  r.nx = c.domain.nx;
  r.ny = c.domain.ny;
  r.nz = c.domain.nz;
  r.dx = c.domain.dx;

  const long last = lastStep(c);
  if (print) {
    fmt::print("coarse start: {} nodes at dx = {:.6g} m, dt = {:.6g} s, up to {} steps\n",
               c.domain.sizeText(), c.domain.dx, c.units.dt(), last);
    std::fflush(stdout);
  }
  SteadyCheck steady(c, *coarse, coupler, irrigation);
  HealthCheck health(c, *coarse, [&] {
    return fmt::format(
        "nothing is written of the coarse start's lattice of {} nodes (run.coarse_levels = 0 "
        "starts from rest)",
        c.domain.sizeText());
  });
  Progress progress(double(c.domain.cells()), last, c.units.dt(), c.run.progressInterval, print);
  while (!r.signal && coarse->stepCount() < last) {
    const auto t0 = std::chrono::steady_clock::now();
    coupler.step();
    progress.stepping(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const long step = coarse->stepCount();
    governor.afterStep();
    health.afterStep(step);
    irrigation.afterStep(step, *coarse);
    steady.afterStep(step);
    if (steady.converged()) break;
    r.signal = SignalGuard::received(comm);
    progress.afterStep(step, steady.residual());
  }
  health.check();
  r.steps = coarse->stepCount();
  r.converged = steady.converged();
  r.residual = steady.residual();
  if (irrigation.controlled()) {
    r.inletPressure =
        c.units.pressureToSI(coarse->parameters().sides[int(irrigation.inlet())].density);
  }
  // The fine lattice at the equilibrium of the coarse flow (the moments its next collision would
  // use), the controlled inlet at the coarse inlet's pressure.
  lbm::MacroscopicFields flow;
  coarse->computeMoments(flow);
  solver.initialiseEquilibrium(
      interpolateFlow(c, *decomposition, flow, fine, solver.decomposition()));
  if (irrigation.controlled()) {
    lbm::SideCondition in = solver.parameters().sides[int(irrigation.inlet())];
    in.density = fine.units.pressureToLatticeDensity(r.inletPressure);
    solver.setSide(irrigation.inlet(), in);
  }
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  if (print) {
    fmt::print(
        "coarse start: {} after {} steps (residual {:.3g}), {:.1f} s of wall time; the {} "
        "lattice starts from its flow\n",
        r.converged ? "steady" : "not steady", r.steps, r.residual, r.wallSeconds,
        fine.domain.sizeText());
    std::fflush(stdout);
  }
  return r;
}

}  // namespace lbdem::coupling
