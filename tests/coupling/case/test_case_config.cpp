// The case parser: every refusal names the file and the key, and says what is allowed.
#include <gtest/gtest.h>

#include <algorithm>

#include "bed_builder.h"
#include "case_config.h"
#include "particle_file.h"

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
  EXPECT_EQ(c.fluid.equilibrium, lbdem::lbm::EquilibriumModel::Compressible);
  EXPECT_EQ(c.fluid.precision, lbdem::lbm::Precision::Double);
  for (const auto& s : c.sides) EXPECT_EQ(s.type, lbdem::lbm::BoundaryType::Wall);
  EXPECT_TRUE(c.output.vtk);
}

TEST(CaseConfig, OverridesReplaceAndAddKeys) {
  const CaseConfig c =
      parseCase(minimal, "case.toml",
                {"fluid.tau=0.9", "fluid.collision=trt", "fluid.equilibrium=incompressible",
                 "boundary.top.velocity=[0.001, 0]", "run.end_time = 2.5"});
  EXPECT_DOUBLE_EQ(*c.fluid.tau, 0.9);
  EXPECT_EQ(c.fluid.collision, lbdem::lbm::CollisionModel::Trt);
  EXPECT_EQ(c.fluid.equilibrium, lbdem::lbm::EquilibriumModel::Incompressible);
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

// fluid.precision: "double" (the default) or "single", read, printed back, and refused otherwise.
TEST(CaseConfig, PrecisionIsAChoice) {
  const CaseConfig c = parseCase(minimal, "case.toml", {"fluid.precision=single"});
  EXPECT_EQ(c.fluid.precision, lbdem::lbm::Precision::Single);
  EXPECT_EQ(parseCase(toToml(c), "printed.toml").fluid.precision, lbdem::lbm::Precision::Single);
  EXPECT_NE(toToml(c).find("precision = 'single'"), std::string::npos) << toToml(c);
  expectRefusal(minimal, {"fluid.precision", "\"half\" is not one of \"double\", \"single\""},
                {"fluid.precision=half"});
  expectRefusal(minimal, {"fluid.precision", "expected one of"}, {"fluid.precision=32"});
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
  expectChoicesRoundTrip<lbdem::lbm::EquilibriumModel>();
  expectChoicesRoundTrip<lbdem::lbm::Precision>();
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

namespace {

// Whether one of the case's warnings contains every fragment.
bool warns(const CaseConfig& c, std::vector<std::string> fragments) {
  for (const auto& w : c.warnings) {
    if (std::all_of(fragments.begin(), fragments.end(),
                    [&](const std::string& f) { return w.find(f) != std::string::npos; }))
      return true;
  }
  return false;
}

}  // namespace

// issue 13: an absurd tau is blamed on fluid.tau, not on a pressure side it makes meaningless.
TEST(CaseConfig, AbsurdTauIsBlamedOnTau) {
  try {
    parseCase(minimal, "case.toml",
              {"fluid.tau=1e300", "boundary.left.type=pressure", "boundary.left.pressure=0.005"});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("fluid.tau = 1e+300"), std::string::npos) << m;
    EXPECT_EQ(m.find("boundary.left"), std::string::npos) << m;
  }
}

// tau within 0.01 of 1/2 is warned about, and printed with every digit it was given.
TEST(CaseConfig, TauCloseToHalfIsWarnedAbout) {
  const CaseConfig c = parseCase(minimal, "case.toml", {"fluid.tau=0.5000000001"});
  EXPECT_TRUE(warns(c, {"fluid.tau = 0.5000000001", "within 0.01 of 1/2"}));
  EXPECT_NE(c.units.describe().find("tau = 0.5000000001,"), std::string::npos);
  EXPECT_FALSE(warns(parseCase(minimal, "case.toml"), {"fluid.tau"}));
}

// Single precision's warnings (precisionWarnings): the minimal case's lattice speed is 100 u
// [m/s] (dx / dt = 1e-3 / 0.1 m/s); eps = 2^-24, r = eps (|drho| + |u|) / |u| per step. The
// cases are periodic (no walled extent: no settled floor) but the last, which has its walls.
TEST(CaseConfig, SinglePrecisionIsWarnedAboutWhereItIsNotGoodEnough) {
  const std::vector<std::string> periodic = {
      "boundary.left.type=periodic", "boundary.right.type=periodic",
      "boundary.bottom.type=periodic", "boundary.top.type=periodic"};
  const auto with = [&](std::vector<std::string> set) {
    set.insert(set.end(), periodic.begin(), periodic.end());
    return parseCase(minimal, "case.toml", set);
  };
  const CaseConfig d = with({"run.max_steps=1000"});
  const CaseConfig s = with({"run.max_steps=1000", "fluid.precision=single"});
  auto lines = [](const CaseConfig& c, double speed, double density) {
    return precisionWarnings(c, speed, density);
  };
  auto says = [](const std::vector<std::string>& w, const std::string& fragment) {
    return w.size() == 1 && w[0].rfind("case.toml: fluid.precision = \"single\"", 0) == 0 &&
           w[0].find(fragment) != std::string::npos;
  };
  // A lattice speed of 1e-2 without density deviations: 1000 steps round it by sqrt(1000) eps.
  EXPECT_TRUE(lines(s, 1e-4, 0.0).empty());
  EXPECT_TRUE(lines(d, 1e-9, 1.0).empty());  // double precision: never
  // Below a lattice speed of 1e-5 (5e-6 here).
  EXPECT_TRUE(says(lines(s, 5e-8, 0.0), "expected lattice speed of 5e-06, below 1e-5"));
  EXPECT_TRUE(lines(s, 2e-7, 0.0).empty());
  EXPECT_TRUE(lines(s, 0.0, 0.1).empty());  // no estimate: nothing to judge against
  // |drho| / |u| above 1e3 (2000 at u = 1e-4): r = 1.2e-4 every step.
  EXPECT_TRUE(says(lines(s, 1e-6, 0.2), "|drho| / |u| = 2e+03, above 1e3"));
  EXPECT_TRUE(says(lines(s, 1e-6, 0.2), "= 0.00012 of itself"));
  // |drho| / |u| = 500: r = 3e-5, and sqrt(steps) r passes 1e-3 between 1000 and 1200 steps.
  EXPECT_TRUE(lines(s, 1e-6, 0.05).empty());
  const CaseConfig longer = with({"run.max_steps=1200", "fluid.precision=single"});
  EXPECT_TRUE(says(lines(longer, 1e-6, 0.05), "over up to 1200 steps"));
  EXPECT_TRUE(says(lines(longer, 1e-6, 0.05), "sqrt(steps) x 3e-05 = 0.001"));
  // The end time counts where it comes first: 100 steps of 0.1 s.
  const CaseConfig shorter =
      with({"run.max_steps=1200", "run.end_time=10", "fluid.precision=single"});
  EXPECT_TRUE(lines(shorter, 1e-6, 0.05).empty());
  // With its walls, the 1000 steps settle across 10 nodes: W^2 / (pi^2 nu) = 101 steps at
  // nu = 0.1, and r = 3e-5 puts the settled state up to 3.0e-3 off; at r = 6e-8 (no density
  // deviations) 6e-6.
  const CaseConfig walled =
      parseCase(minimal, "case.toml", {"run.max_steps=1000", "fluid.precision=single"});
  EXPECT_TRUE(says(lines(walled, 1e-6, 0.05), "a clear flow settling across 10 nodes"));
  EXPECT_TRUE(says(lines(walled, 1e-6, 0.05), "= 0.003 of the velocity off the exact state"));
  EXPECT_TRUE(lines(walled, 1e-4, 0.0).empty());
  // validate() warns a case without a bed at its own estimates: a lid of 5e-8 m/s.
  EXPECT_TRUE(warns(parseCase(minimal, "case.toml",
                              {"fluid.precision=single", "boundary.top.velocity=[5e-8, 0]"}),
                    {"fluid.precision", "below 1e-5"}));
  EXPECT_FALSE(warns(parseCase(minimal, "case.toml", {"boundary.top.velocity=[5e-8, 0]"}),
                     {"fluid.precision"}));
  // The pressure sides' density deviations: 0.005 Pa is a lattice density of 1.15.
  EXPECT_NEAR(densityDeviation(
                  parseCase(minimal, "case.toml",
                            {"boundary.left.type=pressure", "boundary.left.pressure=0.005",
                             "boundary.right.type=pressure", "boundary.right.pressure=0.001"})),
              0.15, 1e-12);
}

// dt of the minimal case: (0.8 - 1/2) (1e-3)^2 / (3e-6) = 0.1 s.
TEST(CaseConfig, ScheduleMismatchesAreWarnedAbout) {
  EXPECT_TRUE(warns(parseCase(minimal, "case.toml", {"output.interval=0.01"}),
                    {"output.interval = 0.01 s is shorter than the time step dt = 0.1 s"}));
  EXPECT_TRUE(warns(parseCase(minimal, "case.toml", {"run.end_time=10", "run.max_steps=500"}),
                    {"run.max_steps = 500 is more than the 100 steps of run.end_time = 10 s"}));
  EXPECT_TRUE(warns(parseCase(minimal, "case.toml", {"run.end_time=10", "run.max_steps=50"}),
                    {"more than run.max_steps = 50", "stops at t = 5 s"}));
  // The default cap and an end time it exceeds: nothing to say.
  EXPECT_TRUE(parseCase(minimal, "case.toml", {"run.end_time=10"}).warnings.empty());
}

// issue 13: the printed case has the shortest text of each number, and integers stay integers.
TEST(CaseConfig, PrintedNumbersAreShortestAndIntegersStayIntegers) {
  const CaseConfig a = parseCase(
      minimal, "case.toml",
      {"domain.dx=0.0003", "domain.width=0.0201", "domain.height=0.0102",
       "dem.variables.n_particles=90", "dem.variables.scale=1.5", "packing.source=liggghts",
       "packing.deck=pour.lmp", "packing.variables.seed=12345"});
  const std::string text = toToml(a);
  EXPECT_NE(text.find("dx = 0.0003\n"), std::string::npos) << text;
  EXPECT_NE(text.find("width = 0.0201\n"), std::string::npos) << text;
  EXPECT_NE(text.find("n_particles = 90\n"), std::string::npos) << text;
  EXPECT_NE(text.find("seed = 12345\n"), std::string::npos) << text;
  EXPECT_NE(text.find("scale = 1.5\n"), std::string::npos) << text;
  EXPECT_NE(text.find("rho = 1000.0\n"), std::string::npos) << text;  // still a float
  const CaseConfig b = parseCase(text, "printed.toml");
  EXPECT_EQ(b.domain.dx, a.domain.dx);
  EXPECT_EQ(b.domain.width, a.domain.width);
  EXPECT_EQ(b.dem.variables, a.dem.variables);
  EXPECT_EQ(b.dem.integerVariables, a.dem.integerVariables);
  EXPECT_EQ(b.packing.integerVariables, std::vector<std::string>{"seed"});
  EXPECT_EQ(toToml(b).substr(toToml(b).find('\n')), text.substr(text.find('\n')));
}

// issue 13: overlapping disks are counted and measured; beyond half the smaller radius without a
// DEM they are refused, naming the two particles; a UTF-8 byte-order mark is not a column name.
TEST(CaseConfig, OverlappingDisksAreMeasuredAndRefusedBeyondHalfARadius) {
  const CaseConfig c = parseCase(minimal, "case.toml");
  const std::vector<Particle> apart =
      parseParticleFile("id,x,y,r\n1,0.004,0.005,0.002\n2,0.012,0.005,0.002\n", "bed.csv");
  EXPECT_TRUE(checkOverlaps(c, apart, "bed.csv").empty());
  // Centres 3 mm apart, radii 2 and 1.5 mm: 0.5 mm of overlap, 1/3 of the smaller radius.
  const std::vector<Particle> touching = parseParticleFile(
      "id,x,y,r\n1,0.004,0.005,0.002\n2,0.007,0.005,0.0015\n3,0.015,0.005,0.002\n", "bed.csv");
  const auto w = checkOverlaps(c, touching, "bed.csv");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("1 pair(s) of disks overlap, the most by 0.333 of the smaller radius "
                      "(particles 1 and 2)"),
            std::string::npos)
      << w[0];
  const std::vector<Particle> coincident =
      parseParticleFile("id,x,y,r\n7,0.01,0.005,0.002\n3,0.01,0.005,0.002\n", "bed.csv");
  try {
    checkOverlaps(c, coincident, "bed.csv");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "bed.csv: particles 3 and 7: the disks overlap by 2 of the smaller radius"),
              std::string::npos)
        << e.what();
  }
  // With a DEM deck they are pushed apart: a warning only.
  CaseConfig withDem = c;
  withDem.dem.deck = "deck.lmp";
  EXPECT_EQ(checkOverlaps(withDem, coincident, "bed.csv").size(), 1u);
}

