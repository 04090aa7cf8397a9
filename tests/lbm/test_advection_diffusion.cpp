// The solute's advection-diffusion lattice (lbm/advection_diffusion.h) against analytic results:
// the stencils' moments, the variance of a diffusing Gaussian (2 D t per axis), a front carried
// by a uniform flow (its speed u and its spreading 2 D t: the error-function solution), Taylor-
// Aris dispersion in plane Poiseuille flow, and the solute balance of a bed: conserved to
// round-off in a closed box, and in minus out equal to the change held in an open channel.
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

using namespace lbdem::lbm;

namespace {

template <class L>
class TransportStencil : public ::testing::Test {};
using Stencils = ::testing::Types<D2Q5, D3Q7>;
TYPED_TEST_SUITE(TransportStencil, Stencils);

// sum w = 1, sum w c = 0, sum w c c = cs2 I; opposites pair up; the equilibrium's moments are
// C, C u and C (cs2 I + diag(u u)).
TYPED_TEST(TransportStencil, MomentsOfTheWeightsAndTheEquilibrium) {
  using L = TypeParam;
  double sum = 0.0, first[3] = {}, second[3][3] = {};
  for (int i = 0; i < L::Q; ++i) {
    sum += L::w[i];
    EXPECT_EQ(L::c[L::opposite[i]][0], -L::c[i][0]);
    EXPECT_EQ(L::c[L::opposite[i]][1], -L::c[i][1]);
    EXPECT_EQ(L::c[L::opposite[i]][2], -L::c[i][2]);
    for (int a = 0; a < 3; ++a) {
      first[a] += L::w[i] * L::c[i][a];
      for (int b = 0; b < 3; ++b) second[a][b] += L::w[i] * L::c[i][a] * L::c[i][b];
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(first[a], 0.0, 1e-15);
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(second[a][b], a == b && a < L::D ? L::cs2 : 0.0, 1e-15);
    }
  }
  const double c = 0.7, u[3] = {0.03, -0.02, 0.05};
  double m0 = 0.0, m1[3] = {}, m2[3][3] = {};
  for (int i = 0; i < L::Q; ++i) {
    const double e = AdvectionDiffusion<L>::equilibrium(i, c, u);
    m0 += e;
    for (int a = 0; a < 3; ++a) {
      m1[a] += e * L::c[i][a];
      for (int b = 0; b < 3; ++b) m2[a][b] += e * L::c[i][a] * L::c[i][b];
    }
  }
  EXPECT_NEAR(m0, c, 1e-15);
  for (int a = 0; a < L::D; ++a) {
    EXPECT_NEAR(m1[a], c * u[a], 1e-15);
    for (int b = 0; b < L::D; ++b) {
      EXPECT_NEAR(m2[a][b], a == b ? c * (L::cs2 + u[a] * u[a]) : 0.0, 1e-15);
    }
  }
}

// Single precision rounds every population to float where it is stored, once a step: each by
// at most 2^-24 of itself (half an ulp), so that the mass (the sum of the stored values, the
// populations nonnegative in these tests) changes by at most 2^-24 of itself per step from the
// rounding, T 2^-24 over T steps, if every rounding erred the same way by its most. Rounding to
// nearest errs either way, and the drift measured is 0.1 to 7 % of T 2^-24 (most where the
// field is nearly uniform and changes slowly: there the same values round alike step after
// step, the errors no longer independent); a rounding toward zero would drift by about half
// of it. The bound the tests take: a quarter of T 2^-24.
double singleDriftBound(long steps) { return double(steps) * 0x1p-24 / 4; }

TransportParameters periodicBox(double diffusivity, Precision precision) {
  TransportParameters p;
  p.diffusivity = diffusivity;
  p.precision = precision;
  for (auto& s : p.sides) s.type = TransportSideType::Periodic;
  return p;
}

// A Gaussian pulse in a periodic box at rest: once the first steps' non-equilibrium layer has
// relaxed (the start is at equilibrium; its offset in the variance decays within a few tau-), the
// variance along each axis grows at exactly 2 D per step: the second-moment equation of the
// scheme closes on it, and the tails' wrap-around is below 1e-10 here. The mass stays to
// round-off (a relative 1e-15 per node update, summed as a random walk). The box is wide enough
// that the Gaussian is more than 6 sigma from its periodic image at the end.
template <class L>
void diffusingGaussian(int n, double diffusivity, int steps, Precision precision) {
  AdvectionDiffusion<L> s({n, n, n}, periodicBox(diffusivity, precision));
  const double centre = 0.5 * (n - 1), sigma0 = 4.0;
  const int nz = L::D == 3 ? n : 1;
  std::vector<double> c(s.nodes());
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        double r2 = (x - centre) * (x - centre) + (y - centre) * (y - centre);
        if (L::D == 3) r2 += (z - centre) * (z - centre);
        c[s.node(x, y, z)] = std::exp(-r2 / (2 * sigma0 * sigma0));
      }
    }
  }
  s.setConcentration(c);
  auto variance = [&](const std::vector<double>& v) {
    std::array<double, 3> m{};
    double total = 0.0;
    for (int z = 0; z < nz; ++z) {
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          const double w = v[s.node(x, y, z)];
          total += w;
          m[0] += w * (x - centre) * (x - centre);
          m[1] += w * (y - centre) * (y - centre);
          m[2] += w * (z - centre) * (z - centre);
        }
      }
    }
    for (double& a : m) a /= total;
    return m;
  };
  const double mass = s.mass();
  const int settle = int(std::ceil(40 * s.tauAntisymmetric()));
  for (int t = 0; t < settle; ++t) s.step();
  const auto before = variance(s.concentration());
  for (int t = 0; t < steps; ++t) s.step();
  const auto after = variance(s.concentration());
  const bool single = precision == Precision::Single;
  for (int a = 0; a < L::D; ++a) {
    const double ratio = (after[a] - before[a]) / (2 * diffusivity * steps);
    std::printf("%s %s, n %d, D %g: variance growth / 2 D t - 1 = %.3e (axis %d)\n", L::name,
                precisionName(precision).data(), n, diffusivity, ratio - 1.0, a);
    EXPECT_NEAR(ratio, 1.0, 1e-6) << "axis " << a;
  }
  const double updates = double(s.nodes()) * (settle + steps);
  std::printf("%s %s: mass drift %.3e over %d steps (%.1f %% of T 2^-24)\n", L::name,
              precisionName(precision).data(), s.mass() / mass - 1.0, settle + steps,
              100.0 * std::abs(s.mass() / mass - 1.0) / ((settle + steps) * 0x1p-24));
  EXPECT_NEAR(s.mass() / mass, 1.0,
              single ? singleDriftBound(settle + steps) : 1e-15 * std::sqrt(updates) * 10);
}

