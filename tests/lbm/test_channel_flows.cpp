// Analytic channel flows with half-way bounce-back walls at y = 0 and y = H = ny (node j at
// y = j + 1/2, lattice units):
//   Poiseuille by body force F:  u(y) = F / (2 rho nu) y (H - y)
//   Poiseuille by pressure drop: the same with F = -dp/dx, dp = c_s^2 (rho_out - rho_in) over the
//                                (nx - 1) links between the two Zou-He node columns
//   Couette, top wall at U:      u(y) = U y / H (exact on the lattice: linear profiles carry no
//                                bounce-back slip error)
// Accuracy is checked by the convergence order over three resolutions in diffusive scaling
// (tau fixed, the physical problem fixed), where BGK's bounce-back error is O(dx^2) (He, Zou,
// Luo & Dembo 1997); and by TRT with Lambda = 3/16, for which bounce-back Poiseuille is exact
// (Ginzburg & d'Humieres 2003).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "flow_benchmarks.h"
#include "fluid_solver.h"

using namespace lbdem::lbm;
using namespace lbdem::test;

TEST(PoiseuilleBodyForce, BgkConvergesAtSecondOrder) {
  const double tau = 0.8;
  const double e16 = bodyForcePoiseuilleError(16, CollisionModel::Bgk, tau);
  const double e32 = bodyForcePoiseuilleError(32, CollisionModel::Bgk, tau);
  const double e64 = bodyForcePoiseuilleError(64, CollisionModel::Bgk, tau);
  RecordProperty("error_16", std::to_string(e16));
  RecordProperty("error_64", std::to_string(e64));
  std::printf("BGK body-force Poiseuille, tau = %.2f: L2 errors %.3e %.3e %.3e, orders %.3f %.3f\n",
              tau, e16, e32, e64, order(e16, e32), order(e32, e64));
  // Second order: each halving of dx divides the error by 4 (order 2 +- 0.1).
  EXPECT_NEAR(order(e16, e32), 2.0, 0.1);
  EXPECT_NEAR(order(e32, e64), 2.0, 0.1);
  // And the error is that of a wall offset of order dx^2: below 1 % at 16 nodes.
  EXPECT_LT(e16, 1e-2);
}

TEST(PoiseuilleBodyForce, TrtWithMagicThreeSixteenthsIsExact) {
  // Exact whatever tau: the bounce-back wall sits mid-link for Lambda = 3/16. Round-off over
  // the steady-state iterations leaves about 1e-12.
  for (double tau : {0.6, 0.8, 1.5}) {
    EXPECT_LT(bodyForcePoiseuilleError(16, CollisionModel::Trt, tau), 1e-10) << "tau " << tau;
  }
}

TEST(PoiseuillePressure, ZouHeBgkConvergesAtSecondOrder) {
  const double tau = 0.8;
  const double e8 = pressurePoiseuilleError(8, tau);
  const double e16 = pressurePoiseuilleError(16, tau);
  const double e32 = pressurePoiseuilleError(32, tau);
  std::printf(
      "BGK Zou-He pressure Poiseuille, tau = %.2f: L2 errors %.3e %.3e %.3e, orders %.3f %.3f\n",
      tau, e8, e16, e32, order(e8, e16), order(e16, e32));
  EXPECT_GT(order(e8, e16), 1.8);
  EXPECT_GT(order(e16, e32), 1.8);
  // At 32 nodes: BGK's bounce-back slip (7e-4, the body-force test's error at 32 nodes) plus
  // the compressibility error 3 u_max^2 ~ 2e-4.
  EXPECT_LT(e32, 1.5e-3);
}

