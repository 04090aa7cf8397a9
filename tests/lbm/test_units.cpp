// The unit converter: nu = c_s^2 (tau - 1/2) dx^2 / dt, its derivations, conversions and
// refusals (Table 1 of the paper over-specifies: dx = 3e-4 m, dt = 1e-4 s, tau = 0.55 and
// nu = 1e-5 m^2/s cannot all hold).
#include <gtest/gtest.h>

#include <cmath>

#include "units.h"

using namespace lbdem::lbm;

TEST(Units, DerivesDtFromNuAndTau) {
  // Water at dx = 3e-4 m, tau = 0.55: dt = (0.05 / 3) * 9e-8 / 1e-6 = 1.5e-3 s.
  const Units u = Units::fromInput({3e-4, 1000.0, 1e-6, std::nullopt, 0.55});
  EXPECT_NEAR(u.dt(), 1.5e-3, 1e-15);
  EXPECT_EQ(u.derived(), "dt");
  EXPECT_NEAR(u.nuLattice(), 0.05 / 3.0, 1e-15);
}

TEST(Units, DerivesTauFromNuAndDt) {
  const Units u = Units::fromInput({3e-4, 1000.0, 1e-5, 1e-4, std::nullopt});
  // tau = 1/2 + 3 nu dt / dx^2 = 0.5 + 3e-9 / 9e-8 = 0.5333...
  EXPECT_NEAR(u.tau(), 0.5 + 1.0 / 30.0, 1e-14);
  EXPECT_EQ(u.derived(), "tau");
}

TEST(Units, DerivesNuFromDtAndTau) {
  const Units u = Units::fromInput({3e-4, 1000.0, std::nullopt, 1e-4, 0.55});
  EXPECT_NEAR(u.nu(), 1.5e-5, 1e-18);
  EXPECT_EQ(u.derived(), "nu");
}

TEST(Units, AcceptsThreeConsistentValues) {
  const Units u = Units::fromInput({3e-4, 1000.0, 1.5e-5, 1e-4, 0.55});
  EXPECT_NEAR(u.tau(), 0.55, 1e-12);
}

TEST(Units, RefusesTable1WithEveryImplication) {
  try {
    Units::fromInput({3e-4, 1000.0, 1e-5, 1e-4, 0.55});
    FAIL() << "Table 1's four values are inconsistent";
  } catch (const UnitsError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("fluid.nu"), std::string::npos) << m;
    EXPECT_NE(m.find("fluid.dt"), std::string::npos) << m;
    EXPECT_NE(m.find("fluid.tau"), std::string::npos) << m;
    EXPECT_NE(m.find("tau = 0.533333"), std::string::npos) << m;  // from nu and dt
    EXPECT_NE(m.find("dt = 0.00015"), std::string::npos) << m;    // from nu and tau
    EXPECT_NE(m.find("nu = 1.5e-05"), std::string::npos) << m;    // from dt and tau
  }
}

TEST(Units, RefusesTauAtOrBelowOneHalf) {
  EXPECT_THROW(Units::fromInput({1e-3, 1000.0, 1e-6, std::nullopt, 0.5}), UnitsError);
  EXPECT_THROW(Units::fromInput({1e-3, 1000.0, 1e-6, std::nullopt, 0.3}), UnitsError);
}

TEST(Units, RefusesTooFewOrNonPositiveValues) {
  EXPECT_THROW(Units::fromInput({1e-3, 1000.0, 1e-6, std::nullopt, std::nullopt}), UnitsError);
  EXPECT_THROW(Units::fromInput({0.0, 1000.0, 1e-6, 1e-3, std::nullopt}), UnitsError);
  EXPECT_THROW(Units::fromInput({1e-3, -1.0, 1e-6, 1e-3, std::nullopt}), UnitsError);
  EXPECT_THROW(Units::fromInput({1e-3, 1000.0, -1e-6, 1e-3, std::nullopt}), UnitsError);
  EXPECT_THROW(Units::fromInput({1e-3, 1000.0, 1e-6, NAN, std::nullopt}), UnitsError);
}

TEST(Units, ConversionsFollowFromDxDtRho) {
  const Units u = Units::fromInput({2e-4, 1000.0, 1e-6, 1e-3, std::nullopt});
  const double c = 2e-4 / 1e-3;  // 0.2 m/s
  EXPECT_NEAR(u.latticeSpeed(), c, 1e-15);
  EXPECT_NEAR(u.velocityToSI(u.velocityToLattice(0.013)), 0.013, 1e-15);
  EXPECT_NEAR(u.velocityToLattice(0.02), 0.1, 1e-15);
  EXPECT_NEAR(u.accelerationToLattice(9.81), 9.81 * 1e-6 / 2e-4, 1e-15);
  // p = c_s^2 (rho - 1) rho0 C^2: a lattice density of 1.003 is 1e-3 rho0 C^2 = 0.04 Pa.
  EXPECT_NEAR(u.pressureToSI(1.003), 1e-3 * 1000.0 * c * c, 1e-12);
  EXPECT_NEAR(u.pressureToLatticeDensity(u.pressureToSI(1.0042)), 1.0042, 1e-14);
  // Per unit depth: force rho dx^3 / dt^2 [N/m], torque one dx more [N], flux dx^2/dt [m^2/s].
  EXPECT_NEAR(u.forcePerDepthToSI(1.0), 1000.0 * 8e-12 / 1e-6, 1e-15);
  EXPECT_NEAR(u.torquePerDepthToSI(1.0), 1000.0 * 1.6e-15 / 1e-6, 1e-18);
  EXPECT_NEAR(u.fluxPerDepthToSI(1.0), 4e-8 / 1e-3, 1e-18);
  EXPECT_NEAR(u.mach(c * std::sqrt(1.0 / 3.0)), 1.0, 1e-12);
  EXPECT_NEAR(u.reynolds(0.01, 0.06), 600.0, 1e-9);
}
