// D2Q9 invariants (paper eq. 6 and 9) and the equilibrium's moments (eq. 8).
#include <gtest/gtest.h>

#include "collision.h"
#include "d2q9.h"

using namespace lbdem::lbm;

TEST(Stencil, WeightsSumToOne) {
  double sum = 0.0;
  for (double w : d2q9::w) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-15);
}

TEST(Stencil, MomentsOfTheWeights) {
  // sum w c = 0, sum w c_a c_b = c_s^2 delta_ab, sum w c_a c_b c_c = 0.
  double m1[2] = {0, 0}, m2[2][2] = {{0, 0}, {0, 0}}, m3 = 0.0;
  for (int i = 0; i < d2q9::Q; ++i) {
    const int c[2] = {d2q9::cx[i], d2q9::cy[i]};
    for (int a = 0; a < 2; ++a) {
      m1[a] += d2q9::w[i] * c[a];
      for (int b = 0; b < 2; ++b) m2[a][b] += d2q9::w[i] * c[a] * c[b];
    }
    m3 += d2q9::w[i] * c[0] * c[0] * c[1];
  }
  EXPECT_NEAR(m1[0], 0.0, 1e-16);
  EXPECT_NEAR(m1[1], 0.0, 1e-16);
  EXPECT_NEAR(m2[0][0], d2q9::cs2, 1e-15);
  EXPECT_NEAR(m2[1][1], d2q9::cs2, 1e-15);
  EXPECT_NEAR(m2[0][1], 0.0, 1e-16);
  EXPECT_NEAR(m3, 0.0, 1e-16);
}

TEST(Stencil, OppositeDirectionsPairUp) {
  for (int i = 0; i < d2q9::Q; ++i) {
    const int o = d2q9::opposite[i];
    EXPECT_EQ(d2q9::cx[o], -d2q9::cx[i]);
    EXPECT_EQ(d2q9::cy[o], -d2q9::cy[i]);
    EXPECT_EQ(d2q9::opposite[o], i);
    EXPECT_DOUBLE_EQ(d2q9::w[o], d2q9::w[i]);
  }
}

TEST(Stencil, PaperOrderingOfDirections) {
  // eq. 6: 1-4 along (cos, sin) of (i-1) pi/2, 5-8 along the diagonals starting at pi/4.
  EXPECT_EQ(d2q9::cx[1], 1);
  EXPECT_EQ(d2q9::cy[2], 1);
  EXPECT_EQ(d2q9::cx[3], -1);
  EXPECT_EQ(d2q9::cy[4], -1);
  EXPECT_TRUE(d2q9::cx[5] == 1 && d2q9::cy[5] == 1);
  EXPECT_TRUE(d2q9::cx[7] == -1 && d2q9::cy[7] == -1);
}

TEST(Equilibrium, ReproducesDensityMomentumAndStress) {
  const double rho = 1.03, ux = 0.04, uy = -0.07;
  double f[d2q9::Q];
  double pxx = 0, pxy = 0;
  for (int i = 0; i < d2q9::Q; ++i) {
    f[i] = d2q9::equilibrium(i, rho, ux, uy);
    pxx += f[i] * d2q9::cx[i] * d2q9::cx[i];
    pxy += f[i] * d2q9::cx[i] * d2q9::cy[i];
  }
  const Moments m = moments(f);
  EXPECT_NEAR(m.rho, rho, 1e-15);
  EXPECT_NEAR(m.ux, ux, 1e-15);
  EXPECT_NEAR(m.uy, uy, 1e-15);
  // Pi_eq = rho c_s^2 I + rho u u.
  EXPECT_NEAR(pxx, rho * d2q9::cs2 + rho * ux * ux, 1e-15);
  EXPECT_NEAR(pxy, rho * ux * uy, 1e-15);
}

TEST(Collision, ConservesMassAndMomentumAndAddsTheForce) {
  // Post-collision momentum is rho u + F/2 with Guo forcing, i.e. the pre-collision momentum
  // plus F; mass is unchanged. For both operators.
  double f0[d2q9::Q];
  for (int i = 0; i < d2q9::Q; ++i)
    f0[i] = d2q9::equilibrium(i, 1.0, 0.02, 0.01) * (1.0 + 0.01 * i);
  const double fx = 1e-4, fy = -2e-4;
  auto check = [&](auto collision) {
    double f[d2q9::Q];
    std::copy(f0, f0 + d2q9::Q, f);
    const Moments before = moments(f);
    const Moments m = moments(f, fx, fy);
    collision.template relax<true>(f, m, fx, fy);
    const Moments after = moments(f);
    EXPECT_NEAR(after.rho, before.rho, 1e-15);
    EXPECT_NEAR(after.rho * after.ux, before.rho * before.ux + fx, 1e-15);
    EXPECT_NEAR(after.rho * after.uy, before.rho * before.uy + fy, 1e-15);
  };
  check(Bgk(0.7));
  check(Trt(0.7, 3.0 / 16.0));
}

TEST(Collision, TrtWithMagicOneQuarterAndTauOneIsBgk) {
  // Lambda = (tau+ - 1/2)(tau- - 1/2); with tau+ = tau- the two operators coincide:
  // tau = 1 gives Lambda = 1/4.
  double a[d2q9::Q], b[d2q9::Q];
  for (int i = 0; i < d2q9::Q; ++i) a[i] = b[i] = d2q9::equilibrium(i, 1.0, 0.03, -0.02) + 1e-3 * i;
  const Moments m = moments(a);
  Bgk(1.0).relax<false>(a, m, 0, 0);
  Trt(1.0, 0.25).relax<false>(b, m, 0, 0);
  for (int i = 0; i < d2q9::Q; ++i) EXPECT_NEAR(a[i], b[i], 1e-15);
}