// Clumps: the particle file's clump column joins spheres (disks) into one body; their overlaps
// are the body's own, not refused; a clump in pieces, one moved by a DEM deck, or one whose
// prescribed motion is not one translation is refused, naming the clump and the particles; a
// clump number that is no integer is refused; the column is written back where a clump exists.
TEST(CaseConfig, ClumpsAreOneBodyWhoseSpheresMustHoldTogether) {
  const CaseConfig c = parseCase(minimal, "case.toml");
  const std::vector<Particle> doublet = parseParticleFile(
      "id,x,y,r,clump\n1,0.004,0.005,0.002,0\n2,0.006,0.005,0.002,0\n3,0.015,0.005,0.002,-1\n",
      "bed.csv");
  ASSERT_EQ(doublet.size(), 3u);
  EXPECT_EQ(doublet[0].clump, 0);
  EXPECT_EQ(doublet[2].clump, -1);
  EXPECT_TRUE(checkOverlaps(c, doublet, "bed.csv").empty());  // half a radius: the body's own
  EXPECT_NO_THROW(checkClumps(c, doublet, "bed.csv"));
  const auto refused = [&](const std::string& text, const CaseConfig& config,
                           const std::string& fragment) {
    try {
      checkClumps(config, parseParticleFile(text, "bed.csv"), "bed.csv");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  refused("id,x,y,r,clump\n1,0.004,0.005,0.002,4\n2,0.0081,0.005,0.002,4\n", c,
          "bed.csv: clump: clump 4 is in pieces: particle 2 touches none of the spheres of "
          "particle 1's part");
  CaseConfig withDem = c;
  withDem.dem.deck = "deck.lmp";
  refused("id,x,y,r,clump\n1,0.004,0.005,0.002,0\n2,0.006,0.005,0.002,0\n", withDem,
          "a DEM deck moves each sphere on its own");
  CaseConfig prescribed = c;
  prescribed.particles.motion = ParticleMotion::Prescribed;
  refused("id,x,y,r,vx,clump\n1,0.004,0.005,0.002,0.01,0\n2,0.006,0.005,0.002,0.02,0\n", prescribed,
          "clump 0: a prescribed clump translates as one body: particle 2");
  try {
    parseParticleFile("id,x,y,r,clump\n1,0.004,0.005,0.002,0.5\n", "bed.csv");
    ADD_FAILURE() << "a clump of 0.5 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("clump = 0.5 is not a clump number"), std::string::npos)
        << e.what();
  }
}

TEST(CaseConfig, OverlapsAcrossAPeriodicFaceAreMeasuredBetweenNearestImages) {
  // Spheres of r = 0.5 mm at x = 0.2 and 2.3 mm in a box 2.4 mm wide: 2.1 mm apart inside it,
  // 0.3 mm apart through the face x = 0 when x is periodic, an overlap of 0.7 mm, 1.4 radii.
  const std::string box = R"(
[domain]
dimension = 3
dx = 1e-4
width = 0.0024
height = 0.0024
depth = 0.0024
[fluid]
nu = 1e-6
tau = 0.8
)";
  const std::string periodicX =
      box + "[boundary.left]\ntype = \"periodic\"\n[boundary.right]\ntype = \"periodic\"\n";
  const std::vector<Particle> pair = parseParticleFile(
      "id,x,y,z,r\n1,0.0002,0.0012,0.0012,0.0005\n2,0.0023,0.0012,0.0012,0.0005\n", "bed.csv", 3);
  EXPECT_TRUE(checkOverlaps(parseCase(box, "case.toml"), pair, "bed.csv").empty());
  try {
    checkOverlaps(parseCase(periodicX, "case.toml"), pair, "bed.csv");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "bed.csv: particles 1 and 2: the spheres overlap by 1.4 of the smaller radius "
                  "(1 pair(s)"),
              std::string::npos)
        << e.what();
  }
  // The same through a periodic y face, with a third sphere between them in x (the sweep's order),
  // and a pair 1.5 mm apart inside the box, 0.9 mm through the face: an overlap of 0.2 radii,
  // one warning, the pair counted once.
  const std::string periodicY =
      box + "[boundary.bottom]\ntype = \"periodic\"\n[boundary.top]\ntype = \"periodic\"\n";
  const std::vector<Particle> across = parseParticleFile(
      "id,x,y,z,r\n1,0.0012,0.0002,0.0012,0.0005\n2,0.0012,0.0023,0.0012,0.0005\n", "bed.csv", 3);
  EXPECT_THROW(checkOverlaps(parseCase(periodicY, "case.toml"), across, "bed.csv"), InputError);
  const std::vector<Particle> touching = parseParticleFile(
      "id,x,y,z,r\n1,0.0004,0.0012,0.0012,0.0005\n2,0.0019,0.0012,0.0012,0.0005\n", "bed.csv", 3);
  const auto w = checkOverlaps(parseCase(periodicX, "case.toml"), touching, "bed.csv");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("1 pair(s) of spheres overlap, the most by 0.2 of the smaller radius"),
            std::string::npos)
      << w[0];
}