TEST(AdvectionDiffusion, GaussianVarianceGrowsAsTwoDtInTwoDimensions) {
  diffusingGaussian<D2Q5>(96, 0.05, 400, Precision::Double);
  diffusingGaussian<D2Q5>(160, 0.5, 60, Precision::Double);
}

TEST(AdvectionDiffusion, GaussianVarianceGrowsAsTwoDtInThreeDimensions) {
  diffusingGaussian<D3Q7>(64, 0.05, 100, Precision::Double);
}

TEST(AdvectionDiffusionSingle, GaussianVarianceGrowsAsTwoDtInTwoDimensions) {
  diffusingGaussian<D2Q5>(96, 0.05, 400, Precision::Single);
  diffusingGaussian<D2Q5>(160, 0.5, 60, Precision::Single);
}

TEST(AdvectionDiffusionSingle, GaussianVarianceGrowsAsTwoDtInThreeDimensions) {
  diffusingGaussian<D3Q7>(64, 0.05, 100, Precision::Single);
}

// A band of solute carried along `axis` by a uniform flow in a periodic box: each front is the
// error-function solution, so the derivative of the concentration across it is a Gaussian that
// moves at u and whose variance grows as 2 D t. Measured on the rising front: its centroid moves
// by u t and its variance is 2 D t; the second-order equilibrium leaves no -(tau- - 1/2) u^2
// numerical diffusion along an axis.
template <class L>
void carriedFront(int axis, double speed, double diffusivity, int steps, Precision precision) {
  const int length = 320, width = 4;
  std::array<int, 3> n{width, width, width};
  n[axis] = length;
  AdvectionDiffusion<L> s(n, periodicBox(diffusivity, precision));
  std::array<std::vector<double>, L::D> u;
  for (auto& component : u) component.assign(s.nodes(), 0.0);
  u[axis].assign(s.nodes(), speed);
  s.setVelocity(u);
  const int nz = L::D == 3 ? n[2] : 1;
  auto along = [&](int x, int y, int z) { return axis == 0 ? x : axis == 1 ? y : z; };
  std::vector<double> c(s.nodes());
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < n[1]; ++y) {
      for (int x = 0; x < n[0]; ++x) {
        const int k = along(x, y, z);
        c[s.node(x, y, z)] = k >= 60 && k < 160 ? 1.0 : 0.0;
      }
    }
  }
  s.setConcentration(c);
  // The rising front's weight, centroid and variance: differences C[k+1] - C[k] of the profile
  // (the mean over the cross-section) at k + 1/2, up to the middle of the band.
  auto front = [&]() {
    const std::vector<double> now = s.concentration();
    std::vector<double> profile(std::size_t(length), 0.0);
    for (int z = 0; z < nz; ++z) {
      for (int y = 0; y < n[1]; ++y) {
        for (int x = 0; x < n[0]; ++x) profile[std::size_t(along(x, y, z))] += now[s.node(x, y, z)];
      }
    }
    for (double& v : profile) v /= double(s.nodes() / std::size_t(length));
    const double middle = 110.0 + speed * s.stepCount();
    double w = 0.0, mean = 0.0, second = 0.0;
    for (int k = 0; k + 0.5 <= middle; ++k) {
      const double d = profile[std::size_t(k) + 1] - profile[std::size_t(k)];
      w += d;
      mean += d * (k + 0.5);
      second += d * (k + 0.5) * (k + 0.5);
    }
    mean /= w;
    return std::array<double, 3>{w, mean, second / w - mean * mean};
  };
  for (int t = 0; t < steps / 2; ++t) s.step();
  const auto half = front();
  for (int t = steps / 2; t < steps; ++t) s.step();
  const auto end = front();
  const double shift = speed * steps, growth = (end[2] - half[2]) / (2 * diffusivity * (steps / 2));
  std::printf(
      "%s %s along %d: front moved %.6f (u t %.1f), variance %.4f (2 D t %.1f), growth over "
      "the second half / 2 D t = %.6f, rise - 1 = %.2e\n",
      L::name, precisionName(precision).data(), axis, end[1] - 59.5, shift, end[2],
      2 * diffusivity * steps, growth, end[0] - 1.0);
  // The front's full rise, less the erf tails beyond the band's middle (5 sigma away: 6e-7); in
  // single precision less the drift of the band's plateau too (its nearly uniform values round
  // alike step after step: singleDriftBound; measured 0.7 to 1.4e-5).
  const bool single = precision == Precision::Single;
  EXPECT_NEAR(end[0], 1.0, 2e-6 + (single ? singleDriftBound(steps) : 0.0));
  EXPECT_NEAR(end[1] - 59.5, shift, 1e-3);  // carried at u
  // Spread as 2 D t: the variance within the offset the sharp start leaves (its first steps'
  // non-equilibrium layer, 0.2 % here), its growth over the second half within 1e-4. In single
  // precision the plateau's drift, delta = 1 - rise, nonuniform over the L = 50 nodes between
  // the front and the band's middle, moves the front's second moment by up to delta L^2: its
  // growth within 1e-4 + delta L^2 / (2 D t / 2) (measured 3 to 5e-4, bounds 6 to 8e-4).
  EXPECT_NEAR(end[2] / (2 * diffusivity * steps), 1.0, 5e-3);
  const double plateau = single ? std::abs(1.0 - end[0]) * 50.0 * 50.0 : 0.0;
  EXPECT_NEAR(growth, 1.0, 1e-4 + plateau / (2 * diffusivity * (steps / 2)));
}

