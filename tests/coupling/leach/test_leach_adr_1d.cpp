// A regular bed at low conversion against a one-dimensional advection-dispersion-reaction model
// of it, written here independently of the lattice: the bed as a continuum with the particles'
// surface area per volume a, a first-order uptake k C on it, the flow's superficial velocity and
// the effective diffusivity of a square array of cylinders (Maxwell 1873; Rayleigh 1892: for
// insulating cylinders D_eff / D = (1 - phi) / (1 + phi), to O(phi^4)).
//
// The bed: 24 rows of disks (R = 4 nodes, one per 16 x 16 cell, periodic across) in potential
// flow (the doublet rows' closed form, their strength set so that a disk's surface is a
// streamline to O((R/h)^4)), the particle Peclet number U R / D = 0.1, so that the mechanical
// dispersion (O(Pe^2) of D) and the film (k R / D = 2.7e-3) are small, and the bed's Damkoehler
// number a k L / u_s = 1, so that the reagent falls to about a third of the feed's across it. What
// the 1D model leaves out, each estimated:
//   - the film between a cell's mean concentration and its disk's surface: k R / D ln(h / R)
//     = 0.4 %;
//   - the staircase disk against a circle in D_eff (the solid fraction is the lattice's count;
//     the shape's part is of the order of phi times the staircase's 1/(2R) relative error in
//     the radius, 2 %, on the dispersion term, whose share of the bed's decay is 1 / Pe_L =
//     10 %): 0.2 %;
//   - the bed's ends as a continuum (a cell's worth, 16 of 384 nodes, in the profile's decay:
//     Da / 24 = 4 % over one cell): the rows are compared with the profile at their centres, so
//     that only the first row's inlet side differs by a fraction of that.
// Hence 1.5 % on each row's surface concentration against the 1D profile at its centre, and on
// the effluent. The carrier the leach makes of this flow (conserving_carrier.h) is what makes
// the comparison hold: the staircase disks meet the potential flow at an angle, and the raw
// field's volume fluxes are out of balance by half the largest speed at some nodes; on it the
// lattice's effluent is 5 % below the model's.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "decomposition.h"
#include "quasi_steady_leach.h"

