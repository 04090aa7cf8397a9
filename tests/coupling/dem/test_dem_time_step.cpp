// The DEM time step against the Rayleigh time step (dem_time_step.h):
//   T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766),  G = E / (2 (1 + nu)),
// worked by hand for the default column's beads (r = 4 mm, rho = 2500 kg/m^3, E = 5e8 Pa,
// nu = 0.45): G = 1.72414e8 Pa, sqrt(rho / G) = 3.80789e-3 s/m, T_R = 5.0371e-5 s, so Table 1's
// dem.dt = 2.5e-5 s is 0.496 of it, above the 0.2 of Li, Xu & Thornton (2005) for dense packings.
#include <gtest/gtest.h>

#include <cmath>

#include "case_config.h"
#include "dem_time_step.h"

using namespace lbdem::coupling;

TEST(DemTimeStep, RayleighTimeStepOfTheColumnsBeads) {
  EXPECT_NEAR(rayleighTimeStep(0.004, 2500.0, 5e8, 0.45), 5.0371e-5, 1e-9);
  // T_R grows as r and as sqrt(rho / E).
  const double t = rayleighTimeStep(0.004, 2500.0, 5e8, 0.45);
  EXPECT_NEAR(rayleighTimeStep(0.008, 2500.0, 5e8, 0.45) / t, 2.0, 1e-12);
  EXPECT_NEAR(rayleighTimeStep(0.004, 10000.0, 5e8, 0.45) / t, 2.0, 1e-12);
  EXPECT_NEAR(rayleighTimeStep(0.004, 2500.0, 5e6, 0.45) / t, 10.0, 1e-12);
}

namespace {

const char* pour = R"(
[domain]
dx = 3e-4
width = 0.06
height = 0.18
[fluid]
nu = 1e-6
tau = 0.55
[packing]
source = "liggghts"
deck = "pour.lmp"
[packing.variables]
dmin = 0.008
dmax = 0.012
[dem]
dt = 2.5e-5
density = 2500.0
young = 5.0e8
poisson = 0.45
)";

}  // namespace

TEST(DemTimeStep, SmallestParticleOfTheBedOrOfThePoursSizes) {
  const CaseConfig config = parseCase(pour, "pour.toml");
  // Before the pour: the smallest diameter of its variables.
  const auto before = demTimeStep(config, {});
  ASSERT_TRUE(before);
  EXPECT_DOUBLE_EQ(before->radius, 0.004);
  EXPECT_EQ(before->from, "packing.variables.dmin");
  EXPECT_NEAR(before->fraction, 2.5e-5 / 5.0371e-5, 1e-4);
  EXPECT_NE(demTimeStepWarning(config, *before).find("0.496 of the Rayleigh time step"),
            std::string::npos);
  // A bed: its smallest particle.
  std::vector<Particle> bed(3);
  bed[0].radius = 0.005;
  bed[1].radius = 0.002;
  bed[2].radius = 0.006;
  const auto after = demTimeStep(config, bed);
  ASSERT_TRUE(after);
  EXPECT_DOUBLE_EQ(after->radius, 0.002);
  // Half the radius, half T_R: twice the fraction.
  EXPECT_NEAR(after->fraction / before->fraction, 2.0, 1e-12);
  // A step under 0.2 T_R: no warning.
  CaseConfig fine = config;
  fine.dem.dt = 0.19 * before->rayleigh;
  EXPECT_TRUE(demTimeStepWarning(fine, *demTimeStep(fine, {})).empty());
  fine.dem.dt = 0.21 * before->rayleigh;
  EXPECT_FALSE(demTimeStepWarning(fine, *demTimeStep(fine, {})).empty());
  // No DEM, no DEM step.
  CaseConfig none = config;
  none.packing.source = PackingSource::None;
  EXPECT_FALSE(demTimeStep(none, bed));
}
