// The solute lattice's reactions (advection_diffusion.h, setSinks and setSources): a uniform
// first-order sink decays a uniform field geometrically, a periodic source against a uniform
// sink settles on the reaction-diffusion solution (second order in the resolution), the solute
// held balances what came in, went out, reacted and was released, in both precisions, and a
// block cut in two with reactions on its faces gives the bits of the whole.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "advection_diffusion.h"

using namespace lbdem::lbm;

namespace {

using T = TransportSideType;

template <class L>
std::array<std::vector<double>, L::D> uniformVelocity(std::size_t nodes, double ux) {
  std::array<std::vector<double>, L::D> u;
  for (auto& c : u) c.assign(nodes, 0.0);
  u[0].assign(nodes, ux);
  return u;
}

// Every node a sink of the same rate: a uniform field stays uniform and, the sink taking
// rate x C each step, C_t = C_0 (1 - rate)^t exactly; the products of the lattice's sums and
// the power differ by round-off (t of them, 1e-16 each).
template <class L>
void uniformDecay(std::array<int, 3> n) {
  TransportParameters p;
  p.diffusivity = 0.05;
  for (auto& s : p.sides) s.type = T::Periodic;
  AdvectionDiffusion<L> s(n, p);
  s.setVelocity(uniformVelocity<L>(s.nodes(), 0.03));
  s.setConcentration(std::vector<double>(s.nodes(), 0.8));
  const double rate = 0.01;
  std::vector<typename AdvectionDiffusion<L>::NodeRate> sinks;
  for (std::size_t k = 0; k < s.nodes(); ++k) sinks.push_back({k, rate});
  s.setSinks(sinks);
  const double m0 = s.mass();
  const int steps = 300;
  for (int t = 0; t < steps; ++t) s.step();
  const double exact = 0.8 * std::pow(1.0 - rate, steps);
  double worst = 0.0;
  for (double c : s.concentration()) worst = std::max(worst, std::abs(c / exact - 1.0));
  EXPECT_LT(worst, 1e-12) << L::name;
  EXPECT_NEAR(s.reacted(), m0 - s.mass(), 1e-12 * m0) << L::name;
  EXPECT_NEAR(s.reacted(), m0 * (1.0 - std::pow(1.0 - rate, steps)), 1e-12 * m0) << L::name;
}

// A periodic row of N nodes with the source A (1 + cos kx) at every node and the sink lambda C:
// the steady field of D C'' - lambda C + A (1 + cos kx) = 0 is C = A / lambda + A cos kx /
// (lambda + D k^2). Diffusive scaling (lambda ~ 1/N^2 at the same D) keeps the Thiele number
// fixed, so the error of the cosine's amplitude falls as 1/N^2. Returns the largest error of the
// field relative to the cosine's amplitude.
double periodicReactionDiffusion(int N) {
  TransportParameters p;
  p.diffusivity = 0.1;
  for (auto& s : p.sides) s.type = T::Periodic;
  AdvectionDiffusion<D2Q5> s({N, 1, 1}, p);
  s.setVelocity(uniformVelocity<D2Q5>(s.nodes(), 0.0));
  const double k = 2.0 * M_PI / N, lambda = 4.0 * p.diffusivity * k * k, amplitude = 1e-3;
  std::vector<AdvectionDiffusion<D2Q5>::NodeRate> sinks, sources;
  for (int x = 0; x < N; ++x) {
    sinks.push_back({std::size_t(x), lambda});
    sources.push_back({std::size_t(x), amplitude * (1.0 + std::cos(k * x))});
  }
  s.setSinks(sinks);
  s.setSources(sources);
  s.setConcentration(std::vector<double>(s.nodes(), amplitude / lambda));
  const double wave = amplitude / (lambda + p.diffusivity * k * k);
  // Relaxation: the slowest mode decays as exp(-(lambda) t); 40 e-folds.
  const int steps = int(40.0 / lambda);
  for (int t = 0; t < steps; ++t) s.step();
  const std::vector<double> c = s.concentration();
  double worst = 0.0;
  for (int x = 0; x < N; ++x) {
    const double exact = amplitude / lambda + wave * std::cos(k * x);
    worst = std::max(worst, std::abs(c[std::size_t(x)] - exact) / wave);
  }
  std::printf(
      "periodic reaction-diffusion, N = %d: lambda %.3e per step, %d steps, largest error "
      "%.3e of the wave's amplitude\n",
      N, lambda, steps, worst);
  return worst;
}

// A bed in an open channel (a prescribed inlet, an outflow, zero-flux walls) with sinks on the
// fluid nodes next to the solids and sources elsewhere: what the lattice holds is what it held
// plus inflow - outflow - reacted + released. In double precision to round-off; in single
// precision the streaming's rounding is not counted (test_solute_balance bounds it), so the
// reactions are checked alone, react() by itself against the change of the mass.
template <class L>
void balance(std::array<int, 3> n, Precision precision) {
  TransportParameters p;
  p.diffusivity = 0.03;
  p.precision = precision;
  p.sides[int(Side::Left)] = {T::Concentration, 1.0};
  p.sides[int(Side::Right)].type = T::Outflow;
  AdvectionDiffusion<L> s(n, p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::uint8_t> solid(s.nodes(), 0);
  for (auto& f : solid) f = unit(rng) < 0.2;
  std::array<std::vector<double>, L::D> u;
  for (auto& c : u) {
    c.resize(s.nodes());
    for (double& v : c) v = 0.02 * (unit(rng) - 0.3);
  }
  s.setVelocity(u);
  s.setSolid(solid);
  std::vector<double> c0(s.nodes());
  for (double& v : c0) v = unit(rng);
  s.setConcentration(c0);
  std::vector<typename AdvectionDiffusion<L>::NodeRate> sinks, sources;
  for (std::size_t k = 0; k < s.nodes(); ++k) {
    if (solid[k]) continue;
    const bool touches = (k > 0 && solid[k - 1]) || (k + 1 < s.nodes() && solid[k + 1]);
    if (touches) {
      sinks.push_back({k, 0.2 * unit(rng)});
    } else if (unit(rng) < 0.1) {
      sources.push_back({k, 1e-3 * unit(rng)});
    }
  }
  ASSERT_GT(sinks.size(), 10u);
  ASSERT_GT(sources.size(), 10u);
  s.setSinks(sinks);
  s.setSources(sources);
  const double m0 = s.mass();
  if (precision == Precision::Single) {
    for (int t = 0; t < 50; ++t) {
      const double before = s.mass(), reacted = s.reacted(), released = s.released();
      s.react();
      const double change = s.mass() - before;
      const double counted = (s.released() - released) - (s.reacted() - reacted);
      // The stored values' sum in another order: 1e-15 of the mass per term of it.
      EXPECT_NEAR(change, counted, 1e-12 * before) << L::name << " step " << t;
      const double consumed = std::accumulate(s.consumed().begin(), s.consumed().end(), 0.0);
      EXPECT_NEAR(consumed, s.reacted() - reacted, 1e-12 * before);
      s.collide();
      s.stream();
    }
    EXPECT_GT(s.reacted(), 0.0);
    return;
  }
  for (int t = 0; t < 400; ++t) s.step();
  double in = 0.0, out = 0.0;
  for (int side = 0; side < kSides; ++side) {
    in += s.inflow()[std::size_t(side)];
    out += s.outflow()[std::size_t(side)];
  }
  const double expected = m0 + in - out - s.reacted() + s.released();
  // Sums of some 1e4 terms of order 1 over 400 steps: 1e-12 relative is 1e4 times round-off's
  // share of one sum and far below any term of the balance.
  EXPECT_NEAR(s.mass(), expected, 1e-12 * m0) << L::name;
  EXPECT_GT(s.reacted(), 0.05 * m0);  // every term matters
  EXPECT_GT(s.released(), 0.01 * m0);
  EXPECT_GT(in, 0.05 * m0);
  EXPECT_GT(out, 0.05 * m0);
}

}  // namespace

TEST(SoluteReactions, UniformSinkDecaysGeometrically) {
  uniformDecay<D2Q5>({12, 7, 1});
  uniformDecay<D3Q7>({6, 5, 4});
}

TEST(SoluteReactions, PeriodicSourceAndSinkSettleOnTheReactionDiffusionSolution) {
  const double coarse = periodicReactionDiffusion(16), fine = periodicReactionDiffusion(32);
  // The scheme's truncation error on the cosine: 1.5e-3 of its amplitude at 16 nodes per
  // wavelength (measured), some tenths of (k dx)^2 / 12 = 0.013.
  EXPECT_LT(coarse, 5e-3);
  EXPECT_LT(fine, coarse / 3.0);  // second order: 4x at twice the nodes, 3x allowing for O(N^-3)
}

TEST(SoluteReactions, HeldEqualsInMinusOutMinusReactedPlusReleased) {
  for (Precision precision : {Precision::Double, Precision::Single}) {
    balance<D2Q5>({30, 12, 1}, precision);
    balance<D3Q7>({14, 8, 6}, precision);
  }
}

// A block cut in two along x, each half a Neighbour of the other across the cut, with a sink and
// a source on each face node of the cut: react() before collide() (as TransportExchange::step
// does) gives the whole block's bits.
TEST(SoluteReactions, TwoBlocksWithReactionsOnTheirFacesAreOneBlock) {
  const int nx = 20, ny = 9, cut = 11;
  TransportParameters whole;
  whole.diffusivity = 0.04;
  whole.sides[int(Side::Left)] = {T::Concentration, 1.0};
  whole.sides[int(Side::Right)].type = T::Outflow;
  auto velocity = [&](int x0, int n) {
    std::array<std::vector<double>, 2> u;
    for (auto& c : u) c.assign(std::size_t(n * ny), 0.0);
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < n; ++x) {
        u[0][std::size_t(x + n * y)] = 0.03 + 0.01 * std::sin(0.5 * y);
        u[1][std::size_t(x + n * y)] = 0.01 * std::cos(0.4 * (x0 + x));
      }
    }
    return u;
  };
  // Sinks on the two columns about the cut, sources on the column before them.
  auto reactions = [&](AdvectionDiffusion<D2Q5>& s, int x0, int n) {
    std::vector<AdvectionDiffusion<D2Q5>::NodeRate> sinks, sources;
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < n; ++x) {
        const int gx = x0 + x;
        // (10 + y) / 100: one rounding, the same wherever it is compiled (0.1 + 0.01 y may be
        // fused into one multiply-add at one call and not at another)
        if (gx == cut - 1 || gx == cut) sinks.push_back({s.node(x, y), (10 + y) / 100.0});
        if (gx == cut - 2) sources.push_back({s.node(x, y), 1e-3 * (1 + y)});
      }
    }
    s.setSinks(sinks);
    s.setSources(sources);
  };
  AdvectionDiffusion<D2Q5> one({nx, ny, 1}, whole);
  one.setVelocity(velocity(0, nx));
  reactions(one, 0, nx);
  TransportParameters left = whole, right = whole;
  left.sides[int(Side::Right)].type = T::Neighbour;
  right.sides[int(Side::Left)].type = T::Neighbour;
  AdvectionDiffusion<D2Q5> a({cut, ny, 1}, left), b({nx - cut, ny, 1}, right);
  a.setVelocity(velocity(0, cut));
  b.setVelocity(velocity(cut, nx - cut));
  std::array<std::vector<std::uint8_t>, kSides> acrossA, acrossB;
  acrossA[int(Side::Right)] = b.faceSolid(Side::Left);
  acrossB[int(Side::Left)] = a.faceSolid(Side::Right);
  a.setNeighbourSolid(acrossA);
  b.setNeighbourSolid(acrossB);
  reactions(a, 0, cut);
  reactions(b, cut, nx - cut);
  for (int t = 0; t < 300; ++t) {
    one.step();
    a.react();
    b.react();
    a.collide();
    b.collide();
    a.leaving(Side::Right, b.entering(Side::Left));
    b.leaving(Side::Left, a.entering(Side::Right));
    a.stream();
    b.stream();
  }
  const std::vector<double> c = one.concentration(), ca = a.concentration(), cb = b.concentration();
  int differ = 0;
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const double split = x < cut ? ca[a.node(x, y)] : cb[b.node(x - cut, y)];
      differ += split != c[one.node(x, y)];
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(one.reacted(), 1.0);  // the solute reached the sinks
  EXPECT_EQ(a.released() + b.released(), one.released());
  EXPECT_NEAR(a.reacted() + b.reacted(), one.reacted(), 1e-13 * one.reacted());
}

