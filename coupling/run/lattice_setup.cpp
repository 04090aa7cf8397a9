#include "lattice_setup.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <stdexcept>

namespace lbdem::coupling {

lbm::FluidParameters fluidParameters(const CaseConfig& c) {
  const lbm::Units& u = c.units;
  lbm::FluidParameters p;
  p.collision = c.fluid.collision;
  p.equilibrium = c.fluid.equilibrium;
  p.precision = c.fluid.precision;
  p.tau = u.tau();
  p.magic = c.fluid.magic;
  p.force = {u.accelerationToLattice(c.fluid.bodyAcceleration[0]),
             u.accelerationToLattice(c.fluid.bodyAcceleration[1]),
             u.accelerationToLattice(c.fluid.bodyAcceleration[2])};
  for (int s = 0; s < 2 * c.domain.dimension; ++s) {
    const SideConfig& side = c.sides[s];
    p.sides[s] = {side.type,
                  {u.velocityToLattice(side.velocity[0]), u.velocityToLattice(side.velocity[1]),
                   u.velocityToLattice(side.velocity[2])},
                  u.pressureToLatticeDensity(side.pressure),
                  side.profile};
  }
  return p;
}

std::unique_ptr<lbm::Decomposition> makeDecomposition(const CaseConfig& c, MPI_Comm comm) {
  auto periodic = [&](int axis) { return c.sides[2 * axis].type == lbm::BoundaryType::Periodic; };
  const auto& g = c.parallel.grid;
  try {
    if (c.domain.threeD()) {
      return std::make_unique<lbm::Decomposition>(
          comm, std::array<int, 3>{c.domain.nx, c.domain.ny, c.domain.nz},
          std::array<bool, 3>{periodic(0), periodic(1), periodic(2)}, g);
    }
    return std::make_unique<lbm::Decomposition>(comm, c.domain.nx, c.domain.ny,
                                                std::array<bool, 2>{periodic(0), periodic(1)},
                                                std::array<int, 2>{g[0], g[1]});
  } catch (const std::invalid_argument& e) {
    throw InputError(c.sourceFile, "parallel.grid", e.what());
  }
}

std::unique_ptr<lbm::FluidSolver> allocateSolver(const lbm::Decomposition& decomposition,
                                                 const lbm::FluidParameters& parameters) {
  std::unique_ptr<lbm::FluidSolver> solver;
  int failed = 0;
  try {
    solver = std::make_unique<lbm::FluidSolver>(decomposition, parameters);
  } catch (const std::bad_alloc&) {
    failed = 1;
  }
  MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, decomposition.comm());
  if (failed) solver.reset();
  return solver;
}

void initialiseFluid(const CaseConfig& config, const lbm::Decomposition& decomposition,
                     lbm::FluidSolver& solver) {
  const lbm::Box& box = decomposition.local();
  const auto& sides = solver.parameters().sides;
  lbm::MacroscopicFields m;
  m.resize(box.nx, box.ny, box.nz);
  const auto& v = config.fluid.initialVelocity;
  const lbm::Units& u = config.units;
  const double ux = u.velocityToLattice(v[0]), uy = u.velocityToLattice(v[1]);
  const double uz = u.velocityToLattice(v[2]);
  const int n[3] = {config.domain.nx, config.domain.ny, config.domain.nz};
  const int axes = config.domain.dimension;
  for (int z = 0; z < box.nz; ++z) {
    for (int y = 0; y < box.ny; ++y) {
      for (int x = 0; x < box.nx; ++x) {
        double rho = 1.0;
        const int global[3] = {box.x0 + x, box.y0 + y, box.z0 + z};
        for (int axis = 0; axis < axes; ++axis) {
          const auto& low = sides[2 * axis];
          const auto& high = sides[2 * axis + 1];
          if (low.type == lbm::BoundaryType::Pressure && high.type == lbm::BoundaryType::Pressure) {
            const double s = double(global[axis]) / (n[axis] - 1);
            rho += (1.0 - s) * (low.density - 1.0) + s * (high.density - 1.0);
          }
        }
        const std::size_t k = m.at(x, y, z);
        m.rho[k] = rho;
        m.ux[k] = ux;
        m.uy[k] = uy;
        if (m.threeD()) m.uz[k] = uz;
      }
    }
  }
  solver.initialiseEquilibrium(m);
}

long lastStep(const CaseConfig& config) {
  long steps = config.run.maxSteps;
  if (config.run.endTime) {
    steps = std::min(steps, long(std::ceil(*config.run.endTime / config.units.dt() - 1e-9)));
  }
  return steps;
}

}  // namespace lbdem::coupling