TEST(AdvectionDiffusion, FrontCarriedByAUniformFlowMovesAtUAndSpreadsAsTwoDt) {
  carriedFront<D2Q5>(0, 0.05, 0.02, 2000, Precision::Double);
  carriedFront<D2Q5>(1, 0.1, 0.05, 1000, Precision::Double);
  carriedFront<D3Q7>(2, 0.05, 0.02, 2000, Precision::Double);
}

TEST(AdvectionDiffusionSingle, FrontCarriedByAUniformFlowMovesAtUAndSpreadsAsTwoDt) {
  carriedFront<D2Q5>(0, 0.05, 0.02, 2000, Precision::Single);
  carriedFront<D2Q5>(1, 0.1, 0.05, 1000, Precision::Single);
  carriedFront<D3Q7>(2, 0.05, 0.02, 2000, Precision::Single);
}

// Taylor-Aris dispersion: a pulse in plane Poiseuille flow between two zero-flux walls h apart
// (halfway bounce-back: the walls lie half a node outside the first and last rows), mean speed U.
// Once the cross-channel transient has decayed (its slowest mode as exp(-pi^2 D t / h^2)), the
// section-averaged pulse moves at U and its variance grows as 2 D_eff t with
// D_eff = D (1 + Pe^2 / 210), Pe = U h / D (Taylor 1953, Aris 1956; the plates' coefficient).
double taylorArisRatio(double meanSpeed, double diffusivity, int h, Precision precision) {
  const int length = 1024;
  TransportParameters p;
  p.diffusivity = diffusivity;
  p.precision = precision;
  p.sides[int(Side::Left)].type = p.sides[int(Side::Right)].type = TransportSideType::Periodic;
  AdvectionDiffusion<D2Q5> s({length, h, 1}, p);
  std::array<std::vector<double>, 2> u{std::vector<double>(s.nodes()),
                                       std::vector<double>(s.nodes(), 0.0)};
  double sum = 0.0;  // the sampled profile's own mean speed
  for (int y = 0; y < h; ++y) {
    const double eta = (y + 0.5) / h;
    for (int x = 0; x < length; ++x) u[0][s.node(x, y)] = 6.0 * meanSpeed * eta * (1.0 - eta);
    sum += 6.0 * meanSpeed * eta * (1.0 - eta);
  }
  const double sampledMean = sum / h;
  s.setVelocity(u);
  std::vector<double> c(s.nodes());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < length; ++x) c[s.node(x, y)] = std::exp(-(x - 200.0) * (x - 200.0) / 200.0);
  }
  s.setConcentration(c);
  // Variance along x of the whole pulse about where it should be, unwrapped.
  auto variance = [&]() {
    const std::vector<double> now = s.concentration();
    const double centre = 200.0 + sampledMean * s.stepCount();
    double w = 0.0, m1 = 0.0, m2 = 0.0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < length; ++x) {
        double dx = x - centre;
        dx -= length * std::nearbyint(dx / length);
        const double v = now[s.node(x, y)];
        w += v;
        m1 += v * dx;
        m2 += v * dx * dx;
      }
    }
    return m2 / w - (m1 / w) * (m1 / w);
  };
  const int settle = int(1.5 * h * h / diffusivity), measure = 4000;
  for (int t = 0; t < settle; ++t) s.step();
  const double before = variance();
  for (int t = 0; t < measure; ++t) s.step();
  const double after = variance();
  const double measured = (after - before) / (2.0 * measure);
  const double pe = meanSpeed * h / diffusivity;
  const double taylor = diffusivity * (1.0 + pe * pe / 210.0);
  std::printf("Taylor-Aris, %s, Pe %.1f: D_eff / D %.7f measured, %.5f (1 + Pe^2 / 210)\n",
              precisionName(precision).data(), pe, measured / diffusivity, taylor / diffusivity);
  return measured / taylor;
}