TEST(CaseConfig, TheColumnDiameterOfA3DCylinderCaseIsTheCylinders) {
  const std::string pipe = R"(
[domain]
dimension = 3
dx = 1e-3
width = 0.022
height = 0.022
depth = 0.03
cylinder_diameter = 0.02
[fluid]
nu = 1e-6
tau = 0.8
)";
  // Irrigated through the cylinder: another column diameter is refused, the same one accepted.
  expectRefusal(pipe,
                {"irrigation.column_diameter: 0.06 m disagrees with domain.cylinder_diameter"},
                {"irrigation.rate=3.2e-3", "irrigation.column_diameter=0.06"});
  EXPECT_DOUBLE_EQ(
      parseCase(pipe, "case.toml", {"irrigation.rate=3.2e-3", "irrigation.column_diameter=0.02"})
          .irrigation.columnDiameter,
      0.02);
  // The case as printed, without a rate, carries the cylinder's diameter: irrigated afterwards,
  // it reads back as valid.
  const CaseConfig printed =
      parseCase(toToml(parseCase(pipe, "case.toml")), "printed.toml", {"irrigation.rate=3.2e-3"});
  EXPECT_DOUBLE_EQ(printed.irrigation.columnDiameter, 0.02);
}

TEST(CaseConfig, ByteOrderMarkIsAccepted) {
  const auto bed = parseParticleFile("\xEF\xBB\xBFid,x,y,r\n1,0.01,0.005,0.002\n", "bom.csv");
  ASSERT_EQ(bed.size(), 1u);
  EXPECT_EQ(bed[0].id, 1);
}

