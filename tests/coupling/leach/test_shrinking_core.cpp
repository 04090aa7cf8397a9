// The leach of one particle (coupling/leach/shrinking_core.h): the shrinking core against
// Levenspiel's closed forms in its limits and between them, the uptake rate against the step, a
// varying reagent against an RK4 leach, the mineral's balance, the shrinking particle, the step
// control and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "shrinking_core.h"

using namespace lbdem::leach;

namespace {

constexpr double kPi = 3.14159265358979323846;
// A 5 mm particle, 500 mol/m^3 of mineral, 2 mol of reagent per mol, 10 mol/m^3 on its surface.
constexpr double kRadius = 5e-3;
constexpr double kMolarDensity = 500.0;
constexpr double kSigma = 2.0;
constexpr double kCs = 10.0;
constexpr double kRate = 1e-7;  // m/s: tau_r = sigma rhoB R / (k Cs) = 5e6 s

const Geometry kGeometries[] = {Geometry::Sphere, Geometry::Cylinder};
const ParticleModel kModels[] = {ParticleModel::ShrinkingCore, ParticleModel::ShrinkingParticle};

const char* name(Geometry g) { return g == Geometry::Sphere ? "sphere" : "cylinder"; }
const char* name(ParticleModel m) {
  return m == ParticleModel::ShrinkingCore ? "shrinking core" : "shrinking particle";
}
double dimension(Geometry g) { return g == Geometry::Sphere ? 3.0 : 2.0; }

// tau_r and tau_d (s) from the parameters: sigma rhoB R / (k Cs), sigma rhoB R^2 / (c De Cs), c = 6
// for a sphere, 4 for a cylinder.
double tauReaction(const MineralProperties& m, double cs) {
  return m.stoichiometry * m.molarDensity * kRadius / (m.rateConstant * cs);
}
double tauDiffusion(Geometry g, const MineralProperties& m, double cs) {
  const double c = g == Geometry::Sphere ? 6.0 : 4.0;
  return m.stoichiometry * m.molarDensity * kRadius * kRadius / (c * m.shellDiffusivity * cs);
}

// The mineral with tau_d / tau_r = ratio at kCs: k = kRate and tau_d = ratio tau_r for a ratio up
// to 1; above it, tau_d = 5e6 s (k = kRate's tau_r) and k raised by the ratio. De from
// tau_d = sigma rhoB R^2 / (c De Cs).
MineralProperties mineral(Geometry g, double ratio) {
  MineralProperties m{kMolarDensity, kSigma, kRate, 0.0};
  const double tauD = std::min(ratio, 1.0) * tauReaction(m, kCs);
  const double c = g == Geometry::Sphere ? 6.0 : 4.0;
  m.shellDiffusivity = kSigma * kMolarDensity * kRadius * kRadius / (c * kCs * tauD);
  if (ratio > 1.0) m.rateConstant *= ratio;
  return m;
}

// The reaction's and the shell's shares of Levenspiel's time to conversion X: 1 - (1-X)^(1/3)
// and 1 - 3(1-X)^(2/3) + 2(1-X) (sphere), 1 - (1-X)^(1/2) and X + (1-X) ln(1-X) (cylinder).
double reactionShare(Geometry g, double x) { return 1.0 - std::pow(1.0 - x, 1.0 / dimension(g)); }
double shellShare(Geometry g, double x) {
  const double left = 1.0 - x;
  if (g == Geometry::Sphere) return 1.0 - 3.0 * std::pow(left, 2.0 / 3.0) + 2.0 * left;
  return x + (left > 0.0 ? left * std::log(left) : 0.0);
}

// A particle at conversion x: its core at R (1 - x)^(1/d), its outer radius R or the core's.
LeachingParticle atConversion(Geometry g, ParticleModel model, double x) {
  const double rc = kRadius * std::pow(1.0 - x, 1.0 / dimension(g));
  return {model == ParticleModel::ShrinkingCore ? kRadius : rc, kRadius, rc};
}

}  // namespace

