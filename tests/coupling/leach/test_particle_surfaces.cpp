// Where the leach's particles meet the solute lattice (leach/particle_surfaces.h): the reagent
// taken up by a sphere (3D) and a disk (2D) through a resolved diffusion film against the closed
// forms of the concentric sphere and cylinder, at two resolutions; the sinks taking exactly the
// particles' uptake and sharing it back; blocks that together are the whole lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "advection_diffusion.h"
#include "particle_surfaces.h"

using namespace lbdem;
using leach::LatticeBlock;
using leach::LatticeParticle;

namespace {

// One particle of radius R (nodes) at the centre of a box, still fluid of diffusivity Dl, the
// concentration held at cInf beyond Rout by a reservoir (every node there relaxed half-way to
// cInf each step: sink 1/2, source cInf / 2), the particle taking up K C_s with K = area k (k
// the surface rate constant, lattice units). The steady uptake of the concentric geometry:
//   sphere:   N = 4 pi R^2 k C_s, C_s = cInf / (1 + (k R^2 / Dl)(1/R - 1/Rout));
//   cylinder: N = 2 pi R k C_s,   C_s = cInf / (1 + (k R / Dl) ln(Rout / R)).
// Returns the lattice's steady uptake over the closed form's, less 1.
template <class L>
double uptakeAgainstClosedForm(double R, double damkohler) {
  constexpr int D = L::D;
  const double Dl = 0.1, cInf = 1.0, Rout = 2.5 * R;
  const double k = damkohler * Dl / R;  // Da = k R / D: the reaction's against the film's
  const int n = 2 * int(std::ceil(Rout)) + 5;
  const double c = 0.5 * (n - 1);
  lbm::TransportParameters p;
  p.diffusivity = Dl;
  for (auto& s : p.sides) s.type = lbm::TransportSideType::ZeroFlux;
  lbm::AdvectionDiffusion<L> lattice({n, n, D == 3 ? n : 1}, p);
  LatticeBlock block;
  for (int a = 0; a < D; ++a) block.size[a] = block.global[a] = n;
  const std::vector<LatticeParticle> particle = {{c, c, D == 3 ? c : 0.0, R}};
  const leach::ParticleSurfaces surfaces = leach::particleSurfaces<L>(block, particle);
  std::array<std::vector<double>, D> u;
  for (auto& v : u) v.assign(lattice.nodes(), 0.0);
  lattice.setVelocity(u);
  lattice.setSolid(surfaces.solid);
  const double area = D == 3 ? 4 * M_PI * R * R : 2 * M_PI * R;
  const double K = area * k;
  const leach::SurfaceSinks sinks = leach::surfaceSinks(surfaces, {K}, surfaces.links);
  // The reservoir, and the start: the closed form's profile C = a + b / r (3D), a + b ln r (2D).
  const double cs = D == 3 ? cInf / (1 + k * R * R / Dl * (1 / R - 1 / Rout))
                           : cInf / (1 + k * R / Dl * std::log(Rout / R));
  const double exact = K * cs;
  std::vector<lbm::NodeRate> allSinks = sinks.sinks, sources;
  std::vector<double> start(lattice.nodes(), 0.0);
  for (int z = 0; z < (D == 3 ? n : 1); ++z) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const std::size_t node = lattice.node(x, y, z);
        const double r =
            std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (D == 3 ? (z - c) * (z - c) : 0.0));
        if (surfaces.solid[node]) continue;
        const double rr = std::max(r, R);
        start[node] = D == 3 ? cs + (cInf - cs) * (1 / R - 1 / rr) / (1 / R - 1 / Rout)
                             : cs + (cInf - cs) * std::log(rr / R) / std::log(Rout / R);
        if (r > Rout) {
          allSinks.push_back({node, 0.5});
          sources.push_back({node, 0.5 * cInf});
          start[node] = cInf;
        }
      }
    }
  }
  lattice.setConcentration(start);
  lattice.setSinks(allSinks);
  lattice.setSources(sources);
  // To steady state: the uptake changes by less than 1e-7 of itself over 500 steps (the slowest
  // mode decays over Rout^2 / Dl steps, a few thousand; the start is near the end).
  auto uptake = [&] {
    const std::vector<double>& consumed = lattice.consumed();
    return std::accumulate(consumed.begin(), consumed.begin() + long(sinks.sinks.size()), 0.0);
  };
  double last = 0.0;
  long steps = 0;
  for (;;) {
    for (int t = 0; t < 500; ++t) lattice.step();
    steps += 500;
    const double now = uptake();
    if (std::abs(now - last) < 1e-7 * now || steps > 200000) break;
    last = now;
  }
  const double error = uptake() / exact - 1.0;
  std::printf(
      "%s R = %.0f, Da = %.1f: %ld steps, uptake %.6e against %.6e: %+.3e (%zu surface "
      "nodes, %ld links)\n",
      L::name, R, damkohler, steps, uptake(), exact, error, surfaces.nodes[0].size(),
      surfaces.links[0]);
  return error;
}

}  // namespace