// issue 13: a pressure-driven bed's speed estimate comes from the bed (Kozeny-Carman); without
// particles it stays the channel's Poiseuille peak.
TEST(CaseConfig, SpeedEstimateOfAPressureDrivenBedUsesTheBed) {
  const std::vector<std::string> driven = {
      "boundary.top.type=pressure", "boundary.top.pressure=0.001", "boundary.bottom.type=pressure",
      "boundary.bottom.pressure=0"};
  const CaseConfig channel = parseCase(minimal, "case.toml", driven);
  // G h^2 / (8 mu): 0.001 Pa over 0.01 m, between walls 0.02 m apart, mu = 1e-3 Pa s.
  EXPECT_NEAR(speedEstimate(channel), 0.1 * 0.02 * 0.02 / 8e-3, 1e-12);
  std::vector<std::string> withBed = driven;
  withBed.push_back("particles.file=bed.csv");
  const CaseConfig bed = parseCase(minimal, "case.toml", withBed);
  EXPECT_EQ(speedEstimate(bed), 0.0);  // the bed not known yet: prescribed speeds only
  // A bed spanning the whole height at porosity 0.4, mean diameter 2 mm (as the fluid sees it).
  BedShape shape;
  shape.solid = 0.6 * 0.02 * 0.01;
  shape.meanRadius = 1e-3;
  shape.low = {0.0, 0.0};
  shape.high = {0.02, 0.01};
  const double n = 0.4, d = 2e-3;
  const double u = 0.1 * n * n * n * d * d / (180.0 * 1e-3 * (1 - n) * (1 - n));
  EXPECT_NEAR(speedEstimate(bed, &shape), kPorePeakFactor * u / n, 1e-9 * u);
  EXPECT_LT(speedEstimate(bed, &shape), speedEstimate(channel));
}
