// The solute lattice's balance and exactness, in double and single precision: the solute of a
// bed conserved to round-off (or to single precision's rounding) in a closed box, in minus out
// equal to the change held in an open channel, two blocks exchanging their faces giving the bits
// of one, one and two threads alike, and a restored state stepping on to the same bits.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <tuple>
#include <vector>

#include "advection_diffusion.h"
#include "lattice_test_support.h"

using namespace lbdem::lbm;
using lbdem::test::singleDriftBound;

namespace {

// Random solid nodes (a bed) in a box with zero-flux sides and a swirling velocity field: the
// solute is conserved to round-off and none enters the solid. Returns the relative change of the
// mass over the run.
double closedBox(Precision precision, int steps) {
  TransportParameters p;
  p.diffusivity = 0.02;
  p.precision = precision;
  const int n = 40;
  AdvectionDiffusion<D2Q5> s({n, n, 1}, p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::uint8_t> solid(s.nodes(), 0);
  for (int k = 0; k < 12; ++k) {  // disks of radius 4
    const double cx = 4 + 32 * unit(rng), cy = 4 + 32 * unit(rng);
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) < 16.0) solid[s.node(x, y)] = 1;
      }
    }
  }
  std::array<std::vector<double>, 2> u{std::vector<double>(s.nodes()),
                                       std::vector<double>(s.nodes())};
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      u[0][s.node(x, y)] = 0.05 * std::sin(M_PI * (y + 0.5) / n);
      u[1][s.node(x, y)] = -0.05 * std::sin(M_PI * (x + 0.5) / n);
    }
  }
  s.setVelocity(u);
  s.setSolid(solid);
  std::vector<double> c(s.nodes());
  for (std::size_t k = 0; k < c.size(); ++k) c[k] = unit(rng);
  s.setConcentration(c);
  const double mass = s.mass();
  for (int t = 0; t < steps; ++t) s.step();
  const std::vector<double> after = s.concentration();
  for (std::size_t k = 0; k < after.size(); ++k) {
    if (solid[k]) {
      EXPECT_EQ(after[k], 0.0);
    }
  }
  for (double in : s.inflow()) EXPECT_EQ(in, 0.0);
  std::printf("closed box, %s: mass drift %.3e over %d steps (%.1f %% of T 2^-24)\n",
              precisionName(precision).data(), s.mass() / mass - 1.0, steps,
              100.0 * std::abs(s.mass() / mass - 1.0) / (steps * 0x1p-24));
  return s.mass() / mass - 1.0;
}

TEST(AdvectionDiffusion, ClosedBoxWithABedConservesTheSolute) {
  EXPECT_NEAR(closedBox(Precision::Double, 2000), 0.0, 1e-13);
}

TEST(AdvectionDiffusionSingle, ClosedBoxWithABedConservesTheSolute) {
  EXPECT_NEAR(closedBox(Precision::Single, 2000), 0.0, singleDriftBound(2000));
}

// An open channel through a bed, solute entering at concentration 1 on the left and leaving on
// the right: the mass held changes by what came in minus what went out, to round-off (in single
// precision: to the rounding of the populations held, at most singleDriftBound(T) of the mass
// held; what comes in is counted as it is stored). Returns held - (in - out), held and in.
std::tuple<double, double, double> openChannel(Precision precision) {
  TransportParameters p;
  p.diffusivity = 0.01;
  p.precision = precision;
  p.sides[int(Side::Left)] = {TransportSideType::Concentration, 1.0};
  p.sides[int(Side::Right)] = {TransportSideType::Outflow, 0.0};
  const int nx = 120, ny = 30;
  AdvectionDiffusion<D2Q5> s({nx, ny, 1}, p);
  std::vector<std::uint8_t> solid(s.nodes(), 0);
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const double dx = std::fmod(x, 20.0) - 10.0, dy = std::fmod(y, 10.0) - 5.0;
      if (x > 20 && x < 100 && dx * dx + dy * dy < 9.0) solid[s.node(x, y)] = 1;
    }
  }
  s.setSolid(solid);
  std::array<std::vector<double>, 2> u{std::vector<double>(s.nodes(), 0.04),
                                       std::vector<double>(s.nodes(), 0.0)};
  s.setVelocity(u);
  s.setConcentration(std::vector<double>(s.nodes(), 0.0));
  for (int t = 0; t < 4000; ++t) s.step();
  const double in = std::accumulate(s.inflow().begin(), s.inflow().end(), 0.0);
  const double out = std::accumulate(s.outflow().begin(), s.outflow().end(), 0.0);
  EXPECT_GT(out, 0.1 * in);  // the front has reached the outlet
  std::printf(
      "open channel, %s: in %.6f, out %.6f, held %.6f, held / (in - out) - 1 = %.3e (%.1f %% "
      "of T 2^-24)\n",
      precisionName(precision).data(), in, out, s.mass(), s.mass() / (in - out) - 1.0,
      100.0 * std::abs(s.mass() / (in - out) - 1.0) / (4000 * 0x1p-24));
  return {s.mass() - (in - out), s.mass(), in};
}