// The surface concentration is the surface nodes' own, which lie about half a node outside the
// bounce-back surface, where C is higher by the film's gradient: the uptake comes out high by
// O(dx / R), first order, most where the reaction is fast against the film (Da = k R / D = 3;
// measured 9.5 % and 4.6 % at R = 4 and 8 nodes; 1.9 % and 1.0 % at Da = 0.3). Each is held to
// 0.5 / R and to first order: halving the node spacing halves the error (0.4 to 0.6 of it).
static void expectFirstOrder(double coarse, double fine, double coarseR) {
  EXPECT_LT(std::abs(coarse), 0.5 / coarseR);
  EXPECT_LT(std::abs(fine), 0.5 / (2 * coarseR));
  EXPECT_GT(fine / coarse, 0.4);
  EXPECT_LT(fine / coarse, 0.6);
}

TEST(ParticleSurfaces, SphereUptakeThroughAResolvedFilmAgainstTheConcentricSpheres) {
  for (double da : {0.3, 3.0}) {
    expectFirstOrder(uptakeAgainstClosedForm<lbm::D3Q7>(4.0, da),
                     uptakeAgainstClosedForm<lbm::D3Q7>(8.0, da), 4.0);
  }
}

TEST(ParticleSurfaces, DiskUptakeThroughAResolvedFilmAgainstTheConcentricCylinders) {
  for (double da : {0.3, 3.0}) {
    expectFirstOrder(uptakeAgainstClosedForm<lbm::D2Q5>(8.0, da),
                     uptakeAgainstClosedForm<lbm::D2Q5>(16.0, da), 8.0);
  }
}

// Two disks a node apart, so that some fluid nodes lie on both surfaces: each particle's sinks
// add up to its uptake, and on a uniform field what the sinks take is shared back as K_p C.
TEST(ParticleSurfaces, SinksTakeEachParticlesUptakeAndShareItBack) {
  const int n = 40;
  LatticeBlock block;
  block.size = block.global = {n, n, 1};
  const std::vector<LatticeParticle> disks = {{12.3, 20.0, 0.0, 7.2}, {27.6, 20.4, 0.0, 6.9}};
  const leach::ParticleSurfaces surfaces = leach::particleSurfaces<lbm::D2Q5>(block, disks);
  const std::vector<double> uptake = {0.8, 0.3};
  const leach::SurfaceSinks sinks = leach::surfaceSinks(surfaces, uptake, surfaces.links);
  std::vector<double> asked(2, 0.0);
  int shared = 0;
  for (std::size_t k = 0; k < sinks.sinks.size(); ++k) {
    shared += sinks.begin[k + 1] - sinks.begin[k] > 1;
    for (std::uint32_t j = sinks.begin[k]; j < sinks.begin[k + 1]; ++j) {
      asked[sinks.owners[j]] += sinks.sinks[k].rate * sinks.share[j];
    }
  }
  ASSERT_GT(shared, 0);  // the disks share surface nodes
  for (int p = 0; p < 2; ++p) EXPECT_NEAR(asked[p], uptake[p], 1e-14 * uptake[p]);
  lbm::TransportParameters params;
  params.diffusivity = 0.1;
  lbm::AdvectionDiffusion<lbm::D2Q5> lattice({n, n, 1}, params);
  lattice.setVelocity(
      {std::vector<double>(lattice.nodes(), 0.0), std::vector<double>(lattice.nodes(), 0.0)});
  lattice.setSolid(surfaces.solid);
  lattice.setConcentration(std::vector<double>(lattice.nodes(), 0.7));
  lattice.setSinks(sinks.sinks);
  lattice.react();
  const std::vector<double> taken = leach::particleConsumption(sinks, lattice.consumed(), 2);
  for (int p = 0; p < 2; ++p) EXPECT_NEAR(taken[p], 0.7 * uptake[p], 1e-13);
  EXPECT_NEAR(taken[0] + taken[1], lattice.reacted(), 1e-14);
}

