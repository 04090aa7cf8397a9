// The case parser: every refusal names the file and the key, and says what is allowed.
#include <gtest/gtest.h>

#include <algorithm>

#include "case_config.h"

using namespace lbdem::coupling;

namespace {

const char* minimal = R"(
[domain]
dx = 1e-3
width = 0.02
height = 0.01
[fluid]
nu = 1e-6
tau = 0.8
)";

// Expects parseCase to refuse, with a message containing every fragment.
void expectRefusal(const std::string& text, std::vector<std::string> fragments,
                   std::vector<std::string> overrides = {}) {
  try {
    parseCase(text, "case.toml", overrides);
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("case.toml: ", 0), 0u) << m;
    for (const auto& f : fragments)
      EXPECT_NE(m.find(f), std::string::npos) << "'" << f << "' not in: " << m;
  }
}

}  // namespace

TEST(CaseConfig, MinimalCaseGetsDefaults) {
  const CaseConfig c = parseCase(minimal, "case.toml");
  EXPECT_EQ(c.domain.nx, 20);
  EXPECT_EQ(c.domain.ny, 10);
  EXPECT_DOUBLE_EQ(c.fluid.rho, 1000.0);
  EXPECT_EQ(c.fluid.collision, lbdem::lbm::CollisionModel::Bgk);
  for (const auto& s : c.sides) EXPECT_EQ(s.type, lbdem::lbm::BoundaryType::Wall);
  EXPECT_TRUE(c.output.vtk);
}

TEST(CaseConfig, OverridesReplaceAndAddKeys) {
  const CaseConfig c = parseCase(minimal, "case.toml",
                                 {"fluid.tau=0.9", "fluid.collision=trt",
                                  "boundary.top.velocity=[0.001, 0]", "run.end_time = 2.5"});
  EXPECT_DOUBLE_EQ(*c.fluid.tau, 0.9);
  EXPECT_EQ(c.fluid.collision, lbdem::lbm::CollisionModel::Trt);
  EXPECT_DOUBLE_EQ(c.sides[3].velocity[0], 0.001);
  EXPECT_DOUBLE_EQ(*c.run.endTime, 2.5);
}

TEST(CaseConfig, PrintedCaseParsesBackToTheSameCase) {
  // 0.005 Pa: a lattice density of 1.15 on this lattice (validate() refuses one far from 1).
  const CaseConfig a = parseCase(minimal, "case.toml",
                                 {"boundary.left.type=pressure", "boundary.left.pressure=0.005"});
  const CaseConfig b = parseCase(toToml(a), "printed.toml");
  EXPECT_EQ(b.domain.nx, a.domain.nx);
  EXPECT_EQ(b.sides[0].type, lbdem::lbm::BoundaryType::Pressure);
  EXPECT_DOUBLE_EQ(b.sides[0].pressure, 0.005);
  EXPECT_DOUBLE_EQ(*b.fluid.tau, *a.fluid.tau);
}

TEST(CaseConfig, UnknownKeySuggestsTheNearestOne) {
  expectRefusal(std::string(minimal) + "[run]\nmax_step = 10\n",
                {"run.max_step", "unknown key", "run.max_steps"});
  expectRefusal(std::string(minimal) + "[outptu]\n", {"outptu", "did you mean \"output\""});
}

TEST(CaseConfig, WrongTypesAreNamed) {
  expectRefusal(minimal, {"fluid.tau", "expected a number", "\"fast\""}, {"fluid.tau=\"fast\""});
  expectRefusal(minimal, {"run.max_steps", "expected an integer"}, {"run.max_steps=1.5"});
  expectRefusal(minimal, {"output.vtk", "true or false"}, {"output.vtk=3"});
  expectRefusal(minimal, {"fluid.body_acceleration", "array of 2 numbers"},
                {"fluid.body_acceleration=[1,2,3]"});
  expectRefusal(minimal, {"boundary.top.type", "\"slip\" is not one of", "\"wall\""},
                {"boundary.top.type=slip"});
}

TEST(CaseConfig, SyntaxErrorsGiveTheLine) { expectRefusal("[domain]\ndx = = 3\n", {"line 2"}); }

TEST(CaseConfig, MissingFileIsNamed) {
  try {
    loadCase("/nonexistent/case.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/case.toml"), std::string::npos);
  }
}

TEST(CaseConfig, GeometryMustBeWholeLatticeSpacings) {
  expectRefusal(minimal, {"domain.width", "not a whole number"}, {"domain.width=0.0205"});
  expectRefusal("[domain]\nwidth = 0.02\nheight = 0.01\n[fluid]\nnu = 1e-6\ntau = 0.8\n",
                {"domain.dx", "required"});
}

TEST(CaseConfig, UnitsConflictsAndTauAreRefused) {
  expectRefusal(minimal, {"fluid.tau", "greater than 0.5"}, {"fluid.tau=0.5"});
  // Table 1 of the paper: all four values given, and they disagree.
  expectRefusal(minimal, {"conflict", "tau = 0.533333"},
                {"domain.dx=3e-4", "domain.width=0.06", "domain.height=0.18", "fluid.nu=1e-5",
                 "fluid.dt=1e-4", "fluid.tau=0.55"});
}

TEST(CaseConfig, BoundaryCombinationsAreChecked) {
  expectRefusal(minimal, {"boundary.right.type", "periodic too"}, {"boundary.left.type=periodic"});
  expectRefusal(minimal, {"boundary.top.pressure", "needs"}, {"boundary.top.type=pressure"});
  expectRefusal(minimal, {"boundary.top.velocity", "needs"}, {"boundary.top.type=velocity"});
  expectRefusal(minimal, {"boundary.top.velocity", "normal velocity"},
                {"boundary.top.velocity=[0, 1e-3]"});
  expectRefusal(minimal, {"boundary.left.pressure", "only a pressure side"},
                {"boundary.left.pressure=1"});
}

// Each choice's text reads back to its enum, and no two values of one choice share a text.
template <class E>
void expectChoicesRoundTrip() {
  const auto names = choiceNames<E>();
  for (const auto& [value, text] : Choices<E>::table) {
    EXPECT_EQ(parseChoice<E>(text), value) << text;
    EXPECT_EQ(choiceName(value), std::string(text));
    EXPECT_EQ(std::count(names.begin(), names.end(), std::string(text)), 1) << text;
  }
  EXPECT_FALSE(parseChoice<E>("no such choice"));
}

TEST(CaseConfig, EveryChoiceReadsBackFromItsText) {
  expectChoicesRoundTrip<lbdem::lbm::CollisionModel>();
  expectChoicesRoundTrip<lbdem::lbm::BoundaryType>();
  expectChoicesRoundTrip<lbdem::lbm::Profile>();
  expectChoicesRoundTrip<lbdem::lbm::Side>();
  expectChoicesRoundTrip<lbdem::lbm::SolidOperator>();
  expectChoicesRoundTrip<lbdem::lbm::SolidWeighting>();
  expectChoicesRoundTrip<ParticleMotion>();
  expectChoicesRoundTrip<PackingSource>();
  expectChoicesRoundTrip<PorosityOf>();
  expectChoicesRoundTrip<ImageMethod>();
  expectChoicesRoundTrip<IrrigationMapping>();
  expectChoicesRoundTrip<IrrigationInlet>();
  // A side's text is the lattice's own name for it.
  for (auto side : lbdem::lbm::allSides) EXPECT_EQ(choiceName(side), lbdem::lbm::sideName(side));
}
