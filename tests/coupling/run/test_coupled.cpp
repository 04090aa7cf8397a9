// lbdem driving LIGGGHTS, checked against physics:
//   - a disk settling in a closed channel reaches the terminal velocity at which the drag
//     balances its net weight; that velocity matches Faxen's drag on a cylinder moving along
//     the midline between two walls (Faxen 1946, as given by Happel & Brenner 1965; per unit depth)
//       F = 4 pi mu U / (ln(W/d) - 0.9157 + 1.7244 (d/W)^2 - 1.7302 (d/W)^4),
//     and the prescribed-motion mode, moving the same disk at that velocity, computes that drag;
//   - a free disk in the middle of a Couette flow turns at half the vorticity, -gamma/2;
//   - 1 and 2 ranks give the same trajectory (to round-off of the sums over ranks).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "case_config.h"
#include "coupled_runs.h"
#include "scratch_dir.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

const std::string deck = std::string(LBDEM_SOURCE_DIR) + "/liggghts_inputs/single_disk.lmp";

// The settling disk of cases/settling_disk.toml: d = 4 mm, rho_p = 1100 in water-glycerol
// (nu = 1e-4) between walls W = 20 mm apart.
std::string settlingCase(double endTime, bool withDem = true) {
  const std::string dem = R"(
[dem]
deck = ")" + deck + R"("
dt = 1.0e-5
density = 1100.0
gravity = [0.0, -0.891818181818]
[dem.variables]
x0 = 0.01
y0 = 0.045
d = 0.004
)";
  return R"(
[domain]
dx = 2.0e-4
width = 0.02
height = 0.06
[fluid]
rho = 1000.0
nu = 1.0e-4
tau = 0.8
collision = "trt"
[particles]
hydraulic_radius_ratio = 1.0
)" + (withDem ? dem : std::string()) +
         R"(
[run]
steady_tolerance = 0.0
end_time = )" +
         std::to_string(endTime) + R"(
[output]
vtk = false
hdf5 = false
)";
}

constexpr double netWeight = 1100.0 * M_PI * 0.002 * 0.002 * 0.891818181818;  // [N/m]

double faxenVelocity() {
  const double k = 0.2, mu = 0.1;  // d / W, rho nu
  return netWeight * (std::log(1.0 / k) - 0.9157 + 1.7244 * k * k - 1.7302 * std::pow(k, 4)) /
         (4.0 * M_PI * mu);
}

}  // namespace

TEST(Coupled, SettlingDiskReachesFaxensTerminalVelocity) {
  if (lbdem::test::worldSize() > 1) GTEST_SKIP() << "serial test";
  const fs::path dir = scratchDir("settling");
  Simulation sim(parseCase(settlingCase(1.0), "settling.toml"), MPI_COMM_SELF);
  EXPECT_EQ(sim.demSubSteps(), 4);
  const RunResult r = lbdem::test::runQuietly(sim, dir / "coupled");
  ASSERT_EQ(r.particles.size(), 1u);
  const double u = -r.particles[0].vy;
  std::printf(
      "settling disk: U_t = %.5e m/s (Faxen %.5e), drag %.5e N/m (net weight %.5e), at y = %.4f "
      "m\n",
      u, faxenVelocity(), r.loads[0].fy, netWeight, r.particles[0].y);
  // Terminal: the drag balances the net weight (what is left is the deceleration ~ exp(-t/T)).
  EXPECT_NEAR(r.loads[0].fy / netWeight, 1.0, 2e-3);
  // Faxen's Stokes drag; Re = 0.3 adds an Oseen correction of order a percent, and the PSM disk
  // at 20 nodes per diameter is within about 1 % (Schafer-Turek test).
  EXPECT_NEAR(u / faxenVelocity(), 1.0, 0.03);
  // It fell straight down the midline and did not turn.
  EXPECT_NEAR(r.particles[0].x, 0.01, 1e-9);
  EXPECT_NEAR(r.particles[0].omega, 0.0, 1e-9);

  // The prescribed-motion mode moves the same disk at that velocity from the same start.
  fs::create_directories(dir);
  std::ofstream(dir / "disk.csv") << "id,x,y,r,vx,vy,omega\n1,0.01,0.045,0.002,0," << -u << ",0\n";
  const CaseConfig prescribed =
      parseCase(settlingCase(1.0, false), (dir / "prescribed.toml").string(),
                {"particles.motion=prescribed", "particles.file=\"disk.csv\""});
  const RunResult p = lbdem::test::runQuietly(prescribed, MPI_COMM_SELF, dir / "prescribed");
  std::printf("prescribed disk at U_t: drag %.5e N/m\n", p.loads[0].fy);
  EXPECT_NEAR(p.loads[0].fy / r.loads[0].fy, 1.0, 0.01);
  fs::remove_all(dir);
}

TEST(Coupled, FreeDiskInShearTurnsAtHalfTheVorticity) {
  if (lbdem::test::worldSize() > 1) GTEST_SKIP() << "serial test";
  // Couette flow between walls moving at -U (bottom) and +U (top), H = 20 mm apart, periodic
  // along x: gamma = 2 U / H. A neutrally buoyant free disk at the centre turns at -gamma / 2
  // (Jeffery's rate for a circle) up to a confinement correction of order (d/H)^2 small
  // at d/H = 0.2.
  const fs::path dir = scratchDir("shear");
  const double uWall = 1e-3, h = 0.02, gamma = 2 * uWall / h;
  std::string text = settlingCase(0.8);
  CaseConfig config =
      parseCase(text, "shear.toml",
                {"domain.height=0.02", "domain.width=0.04", "boundary.left.type=periodic",
                 "boundary.right.type=periodic", "boundary.bottom.velocity=[-1e-3, 0]",
                 "boundary.top.velocity=[1e-3, 0]", "dem.gravity=[0, 0]", "dem.variables.x0=0.02",
                 "dem.variables.y0=0.01"});
  const RunResult r = lbdem::test::runQuietly(config, MPI_COMM_SELF, dir);
  std::printf("free disk in shear: omega = %.5e rad/s, -gamma/2 = %.5e\n", r.particles[0].omega,
              -gamma / 2);
  EXPECT_NEAR(r.particles[0].omega / (-gamma / 2), 1.0, 0.05);
  EXPECT_NEAR(r.particles[0].y, 0.01, 1e-6);  // stays on the midline
  fs::remove_all(dir);
}

TEST(Coupled, RanksAgreeOnTheTrajectory) {
  const auto r = lbdem::test::runOnWorldAndSelf(parseCase(settlingCase(0.1), "settling.toml"),
                                                scratchDir("ranks"));
  // Every rank built the same gathered bed.
  ASSERT_EQ(r.world.particles.size(), 1u);
  if (lbdem::test::worldRank() == 0) {
    EXPECT_NEAR(r.world.particles[0].y, r.self.particles[0].y, 1e-12);
    EXPECT_NEAR(r.world.particles[0].vy / r.self.particles[0].vy, 1.0, 1e-9);
    EXPECT_NEAR(r.world.loads[0].fy / r.self.loads[0].fy, 1.0, 1e-9);
  }
}