// At constant Cs the model's conversion after each of 100 steps, put into Levenspiel's closed
// form, gives back the time elapsed: to 1e-9 tau (tau = tau_r + tau_d, the time to full
// conversion), for the advance follows the closed form exactly (its solve stops at 1e-15 of the
// radius per step; the test's own (1-X)^(1/3) loses eps / (1-X) near the end, 1e-12 tau at most
// for the X of the last steps). And the limit's form alone is within the 1 % of tau the issue
// asks: tau_r (1 - (1-X)^(1/d)) with tau_d / tau_r = 1e-6, tau_d's share with tau_r / tau_d =
// 1e-6, and between them (tau_r = tau_d) the sum.
TEST(ShrinkingCore, ConversionFollowsClosedFormInBothLimitsAndBetween) {
  struct Regime {
    const char* name;
    double ratio;  // tau_d / tau_r
    bool reaction, shell;
  };
  const Regime regimes[] = {{"reaction-controlled", 1e-6, true, false},
                            {"shell-diffusion-controlled", 1e6, false, true},
                            {"mixed", 1.0, true, true}};
  for (Geometry g : kGeometries)
    for (const Regime& regime : regimes) {
      const MineralProperties m = mineral(g, regime.ratio);
      const LeachingLaw law(g, ParticleModel::ShrinkingCore, m);
      const double tauR = tauReaction(m, kCs), tauD = tauDiffusion(g, m, kCs);
      EXPECT_NEAR(tauD / tauR, regime.ratio, 1e-12 * regime.ratio);
      const double tau = tauR + tauD;
      const int steps = 100;
      const double dt = tau / steps;
      LeachingParticle p = LeachingLaw::fresh(kRadius);
      double exact = 0.0, limit = 0.0;
      for (int i = 1; i <= steps; ++i) {
        law.advance(p, kCs, dt);
        const double x = law.conversion(p);
        const double t = i * dt;
        const double closed = tauR * reactionShare(g, x) + tauD * shellShare(g, x);
        const double limitForm = (regime.reaction ? tauR * reactionShare(g, x) : 0.0) +
                                 (regime.shell ? tauD * shellShare(g, x) : 0.0);
        exact = std::max(exact, std::abs(closed - t) / tau);
        limit = std::max(limit, std::abs(limitForm - t) / tau);
      }
      EXPECT_LT(exact, 1e-9) << name(g) << ", " << regime.name;
      EXPECT_LT(limit, 0.01) << name(g) << ", " << regime.name;
      EXPECT_NEAR(law.conversion(p), 1.0, 1e-12) << name(g) << ", " << regime.name;
      std::printf("%s, %s: max |t(X) - t| / tau %.2e (closed form), %.2e (limit's form)\n", name(g),
                  regime.name, exact, limit);
    }
}

// The uptake at an instant is sigma times the mineral a step of 1e-8 of the core's mineral
// dissolves, per time: to 1e-6, for the forward difference is off by half the step's relative
// change of the rate (about 1e-8 times d ln NA / d ln M, a few at most) and the stored radii
// resolve the step's 3e-9 of the radius to eps / 3e-9 = 4e-8.
TEST(ShrinkingCore, UptakeRateIsTheStepsConsumptionPerTime) {
  for (Geometry g : kGeometries)
    for (ParticleModel model : kModels) {
      const LeachingLaw law(g, model, mineral(g, 1.0));
      double worst = 0.0;
      for (double x : {0.0, 0.2, 0.6, 0.95}) {
        LeachingParticle p = atConversion(g, model, x);
        const double rate = law.uptakeRate(p, kCs);
        ASSERT_GT(rate, 0.0);
        const double dt = 1e-8 * kSigma * law.mineralHeld(p) / rate;
        const LeachStep step = law.advance(p, kCs, dt);
        worst = std::max(worst, std::abs(step.reagentConsumed / dt - rate) / rate);
        EXPECT_NEAR(step.reagentConsumed / dt, rate, 1e-6 * rate)
            << name(g) << ", " << name(model) << ", X = " << x;
      }
      std::printf("%s, %s: max relative |uptake - consumed/dt| %.2e\n", name(g), name(model),
                  worst);
    }
}

