// Analytic duct and channel flows on the D3Q19 lattice, half-way bounce-back walls half a node
// outside the first and last nodes (node j at y = j + 1/2, lattice units):
//   Rectangular duct, |y| < a, |z| < b, driven by G (body force or -dp/dx), viscosity mu:
//     u(y, z) = 16 G a^2 / (mu pi^3) sum_{n odd} (-1)^((n-1)/2) / n^3
//               [1 - cosh(n pi z / 2a) / cosh(n pi b / 2a)] cos(n pi y / 2a)
//     Q       = 4 b a^3 G / (3 mu) [1 - 192 a / (pi^5 b) sum_{n odd} tanh(n pi b / 2a) / n^5]
//   (White, Viscous Fluid Flow, 3rd ed., eq. 3-48 and 3-49; a <= b for the flux).
//   Plane Poiseuille with periodic z: the D2Q9 channel of the same height. Summed over c_z, the
//   D3Q19 weights are the D2Q9 ones (4/9, 1/9, 1/36) and, with u_z = 0 and no z dependence,
//   so are the equilibria, Guo sources and bounce-back: the two lattices do the same
//   arithmetic up to the order of the sums.
// Accuracy in diffusive scaling (tau fixed, lattice velocity ~ 1/N): BGK's bounce-back error is
// O(dx^2) (He, Zou, Luo & Dembo 1997); TRT with Lambda = 3/16 is exact for the parabola and
// leaves only the higher-order error of the duct's non-polynomial profile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "flow_benchmarks.h"
#include "fluid_solver.h"

using namespace lbdem::lbm;
using namespace lbdem::test;

namespace {

bool longRuns() { return std::getenv("LBDEM_LONG") != nullptr; }

// The body-force duct at each size: prints the errors and orders, and asserts order > 1.8.
void checkDuctConvergence(CollisionModel model, std::vector<int> sizes, double tau) {
  std::vector<double> errors;
  for (int n : sizes) errors.push_back(bodyForceDuctError(n, model, tau));
  const char* name = model == CollisionModel::Bgk ? "BGK" : "TRT";
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    std::printf("%s body-force duct, tau %.2f, %d nodes across: L2 error %.3e", name, tau, sizes[k],
                errors[k]);
    if (k) std::printf(", order %.3f", order(errors[k - 1], errors[k]));
    std::printf("\n");
  }
  for (std::size_t k = 1; k < sizes.size(); ++k) {
    EXPECT_GT(order(errors[k - 1], errors[k]), 1.8) << name << " " << sizes[k] << " nodes";
  }
}

}  // namespace

TEST(DuctSeries, VelocityAndFluxAgree) {
  // The two series checked against each other and the plane-channel limit: the midpoint rule
  // over 100 x 200 cells of the a = 1, b = 2 duct integrates the velocity series to the flux
  // series (quadrature error ~ h^2 / 24 of the curvature, below 1e-4 relative), and a duct
  // 20 times wider than high has the channel's centre velocity G a^2 / (2 mu) (the cosh term is
  // e^{-10 pi} there).
  const double a = 1.0, b = 2.0, g = 1.0, mu = 1.0;
  const int ny = 100, nz = 200;
  double q = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      const double y = -a + (j + 0.5) * 2.0 * a / ny, z = -b + (k + 0.5) * 2.0 * b / nz;
      q += ductVelocity(y, z, a, b, g, mu) * (2.0 * a / ny) * (2.0 * b / nz);
    }
  }
  EXPECT_NEAR(q / ductFlux(a, b, g, mu), 1.0, 1e-4);
  EXPECT_NEAR(ductVelocity(0.0, 0.0, 1.0, 20.0, g, mu), 0.5, 1e-9);  // the truncated tail, 3e-11
}