TEST(AdvectionDiffusion, OpenChannelBalancesInflowOutflowAndHoldup) {
  const auto [imbalance, held, in] = openChannel(Precision::Double);
  EXPECT_NEAR(imbalance, 0.0, 1e-12 * in);
}

TEST(AdvectionDiffusionSingle, OpenChannelBalancesInflowOutflowAndHoldup) {
  const auto [imbalance, held, in] = openChannel(Precision::Single);
  EXPECT_NEAR(imbalance, 0.0, singleDriftBound(4000) * held);
}

// Neighbour sides: a D3Q7 box cut in two along x, the halves handing each other the populations
// that cross the cut (leaving() into the other's entering(), as transport_exchange.h does over
// MPI), and periodic along y through Neighbour sides that face themselves, gives the single
// block's concentration and side balances to the bit; spheres of solid lie across the cut.
void twoBlocks(Precision precision) {
  const int nx = 30, ny = 12, nz = 10, cut = 13;
  TransportParameters whole;
  whole.diffusivity = 0.03;
  whole.precision = precision;
  whole.sides[int(Side::Left)] = {TransportSideType::Concentration, 1.0};
  whole.sides[int(Side::Right)] = {TransportSideType::Outflow, 0.0};
  whole.sides[int(Side::Bottom)].type = whole.sides[int(Side::Top)].type =
      TransportSideType::Periodic;
  // Off-centre spheres, so that solid nodes face fluid ones across the cut (x = 12 | 13) and
  // across the periodic wrap (y = 11 | 0): those links must bounce back.
  auto solidAt = [&](int x, int y, int z) {
    const double a = x - 14.2, b = y - 5.0, c = z - 4.5, d = x - 21.0;
    const double e = y < ny / 2 ? y - 0.3 : y - ny - 0.3;  // nearest image along y
    return a * a + b * b + c * c < 9.0 || d * d + e * e + c * c < 7.0;
  };
  auto field = [&](int x0, int n) {  // velocity and solid of the block [x0, x0 + n)
    std::array<std::vector<double>, 3> u;
    for (auto& v : u) v.assign(std::size_t(n) * ny * nz, 0.0);
    std::vector<std::uint8_t> solid(std::size_t(n) * ny * nz, 0);
    for (int z = 0; z < nz; ++z) {
      for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < n; ++x) {
          const std::size_t k = std::size_t(x) + std::size_t(n) * (y + std::size_t(ny) * z);
          const int gx = x0 + x;
          u[0][k] = 0.04 + 0.01 * std::sin(2 * M_PI * y / ny);
          u[1][k] = 0.02 * std::cos(2 * M_PI * gx / nx);
          u[2][k] = 0.01 * std::sin(2 * M_PI * (gx + y) / nx);
          solid[k] = solidAt(gx, y, z);
        }
      }
    }
    return std::make_pair(u, solid);
  };
  AdvectionDiffusion<D3Q7> one({nx, ny, nz}, whole);
  {
    auto [u, solid] = field(0, nx);
    one.setVelocity(u);
    one.setSolid(solid);
  }
  TransportParameters left = whole, right = whole;
  left.sides[int(Side::Right)].type = TransportSideType::Neighbour;
  right.sides[int(Side::Left)].type = TransportSideType::Neighbour;
  for (TransportParameters* p : {&left, &right}) {
    p->sides[int(Side::Bottom)].type = p->sides[int(Side::Top)].type = TransportSideType::Neighbour;
  }
  AdvectionDiffusion<D3Q7> a({cut, ny, nz}, left), b({nx - cut, ny, nz}, right);
  for (auto [block, x0, n] : {std::tuple{&a, 0, cut}, std::tuple{&b, cut, nx - cut}}) {
    auto [u, solid] = field(x0, n);
    block->setVelocity(u);
    block->setSolid(solid);
  }
  for (auto [block, other, cutSide] :
       {std::tuple{&a, &b, Side::Right}, std::tuple{&b, &a, Side::Left}}) {
    std::array<std::vector<std::uint8_t>, kSides> across;
    across[int(cutSide)] = other->faceSolid(Side(int(cutSide) ^ 1));
    across[int(Side::Bottom)] = block->faceSolid(Side::Top);
    across[int(Side::Top)] = block->faceSolid(Side::Bottom);
    block->setNeighbourSolid(across);
  }
  std::vector<double> buffer;
  for (int t = 0; t < 400; ++t) {
    const double inlet = t < 100 ? 1.0 : 0.0;
    one.setSideConcentration(Side::Left, inlet);
    a.setSideConcentration(Side::Left, inlet);
    one.step();
    a.collide();
    b.collide();
    a.leaving(Side::Right, b.entering(Side::Left));
    b.leaving(Side::Left, a.entering(Side::Right));
    for (AdvectionDiffusion<D3Q7>* block : {&a, &b}) {
      block->leaving(Side::Top, buffer);
      block->leaving(Side::Bottom, block->entering(Side::Top));
      block->entering(Side::Bottom) = buffer;
    }
    a.stream();
    b.stream();
  }
  const std::vector<double> c = one.concentration(), ca = a.concentration(), cb = b.concentration();
  int differ = 0;
  double held = 0.0;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        const double split = x < cut ? ca[a.node(x, y, z)] : cb[b.node(x - cut, y, z)];
        differ += split != c[one.node(x, y, z)];
        held += c[one.node(x, y, z)];
      }
    }
  }
  EXPECT_GT(held, 1.0);  // the pulse is inside
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(a.inflow()[int(Side::Left)], one.inflow()[int(Side::Left)]);
  EXPECT_EQ(a.outflow()[int(Side::Left)], one.outflow()[int(Side::Left)]);
  EXPECT_EQ(b.outflow()[int(Side::Right)], one.outflow()[int(Side::Right)]);
  EXPECT_EQ(b.inflow()[int(Side::Right)], one.inflow()[int(Side::Right)]);
  EXPECT_GT(one.outflow()[int(Side::Right)], 0.0);  // some has left
  EXPECT_EQ(a.inflow()[int(Side::Right)], 0.0);     // the cut is not an open side
}

