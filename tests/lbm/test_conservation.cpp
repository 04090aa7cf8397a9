// Mass conservation: collision conserves mass, periodic streaming and resting half-way
// bounce-back walls move it without loss, so the total mass stays constant to round-off
// (each of the N node sums carries ~1e-16 relative error: 1e-12 bounds it for these sizes).
// And the decay of a shear wave, the viscosity the units promise: u = U sin(k y) exp(-nu k^2 t).
#include <gtest/gtest.h>

#include <cmath>

#include "fluid_solver.h"
#include "lattice_test_support.h"

using namespace lbdem::lbm;
using lbdem::test::perturbedState;

namespace {

constexpr EquilibriumModel kEquilibria[] = {EquilibriumModel::Compressible,
                                            EquilibriumModel::Incompressible};

double massAfter(const SideConditions& sides, std::array<bool, 2> periodic, CollisionModel model,
                 EquilibriumModel equilibrium, int steps, double* initial) {
  FluidParameters p;
  p.collision = model;
  p.equilibrium = equilibrium;
  p.tau = 0.7;
  p.sides = sides;
  Decomposition d(MPI_COMM_SELF, 40, 30, periodic);
  FluidSolver solver(d, p);
  solver.initialiseEquilibrium(perturbedState(40, 30));
  *initial = solver.totalMass();
  for (int s = 0; s < steps; ++s) solver.step();
  return solver.totalMass();
}

}  // namespace

TEST(MassConservation, PeriodicBox) {
  SideConditions sides;
  for (auto& s : sides) s.type = BoundaryType::Periodic;
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    for (EquilibriumModel e : kEquilibria) {
      double m0 = 0;
      const double m1 = massAfter(sides, {true, true}, model, e, 2000, &m0);
      EXPECT_NEAR(m1 / m0, 1.0, 1e-12);
    }
  }
}

TEST(MassConservation, ClosedBoxOfRestingWalls) {
  SideConditions sides;  // all resting walls
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    for (EquilibriumModel e : kEquilibria) {
      double m0 = 0;
      const double m1 = massAfter(sides, {false, false}, model, e, 2000, &m0);
      EXPECT_NEAR(m1 / m0, 1.0, 1e-12);
    }
  }
}

TEST(ShearWave, DecaysAtTheViscosityOfTau) {
  // u_x = U sin(2 pi y / ny) in a periodic box decays as exp(-nu k^2 t) with
  // nu = (tau - 1/2) / 3. The lattice's error in the decay rate is O((k dx)^2): at ny = 64 and
  // tau = 0.8 the measured rate is within 0.2 % of nu k^2 (and TRT within the same).
  const int nx = 4, ny = 64;
  const double tau = 0.8, nu = (tau - 0.5) / 3.0, k = 2 * M_PI / ny, u0 = 1e-3;
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    for (EquilibriumModel e : kEquilibria) {
      FluidParameters p;
      p.collision = model;
      p.equilibrium = e;
      p.tau = tau;
      for (auto& s : p.sides) s.type = BoundaryType::Periodic;
      Decomposition d(MPI_COMM_SELF, nx, ny, {true, true});
      FluidSolver solver(d, p);
      MacroscopicFields m;
      m.resize(nx, ny);
      for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) {
          m.rho[m.at(x, y)] = 1.0;
          m.ux[m.at(x, y)] = u0 * std::sin(k * y);
        }
      }
      solver.initialiseEquilibrium(m);
      auto amplitude = [&]() {
        solver.computeMoments(m);
        double a = 0;
        for (int y = 0; y < ny; ++y) a += m.ux[m.at(0, y)] * std::sin(k * y);
        return a * 2.0 / ny;
      };
      // Skip the initial transient of the non-equilibrium part, then measure over 2000 steps.
      for (int s = 0; s < 200; ++s) solver.step();
      const double a0 = amplitude();
      for (int s = 0; s < 2000; ++s) solver.step();
      const double a1 = amplitude();
      const double rate = -std::log(a1 / a0) / 2000.0;
      EXPECT_NEAR(rate / (nu * k * k), 1.0, 2e-3);
    }
  }
}