TEST(DuctBodyForce, BgkConvergesAtSecondOrder) {
  checkDuctConvergence(CollisionModel::Bgk, {6, 12, 24}, 0.8);
  // The wall offset of BGK's bounce-back, O(dx^2): under 3 % at 6 nodes across (the measured
  // 2.6 % is the plane channel's slip plus the bulk error TRT leaves, see below).
  EXPECT_LT(bodyForceDuctError(6, CollisionModel::Bgk, 0.8), 3e-2);
}

TEST(DuctBodyForce, TrtMagicIsSecondOrderAndMoreAccurate) {
  checkDuctConvergence(CollisionModel::Trt, {6, 12, 24}, 0.8);
  // With Lambda = 3/16 the walls carry no slip (the plane channel is exact): what is left is
  // the bulk's O(dx^2) error on the duct's non-polynomial profile, D3Q19's anisotropic
  // fourth-order term (d_y^4 + d_z^4 u does not vanish). BGK at tau = 0.8 has that plus the
  // plane channel's slip, 2.8e-3 at 16 nodes (PlanePoiseuille3D): TRT's error is well under
  // half BGK's.
  const double trt = bodyForceDuctError(12, CollisionModel::Trt, 0.8);
  const double bgk = bodyForceDuctError(12, CollisionModel::Bgk, 0.8);
  EXPECT_LT(trt, 0.5 * bgk);
  // TRT's steady Stokes solution depends on Lambda only (the force scaled with nu), BGK's on
  // tau: from tau = 0.8 to 1.5 TRT's error may change only through the O(u^2) terms of the
  // equilibrium and of Guo's source (u_max^2 = 1.1e-3 at 12 nodes), by under 1 % of itself,
  // while BGK's slip grows with (tau - 1/2)^2.
  const double trt15 = bodyForceDuctError(12, CollisionModel::Trt, 1.5);
  const double bgk15 = bodyForceDuctError(12, CollisionModel::Bgk, 1.5);
  std::printf("12 nodes across: TRT error %.6e (tau 0.8) %.6e (tau 1.5), BGK %.3e / %.3e\n", trt,
              trt15, bgk, bgk15);
  EXPECT_NEAR(trt15 / trt, 1.0, 1e-2);
  EXPECT_GT(bgk15, 2.0 * bgk);
}

TEST(DuctBodyForceLong, SixtyFourNodesAcross) {
  if (!longRuns()) GTEST_SKIP() << "set LBDEM_LONG=1 (ctest -L long)";
  checkDuctConvergence(CollisionModel::Bgk, {16, 32, 64}, 0.8);
  checkDuctConvergence(CollisionModel::Trt, {16, 32, 64}, 0.8);
}

namespace {

// ux along y at x = 0, z = 0 (3D) or x = 0 (2D) after `steps` steps from rest of the plane
// channel ny high, driven by F along x, periodic x (and z).
std::vector<double> channelProfile(int dimension, int ny, CollisionModel model, double tau,
                                   double force, int steps, double* worstCross) {
  FluidParameters p;
  p.collision = model;
  p.tau = tau;
  p.force = {force, 0.0, 0.0};
  for (Side s : {Side::Left, Side::Right, Side::Back, Side::Front}) {
    p.sides[int(s)].type = BoundaryType::Periodic;
  }
  std::unique_ptr<Decomposition> d;
  if (dimension == 3) {
    d = std::make_unique<Decomposition>(MPI_COMM_SELF, std::array<int, 3>{4, ny, 4},
                                        std::array<bool, 3>{true, false, true});
  } else {
    d = std::make_unique<Decomposition>(MPI_COMM_SELF, 4, ny, std::array<bool, 2>{true, false});
  }
  FluidSolver solver(*d, p);
  for (int s = 0; s < steps; ++s) solver.step();
  MacroscopicFields m;
  solver.computeMoments(m);
  std::vector<double> u(ny);
  for (int y = 0; y < ny; ++y) u[y] = m.ux[m.at(0, y, 0)];
  // The largest departure from that profile anywhere else (x, z), and of uy, uz.
  double worst = 0;
  for (int z = 0; z < m.nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < m.nx; ++x) {
        const std::size_t k = m.at(x, y, z);
        worst = std::max({worst, std::abs(m.ux[k] - u[y]), std::abs(m.uy[k]),
                          m.threeD() ? std::abs(m.uz[k]) : 0.0});
      }
    }
  }
  *worstCross = worst;
  return u;
}

}  // namespace