// Cs(t) = C0 (1 + 0.5 sin(2 pi t / T)) held over each of 100 steps at its midpoint value: the core
// radius after each step against an RK4 integration of drc/dt = -NA / (sigma rhoB area(rc)) from
// Levenspiel's rate with 1000 substeps per step (1e5 in all). RK4's error at h = 1e-5 tau is of
// order (h/tau)^4, far below round-off; its round-off over 1e5 substeps is below 1e5 eps = 2e-11
// of R even were every rounding the same way; 1e-10 R leaves room for that and for the model's
// 1e-15 per step.
TEST(ShrinkingCore, VaryingReagentFollowsAnRk4Leach) {
  for (Geometry g : kGeometries) {
    const MineralProperties m = mineral(g, 1.0);
    const LeachingLaw law(g, ParticleModel::ShrinkingCore, m);
    const double k = m.rateConstant, De = m.shellDiffusivity, R = kRadius;
    const auto drcdt = [&](double rc, double cs) {
      if (g == Geometry::Sphere) {
        const double na = 4.0 * kPi * cs / ((1.0 / rc - 1.0 / R) / De + 1.0 / (k * rc * rc));
        return -na / (m.stoichiometry * m.molarDensity * 4.0 * kPi * rc * rc);
      }
      const double na = 2.0 * kPi * cs / (std::log(R / rc) / De + 1.0 / (k * rc));
      return -na / (m.stoichiometry * m.molarDensity * 2.0 * kPi * rc);
    };
    const double tau = tauReaction(m, kCs) + tauDiffusion(g, m, kCs);
    const int steps = 100, substeps = 1000;
    const double dt = 0.8 * tau / steps, period = 0.2 * tau, h = dt / substeps;
    LeachingParticle p = LeachingLaw::fresh(R);
    double rc = R, worst = 0.0;
    for (int i = 0; i < steps; ++i) {
      const double cs = kCs * (1.0 + 0.5 * std::sin(2.0 * kPi * (i + 0.5) * dt / period));
      law.advance(p, cs, dt);
      for (int j = 0; j < substeps; ++j) {
        const double k1 = drcdt(rc, cs), k2 = drcdt(rc + 0.5 * h * k1, cs);
        const double k3 = drcdt(rc + 0.5 * h * k2, cs), k4 = drcdt(rc + h * k3, cs);
        rc += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      worst = std::max(worst, std::abs(p.coreRadius - rc) / R);
      ASSERT_NEAR(p.coreRadius, rc, 1e-10 * R) << name(g) << ", step " << i;
    }
    EXPECT_GT(law.conversion(p), 0.5) << name(g);  // a leach well under way, not yet done
    EXPECT_LT(law.conversion(p), 0.999) << name(g);
    std::printf("%s: max |rc - rc_RK4| / R %.2e at X = %.3f\n", name(g), worst, law.conversion(p));
  }
}

// Over a whole leach (1.1 tau in 130 steps, the last ones past full conversion) the steps'
// mineral adds up to what the particle held (1e-12: each step's amount is the exact volume
// between the radii it stored, to a few eps of itself); the reagent is sigma times the mineral
// step by step (1e-15, one product); X reaches 1 and stays there, later steps dissolving nothing.
TEST(ShrinkingCore, WholeLeachConservesMineralAndReagent) {
  for (Geometry g : kGeometries)
    for (ParticleModel model : kModels) {
      const MineralProperties m = mineral(g, 1.0);
      const LeachingLaw law(g, model, m);
      LeachingParticle p = LeachingLaw::fresh(kRadius);
      const double initial = law.mineralHeld(p);
      const double tau = law.timeToConvert(p, kCs, 1.0);
      double dissolved = 0.0;
      bool done = false;
      for (int i = 0; i < 130; ++i) {
        const LeachStep step = law.advance(p, kCs, 1.1 * tau / 130);
        EXPECT_NEAR(step.reagentConsumed, kSigma * step.mineralDissolved,
                    1e-15 * step.reagentConsumed);
        if (done) {
          EXPECT_EQ(step.mineralDissolved, 0.0) << name(g) << ", " << name(model);
        }
        dissolved += step.mineralDissolved;
        done = law.conversion(p) == 1.0;
      }
      EXPECT_TRUE(done) << name(g) << ", " << name(model);
      EXPECT_EQ(law.mineralHeld(p), 0.0);
      EXPECT_NEAR(dissolved, initial - law.mineralHeld(p), 1e-12 * initial)
          << name(g) << ", " << name(model);
      std::printf("%s, %s: |sum dissolved - held| / held %.2e\n", name(g), name(model),
                  std::abs(dissolved - initial) / initial);
    }
}

// A step much longer than what is left of the leach dissolves exactly the mineral left (to a
// few eps of it) and leaves X = 1.
TEST(ShrinkingCore, StepPastFullConversionDissolvesOnlyWhatWasLeft) {
  for (Geometry g : kGeometries)
    for (ParticleModel model : kModels) {
      const LeachingLaw law(g, model, mineral(g, 1.0));
      LeachingParticle p = atConversion(g, model, 0.7);
      const double left = law.mineralHeld(p);
      const LeachStep step = law.advance(p, kCs, 10.0 * law.timeToConvert(p, kCs, 1.0));
      EXPECT_NEAR(step.mineralDissolved, left, 1e-14 * left) << name(g) << ", " << name(model);
      EXPECT_EQ(law.conversion(p), 1.0);
      EXPECT_EQ(p.coreRadius, 0.0);
    }
}

// dissolve() takes an amount from elsewhere (the lattice's uptake over a quasi-steady step): the
// core then holds that much less, to the round-off of a cube or square root (1e-14 of the held
// mineral), the reagent is sigma times it, a shrinking particle's radius follows its core, and
// more than is left dissolves what is left.
TEST(ShrinkingCore, DissolveTakesAGivenAmountOrWhatIsLeft) {
  for (Geometry g : kGeometries)
    for (ParticleModel model : kModels) {
      const LeachingLaw law(g, model, mineral(g, 1.0));
      LeachingParticle p = atConversion(g, model, 0.3);
      const double held = law.mineralHeld(p);
      const LeachStep step = law.dissolve(p, 0.25 * held);
      EXPECT_NEAR(step.mineralDissolved, 0.25 * held, 1e-14 * held)
          << name(g) << ", " << name(model);
      EXPECT_NEAR(law.mineralHeld(p), 0.75 * held, 1e-14 * held);
      EXPECT_EQ(step.reagentConsumed, kSigma * step.mineralDissolved);
      EXPECT_EQ(p.radius, model == ParticleModel::ShrinkingCore ? kRadius : p.coreRadius);
      const double left = law.mineralHeld(p);
      EXPECT_NEAR(law.dissolve(p, 2.0 * left).mineralDissolved, left, 1e-14 * held);
      EXPECT_EQ(p.coreRadius, 0.0);
      EXPECT_EQ(law.dissolve(p, 1.0).mineralDissolved, 0.0);
      EXPECT_THROW(law.dissolve(p, -1.0), std::invalid_argument);
    }
}

// No reagent, no reaction: cs <= 0 takes up nothing, changes nothing, and never converts.
TEST(ShrinkingCore, NoReagentNoReaction) {
  for (Geometry g : kGeometries)
    for (ParticleModel model : kModels) {
      const LeachingLaw law(g, model, mineral(g, 1.0));
      for (double cs : {0.0, -kCs}) {
        LeachingParticle p = atConversion(g, model, 0.3);
        const LeachingParticle before = p;
        EXPECT_EQ(law.uptakeRate(p, cs), 0.0);
        const LeachStep step = law.advance(p, cs, 1e6);
        EXPECT_EQ(step.mineralDissolved, 0.0);
        EXPECT_EQ(step.reagentConsumed, 0.0);
        EXPECT_EQ(p.coreRadius, before.coreRadius);
        EXPECT_EQ(p.radius, before.radius);
        EXPECT_EQ(law.timeToConvert(p, cs, 0.1), std::numeric_limits<double>::infinity());
      }
    }
}

// The shrinking particle under a constant Cs: R(t) = R0 - k Cs t / (sigma rhoB), to 1e-12 R0 (one
// rounding of the radius per step, 100 steps), until it reaches 0 (at t = 0.777 of the run) and
// stays there; its core is the particle.
TEST(ShrinkingParticle, RadiusFallsLinearlyInTime) {
  for (Geometry g : kGeometries) {
    const MineralProperties m{kMolarDensity, kSigma, kRate, 0.0};  // De unused
    const LeachingLaw law(g, ParticleModel::ShrinkingParticle, m);
    const double speed = kRate * kCs / (kSigma * kMolarDensity);  // m/s
    const int steps = 100;
    const double dt = kRadius / speed / (0.777 * steps);
    LeachingParticle p = LeachingLaw::fresh(kRadius);
    double worst = 0.0;
    for (int i = 1; i <= steps; ++i) {
      law.advance(p, kCs, dt);
      const double expected = std::max(kRadius - speed * i * dt, 0.0);
      worst = std::max(worst, std::abs(p.radius - expected) / kRadius);
      EXPECT_NEAR(p.radius, expected, 1e-12 * kRadius) << name(g) << ", step " << i;
      EXPECT_EQ(p.coreRadius, p.radius);
      if (expected == 0.0) {
        EXPECT_EQ(p.radius, 0.0);
      }
      const double x = 1.0 - std::pow(p.radius / kRadius, dimension(g));
      EXPECT_NEAR(law.conversion(p), x, 1e-14);
    }
    std::printf("%s: max |R - R_linear| / R0 %.2e\n", name(g), worst);
  }
}

// Advancing by timeToConvert(dX) grows X by dX (1e-10: the solve and the time's inverse agree to
// 1e-15 of the radius); with X + dX >= 1 it is the time to full conversion: X = 1 after it, and
// after 1 - 1e-6 of it some core is left (too little for X to show it below 1).
TEST(ShrinkingCore, TimeToConvertGrowsConversionByDx) {
  for (Geometry g : kGeometries)
    for (ParticleModel model : kModels) {
      const LeachingLaw law(g, model, mineral(g, 1.0));
      double worst = 0.0;
      for (double x0 : {0.0, 0.3, 0.9})
        for (double dX : {1e-6, 1e-3, 0.05, 0.5}) {
          LeachingParticle p = atConversion(g, model, x0);
          const double start = law.conversion(p);
          const double t = law.timeToConvert(p, kCs, dX);
          ASSERT_GT(t, 0.0);
          if (start + dX < 1.0) {
            law.advance(p, kCs, t);
            worst = std::max(worst, std::abs(law.conversion(p) - start - dX));
            EXPECT_NEAR(law.conversion(p), start + dX, 1e-10)
                << name(g) << ", " << name(model) << ", X0 = " << x0 << ", dX = " << dX;
          } else {
            LeachingParticle early = p;
            law.advance(early, kCs, (1.0 - 1e-6) * t);
            EXPECT_GT(early.coreRadius, 0.0) << name(g) << ", " << name(model) << ", X0 = " << x0;
            law.advance(p, kCs, t);
            EXPECT_EQ(law.conversion(p), 1.0) << name(g) << ", " << name(model);
          }
        }
      LeachingParticle p = LeachingLaw::fresh(kRadius);
      EXPECT_EQ(law.timeToConvert(p, kCs, 0.0), 0.0);
      std::printf("%s, %s: max |X1 - X0 - dX| %.2e\n", name(g), name(model), worst);
    }
}

// Each non-positive or non-finite parameter is refused, the message naming it and its value;
// the shrinking particle has no shell and takes any De.
TEST(LeachingLaw, RefusesBadParameters) {
  const MineralProperties good{kMolarDensity, kSigma, kRate, 1e-10};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Bad {
    double value;
    const char* text;
  };
  const Bad bads[] = {{0.0, "got 0"}, {-2.5, "got -2.5"}, {nan, "got nan"}, {inf, "got inf"}};
  const auto expectRefusal = [](const auto& make, const std::string& parameter, const Bad& bad) {
    try {
      make();
      ADD_FAILURE() << parameter << " = " << bad.value << " accepted";
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(parameter), std::string::npos) << m;
      EXPECT_NE(m.find(bad.text), std::string::npos) << m;
    }
  };
  for (const Bad& bad : bads) {
    for (const char* parameter :
         {"molarDensity", "stoichiometry", "rateConstant", "shellDiffusivity"}) {
      MineralProperties m = good;
      const std::string p = parameter;
      (p == "molarDensity"    ? m.molarDensity
       : p == "stoichiometry" ? m.stoichiometry
       : p == "rateConstant"  ? m.rateConstant
                              : m.shellDiffusivity) = bad.value;
      expectRefusal([&] { LeachingLaw(Geometry::Sphere, ParticleModel::ShrinkingCore, m); }, p,
                    bad);
      if (p == "shellDiffusivity")
        EXPECT_NO_THROW(LeachingLaw(Geometry::Cylinder, ParticleModel::ShrinkingParticle, m));
      else
        expectRefusal([&] { LeachingLaw(Geometry::Cylinder, ParticleModel::ShrinkingParticle, m); },
                      p, bad);
    }
    expectRefusal([&] { LeachingLaw::fresh(bad.value); }, "radius", bad);
  }
  const LeachingLaw law(Geometry::Sphere, ParticleModel::ShrinkingCore, good);
  LeachingParticle p = LeachingLaw::fresh(kRadius);
  expectRefusal([&] { law.advance(p, kCs, -2.5); }, "dt", {-2.5, "got -2.5"});
  expectRefusal([&] { law.advance(p, kCs, nan); }, "dt", {nan, "got nan"});
  expectRefusal([&] { law.timeToConvert(p, kCs, -2.5); }, "dX", {-2.5, "got -2.5"});
  EXPECT_EQ(p.coreRadius, kRadius);  // the refused calls left the particle alone
}
