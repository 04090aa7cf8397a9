// LiggghtsEngine on liggghts_inputs/single_disk.lmp: LIGGGHTS' 2D conventions (mass and inertia
// per unit depth), the held hydrodynamic loads, free fall, what particles() reports, and the
// deck pre-flight check (3D: test_liggghts_engine3d.cpp). Runs on 1 and 2 ranks (the disk sits
// on the 2-rank cut, so on 2 ranks one rank owns it and the other holds a ghost copy).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "liggghts_engine.h"
#include "liggghts_test_support.h"

namespace {

LiggghtsSetup diskSetup(const std::string& name, double gx, double gy) {
  LiggghtsSetup s;
  s.deck = std::string(LBDEM_SOURCE_DIR) + "/liggghts_inputs/single_disk.lmp";
  s.logFile = scratch(name) + ".log";
  s.variables = {
      {"dt_dem", kDt}, {"rho_p", kRho}, {"xmin", 0.0},    {"xmax", 0.1},        {"ymin", 0.0},
      {"ymax", 0.1},   {"young", 1e7},  {"poisson", 0.3}, {"restitution", 0.9}, {"friction", 0.5},
      {"x0", kX0},     {"y0", kY0},     {"d", kD},        {"gx", gx},           {"gy", gy}};
  return s;
}

// Loads that give particle id the total (fx, fy, torque), spread evenly over all its copies
// (owned and ghosts, every rank): the owner must end up with the sum.
void setLoad(LiggghtsEngine& e, long id, double fx, double fy, double torque) {
  const auto ps = e.particles();
  const int copies = globalState(ps, id).copies;
  ASSERT_GT(copies, 0);
  std::vector<HydrodynamicLoad> loads(ps.size());
  for (std::size_t k = 0; k < ps.size(); ++k)
    if (ps[k].id == id) loads[k] = {fx / copies, fy / copies, torque / copies};
  e.setHydrodynamicLoads(loads);
}

}  // namespace

// Guarding test of LIGGGHTS' 2D conventions and of the held load. Velocity Verlet with a
// constant force is exact: each step adds dt F / m to v (two half kicks of the same force),
// and x gains v dt + F dt^2 / (2m), so after N steps v = F t / m and x - x0 = F t^2 / (2m) to
// rounding, t = N dt; likewise omega = T t / I. m = rho pi R^2 (per unit depth) and
// I = m R^2 / 2 (a disk), not the sphere's 4/3 pi R^3 rho and 2/5 m R^2.
TEST(LiggghtsEngine, TwoDConventionsAndHeldLoad) {
  LiggghtsEngine e(MPI_COMM_WORLD, diskSetup("conventions", 0.0, 0.0));
  EXPECT_DOUBLE_EQ(e.timestep(), kDt);
  const double F = 1e-3;  // [N/m]
  const double T = 1e-3;  // [N]
  const int N = 1000;
  const double m = kRho * kPi * kR * kR;
  const double I = 0.5 * m * kR * kR;
  const double t = N * kDt;

  setLoad(e, 1, F, 0.0, T);
  e.advance(N);
  Global g = globalState(e.particles(), 1);
  ASSERT_EQ(g.owners, 1);
  const double dv = F * t / m, dw = T * t / I, dx = 0.5 * F * t * t / m;
  if (rank() == 0)
    std::printf(
        "  2D conventions after %d steps (t = %g s): vx = %.17g (F t/m = %.17g, rel %.2e)"
        "\n  omega = %.17g (T t/I = %.17g, rel %.2e)\n  x - x0 = %.17g (F t^2/2m = "
        "%.17g, rel %.2e)\n",
        N, t, g.p.vx, dv, rel(g.p.vx, dv), g.p.omega, dw, rel(g.p.omega, dw), g.p.x - kX0, dx,
        rel(g.p.x - kX0, dx));
  EXPECT_LT(rel(g.p.vx, dv), 1e-9);
  EXPECT_LT(rel(g.p.omega, dw), 1e-9);
  EXPECT_LT(rel(g.p.x - kX0, dx), 1e-6);  // a 2.5e-7 m shift of a 0.05 m coordinate
  EXPECT_EQ(g.p.vy, 0.0);
  EXPECT_EQ(g.p.y, kY0);

  // Held over every step of the next advance() without a new call: twice the gain.
  e.advance(N);
  g = globalState(e.particles(), 1);
  if (rank() == 0)
    std::printf(
        "  after 2 x %d steps: vx = %.17g (2 F t/m = %.17g, rel %.2e), omega = %.17g "
        "(rel %.2e)\n",
        N, g.p.vx, 2 * dv, rel(g.p.vx, 2 * dv), g.p.omega, rel(g.p.omega, 2 * dw));
  EXPECT_LT(rel(g.p.vx, 2 * dv), 1e-9);
  EXPECT_LT(rel(g.p.omega, 2 * dw), 1e-9);

  // A new load replaces the old from the first half step on: the opposite load takes exactly
  // one gain off again, none of the old load lingers.
  setLoad(e, 1, -F, 0.0, -T);
  e.advance(N);
  g = globalState(e.particles(), 1);
  EXPECT_LT(rel(g.p.vx, dv), 1e-9);
  EXPECT_LT(rel(g.p.omega, dw), 1e-9);
  setLoad(e, 1, 0.0, 0.0, 0.0);
  e.advance(N);
  const Global h = globalState(e.particles(), 1);
  EXPECT_LT(rel(h.p.vx, dv), 1e-12);
  EXPECT_LT(rel(h.p.omega, dw), 1e-12);
}