TEST(PlanePoiseuille3D, EqualsTheTwoDimensionalChannel) {
  const int ny = 16;
  const double tau = 0.8, nu = kCs2 * (tau - 0.5), peak = 0.05;
  const double force = 8.0 * nu * peak / (double(ny) * ny);
  // From rest the slowest mode decays as exp(-nu pi^2 t / ny^2): after 8000 steps it is
  // e^{-12} ~ 6e-6 of the steady profile. The two lattices are compared at the same step, and
  // each against the parabola with that margin.
  const int steps = 8000;
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    const char* name = model == CollisionModel::Bgk ? "BGK" : "TRT";
    double cross3 = 0, cross2 = 0;
    const auto u3 = channelProfile(3, ny, model, tau, force, steps, &cross3);
    const auto u2 = channelProfile(2, ny, model, tau, force, steps, &cross2);
    double diff = 0, parabolaError = 0, norm = 0;
    for (int y = 0; y < ny; ++y) {
      const double yc = y + 0.5;
      const double exact = 4.0 * peak * yc * (ny - yc) / (double(ny) * ny);
      diff = std::max(diff, std::abs(u3[y] - u2[y]));
      parabolaError += (u3[y] - exact) * (u3[y] - exact);
      norm += exact * exact;
    }
    parabolaError = std::sqrt(parabolaError / norm);
    std::printf(
        "%s plane Poiseuille, %d nodes: max |u3D - u2D| / u_max %.3e, 3D vs parabola %.3e\n", name,
        ny, diff / peak, parabolaError);
    // Same arithmetic in another order: round-off of the 8000 steps, ~1e-12 of the peak.
    EXPECT_LT(diff / peak, 1e-12) << name;
    // The 3D field does not depend on x or z and has no cross-stream velocity (round-off).
    EXPECT_LT(cross3 / peak, 1e-12) << name;
    EXPECT_LT(cross2 / peak, 1e-12) << name;
    // Against the parabola: BGK's O(dx^2) wall slip (1 % at 16 nodes, the 2D channel's
    // test), TRT's exact walls leave the distance to the steady state (6e-6).
    EXPECT_LT(parabolaError, model == CollisionModel::Bgk ? 1e-2 : 2e-5) << name;
  }
}

namespace {

struct DuctFlux {
  double simulated, analytic;
};

// Pressure-driven square duct: Zou-He density faces on x (rho_in, rho_out), n x n nodes across,
// 2n along, walls on y and z. Diffusive scaling: the drop falls as 1/n^2. The mass flux
// through the middle cross-section against the series flux for G = c_s^2 (rho_in - rho_out)
// over the (nx - 1) links between the two faces, mu = rho_0 nu. The mass flux is the same
// through every cross-section at steady state; with rho = p / c_s^2 the isothermal
// compressible flux differs from the incompressible one by O(drop^2) only.
DuctFlux pressureDuctFlux(int n, double tau) {
  const int nx = 2 * n;
  const double nu = kCs2 * (tau - 0.5);
  const double drop = 0.02 * (8.0 / n) * (8.0 / n);
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = tau;
  p.sides[int(Side::Left)].type = BoundaryType::Pressure;
  p.sides[int(Side::Left)].density = 1.0 + 0.5 * drop;
  p.sides[int(Side::Right)].type = BoundaryType::Pressure;
  p.sides[int(Side::Right)].density = 1.0 - 0.5 * drop;
  Decomposition d(MPI_COMM_SELF, {nx, n, n}, {false, false, false});
  FluidSolver solver(d, p);
  const MacroscopicFields m = steadyFields(solver, 1e-10, 400L * nx * nx);
  double flux = 0;
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y) flux += m.rho[m.at(nx / 2, y, z)] * m.ux[m.at(nx / 2, y, z)];
  }
  const double g = kCs2 * drop / (nx - 1);
  return {flux, ductFlux(0.5 * n, 0.5 * n, g, nu)};
}

}  // namespace

