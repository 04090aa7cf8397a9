// The solute's advection-diffusion lattice (lbm/advection_diffusion.h) against analytic results,
// in double and single precision: the stencils' moments, the variance of a diffusing Gaussian
// (2 D t per axis), a front carried by a uniform flow (its speed u and its spreading 2 D t: the
// error-function solution) and Taylor-Aris dispersion in plane Poiseuille flow. The solute's
// balance, blocks, threads and restarts: test_solute_balance.cpp.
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

}  // namespace
