// D2Q9 invariants (paper eq. 6 and 9) and the equilibrium's moments (eq. 8), then the same
// invariants for every descriptor (D2Q9 and D3Q19).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>

#include "collision.h"
#include "d2q9.h"
#include "descriptor.h"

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

// The same invariants for every descriptor (descriptor.h), as typed tests over D2Q9 and D3Q19:
// the isotropy of the weights up to third order, the opposite pairs and the pair list the
// collisions run over, the equilibrium's moments (eq. 8) and the collisions' conservation of
// mass and their Guo momentum source, all in exact arithmetic on small integers and weights,
// so the tolerances are a few ulps of the O(1) sums.
namespace {

template <class L>
class Descriptor : public ::testing::Test {};

using Descriptors = ::testing::Types<D2Q9, D3Q19>;
TYPED_TEST_SUITE(Descriptor, Descriptors);

// Density and momentum (sum f, sum f c) over all three components.
template <class L>
std::array<double, 4> rawMoments(const double (&f)[L::Q]) {
  std::array<double, 4> m{0, 0, 0, 0};
  for (int i = 0; i < L::Q; ++i) {
    m[0] += f[i];
    for (int a = 0; a < 3; ++a) m[1 + a] += f[i] * L::c[i][a];
  }
  return m;
}

}  // namespace

TYPED_TEST(Descriptor, WeightsSumToOne) {
  using L = TypeParam;
  double sum = 0.0;
  for (double w : L::w) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-15);
}

TYPED_TEST(Descriptor, VelocitiesLieInTheDescriptorsDimensions) {
  using L = TypeParam;
  EXPECT_EQ(L::c[0], (std::array<int, 3>{0, 0, 0}));
  for (int i = 0; i < L::Q; ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(std::abs(L::c[i][a]), 1);
      if (a >= L::D) {
        EXPECT_EQ(L::c[i][a], 0) << "direction " << i;
      }
    }
  }
}

TYPED_TEST(Descriptor, MomentsOfTheWeightsAreIsotropic) {
  // sum w c = 0, sum w c_a c_b = c_s^2 delta_ab, sum w c_a c_b c_c = 0 over the D axes.
  using L = TypeParam;
  for (int a = 0; a < L::D; ++a) {
    double m1 = 0;
    for (int i = 0; i < L::Q; ++i) m1 += L::w[i] * L::c[i][a];
    EXPECT_NEAR(m1, 0.0, 1e-16);
    for (int b = 0; b < L::D; ++b) {
      double m2 = 0;
      for (int i = 0; i < L::Q; ++i) m2 += L::w[i] * L::c[i][a] * L::c[i][b];
      EXPECT_NEAR(m2, a == b ? kCs2 : 0.0, 1e-15) << a << b;
      for (int g = 0; g < L::D; ++g) {
        double m3 = 0;
        for (int i = 0; i < L::Q; ++i) m3 += L::w[i] * L::c[i][a] * L::c[i][b] * L::c[i][g];
        EXPECT_NEAR(m3, 0.0, 1e-16) << a << b << g;
      }
    }
  }
}

TYPED_TEST(Descriptor, FourthMomentIsIsotropic) {
  // sum w c_a c_b c_c c_d = c_s^4 (d_ab d_cd + d_ac d_bd + d_ad d_bc): what makes the viscous
  // stress isotropic (checked on its independent components xxxx, xxyy, and xxyz in 3D).
  using L = TypeParam;
  auto m4 = [](int a, int b, int g, int d) {
    double s = 0;
    for (int i = 0; i < L::Q; ++i) s += L::w[i] * L::c[i][a] * L::c[i][b] * L::c[i][g] * L::c[i][d];
    return s;
  };
  const double cs4 = kCs2 * kCs2;
  for (int a = 0; a < L::D; ++a) {
    EXPECT_NEAR(m4(a, a, a, a), 3.0 * cs4, 1e-15);
    for (int b = 0; b < L::D; ++b) {
      if (b != a) {
        EXPECT_NEAR(m4(a, a, b, b), cs4, 1e-15);
        EXPECT_NEAR(m4(a, a, a, b), 0.0, 1e-16);
      }
    }
  }
  if (L::D == 3) {
    EXPECT_NEAR(m4(0, 0, 1, 2), 0.0, 1e-16);
  }
}