namespace {

using namespace lbdem;

constexpr double kPi = 3.14159265358979323846;
constexpr int kRows = 24, kCell = 16, kInlet = 32, kOutlet = 48;
constexpr int kNx = kInlet + kRows * kCell + kOutlet, kNy = kCell;
constexpr double kR = 4.0;      // nodes
constexpr double kU = 0.005;    // the mean flow, lattice units
constexpr double kD = 0.2;      // the reagent's diffusivity, lattice units
constexpr double kDx = 1e-4;    // m
constexpr double kDt = 1.0;     // s
constexpr double kFeed = 50.0;  // mol/m^3
constexpr double kDamkoehler = 1.0;

double rowCentre(int k) { return kInlet + (k + 0.5) * kCell; }

// The steady 1D model on the lattice's nodes (x = 0 .. nx - 1): the flux between nodes i and
// i + 1 is u_s (C_i + C_i+1) / 2 - D(i + 1/2) (C_i+1 - C_i), the sink a k C at the nodes inside the
// bed, the feed's concentration half a node before node 0 (where the lattice's inlet sets its
// incoming populations), no gradient after the last; solved by the tridiagonal algorithm.
std::vector<double> profile1d(double us, double dBed, double sinkPerNode) {
  const int n = kNx;
  const double bedStart = kInlet, bedEnd = kInlet + kRows * kCell;
  auto inBed = [&](double x) { return x >= bedStart && x < bedEnd; };
  auto diffusivity = [&](double x) { return inBed(x) ? dBed : kD; };
  std::vector<double> lower(n, 0.0), diag(n, 0.0), upper(n, 0.0), rhs(n, 0.0);
  for (int i = 0; i < n; ++i) {
    // Outflow minus inflow of node i = - sink: F(i+1/2) - F(i-1/2) + s C_i = 0.
    if (i + 1 < n) {
      const double d = diffusivity(i + 0.5);
      diag[i] += 0.5 * us + d;
      upper[i] += 0.5 * us - d;
    } else {
      diag[i] += us;  // zero gradient: what leaves is u_s C
    }
    if (i > 0) {
      const double d = diffusivity(i - 0.5);
      diag[i] -= 0.5 * us - d;
      lower[i] -= 0.5 * us + d;
    } else {
      // The inlet face half a node before node 0: C there is the feed; its flux is u_s C_feed
      // less the diffusion over half a node.
      const double d = kD;
      diag[i] += 2.0 * d;
      rhs[i] += us * kFeed + 2.0 * d * kFeed;
    }
    if (inBed(i)) diag[i] += sinkPerNode;
  }
  for (int i = 1; i < n; ++i) {
    const double m = lower[i] / diag[i - 1];
    diag[i] -= m * upper[i - 1];
    rhs[i] -= m * rhs[i - 1];
  }
  std::vector<double> c(n);
  c[n - 1] = rhs[n - 1] / diag[n - 1];
  for (int i = n - 2; i >= 0; --i) c[i] = (rhs[i] - upper[i] * c[i + 1]) / diag[i];
  return c;
}

TEST(LeachAgainst1D, ARegularBedAtLowConversionFollowsTheAdvectionDispersionReactionModel) {
  lbm::Decomposition lattice(MPI_COMM_SELF, kNx, kNy, std::array<bool, 2>{false, true});
  std::array<lbm::TransportSide, lbm::kSides> sides{};
  sides[int(lbm::Side::Left)] = {lbm::TransportSideType::Concentration, 0.0};
  sides[int(lbm::Side::Right)].type = lbm::TransportSideType::Outflow;
  sides[int(lbm::Side::Bottom)].type = sides[int(lbm::Side::Top)].type =
      lbm::TransportSideType::Periodic;

  std::vector<leach::LatticeParticle> disks;
  for (int k = 0; k < kRows; ++k) disks.push_back({rowCentre(k), 7.5, 0.0, kR});
  // The rate constant that makes the bed's Damkoehler number a k L / U one (lattice units).
  const double area = 2.0 * kPi * kR / (kCell * kCell);
  const double k = kDamkoehler * kU / (area * kRows * kCell);

  leach::MineralProperties mineral;
  mineral.molarDensity = 200.0;
  mineral.stoichiometry = 1.5;
  mineral.rateConstant = k * kDx / kDt;
  mineral.shellDiffusivity = 1e-10;
  const leach::LeachingLaw law(leach::Geometry::Cylinder, leach::ParticleModel::ShrinkingCore,
                               mineral);
  std::vector<leach::LeachingParticle> states;
  for (const auto& d : disks) states.push_back(leach::LeachingLaw::fresh(d.r * kDx));

  // Each row of disks (period h across) in the mean flow U: the complex velocity
  // u_x - i u_y = U (1 - (pi R / h)^2 sum_k csch^2(pi (z - z_k) / h)), zero inside the disks.
  const std::size_t nodes = std::size_t(kNx) * kNy;
  std::array<std::vector<double>, 2> velocity = {std::vector<double>(nodes, 0.0),
                                                 std::vector<double>(nodes, 0.0)};
  std::vector<std::uint8_t> inside(nodes, 0);
  const double h = kCell;
  // The doublets' strength that makes each disk a streamline of its row's flow to O((R/h)^4):
  // near a disk, coth(pi z / h) = h / (pi z) + pi z / (3 h) + O(z^3) adds a uniform stream, which
  // the strength A = R^2 / (1 - pi^2 R^2 / (3 h^2)) takes into the circle's own.
  const double strength = kR * kR / (1.0 - kPi * kPi * kR * kR / (3.0 * h * h));
  for (int y = 0; y < kNy; ++y) {
    for (int x = 0; x < kNx; ++x) {
      const std::size_t n = std::size_t(x) + std::size_t(kNx) * y;
      std::complex<double> w = 1.0;
      for (const auto& d : disks) {
        const double dx = x - d.x, dy = y - d.y;
        if (dx * dx + dy * dy < d.r * d.r) inside[n] = 1;
        const std::complex<double> s = std::sinh(kPi * std::complex<double>(dx, dy) / h);
        w -= strength * std::pow(kPi / h, 2) / (s * s);
      }
      if (inside[n]) continue;
      velocity[0][n] = kU * w.real();
      velocity[1][n] = -kU * w.imag();
    }
  }

  leach::LeachSettings s;
  s.dx = kDx;
  s.dt = kDt;
  s.reagentDiffusivity = kD * kDx * kDx / kDt;
  s.productDiffusivity = s.reagentDiffusivity;
  s.inletReagent = kFeed;
  s.conversionStep = 1e-3;
  s.steadyTolerance = 1e-9;
  leach::QuasiSteadyLeach<lbm::D2Q5> leach(lattice, sides, velocity, disks, states, law, s);
  const leach::LeachPoint p = leach.advance(1e9);
  ASSERT_LT(p.extraction, 2e-3);  // low conversion: the step's start is what is compared

  // The 1D model's parameters from the lattice's bed: the superficial velocity from the flow
  // through the outlet, the solid fraction from the nodes inside a cell's disk.
  const double us = leach.outletFlow() / kNy;
  int solid = 0;
  for (int y = 0; y < kNy; ++y)
    for (int x = kInlet; x < kInlet + kCell; ++x) solid += inside[std::size_t(x) + kNx * y];
  const double phi = double(solid) / (kCell * kCell);
  const double dBed = kD * (1.0 - phi) / (1.0 + phi);
  const std::vector<double> c1d = profile1d(us, dBed, area * k);

  double worst = 0.0;
  for (int r = 0; r < kRows; ++r) {
    const double x = rowCentre(r);
    const int i = int(std::floor(x));
    const double model = c1d[i] + (x - i) * (c1d[i + 1] - c1d[i]);
    const double lattice = leach.surfaceReagent()[std::size_t(r)];
    const double error = std::abs(lattice - model) / model;
    worst = std::max(worst, error);
    if (r % 4 == 0 || r == kRows - 1) {
      std::printf("row %2d  x %6.1f  surface %.4f  1D %.4f  (%.2e)\n", r, x, lattice, model, error);
    }
    EXPECT_NEAR(lattice, model, 0.015 * model) << "row " << r;
  }
  const double outlet = c1d[kNx - 1];
  std::printf(
      "phi %.4f, u_s %.5f (U %.5f); effluent %.4f, 1D %.4f; largest row error %.2e; %ld solute "
      "steps; carrier's imbalance %.2e -> %.2e of the largest speed\n",
      phi, us, kU, p.effluentReagent, outlet, worst, p.solveSteps, leach.carrierFit().before,
      leach.carrierFit().after);
  EXPECT_NEAR(p.effluentReagent, outlet, 0.015 * outlet);
  // The bed takes up what the model's decay says: about exp(-Da) of the feed leaves.
  EXPECT_LT(outlet / kFeed, 0.45);
}

}  // namespace