TEST(DuctPressure, FluxMatchesTheSeriesAndTheErrorFalls) {
  const double tau = 0.8;
  const DuctFlux f8 = pressureDuctFlux(8, tau);
  const DuctFlux f16 = pressureDuctFlux(16, tau);
  const double e8 = f8.simulated / f8.analytic - 1.0, e16 = f16.simulated / f16.analytic - 1.0;
  std::printf(
      "pressure duct flux (TRT): 8 nodes %.6e vs %.6e (%+.3e), 16 nodes %.6e vs %.6e "
      "(%+.3e)\n",
      f8.simulated, f8.analytic, e8, f16.simulated, f16.analytic, e16);
  // A few percent at most at 8 nodes across (TRT's bulk error of the profile, 4e-3, and the
  // faces' edges, where the Zou-He nodes beside the walls take a uniform density), falling at
  // second order with the resolution: by more than 3 from 8 to 16 nodes.
  EXPECT_LT(std::abs(e8), 3e-2);
  EXPECT_LT(std::abs(e16), 1e-2);
  EXPECT_LT(std::abs(e16), std::abs(e8) / 3.0);
}

TEST(DuctVelocityFace, MassFluxInEqualsMassFluxOut) {
  // Zou-He velocity face on the left (uniform or parabolic), density face on the right, walls
  // elsewhere: at steady state the mass entering through the left face leaves through the
  // right one. What is left of the imbalance follows the steady-state stop: with 1e-10 per 100
  // steps it is 3e-9 (uniform) and 1e-9 (parabolic), with 1e-13 it is 3e-12 (measured), so the
  // bound is 1e-7.
  const int n = 8, nx = 24;
  for (Profile profile : {Profile::Uniform, Profile::Parabolic}) {
    FluidParameters p;
    p.collision = CollisionModel::Trt;
    p.tau = 0.8;
    p.sides[int(Side::Left)].type = BoundaryType::Velocity;
    p.sides[int(Side::Left)].velocity = {0.01, 0.0, 0.0};
    p.sides[int(Side::Left)].profile = profile;
    p.sides[int(Side::Right)].type = BoundaryType::Pressure;
    p.sides[int(Side::Right)].density = 1.0;
    Decomposition d(MPI_COMM_SELF, {nx, n, n}, {false, false, false});
    FluidSolver solver(d, p);
    const MacroscopicFields m = steadyFields(solver, 1e-10, 400L * nx * nx);
    double in = 0, out = 0, worstInlet = 0;
    for (int z = 0; z < n; ++z) {
      for (int y = 0; y < n; ++y) {
        in += m.rho[m.at(0, y, z)] * m.ux[m.at(0, y, z)];
        out += m.rho[m.at(nx - 1, y, z)] * m.ux[m.at(nx - 1, y, z)];
        const double target = solver.boundaries().inletVelocity(Side::Left, y, z)[0];
        worstInlet = std::max(worstInlet, std::abs(m.ux[m.at(0, y, z)] - target));
      }
    }
    const char* name = profile == Profile::Uniform ? "uniform" : "parabolic";
    std::printf("velocity face (%s): mass flux in %.10e out %.10e, out / in - 1 = %+.3e\n", name,
                in, out, out / in - 1.0);
    EXPECT_NEAR(out / in, 1.0, 1e-7) << name;
    // The face nodes carry the prescribed velocity (the moments the next collision uses).
    EXPECT_LT(worstInlet, 1e-12 * 0.01) << name;
  }
}
