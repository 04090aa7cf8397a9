#pragma once
// The analytic channel and duct flows the verification tests share (test_channel_flows.cpp,
// test_duct_flows.cpp, test_single_precision.cpp), lattice units, half-way bounce-back walls
// half a node outside the first and last nodes (node j at y = j + 1/2):
//   Poiseuille by body force F:  u(y) = F / (2 rho nu) y (H - y)
//   Poiseuille by pressure drop: the same with F = -dp/dx, dp = c_s^2 (rho_out - rho_in) over the
//                                (nx - 1) links between the two Zou-He node columns
//   Rectangular duct, |y| < a, |z| < b, driven by G (body force or -dp/dx), viscosity mu:
//     u(y, z) = 16 G a^2 / (mu pi^3) sum_{n odd} (-1)^((n-1)/2) / n^3
//               [1 - cosh(n pi z / 2a) / cosh(n pi b / 2a)] cos(n pi y / 2a)
//     Q       = 4 b a^3 G / (3 mu) [1 - 192 a / (pi^5 b) sum_{n odd} tanh(n pi b / 2a) / n^5]
//   (White, Viscous Fluid Flow, 3rd ed., eq. 3-48 and 3-49; a <= b for the flux).
// Each error function takes the precision the populations are stored in (double unless told).
// A single-precision run does not settle the way a double one does: its populations are
// rounded to 2^-24 of f - w_i at every step, and near its steady state the run either stops at
// a fixed point of the rounded update or keeps changing by the rounding (a relative change of
// ux over 100 steps of up to 2e-8 measured, with Zou-He columns), so the double runs' stop
// (1e-12 or 1e-11 over 100 steps) may never come. A single run stops instead when the change
// has fallen below kSingleResidual and then goes on for as many steps again: the transient,
// which fell from O(1) to 1e-7 over the first part, falls by that much again (~1e-14), below
// what the double stop leaves, whatever the slowest decay rate.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fluid_solver.h"

namespace lbdem::test {

using namespace lbdem::lbm;

inline constexpr double kSingleResidual = 1e-7;

inline double order(double coarse, double fine) { return std::log2(coarse / fine); }

struct ColumnProfile {
  std::vector<double> u;  // ux along y at one column
};

// Runs to steady state (relative change of ux at the column below 1e-12 over 100 steps; a
// single-precision run as above).
inline ColumnProfile steadyColumn(FluidSolver& solver, int column, long maxSteps) {
  const bool single = solver.precision() == Precision::Single;
  const double residual = single ? kSingleResidual : 1e-12;
  MacroscopicFields m;
  std::vector<double> last;
  for (long s = 0; s < maxSteps; s += 100) {
    for (int k = 0; k < 100; ++k) solver.step();
    solver.computeMoments(m);
    std::vector<double> u(m.ny);
    double change = 0, norm = 0;
    for (int y = 0; y < m.ny; ++y) {
      u[y] = m.ux[m.at(column, y)];
      if (!last.empty()) change += (u[y] - last[y]) * (u[y] - last[y]);
      norm += u[y] * u[y];
    }
    if (!last.empty() && std::sqrt(change / norm) < residual) {
      if (!single) return {u};
      for (long k = 0; k < s + 100; ++k) solver.step();
      solver.computeMoments(m);
      for (int y = 0; y < m.ny; ++y) u[y] = m.ux[m.at(column, y)];
      return {u};
    }
    last = u;
  }
  ADD_FAILURE() << "no steady state within " << maxSteps << " steps";
  return {last};
}

inline double relativeL2(const std::vector<double>& u, const std::vector<double>& exact) {
  double e = 0, n = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    e += (u[k] - exact[k]) * (u[k] - exact[k]);
    n += exact[k] * exact[k];
  }
  return std::sqrt(e / n);
}