TEST(LiggghtsEngine, ParticlesReportsTheDisk) {
  LiggghtsEngine e(MPI_COMM_WORLD, diskSetup("particles", 0.0, 0.0));
  std::vector<Particle> ps = e.particles();
  Global g = globalState(ps, 1);
  EXPECT_EQ(g.owners, 1);
  EXPECT_EQ(g.p.x, kX0);
  EXPECT_EQ(g.p.y, kY0);
  EXPECT_DOUBLE_EQ(g.p.radius, kR);
  EXPECT_EQ(g.p.vx, 0.0);
  EXPECT_EQ(g.p.vy, 0.0);
  EXPECT_EQ(g.p.omega, 0.0);
  long owned = 0;
  for (const auto& p : ps) owned += p.ghost ? 0 : 1;
  MPI_Allreduce(MPI_IN_PLACE, &owned, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(owned, 1);
  if (ranks() == 2) {
    EXPECT_EQ(g.copies, 2) << "the disk on the cut: a ghost on the other rank";
  }

  e.command("set atom 1 vx 0.1 vy -0.2 omegaz 3");
  e.advance(10);
  ps = e.particles();
  g = globalState(ps, 1);
  ASSERT_EQ(g.owners, 1);
  EXPECT_NEAR(g.p.vx, 0.1, 1e-15);
  EXPECT_NEAR(g.p.vy, -0.2, 1e-15);
  EXPECT_NEAR(g.p.omega, 3.0, 1e-15);
  EXPECT_NEAR(g.p.x, kX0 + 10 * kDt * 0.1, 1e-15);
  EXPECT_NEAR(g.p.y, kY0 - 10 * kDt * 0.2, 1e-15);
  // Ghost copies are up to date after advance(), velocities included.
  expectGhostsMatch(ps, g);
}

TEST(LiggghtsEngine, FreeFall) {
  const double gy = -9.81;
  LiggghtsEngine e(MPI_COMM_WORLD, diskSetup("free_fall", 0.0, gy));
  const int N = 1000;
  const double t = N * kDt;
  const Global g = fallFor(e, N);
  ASSERT_EQ(g.owners, 1);
  if (rank() == 0)
    std::printf("  free fall after %d steps: vy = %.17g (g t = %.17g, rel %.2e)\n", N, g.p.vy,
                gy * t, rel(g.p.vy, gy * t));
  EXPECT_LT(rel(g.p.vy, gy * t), 1e-9);
  EXPECT_LT(rel(g.p.y - kY0, 0.5 * gy * t * t), 1e-9);
  EXPECT_EQ(g.p.vx, 0.0);
  EXPECT_EQ(g.p.omega, 0.0);
}

TEST(LiggghtsEngine, RefusesMisusedLoads) {
  LiggghtsEngine e(MPI_COMM_WORLD, diskSetup("misuse", 0.0, 0.0));
  const auto ps = e.particles();
  EXPECT_THROW(e.setHydrodynamicLoads(std::vector<HydrodynamicLoad>(ps.size() + 1)),
               std::invalid_argument);
  e.advance(1);
  try {  // the right count, but the atoms may have been reordered since particles()
    e.setHydrodynamicLoads(std::vector<HydrodynamicLoad>(ps.size()));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& x) {
    ADD_FAILURE() << "std::invalid_argument instead of the stale-list error: " << x.what();
  } catch (const std::logic_error& x) {
    EXPECT_NE(std::string(x.what()).find("call particles() first"), std::string::npos);
  }
  EXPECT_THROW(e.advance(-1), std::invalid_argument);
}

// A deck that passes the text check but gives atoms without radius, mass, omega or torque:
// refused after the deck has run, and LIGGGHTS is shut down cleanly (the next tests start
// engines again).
TEST(LiggghtsEngine, RefusesAtomsWithoutRotation) {
  LiggghtsSetup s;
  s.deck = scratch("atomic") + ".lmp";
  s.logFile = scratch("atomic") + ".log";
  if (rank() == 0)
    writeFile(s.deck,
              "units si\ndimension 2\natom_style atomic\nboundary f f p\n"
              "region box block 0 1 0 1 -0.5 0.5 units box\ncreate_box 1 box\n"
              "fix lb all couple/lb/onetoone\nfix integr all nve\n"
              "fix e2d all enforce2d\n");
  MPI_Barrier(MPI_COMM_WORLD);
  try {
    LiggghtsEngine e(MPI_COMM_WORLD, s);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& x) {
    EXPECT_NE(std::string(x.what()).find("atom_style granular"), std::string::npos) << x.what();
  }
}

namespace {

// The message of checkDeck on a deck with the given text, "" when it passes.
std::string checkMessage(const std::string& name, const std::string& text) {
  const std::string path = scratch(name) + "_r" + std::to_string(rank()) + ".lmp";
  writeFile(path, text);
  try {
    LiggghtsEngine::checkDeck(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LiggghtsEngineCheckDeck, AcceptsTheShippedDeck) {
  EXPECT_NO_THROW(LiggghtsEngine::checkDeck(std::string(LBDEM_SOURCE_DIR) +
                                            "/liggghts_inputs/single_disk.lmp"));
  EXPECT_EQ(
      checkMessage("ok", std::string(kDeckHead) + "fix lb all couple/lb/onetoone # the loads\n"
                                                  "fix e2d all enforce2d\n"
                                                  "# fix e2d all enforce2d is a comment\n"),
      "");
}

TEST(LiggghtsEngineCheckDeck, RefusesMissingFile) {
  const std::string path = scratch("no_such_deck") + ".lmp";
  try {
    LiggghtsEngine::checkDeck(path);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": cannot open"), std::string::npos) << e.what();
  }
}

TEST(LiggghtsEngineCheckDeck, RefusesDeckWithoutCouplingFix) {
  const std::string msg = checkMessage("no_coupling", std::string(kDeckHead) +
                                                          "fix integr all nve/sphere\n"
                                                          "fix e2d all enforce2d\n");
  EXPECT_NE(msg.find("no_coupling_np"), std::string::npos) << msg;
  EXPECT_NE(msg.find(".lmp:5: no `fix ID all couple/lb/onetoone`"), std::string::npos) << msg;
}

TEST(LiggghtsEngineCheckDeck, RefusesEnforce2dBeforeCouplingFix) {
  const std::string msg = checkMessage("enforce_first", std::string(kDeckHead) +
                                                            "fix e2d all enforce2d\n"
                                                            "fix integr all nve/sphere\n"
                                                            "fix lb all &\n"
                                                            "    couple/lb/onetoone\n");
  EXPECT_NE(msg.find("enforce_first_np"), std::string::npos) << msg;
  EXPECT_NE(msg.find(".lmp:4: fix enforce2d comes before fix couple/lb/onetoone (line 6)"),
            std::string::npos)
      << msg;
}

TEST(LiggghtsEngineCheckDeck, RefusesThreeDimensionsAndTwoCouplingFixes) {
  std::string msg = checkMessage("three_d",
                                 "units si\ndimension 3\n"
                                 "fix lb all couple/lb/onetoone\n");
  EXPECT_NE(msg.find(".lmp:2: dimension 3"), std::string::npos) << msg;
  msg = checkMessage("no_dimension", "units si\nfix lb all couple/lb/onetoone\n");
  EXPECT_NE(msg.find("no `dimension 2`"), std::string::npos) << msg;
  msg = checkMessage("two_couplings", std::string(kDeckHead) +
                                          "fix lb all couple/lb/onetoone\n"
                                          "fix lb2 all couple/lb/onetoone\n");
  EXPECT_NE(msg.find(".lmp:5: a second fix couple/lb/onetoone (the first is on line 4)"),
            std::string::npos)
      << msg;
}

TEST(LiggghtsEngineCheckDeck, ConstructorRefusesBeforeLiggghtsStarts) {
  LiggghtsSetup s = diskSetup("refused", 0.0, 0.0);
  s.deck = scratch("refused_deck") + ".lmp";
  if (rank() == 0)
    writeFile(s.deck, std::string(kDeckHead) +
                          "fix e2d all enforce2d\n"
                          "fix lb all couple/lb/onetoone\n");
  MPI_Barrier(MPI_COMM_WORLD);
  EXPECT_THROW(LiggghtsEngine(MPI_COMM_WORLD, s), std::invalid_argument);
  s = diskSetup("refused_variable", 0.0, 0.0);
  s.variables.emplace_back("bad name", 1.0);
  EXPECT_THROW(LiggghtsEngine(MPI_COMM_WORLD, s), std::invalid_argument);
}