TYPED_TEST(Descriptor, OppositeDirectionsPairUp) {
  using L = TypeParam;
  for (int i = 0; i < L::Q; ++i) {
    const int o = L::opposite[i];
    for (int a = 0; a < 3; ++a) EXPECT_EQ(L::c[o][a], -L::c[i][a]) << "direction " << i;
    EXPECT_EQ(L::opposite[o], i);
    EXPECT_EQ(L::w[o], L::w[i]);
  }
  // The velocities are distinct.
  for (int i = 0; i < L::Q; ++i) {
    for (int j = i + 1; j < L::Q; ++j) EXPECT_NE(L::c[i], L::c[j]) << i << " " << j;
  }
}

TYPED_TEST(Descriptor, PairsCoverEveryMovingDirectionOnce) {
  // Each direction i != 0 is either in `pairs` or the opposite of one in it, exactly once.
  using L = TypeParam;
  std::array<int, L::Q> seen{};
  for (int i : L::pairs) {
    ASSERT_GT(i, 0);
    ASSERT_LT(i, L::Q);
    ++seen[i];
    ++seen[L::opposite[i]];
  }
  EXPECT_EQ(seen[0], 0);
  for (int i = 1; i < L::Q; ++i) EXPECT_EQ(seen[i], 1) << "direction " << i;
}

TYPED_TEST(Descriptor, EquilibriumReproducesDensityMomentumAndStress) {
  // sum f_eq = rho, sum f_eq c = rho u, sum f_eq c_a c_b = rho c_s^2 delta_ab + rho u_a u_b.
  using L = TypeParam;
  const double rho = 1.03;
  const std::array<double, 3> u = {0.04, -0.07, L::D == 3 ? 0.025 : 0.0};
  double f[L::Q];
  for (int i = 0; i < L::Q; ++i) f[i] = equilibrium<L>(i, rho, u);
  const auto m = rawMoments<L>(f);
  EXPECT_NEAR(m[0], rho, 1e-15);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m[1 + a], rho * u[a], 1e-15);
  for (int a = 0; a < L::D; ++a) {
    for (int b = 0; b < L::D; ++b) {
      double pi = 0;
      for (int i = 0; i < L::Q; ++i) pi += f[i] * L::c[i][a] * L::c[i][b];
      EXPECT_NEAR(pi, rho * (a == b ? kCs2 : 0.0) + rho * u[a] * u[b], 1e-15) << a << b;
    }
  }
  const LatticeMoments<L> lm = moments<L>(f, std::array<double, L::D>{});
  EXPECT_NEAR(lm.rho, rho, 1e-15);
  for (int a = 0; a < L::D; ++a) EXPECT_NEAR(lm.u[a], u[a], 1e-15);
}