TEST(AdvectionDiffusion, TwoBlocksExchangingTheirFacesAreOneBlock) { twoBlocks(Precision::Double); }

// The faces cross in double (the collided value) and are rounded where they are stored, as the
// single block rounds what it pulls: the same bits.
TEST(AdvectionDiffusionSingle, TwoBlocksExchangingTheirFacesAreOneBlock) {
  twoBlocks(Precision::Single);
}

// The threads share the nodes and rows; the fields and the side balances do not depend on how
// many there are (bitwise).
void oneAndTwoThreads(Precision precision) {
  auto run = [precision](int threads) {
    omp_set_num_threads(threads);
    TransportParameters p;
    p.diffusivity = 0.01;
    p.precision = precision;
    p.sides[int(Side::Bottom)] = {TransportSideType::Concentration, 1.0};
    p.sides[int(Side::Top)] = {TransportSideType::Outflow, 0.0};
    AdvectionDiffusion<D2Q5> s({37, 53, 1}, p);
    std::array<std::vector<double>, 2> u{std::vector<double>(s.nodes(), 0.01),
                                         std::vector<double>(s.nodes(), 0.03)};
    s.setVelocity(u);
    s.setConcentration(std::vector<double>(s.nodes(), 0.0));
    for (int t = 0; t < 600; ++t) s.step();
    omp_set_num_threads(1);
    return std::make_tuple(s.concentration(), s.inflow(), s.outflow());
  };
  const auto one = run(1), two = run(2);
  EXPECT_EQ(std::get<0>(one), std::get<0>(two));
  EXPECT_EQ(std::get<1>(one), std::get<1>(two));
  EXPECT_EQ(std::get<2>(one), std::get<2>(two));
}

TEST(AdvectionDiffusion, OneAndTwoThreadsGiveTheSameBits) { oneAndTwoThreads(Precision::Double); }

TEST(AdvectionDiffusionSingle, OneAndTwoThreadsGiveTheSameBits) {
  oneAndTwoThreads(Precision::Single);
}