// Pressure-driven Poiseuille with a large density drop (4 %, so the weakly compressible error
// is plain): TRT with Lambda = 3/16 (bounce-back exact for the parabola), ny = 16, nx = 2 ny.
// Steady mass balance makes j = sum c f the same at every column. With the standard
// equilibrium j = rho u, so u grows along the channel as 1/rho (by the drop, 4 %); with He &
// Luo's incompressible one j = rho0 u, so u is the same parabola at every column, the one of
// the pressure gradient c_s^2 drop / (nx - 1).
TEST(PoiseuillePressure, IncompressibleEquilibriumKeepsTheParabolaAlongTheChannel) {
  const int ny = 16, nx = 2 * ny;
  const double tau = 0.8, drop = 0.04;
  const std::vector<double> exact = parabola(ny, pressurePeak(nx, ny, tau, drop));
  for (EquilibriumModel e : {EquilibriumModel::Compressible, EquilibriumModel::Incompressible}) {
    const bool incompressible = e == EquilibriumModel::Incompressible;
    FluidParameters p;
    p.collision = CollisionModel::Trt;
    p.equilibrium = e;
    p.tau = tau;
    p.sides = pressureChannel(drop);
    Decomposition d(MPI_COMM_SELF, nx, ny, {false, false});
    FluidSolver solver(d, p);
    steadyColumn(solver, nx / 2, 400L * nx * nx);
    MacroscopicFields m;
    solver.computeMoments(m);
    std::vector<double> first(ny), last(ny), middle(ny);
    for (int y = 0; y < ny; ++y) {
      first[y] = m.ux[m.at(nx / 4, y)];
      middle[y] = m.ux[m.at(nx / 2, y)];
      last[y] = m.ux[m.at(3 * nx / 4, y)];
    }
    const double growth = last[ny / 2] / first[ny / 2] - 1.0;
    const double rhoRatio = m.rho[m.at(nx / 4, ny / 2)] / m.rho[m.at(3 * nx / 4, ny / 2)];
    const double errors[3] = {relativeL2(first, exact), relativeL2(middle, exact),
                              relativeL2(last, exact)};
    std::printf(
        "TRT pressure Poiseuille, drop %.2f, %s equilibrium: u_max grows by %.3e from "
        "x = nx/4 to 3 nx/4 (rho ratio %.4f); L2 error at nx/4, nx/2, 3 nx/4: %.3e %.3e "
        "%.3e\n",
        drop, incompressible ? "incompressible" : "standard", growth, rhoRatio, errors[0],
        errors[1], errors[2]);
    if (incompressible) {
      // Measured 2.8e-6 and 6.3-6.5e-5; any j / rho left in the update would give ~1e-2.
      EXPECT_LT(std::abs(growth), 1e-4);
      for (double e : errors) EXPECT_LT(e, 3e-4);
    } else {
      // u ~ 1 / rho: measured 2.078e-2 against rho ratio - 1 = 2.09e-2; errors 2.6-4.6e-2.
      EXPECT_NEAR(growth, rhoRatio - 1.0, 0.05 * (rhoRatio - 1.0));
      EXPECT_GT(errors[1], 0.01);
    }
  }
}

TEST(Couette, MovingTopWallGivesTheLinearProfile) {
  const int ny = 20;
  const double u0 = 0.05;
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    FluidParameters p;
    p.collision = model;
    p.tau = 0.9;
    p.sides = channel(BoundaryType::Periodic);
    p.sides[int(Side::Top)].velocity = {u0, 0.0};
    Decomposition d(MPI_COMM_SELF, 4, ny, {true, false});
    FluidSolver solver(d, p);
    const ColumnProfile u = steadyColumn(solver, 2, 200000);
    double worst = 0;
    for (int j = 0; j < ny; ++j) worst = std::max(worst, std::abs(u.u[j] - u0 * (j + 0.5) / ny));
    // Exact up to the steady-state stop (1e-12 relative change per 100 steps).
    EXPECT_LT(worst / u0, 1e-9) << (model == CollisionModel::Bgk ? "BGK" : "TRT");
  }
}

TEST(VelocityInlet, ParabolicInletIsCarriedDownstreamAndMassIsConserved) {
  // Zou-He parabolic inlet on the left, Zou-He pressure outlet on the right: the inlet nodes
  // take the prescribed velocity, the steady flow downstream is the inlet's parabola, and the
  // mass flux in equals the mass flux out.
  const int ny = 16, nx = 48;
  const double peak = 0.01;
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = 0.8;
  p.sides = channel(BoundaryType::Pressure);
  p.sides[int(Side::Left)].type = BoundaryType::Velocity;
  p.sides[int(Side::Left)].velocity = {peak, 0.0};
  p.sides[int(Side::Left)].profile = lbdem::lbm::Profile::Parabolic;
  Decomposition d(MPI_COMM_SELF, nx, ny, {false, false});
  FluidSolver solver(d, p);
  const ColumnProfile mid = steadyColumn(solver, nx / 2, 400000);
  MacroscopicFields m;
  solver.computeMoments(m);
  const std::vector<double> inlet = parabola(ny, peak);
  double in = 0, out = 0, sumMid = 0, sumInlet = 0;
  for (int y = 0; y < ny; ++y) {
    EXPECT_NEAR(m.ux[m.at(0, y)], inlet[y], 1e-12 * peak);
    EXPECT_NEAR(m.uy[m.at(0, y)], 0.0, 1e-12 * peak);
    in += m.rho[m.at(0, y)] * m.ux[m.at(0, y)];
    out += m.rho[m.at(nx - 1, y)] * m.ux[m.at(nx - 1, y)];
    sumMid += mid.u[y];
    sumInlet += inlet[y];
  }
  EXPECT_NEAR(out / in, 1.0, 1e-9);
  // Shape: TRT with Lambda = 3/16 carries a parabola exactly; what is left is the change of
  // density along the channel (0.4 % here), which scales the profile but keeps its shape.
  std::vector<double> scaled(ny);
  for (int y = 0; y < ny; ++y) scaled[y] = mid.u[y] * sumInlet / sumMid;
  EXPECT_LT(relativeL2(scaled, inlet), 1e-4);
  EXPECT_NEAR(sumMid / sumInlet, 1.0, 1e-2);
}