TEST(SoluteReactions, RefusesBadNodesAndRates) {
  TransportParameters p;
  p.diffusivity = 0.1;
  AdvectionDiffusion<D2Q5> s({8, 4, 1}, p);
  std::vector<std::uint8_t> solid(s.nodes(), 0);
  solid[5] = 1;
  s.setSolid(solid);
  using R = AdvectionDiffusion<D2Q5>::NodeRate;
  EXPECT_THROW(s.setSinks({R{32, 0.1}}), std::invalid_argument);  // outside the block
  EXPECT_THROW(s.setSinks({R{5, 0.1}}), std::invalid_argument);   // solid
  EXPECT_THROW(s.setSinks({R{3, 0.1}, R{3, 0.2}}), std::invalid_argument);
  EXPECT_THROW(s.setSinks({R{3, -0.1}}), std::invalid_argument);
  EXPECT_THROW(s.setSinks({R{3, 0.6}}), std::invalid_argument);  // overshoots
  EXPECT_THROW(s.setSinks({R{3, std::nan("")}}), std::invalid_argument);
  EXPECT_THROW(s.setSources({R{3, -1e-3}}), std::invalid_argument);
  EXPECT_THROW(s.setSources({R{5, 1e-3}}), std::invalid_argument);
  EXPECT_THROW(s.setSources({R{3, INFINITY}}), std::invalid_argument);
  s.setSinks({R{3, 0.5}});  // the largest rate taken
  s.setSources({R{3, 1e-3}, R{4, 0.0}});
  EXPECT_EQ(s.sinks().size(), 1u);
  EXPECT_EQ(s.sources().size(), 2u);
}