// A lattice periodic along x cut into three blocks along x, with a sphere across a cut and one
// across the periodic ends: the blocks' covered nodes and surfaces are the whole lattice's.
TEST(ParticleSurfaces, BlocksTogetherAreTheWholeLattice) {
  const std::array<int, 3> global = {30, 14, 12};
  const std::vector<LatticeParticle> spheres = {
      {10.2, 6.5, 5.8, 4.3}, {0.4, 7.1, 6.2, 3.9}, {19.6, 3.0, 9.0, 2.6}};
  LatticeBlock whole;
  whole.size = whole.global = global;
  whole.periodic = {true, false, false};
  const leach::ParticleSurfaces all = leach::particleSurfaces<lbm::D3Q7>(whole, spheres);
  auto wholeNode = [&](int x, int y, int z) {
    return std::size_t(x) + std::size_t(global[0]) * (std::size_t(y) + std::size_t(global[1]) * z);
  };
  // The second sphere covers x = 27 to 29 across the periodic ends (its image at x = 30.4).
  EXPECT_EQ(all.solid[wholeNode(27, 7, 6)], 1);
  EXPECT_EQ(all.solid[wholeNode(29, 7, 6)], 1);
  EXPECT_EQ(all.solid[wholeNode(26, 7, 6)], 0);
  const int cuts[4] = {0, 9, 20, 30};
  std::vector<long> links(spheres.size(), 0);
  std::vector<std::vector<int>> linksAt(spheres.size(), std::vector<int>(all.solid.size(), 0));
  std::vector<std::uint8_t> solid(all.solid.size(), 0);
  for (int b = 0; b < 3; ++b) {
    LatticeBlock block = whole;
    block.origin = {cuts[b], 0, 0};
    block.size = {cuts[b + 1] - cuts[b], global[1], global[2]};
    const leach::ParticleSurfaces part = leach::particleSurfaces<lbm::D3Q7>(block, spheres);
    auto globalNode = [&](std::size_t k) {
      const std::size_t nx = std::size_t(block.size[0]), ny = std::size_t(global[1]);
      const std::size_t x = k % nx, y = (k / nx) % ny, z = k / (nx * ny);
      return x + std::size_t(cuts[b]) + std::size_t(global[0]) * (y + ny * z);
    };
    for (std::size_t k = 0; k < part.solid.size(); ++k) solid[globalNode(k)] = part.solid[k];
    for (std::size_t p = 0; p < spheres.size(); ++p) {
      links[p] += part.links[p];
      for (const leach::SurfaceNode& s : part.nodes[p]) linksAt[p][globalNode(s.node)] += s.links;
    }
  }
  EXPECT_EQ(solid, all.solid);
  for (std::size_t p = 0; p < spheres.size(); ++p) {
    EXPECT_EQ(links[p], all.links[p]) << "particle " << p;
    std::vector<int> expected(all.solid.size(), 0);
    for (const leach::SurfaceNode& s : all.nodes[p]) expected[s.node] = s.links;
    EXPECT_EQ(linksAt[p], expected) << "particle " << p;
    EXPECT_GT(all.links[p], 50);
  }
}

TEST(ParticleSurfaces, RefusesBadParticlesBlocksAndRates) {
  LatticeBlock block;
  block.size = block.global = {20, 20, 1};
  EXPECT_THROW(leach::particleSurfaces<lbm::D2Q5>(block, {{5, 5, 0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(leach::particleSurfaces<lbm::D2Q5>(block, {{5, 5, 0, NAN}}), std::invalid_argument);
  LatticeBlock outside = block;
  outside.origin = {5, 0, 0};
  EXPECT_THROW(leach::particleSurfaces<lbm::D2Q5>(outside, {{5, 5, 0, 2.0}}),
               std::invalid_argument);
  const leach::ParticleSurfaces s = leach::particleSurfaces<lbm::D2Q5>(block, {{10, 10, 0, 3.0}});
  EXPECT_THROW(leach::surfaceSinks(s, {1.0, 2.0}, s.links), std::invalid_argument);
  EXPECT_THROW(leach::surfaceSinks(s, {-1.0}, s.links), std::invalid_argument);
  EXPECT_THROW(leach::surfaceSinks(s, {1.0}, {s.links[0] - 1}), std::invalid_argument);
  try {
    leach::surfaceSinks(s, {1e3}, s.links);  // some 100 per link: far above 1/2 per step
    ADD_FAILURE() << "a rate above 1/2 was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("above the lattice's 1/2"), std::string::npos) << e.what();
  }
}