TYPED_TEST(Descriptor, IncompressibleEquilibriumReproducesDensityMomentumAndStress) {
  // He & Luo (1997), rho0 = 1: sum f_eq = rho, sum f_eq c = rho0 u,
  // sum f_eq c_a c_b = rho c_s^2 delta_ab + rho0 u_a u_b; the moments give back u = j / rho0.
  using L = TypeParam;
  constexpr auto E = EquilibriumModel::Incompressible;
  const double rho = 1.03;
  const std::array<double, 3> u = {0.04, -0.07, L::D == 3 ? 0.025 : 0.0};
  double f[L::Q];
  for (int i = 0; i < L::Q; ++i) f[i] = equilibrium<L, E>(i, rho, u);
  const auto m = rawMoments<L>(f);
  EXPECT_NEAR(m[0], rho, 1e-15);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m[1 + a], u[a], 1e-15);
  for (int a = 0; a < L::D; ++a) {
    for (int b = 0; b < L::D; ++b) {
      double pi = 0;
      for (int i = 0; i < L::Q; ++i) pi += f[i] * L::c[i][a] * L::c[i][b];
      EXPECT_NEAR(pi, rho * (a == b ? kCs2 : 0.0) + u[a] * u[b], 1e-15) << a << b;
    }
  }
  const LatticeMoments<L> lm = moments<L, E>(f, std::array<double, L::D>{});
  EXPECT_NEAR(lm.rho, rho, 1e-15);
  for (int a = 0; a < L::D; ++a) EXPECT_NEAR(lm.u[a], u[a], 1e-15);
  // The run-time choice gives the same populations (to an ulp: FMA contraction may differ).
  for (int i = 0; i < L::Q; ++i) EXPECT_DOUBLE_EQ(equilibrium<L>(E, i, rho, u), f[i]);
}

TYPED_TEST(Descriptor, CollisionConservesMassAndAddsTheForce) {
  // Guo forcing: the post-collision momentum is the pre-collision one plus F (rho u + F/2 on
  // either side of the collision), mass unchanged; for both operators, off equilibrium.
  using L = TypeParam;
  double f0[L::Q];
  const std::array<double, 3> u0 = {0.02, 0.01, -0.015};
  for (int i = 0; i < L::Q; ++i) f0[i] = equilibrium<L>(i, 1.0, u0) * (1.0 + 0.01 * i);
  std::array<double, L::D> force{};
  const double components[3] = {1e-4, -2e-4, 3e-4};
  for (int a = 0; a < L::D; ++a) force[a] = components[a];
  auto check = [&](auto collision, const char* name) {
    double f[L::Q];
    std::copy(f0, f0 + L::Q, f);
    const auto before = rawMoments<L>(f);
    constexpr EquilibriumModel E = decltype(collision)::kEquilibrium;
    const LatticeMoments<L> m = moments<L, E>(f, force);
    collision.template relax<true, L>(f, m, force);
    const auto after = rawMoments<L>(f);
    EXPECT_NEAR(after[0], before[0], 1e-15) << name;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(after[1 + a], before[1 + a] + (a < L::D ? force[a] : 0.0), 1e-15)
          << name << " axis " << a;
    }
    // Unforced, momentum is conserved as it is.
    std::copy(f0, f0 + L::Q, f);
    collision.template relax<false, L>(f, moments<L, E>(f, std::array<double, L::D>{}),
                                       std::array<double, L::D>{});
    const auto free = rawMoments<L>(f);
    for (int a = 0; a < 4; ++a) EXPECT_NEAR(free[a], before[a], 1e-15) << name << " " << a;
  };
  check(Bgk(0.7), "BGK");
  check(Trt(0.7, 3.0 / 16.0), "TRT");
  constexpr auto incompressible = EquilibriumModel::Incompressible;
  check(Bgk<incompressible>(0.7), "BGK, incompressible equilibrium");
  check(Trt<incompressible>(0.7, 3.0 / 16.0), "TRT, incompressible equilibrium");
}

TYPED_TEST(Descriptor, TrtWithMagicOneQuarterAndTauOneIsBgk) {
  using L = TypeParam;
  double a[L::Q], b[L::Q];
  for (int i = 0; i < L::Q; ++i)
    a[i] = b[i] = equilibrium<L>(i, 1.0, {0.03, -0.02, 0.01}) + 1e-3 * i;
  const LatticeMoments<L> m = moments<L>(a, std::array<double, L::D>{});
  Bgk<>(1.0).relax<false, L>(a, m, {});
  Trt<>(1.0, 0.25).relax<false, L>(b, m, {});
  for (int i = 0; i < L::Q; ++i) EXPECT_NEAR(a[i], b[i], 1e-15);
}