// A checkpoint's state (populationsByNode or population(i) one direction at a time, sideCounts,
// the step count) restored into a new lattice steps on to the bits of the lattice it came from:
// in single precision the stored floats are given as doubles, exactly, and restored as they were.
void restoredStepsOn(Precision precision) {
  TransportParameters p;
  p.diffusivity = 0.015;
  p.precision = precision;
  p.sides[int(Side::Left)] = {TransportSideType::Concentration, 1.0};
  p.sides[int(Side::Right)] = {TransportSideType::Outflow, 0.0};
  const int nx = 45, ny = 21;
  std::vector<std::uint8_t> solid(std::size_t(nx) * ny, 0);
  std::array<std::vector<double>, 2> u{std::vector<double>(solid.size()),
                                       std::vector<double>(solid.size())};
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const std::size_t k = std::size_t(x) + std::size_t(nx) * y;
      solid[k] = (x - 22) * (x - 22) + (y - 10) * (y - 10) < 16;
      u[0][k] = 0.03 + 0.01 * std::sin(0.3 * y);
      u[1][k] = 0.01 * std::cos(0.2 * x);
    }
  }
  auto make = [&] {
    AdvectionDiffusion<D2Q5> s({nx, ny, 1}, p);
    s.setVelocity(u);
    s.setSolid(solid);
    return s;
  };
  AdvectionDiffusion<D2Q5> a = make();
  a.setConcentration(std::vector<double>(a.nodes(), 0.0));
  for (int t = 0; t < 300; ++t) a.step();
  const std::vector<double> byNode = a.populationsByNode();
  std::vector<double> direction(a.nodes());
  for (int i = 0; i < D2Q5::Q; ++i) {
    a.population(i, direction.data());
    for (std::size_t n = 0; n < a.nodes(); ++n) {
      ASSERT_EQ(direction[n], byNode[n * D2Q5::Q + std::size_t(i)]);
    }
  }
  if (precision == Precision::Single) {
    for (double v : byNode) ASSERT_EQ(v, double(float(v)));  // the stored floats
  }
  AdvectionDiffusion<D2Q5> b = make();
  b.restore(byNode, a.sideCounts(), a.stepCount());
  EXPECT_EQ(b.populationsByNode(), byNode);
  for (int t = 0; t < 200; ++t) {
    a.step();
    b.step();
  }
  EXPECT_EQ(b.populationsByNode(), a.populationsByNode());
  EXPECT_EQ(b.inflow(), a.inflow());
  EXPECT_EQ(b.outflow(), a.outflow());
  EXPECT_EQ(b.stepCount(), 500);
  EXPECT_GT(a.mass(), 10.0);  // the solute has come in
}

TEST(AdvectionDiffusion, RestoredStateStepsOnToTheSameBits) { restoredStepsOn(Precision::Double); }

TEST(AdvectionDiffusionSingle, RestoredStateStepsOnToTheSameBits) {
  restoredStepsOn(Precision::Single);
}

}  // namespace

// A pocket that only an outflow side feeds: two fluid nodes in a corner of the outlet, walled
// in by solid and a zero-flux side, the carrier coming in through the outlet at one and leaving
// through it at the other (a recirculation under a particle resting on the outlet, as a
// pressure outlet gives it). What comes back in through an outflow side brings no solute, and
// what the walled node would copy also bounces back, so the pocket can only lose what it holds,
// at any speed the solute lattice takes (to 0.3 nodes per step). Copying the inflowing populations
// from the node's own (the outflow's rule where the flow leaves), or setting them to the
// equilibrium of its concentration, duplicates what also bounces back there: the loop then grew by
// 90 orders of magnitude over these steps at u = 0.05.
template <class L>
void outflowPocket(double speed) {
  TransportParameters p;
  p.diffusivity = 0.01;
  p.sides[int(Side::Bottom)] = {TransportSideType::Outflow, 0.0};
  const std::array<int, 3> n{6, 4, L::D == 3 ? 3 : 1};
  AdvectionDiffusion<L> s(n, p);
  std::vector<std::uint8_t> solid(s.nodes(), 1);
  const std::size_t in = s.node(5, 0, 0), out = s.node(4, 0, 0);
  solid[in] = solid[out] = 0;
  std::array<std::vector<double>, L::D> u;
  for (auto& component : u) component.assign(s.nodes(), 0.0);
  u[0][in] = u[0][out] = -speed;  // across, from the corner to its neighbour
  u[1][in] = speed;               // in through the outlet
  u[1][out] = -speed;             // and out again
  s.setVelocity(u);
  s.setSolid(solid);
  std::vector<double> c(s.nodes(), 0.0);
  c[in] = c[out] = 1.0;
  s.setConcentration(c);
  double most = 0.0;
  for (int t = 0; t < 20000; ++t) {
    s.step();
    most = std::max(most, s.mass());
  }
  std::printf("%s pocket at u %.3g: mass %.9f after 20000 steps, at most %.9f\n", L::name, speed,
              s.mass(), most);
  EXPECT_LE(most, 2.0 * (1.0 + 1e-12));
  EXPECT_LT(std::abs(s.mass()), 1e-9);  // washed out, to round-off
}

TEST(AdvectionDiffusion, AnOutflowPocketFedOnlyThroughTheSideGainsNoSolute) {
  for (double speed : {0.009, 0.05, 0.2, 0.3}) {
    outflowPocket<D2Q5>(speed);
    outflowPocket<D3Q7>(speed);
  }
}
