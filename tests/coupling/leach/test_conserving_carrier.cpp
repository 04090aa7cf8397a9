// The leach's carrier (conserving_carrier.h): on the fitted velocity a uniform solute fed at the
// inlet stays uniform through a bed that takes nothing up (the steady state of dC/dt + div(C u)
// = div(D grad C) with div u = 0 is C = the feed's), in 2D (disks) and 3D (a sphere), where the
// flow as it comes piles the solute up on the particles' fronts and thins it behind them.
//
// What the fit leaves: its tolerance (1e-8 of the largest speed) in each node's volume balance,
// and the scheme's own second-order error where the velocity varies: a D2Q5 / D3Q7 lattice
// cannot cancel the off-diagonal part of its numerical flux, -(tau- - 1/2) d_a d_b (C u_a u_b)
// (advection_diffusion.h), a source of (tau- - 1/2) C U^2 / R^2 per step near a particle of
// radius R, held there for about R / U steps: (tau- - 1/2) U / R of C with U the largest speed,
// 2.9e-3 past the disks and 2.3e-3 past the sphere here. The assertion allows three times that,
// against a departure of 14 to 35 % on the flow as it comes (tau- - 1/2 = D / c_s^2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "advection_diffusion.h"
#include "conserving_carrier.h"
#include "particle_surfaces.h"

namespace {

using namespace lbdem;

constexpr double kFeed = 50.0;
constexpr double kDiffusivity = 0.1;  // lattice units

double speed(const std::vector<std::vector<double>>& u) {
  double largest = 0.0;
  for (std::size_t k = 0; k < u[0].size(); ++k) {
    double uu = 0.0;
    for (const auto& ua : u) uu += ua[k] * ua[k];
    largest = std::max(largest, std::sqrt(uu));
  }
  return largest;
}

// The largest |C - feed| / feed after `steps` steps from the feed everywhere.
template <class L>
double departure(std::array<int, 3> n, const std::vector<std::uint8_t>& solid,
                 const std::vector<std::vector<double>>& u, long steps) {
  lbm::TransportParameters p;
  p.diffusivity = kDiffusivity;
  for (auto& s : p.sides) s.type = lbm::TransportSideType::Periodic;
  p.sides[int(lbm::Side::Left)] = {lbm::TransportSideType::Concentration, kFeed};
  p.sides[int(lbm::Side::Right)].type = lbm::TransportSideType::Outflow;
  lbm::AdvectionDiffusion<L> lattice(n, p);
  std::array<std::vector<double>, L::D> velocity;
  for (int a = 0; a < L::D; ++a) velocity[std::size_t(a)] = u[std::size_t(a)];
  lattice.setVelocity(velocity);
  lattice.setSolid(solid);
  lattice.setConcentration(std::vector<double>(solid.size(), kFeed));
  for (long t = 0; t < steps; ++t) lattice.step();
  const std::vector<double> c = lattice.concentration();
  double worst = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!solid[k]) worst = std::max(worst, std::abs(c[k] - kFeed) / kFeed);
  }
  return worst;
}

// The flow through the right side: its fluid nodes' u_x.
double outflow(std::array<int, 3> n, const std::vector<std::uint8_t>& solid,
               const std::vector<double>& ux) {
  double sum = 0.0;
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y) {
      const std::size_t k = std::size_t(n[0] - 1) + std::size_t(n[0]) * (y + std::size_t(n[1]) * z);
      if (!solid[k]) sum += ux[k];
    }
  return sum;
}