inline std::vector<double> parabola(int ny, double peak) {
  std::vector<double> u(ny);
  for (int j = 0; j < ny; ++j) {
    const double y = j + 0.5;
    u[j] = 4.0 * peak * y * (ny - y) / (double(ny) * ny);
  }
  return u;
}

inline SideConditions channel(BoundaryType x) {
  SideConditions s;
  s[int(Side::Left)].type = x;
  s[int(Side::Right)].type = x;
  return s;  // bottom and top stay resting walls
}

// Body-force Poiseuille at ny nodes across: the error against the parabola. Diffusive
// scaling: the peak velocity is 0.05 * 16 / ny in lattice units.
inline double bodyForcePoiseuilleError(int ny, CollisionModel model, double tau,
                                       Precision precision = Precision::Double) {
  const double nu = (tau - 0.5) / 3.0;
  const double peak = 0.05 * 16.0 / ny;
  FluidParameters p;
  p.collision = model;
  p.tau = tau;
  p.force = {8.0 * nu * peak / (double(ny) * ny), 0.0};
  p.sides = channel(BoundaryType::Periodic);
  p.precision = precision;
  Decomposition d(MPI_COMM_SELF, 4, ny, {true, false});
  FluidSolver solver(d, p);
  const ColumnProfile u = steadyColumn(solver, 1, 400L * ny * ny);
  return relativeL2(u.u, parabola(ny, peak));
}

// Pressure-driven Poiseuille through Zou-He density nodes on the left and right, nx = 2 ny.
// Diffusive scaling: the density drop falls as 1/ny^2 and the peak lattice speed as 1/ny
// (0.017 at ny = 16), so the compressibility error, of order Ma^2 = 3 u_max^2, is O(dx^2) as
// well. Compared at the middle column.
// The channel's densities on the left and right: rho = 1 +- drop / 2.
inline SideConditions pressureChannel(double drop) {
  SideConditions sides = channel(BoundaryType::Pressure);
  sides[int(Side::Left)].density = 1.0 + 0.5 * drop;
  sides[int(Side::Right)].density = 1.0 - 0.5 * drop;
  return sides;
}

// The peak of the parabola of the pressure gradient c_s^2 drop / (nx - 1).
inline double pressurePeak(int nx, int ny, double tau, double drop) {
  const double nu = (tau - 0.5) / 3.0;
  return (1.0 / 3.0) * drop / (nx - 1) * double(ny) * ny / (8.0 * nu);
}

inline double pressurePoiseuilleError(int ny, double tau, Precision precision = Precision::Double) {
  const int nx = 2 * ny;
  const double drop = 0.005 * (16.0 / ny) * (16.0 / ny);
  FluidParameters p;
  p.tau = tau;
  p.sides = pressureChannel(drop);
  p.precision = precision;
  Decomposition d(MPI_COMM_SELF, nx, ny, {false, false});
  FluidSolver solver(d, p);
  const ColumnProfile u = steadyColumn(solver, nx / 2, 400L * nx * nx);
  return relativeL2(u.u, parabola(ny, pressurePeak(nx, ny, tau, drop)));
}

inline constexpr double kPi = 3.14159265358979323846;

// cosh(p) / cosh(q) for 0 <= p <= q without overflow.
inline double coshRatio(double p, double q) {
  return std::exp(p - q) * (1.0 + std::exp(-2.0 * p)) / (1.0 + std::exp(-2.0 * q));
}

// Duct velocity at (y, z) from the centre, half-widths a (y) and b (z); terms to n = 2001:
// the 1/n^3 tail beyond is below 1e-7 of the first term.
inline double ductVelocity(double y, double z, double a, double b, double g, double mu) {
  double sum = 0.0;
  for (int n = 1; n <= 2001; n += 2) {
    const double k = n * kPi / (2.0 * a);
    const double sign = ((n - 1) / 2) % 2 ? -1.0 : 1.0;
    sum += sign * (1.0 - coshRatio(k * std::abs(z), k * b)) * std::cos(k * y) / (double(n) * n * n);
  }
  return 16.0 * g * a * a / (mu * kPi * kPi * kPi) * sum;
}

