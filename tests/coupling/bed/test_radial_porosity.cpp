// The radial porosity profile's geometry (coupling/bed/radial_porosity.h) against closed forms
// and an independent quadrature: the lens area of two circles, a sphere inside a coaxial
// cylinder (4 pi / 3 (r^3 - (r^2 - a^2)^(3/2))), an off-axis sphere cut by a cylinder and two
// planes against a polar quadrature of its chord lengths, and shells that partition a sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "radial_porosity.h"

using namespace lbdem::coupling;

namespace {

// The chord of the sphere (centre c, radius r) along z at (x, y), clipped to [z0, z1].
double clippedChord(double x, double y, const double c[3], double r, double z0, double z1) {
  const double rho2 = (x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]);
  if (rho2 >= r * r) return 0.0;
  const double h = std::sqrt(r * r - rho2);
  return std::max(0.0, std::min(z1, c[2] + h) - std::max(z0, c[2] - h));
}

TEST(RadialPorosity, LensAreaOfTwoCircles) {
  EXPECT_DOUBLE_EQ(circleOverlapArea(1.0, 3.0, 1.5), 0.0);            // apart
  EXPECT_NEAR(circleOverlapArea(0.5, 0.2, 2.0), M_PI * 0.25, 1e-15);  // inside
  EXPECT_NEAR(circleOverlapArea(2.0, 0.2, 0.5), M_PI * 0.25, 1e-15);  // containing
  // Equal circles at distance d: 2 r^2 acos(d / 2r) - (d / 2) sqrt(4 r^2 - d^2).
  const double r = 1.3, d = 1.1;
  EXPECT_NEAR(circleOverlapArea(r, d, r),
              2 * r * r * std::acos(d / (2 * r)) - 0.5 * d * std::sqrt(4 * r * r - d * d), 1e-14);
  EXPECT_NEAR(circleOverlapArea(0.7, 1.0, 0.9), circleOverlapArea(0.9, 1.0, 0.7), 1e-15);
}

TEST(RadialPorosity, SphereInACoaxialCylinder) {
  const double r = 0.005;
  for (double a : {0.0005, 0.002, 0.0049, 0.006}) {
    const double inside = a < r ? 4.0 * M_PI / 3.0 * (r * r * r - std::pow(r * r - a * a, 1.5))
                                : 4.0 * M_PI / 3.0 * r * r * r;
    EXPECT_NEAR(sphereInCylinder(0.01, 0.02, 0.03, r, 0.01, 0.02, a, 0.0, 1.0) / inside, 1.0, 1e-12)
        << a;
  }
}

TEST(RadialPorosity, OffAxisSphereCutByACylinderAndTwoPlanes) {
  const double c[3] = {0.004, -0.002, 0.01}, r = 0.005;
  const double a = 0.006, z0 = 0.007, z1 = 0.0135;
  const double v = sphereInCylinder(c[0], c[1], c[2], r, 0.0, 0.0, a, z0, z1);
  // Polar midpoint quadrature over the cylinder's disk of the clipped chords.
  const int nr = 3000, nt = 3000;
  double sum = 0.0;
  for (int i = 0; i < nr; ++i) {
    const double rho = (i + 0.5) * a / nr;
    for (int j = 0; j < nt; ++j) {
      const double t = (j + 0.5) * 2.0 * M_PI / nt;
      sum += clippedChord(rho * std::cos(t), rho * std::sin(t), c, r, z0, z1) * rho;
    }
  }
  const double quadrature = sum * (a / nr) * (2.0 * M_PI / nt);
  std::printf("volume %.10e, quadrature %.10e (%.2e)\n", v, quadrature, v / quadrature - 1.0);
  EXPECT_NEAR(v / quadrature, 1.0,
              1e-6);  // measured 1.7e-8: the polar quadrature's error at the rim
}

TEST(RadialPorosity, ShellsPartitionTheSpheres) {
  std::vector<Particle> bed(3);
  bed[0].x = 0.0, bed[0].y = 0.0, bed[0].z = 0.05, bed[0].radius = 0.004;  // on the axis
  bed[1].x = 0.012, bed[1].y = 0.01, bed[1].z = 0.06, bed[1].radius = 0.005;
  bed[2].x = -0.02, bed[2].y = 0.015, bed[2].z = 0.04, bed[2].radius = 0.0035;  // to 0.0285
  const double R = 0.03, z0 = 0.0, z1 = 0.1;
  const std::vector<RadialShell> shells = radialPorosity(bed, 1.0, 0.0, 0.0, R, z0, z1, 24);
  ASSERT_EQ(shells.size(), 24u);
  double solid = 0.0, spheres = 0.0;
  for (const RadialShell& s : shells) {
    solid += s.solid;
    EXPECT_NEAR(s.porosity,
                1.0 - s.solid / (M_PI * (s.outer * s.outer - s.inner * s.inner) * (z1 - z0)),
                1e-15);
    EXPECT_LE(s.porosity, 1.0 + 1e-15);
  }
  for (const Particle& q : bed) spheres += 4.0 / 3.0 * M_PI * std::pow(q.radius, 3);
  EXPECT_NEAR(solid / spheres, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(shells.back().porosity, 1.0);  // nothing beyond 0.0285 of the axis
  EXPECT_DOUBLE_EQ(shells[0].outer, R / 24.0);
}

}  // namespace
