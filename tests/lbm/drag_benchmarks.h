#pragma once
// The drag benchmarks the immersed-boundary tests share (test_immersed_boundary.cpp,
// test_spheres.cpp, test_tau_dependence.cpp), in lattice units with rho = 1:
//   - Schafer & Turek (1996) 2D-1: a cylinder at Re = 20 in a channel;
//   - a periodic square array of cylinders in Stokes flow (Sangani & Acrivos 1982);
//   - a periodic simple cubic array of spheres in Stokes flow (Zick & Homsy 1982).
#include <algorithm>
#include <cmath>

#include "fluid_solver.h"
#include "solid_field.h"

namespace lbdem::test {

using namespace lbdem::lbm;

struct Coefficients {
  double drag, lift;
};

// Schafer & Turek 2D-1 with D nodes across the cylinder: channel 22 D x 4.1 D, walls at the bottom
// and top, parabolic Zou-He inlet (peak U_m), Zou-He pressure outlet, cylinder centre at (2 D, 2
// D); Re = U_mean D / nu = 20 with U_mean = 2/3 U_m, so U_m = 30 nu / D (diffusive scaling at fixed
// tau). Starts from the developed channel flow; returns c_D and c_L once c_D changes by less than
// 1e-7 relatively over 20 D steps (or stops being finite).
inline Coefficients schaferTurek(int diameter, double tau, CollisionModel model, SolidOperator op,
                                 SolidWeighting weighting,
                                 EquilibriumModel equilibrium = EquilibriumModel::Compressible) {
  const int nx = 22 * diameter;
  const int ny = int(std::lround(4.1 * diameter));
  const double nu = (tau - 0.5) / 3.0;
  const double uMean = 20.0 * nu / diameter;
  FluidParameters p;
  p.collision = model;
  p.equilibrium = equilibrium;
  p.tau = tau;
  p.sides[int(Side::Left)].type = BoundaryType::Velocity;
  p.sides[int(Side::Left)].velocity = {1.5 * uMean, 0.0};
  p.sides[int(Side::Left)].profile = Profile::Parabolic;
  p.sides[int(Side::Right)].type = BoundaryType::Pressure;
  Decomposition d(MPI_COMM_SELF, nx, ny, {false, false});
  FluidSolver solver(d, p);
  MacroscopicFields init;
  init.resize(nx, ny);
  for (int y = 0; y < ny; ++y) {
    const double s = (y + 0.5) / ny;
    for (int x = 0; x < nx; ++x) {
      init.rho[init.at(x, y)] = 1.0;
      init.ux[init.at(x, y)] = 6.0 * uMean * s * (1.0 - s);
    }
  }
  solver.initialiseEquilibrium(init);
  SolidField solids(d, solver.lattice());
  solids.build({{2.0 * diameter, 2.0 * diameter, 0.5 * diameter, 0, 0, 0}});
  solver.setSolids(&solids, {op, weighting});
  const double scale = 0.5 * uMean * uMean * diameter;
  double last = 0;
  const int check = 20 * diameter;
  for (long s = 1; s <= 4000L * diameter * diameter; ++s) {
    solver.step();
    if (s % check == 0) {
      const double cd = solver.diskLoads()[0].fx / scale;
      if (!std::isfinite(cd) || std::abs(cd - last) < 1e-7 * std::abs(cd)) break;
      last = cd;
    }
  }
  return {solver.diskLoads()[0].fx / scale, solver.diskLoads()[0].fy / scale};
}

struct CubicArray {
  double a;             // the sphere's radius [nodes]
  double k;             // K = F / (6 pi mu a U), F = g n^3: all of the driving
  double kWithVolume;   // the same with F = reported force + g 4/3 pi a^3
  double balanceError;  // F_reported / (g (n^3 - sum B)) - 1
  long steps;
};

// One sphere of solid fraction c at the centre of a periodic cube of n nodes (a simple cubic
// array), the flow driven along x by a body force g on the fluid (Stokes flow: u ~ 1e-6). U is the
// superficial velocity, the mean of u_x over every node. F is the force on the sphere as a
// pressure-driven array feels it, the 2D Sangani-Acrivos convention: all of the driving, g n^3
// (Zick & Homsy drive the array by a mean pressure gradient, which then acts on the whole cell,
// the solid's volume included; here the body force stands in for it). The force the solid terms
// report balances the body force on the fluid part, g (n^3 - sum B). The slowest mode decays as
// exp(-nu (2 pi / n)^2 t): the steady state is taken when K changes by less than 1e-6 per tenth of
// its time (the change falls by ~0.9 per check, so K is then within ~1e-5 of its limit).
// The populations are stored in `precision` (double unless told).
inline CubicArray cubicArrayDrag(int n, double c, double tau, CollisionModel model,
                                 SolidOperator op, SolidWeighting weighting,
                                 EquilibriumModel equilibrium = EquilibriumModel::Compressible,
                                 Precision precision = Precision::Double) {
  constexpr double pi = 3.14159265358979323846;
  const double a = n * std::cbrt(3.0 * c / (4.0 * pi));
  const double nu = (tau - 0.5) / 3.0;
  const double g = 1e-6 * nu / (a * a);
  FluidParameters p;
  p.tau = tau;
  p.collision = model;
  p.equilibrium = equilibrium;
  for (auto& side : p.sides) side.type = BoundaryType::Periodic;
  p.force = {g, 0.0, 0.0};
  p.precision = precision;
  Decomposition d(MPI_COMM_SELF, {n, n, n}, {true, true, true});
  FluidSolver solver(d, p);
  SolidField solids(d, solver.layout());
  Disk sphere;
  sphere.x = sphere.y = sphere.z = 0.5 * n;
  sphere.r = a;
  solids.build({sphere});
  solver.setSolids(&solids, {op, weighting});
  const double volume = double(n) * n * n;
  double fluidPart = volume;
  for (const SolidField::Cell& cell : solids.cells())
    fluidPart -= solidWeight(weighting, cell.eps, tau);
  const long check = std::max(10L, long(0.1 * n * n / (4 * pi * pi * nu)));
  MacroscopicFields m;
  CubicArray r{a, 0, 0, 0, 0};
  double last = 0;
  for (long s = 1; s <= 400 * check; ++s) {
    solver.step();
    if (s % check) continue;
    solver.computeMoments(m);
    double sum = 0;
    for (double v : m.ux) sum += v;
    const double u = sum / double(m.ux.size());
    const double reported = solver.diskLoads()[0].fx;
    r.k = g * volume / (6 * pi * nu * a * u);
    r.kWithVolume = (reported + g * 4.0 / 3.0 * pi * a * a * a) / (6 * pi * nu * a * u);
    r.balanceError = reported / (g * fluidPart) - 1.0;
    r.steps = s;
    if (!std::isfinite(r.k) || std::abs(r.k - last) < 1e-6 * r.k) break;
    last = r.k;
  }
  return r;
}

struct ArrayDrag {
  double diameter;      // 2 a in nodes
  double drag;          // F / (4 pi mu U), F = g L^2
  double reference;     // Sangani & Acrivos' series
  double balanceError;  // |F_reported / (g (A - sum B)) - 1|
};

// One disk of solid fraction c in a periodic L x L box, L the nearest integer to give about
// `diameter` nodes across it (the radius then gives c exactly), flow driven by g along x on
// every node, at Re = U 2a / nu = 0.1. U is the flux through the column x = 0 (which the disk
// does not cross) per unit width: in steady state the flux is the same through every column.
inline ArrayDrag squareArray(double diameter, double c, double tau) {
  constexpr double pi = 3.14159265358979323846;
  const int L = int(std::lround(0.5 * diameter * std::sqrt(pi / c)));
  const double a = L * std::sqrt(c / pi);
  const double nu = (tau - 0.5) / 3.0;
  const double reference =
      1.0 / (-0.5 * std::log(c) - 0.738 + c - 0.887 * c * c + 2.038 * c * c * c);
  const double uTarget = 0.1 * nu / (2.0 * a);
  const double g = 4.0 * pi * reference * nu * uTarget / (L * L);
  FluidParameters p;
  p.tau = tau;
  p.force = {g, 0.0, 0.0};
  for (auto& side : p.sides) side.type = BoundaryType::Periodic;
  Decomposition d(MPI_COMM_SELF, L, L, {true, true});
  FluidSolver solver(d, p);
  solver.initialiseEquilibrium(1.0, 0.0, 0.0);
  SolidField solids(d, solver.lattice());
  solids.build({{0.5 * L, 0.5 * L, a, 0, 0, 0}});
  solver.setSolids(&solids, {SolidOperator::NobleTorczynski, SolidWeighting::TauDependent});
  MacroscopicFields m;
  // Checked every 0.05 L^2 / nu steps, about twice the slowest decay time L^2 / (4 pi^2 nu).
  const long check = std::max(100L, long(0.05 * L * L / nu));
  double last = 0, u = 0;
  for (long s = 1; s <= 200L * long(L * L / nu); ++s) {
    solver.step();
    if (s % check == 0) {
      solver.computeMoments(m);
      double flux = 0;
      for (int y = 0; y < L; ++y) flux += m.rho[m.at(0, y)] * m.ux[m.at(0, y)];
      u = flux / L;
      if (!std::isfinite(u) || std::abs(u - last) < 1e-9 * std::abs(u)) break;
      last = u;
    }
  }
  double sumB = 0;
  for (const SolidField::Cell& cell : solids.cells())
    sumB += solidWeight(SolidWeighting::TauDependent, cell.eps, tau);
  const double reported = solver.diskLoads()[0].fx;
  return {2.0 * a, g * L * L / (4.0 * pi * nu * u), reference,
          std::abs(reported / (g * (L * L - sumB)) - 1.0)};
}

}  // namespace lbdem::test