template <class L>
void check(std::array<int, 3> n, const std::vector<leach::LatticeParticle>& particles,
           std::vector<std::vector<double>> u, long steps) {
  leach::LatticeBlock block;
  block.size = block.global = n;
  block.periodic = {false, true, L::D == 3};
  const leach::ParticleSurfaces surfaces = leach::particleSurfaces<L>(block, particles);
  leach::CarrierLattice lattice;
  lattice.n = n;
  lattice.dimension = L::D;
  lattice.periodic = block.periodic;
  lattice.open[int(lbm::Side::Left)] = lattice.open[int(lbm::Side::Right)] = true;
  lattice.keepFlowThrough = int(lbm::Side::Right);
  std::vector<std::vector<double>> fitted = u;
  for (auto& ua : u)
    for (std::size_t k = 0; k < ua.size(); ++k)
      if (surfaces.solid[k]) ua[k] = 0.0;
  const leach::CarrierFit fit = leach::conservingCarrier(lattice, surfaces.solid, fitted);
  EXPECT_LE(fit.after, 1e-8);
  EXPECT_NEAR(outflow(n, surfaces.solid, fitted[0]), outflow(n, surfaces.solid, u[0]),
              1e-8 * outflow(n, surfaces.solid, u[0]));
  const double raw = departure<L>(n, surfaces.solid, u, steps);
  const double conserved = departure<L>(n, surfaces.solid, fitted, steps);
  std::printf(
      "%s: imbalance %.2e -> %.2e of the largest speed (%d iterations); a uniform feed departs "
      "by %.2e on the flow, %.2e on the carrier (the scheme's own (tau- - 1/2) U / R: %.2e)\n",
      L::D == 2 ? "2D" : "3D", fit.before, fit.after, fit.iterations, raw, conserved,
      kDiffusivity / L::cs2 * speed(u) /
          std::min_element(particles.begin(), particles.end(), [](const auto& a, const auto& b) {
            return a.r < b.r;
          })->r);
  double smallest = particles[0].r;
  for (const auto& p : particles) smallest = std::min(smallest, p.r);
  const double scheme = kDiffusivity / L::cs2 * speed(u) / smallest;
  EXPECT_LE(conserved, 3.0 * scheme);
  EXPECT_GE(raw, 1e-2);  // what the fit is for
}

// Potential flow past disks in a channel (periodic across), each disk's doublet superposed.
TEST(ConservingCarrier, AUniformFeedStaysUniformPastDisks) {
  const std::array<int, 3> n = {64, 20, 1};
  const std::vector<leach::LatticeParticle> disks = {
      {16.0, 9.5, 0, 4.5}, {32.0, 12.0, 0, 4.0}, {46.0, 7.0, 0, 5.0}};
  const double U = 0.02;
  std::vector<std::vector<double>> u(2, std::vector<double>(std::size_t(n[0]) * n[1], U));
  u[1].assign(u[1].size(), 0.0);
  for (int y = 0; y < n[1]; ++y)
    for (int x = 0; x < n[0]; ++x) {
      const std::size_t k = std::size_t(x) + std::size_t(n[0]) * y;
      for (const auto& d : disks) {
        const double dx = x - d.x, dy = y - d.y, r2 = dx * dx + dy * dy;
        if (r2 < d.r * d.r) continue;
        u[0][k] -= U * d.r * d.r * (dx * dx - dy * dy) / (r2 * r2);
        u[1][k] -= U * d.r * d.r * 2.0 * dx * dy / (r2 * r2);
      }
    }
  check<lbm::D2Q5>(n, disks, u, 20000);
}

// Potential flow past a sphere in a box (periodic across): u = U x^ + U R^3 / 2 (x^ / r^3 -
// 3 x r / r^5).
TEST(ConservingCarrier, AUniformFeedStaysUniformPastASphere) {
  const std::array<int, 3> n = {40, 20, 20};
  const leach::LatticeParticle sphere = {18.0, 9.5, 9.5, 5.0};
  const double U = 0.02, R3 = std::pow(sphere.r, 3);
  const std::size_t nodes = std::size_t(n[0]) * n[1] * n[2];
  std::vector<std::vector<double>> u(3, std::vector<double>(nodes, 0.0));
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        const std::size_t k = std::size_t(x) + std::size_t(n[0]) * (y + std::size_t(n[1]) * z);
        const double r[3] = {x - sphere.x, y - sphere.y, z - sphere.z};
        const double rr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (rr < sphere.r) continue;
        for (int a = 0; a < 3; ++a) {
          u[std::size_t(a)][k] = (a == 0 ? U : 0.0) + 0.5 * U * R3 *
                                                          ((a == 0 ? 1.0 : 0.0) / std::pow(rr, 3) -
                                                           3.0 * r[0] * r[a] / std::pow(rr, 5));
        }
      }
  check<lbm::D3Q7>(n, {sphere}, u, 4000);
}

}  // namespace