// Duct volume flux, a <= b.
inline double ductFlux(double a, double b, double g, double mu) {
  double sum = 0.0;
  for (int n = 1; n <= 201; n += 2) sum += std::tanh(n * kPi * b / (2.0 * a)) / std::pow(n, 5);
  return 4.0 * b * a * a * a * g / (3.0 * mu) * (1.0 - 192.0 * a / (std::pow(kPi, 5) * b) * sum);
}

// Steps until the relative L2 change of ux over 100 steps falls below `residual` (then the
// distance to the steady state is residual / (1 - e^{-100 lambda}), lambda the slowest decay
// rate; a single-precision run as above), and returns the fields.
inline MacroscopicFields steadyFields(FluidSolver& solver, double residual, long maxSteps) {
  const bool single = solver.precision() == Precision::Single;
  if (single) residual = kSingleResidual;
  MacroscopicFields m;
  std::vector<double> last;
  for (long s = 0; s < maxSteps; s += 100) {
    for (int k = 0; k < 100; ++k) solver.step();
    solver.computeMoments(m);
    if (!last.empty()) {
      double change = 0, norm = 0;
      for (std::size_t k = 0; k < m.ux.size(); ++k) {
        change += (m.ux[k] - last[k]) * (m.ux[k] - last[k]);
        norm += m.ux[k] * m.ux[k];
      }
      if (std::sqrt(change / norm) < residual) {
        if (!single) return m;
        for (long k = 0; k < s + 100; ++k) solver.step();
        solver.computeMoments(m);
        return m;
      }
    }
    last = m.ux;
  }
  ADD_FAILURE() << "no steady state within " << maxSteps << " steps";
  return m;
}

// Square duct of n x n nodes across (walls on y and z), 4 nodes along the periodic x, driven
// by a body force: the relative L2 error of ux over the cross-section against the series.
// Diffusive scaling: the centre velocity is 0.4 / n. Started from the analytic field, so the
// run only has to relax the discretisation error.
inline double bodyForceDuctError(int n, CollisionModel model, double tau,
                                 Precision precision = Precision::Double) {
  const double nu = kCs2 * (tau - 0.5);
  const double a = 0.5 * n;
  const double g = (0.4 / n) / ductVelocity(0.0, 0.0, a, a, 1.0, nu);
  FluidParameters p;
  p.collision = model;
  p.tau = tau;
  p.force = {g, 0.0, 0.0};
  p.sides[int(Side::Left)].type = BoundaryType::Periodic;
  p.sides[int(Side::Right)].type = BoundaryType::Periodic;
  p.precision = precision;
  Decomposition d(MPI_COMM_SELF, {4, n, n}, {true, false, false});
  FluidSolver solver(d, p);
  MacroscopicFields init;
  init.resize(4, n, n);
  std::vector<double> exact(std::size_t(n) * n);
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y) {
      exact[y + n * z] = ductVelocity(y + 0.5 - a, z + 0.5 - a, a, a, g, nu);
      for (int x = 0; x < 4; ++x) {
        init.rho[init.at(x, y, z)] = 1.0;
        init.ux[init.at(x, y, z)] = exact[y + n * z];
      }
    }
  }
  solver.initialiseEquilibrium(init);
  // Slowest decay rate 2 nu pi^2 / n^2: a 1e-11 change per 100 steps leaves < 1e-9 relative.
  const MacroscopicFields m = steadyFields(solver, 1e-11, 400L * n * n);
  double e = 0, norm = 0;
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y) {
      const double u = m.ux[m.at(1, y, z)], ue = exact[y + n * z];
      e += (u - ue) * (u - ue);
      norm += ue * ue;
    }
  }
  return std::sqrt(e / norm);
}

}  // namespace lbdem::test