// At h = 20 nodes the sampled parabola and the halfway walls leave errors of order 1 / h^2
// (0.25 %) in the Taylor integral.
TEST(AdvectionDiffusion, TaylorArisDispersionInPlanePoiseuilleFlow) {
  EXPECT_NEAR(taylorArisRatio(0.05, 0.1, 20, Precision::Double), 1.0, 5e-3);  // Pe 10
  EXPECT_NEAR(taylorArisRatio(0.1, 0.1, 20, Precision::Double), 1.0, 5e-3);   // Pe 20
}

// The same in single precision: the dispersion coefficient within 0.5 % of double's (issue 37's
// target) and of Taylor's.
TEST(AdvectionDiffusionSingle, TaylorArisDispersionInPlanePoiseuilleFlow) {
  for (double speed : {0.05, 0.1}) {  // Pe 10, 20
    const double single = taylorArisRatio(speed, 0.1, 20, Precision::Single);
    const double twice = taylorArisRatio(speed, 0.1, 20, Precision::Double);
    std::printf("Taylor-Aris, U %.2f: D_eff single / double - 1 = %.3e\n", speed,
                single / twice - 1.0);
    EXPECT_NEAR(single / twice, 1.0, 5e-3);
    EXPECT_NEAR(single, 1.0, 5e-3);
  }
}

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
