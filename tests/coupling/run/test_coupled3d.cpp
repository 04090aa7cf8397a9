// lbdem driving LIGGGHTS in 3D (spheres on the D3Q19 lattice), checked against physics:
//   - a sphere settling on the axis of a closed square box reaches the terminal velocity at which
//     the drag balances its net weight. Stokes drag with the wall correction of Haberman & Sayre
//     (1958) for a sphere on the axis of a circular tube,
//       K(l) = (1 - 0.75857 l^5) / (1 - 2.1050 l + 2.0865 l^3 - 1.7068 l^5 + 0.72603 l^6),
//     l = d / D, F = 6 pi mu a U K, bounds it: by the minimum dissipation theorem of Stokes flow
//     (Helmholtz) a larger container gives less drag, and the square duct of side L lies between
//     the inscribed tube (D = L) and the circumscribed one (D = sqrt(2) L), so
//     U(D = L) < U_t < U(D = sqrt(2) L) (the box's ends, 5 diameters away, add a little drag);
//     and the prescribed-motion mode, moving the same sphere at that velocity, computes that drag;
//   - a free, neutrally buoyant sphere in the middle of a Couette flow turns at half the shear
//     rate, -gamma/2 (Jeffery 1922 for a sphere; the walls at d/H = 0.25 change it by ~1 %);
//   - 1, 2 and 4 ranks give the same trajectory (to round-off of the sums over ranks).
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

const std::string deck = std::string(LBDEM_SOURCE_DIR) + "/liggghts_inputs/single_sphere.lmp";

// cases/settling_sphere.toml in a shorter box: d = 2.5 mm (8 nodes), rho_p = 1100 in
// water-glycerol (nu = 1e-4) in a 10 mm x 10 mm x 25 mm box, the sphere 5 diameters from each
// end; the terminal velocity is reached within 0.15 s (to 3e-4).
std::string settlingCase(double endTime, bool withDem = true) {
  const std::string dem = R"(
[dem]
deck = ")" + deck + R"("
dt = 9.765625e-6
density = 1100.0
gravity = [0.0, 0.0, -0.891818181818]
[dem.variables]
x0 = 0.005
y0 = 0.005
z0 = 0.0125
d = 0.0025
)";
  return R"(
[domain]
dimension = 3
dx = 3.125e-4
width = 0.01
height = 0.01
depth = 0.025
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

constexpr double a = 1.25e-3, mu = 0.1;
const double netWeight = 4.0 / 3.0 * M_PI * a * a * a * 1100.0 * 0.891818181818;  // [N]

double haberman(double l) {
  return (1 - 0.75857 * std::pow(l, 5)) / (1 - 2.1050 * l + 2.0865 * std::pow(l, 3) -
                                           1.7068 * std::pow(l, 5) + 0.72603 * std::pow(l, 6));
}
double tubeVelocity(double diameter) {
  return netWeight / (6 * M_PI * mu * a * haberman(2 * a / diameter));
}

}  // namespace

TEST(Coupled3d, SettlingSphereReachesItsTerminalVelocity) {
  if (lbdem::test::worldSize() > 1) GTEST_SKIP() << "serial test";
  const fs::path dir = scratchDir("settling3d");
  Simulation sim(parseCase(settlingCase(0.2), "settling.toml"), MPI_COMM_SELF);
  EXPECT_EQ(sim.demSubSteps(), 10);
  const RunResult r = lbdem::test::runQuietly(sim, dir / "coupled");
  ASSERT_EQ(r.particles.size(), 1u);
  const double u = -r.particles[0].vz;
  const double low = tubeVelocity(0.01), high = tubeVelocity(std::sqrt(2.0) * 0.01);
  std::printf(
      "settling sphere: U_t = %.5e m/s (tube bounds %.5e to %.5e, unbounded Stokes %.5e), drag "
      "%.5e N (net weight %.5e)\n",
      u, low, high, netWeight / (6 * M_PI * mu * a), r.loads[0].fz, netWeight);
  // Terminal: the drag balances the net weight (3e-4 measured at 0.2 s).
  EXPECT_NEAR(r.loads[0].fz / netWeight, 1.0, 2e-3);
  EXPECT_GT(u, low);
  EXPECT_LT(u, high);
  // It fell straight down the axis and did not turn (the box is symmetric about it).
  EXPECT_NEAR(r.particles[0].x, 0.005, 1e-9);
  EXPECT_NEAR(r.particles[0].y, 0.005, 1e-9);
  EXPECT_NEAR(std::hypot(r.particles[0].omegaX, r.particles[0].omegaY, r.particles[0].omega), 0.0,
              1e-9);

  // The prescribed-motion mode moves the same sphere at that velocity from the same start.
  fs::create_directories(dir);
  std::ofstream(dir / "sphere.csv") << "id,x,y,z,r,vz\n1,0.005,0.005,0.0125,0.00125," << -u << "\n";
  const CaseConfig prescribed =
      parseCase(settlingCase(0.2, false), (dir / "prescribed.toml").string(),
                {"particles.motion=prescribed", "particles.file=\"sphere.csv\""});
  const RunResult p = lbdem::test::runQuietly(prescribed, MPI_COMM_SELF, dir / "prescribed");
  std::printf("prescribed sphere at U_t: drag %.5e N\n", p.loads[0].fz);
  EXPECT_NEAR(p.loads[0].fz / r.loads[0].fz, 1.0, 0.01);
  fs::remove_all(dir);
}

TEST(Coupled3d, FreeSphereInShearTurnsAtHalfTheShearRate) {
  if (lbdem::test::worldSize() > 1) GTEST_SKIP() << "serial test";
  // Couette flow between walls moving at -U (bottom, y = 0) and +U (top), H = 10 mm apart,
  // periodic along x and z: gamma = 2 U / H. A neutrally buoyant free sphere at the centre turns
  // about z at -gamma / 2. The flow settles as exp(-pi^2 nu t / H^2): 0.3 % left at 0.6 s.
  const fs::path dir = scratchDir("shear3d");
  const double uWall = 1e-3, h = 0.01, gamma = 2 * uWall / h;
  CaseConfig config =
      parseCase(settlingCase(0.6), "shear.toml",
                {"domain.depth=0.01", "boundary.left.type=periodic", "boundary.right.type=periodic",
                 "boundary.back.type=periodic", "boundary.front.type=periodic",
                 "boundary.bottom.velocity=[-1e-3, 0, 0]", "boundary.top.velocity=[1e-3, 0, 0]",
                 "dem.gravity=[0, 0, 0]", "dem.density=1000.0", "dem.variables.z0=0.005"});
  const RunResult r = lbdem::test::runQuietly(config, MPI_COMM_SELF, dir);
  const Particle& q = r.particles[0];
  std::printf("free sphere in shear: omega = (%.2e, %.2e, %.5e) rad/s, -gamma/2 = %.5e\n", q.omegaX,
              q.omegaY, q.omega, -gamma / 2);
  EXPECT_NEAR(q.omega / (-gamma / 2), 1.0, 0.03);
  EXPECT_LT(std::hypot(q.omegaX, q.omegaY), 1e-6 * gamma);
  EXPECT_NEAR(q.y, 0.005, 1e-6);  // stays on the mid-plane
  fs::remove_all(dir);
}

TEST(Coupled3d, RanksAgreeOnTheTrajectory) {
  const auto r = lbdem::test::runOnWorldAndSelf(parseCase(settlingCase(0.01), "settling.toml"),
                                                scratchDir("ranks3d"));
  ASSERT_EQ(r.world.particles.size(), 1u);
  if (lbdem::test::worldRank() == 0) {
    // The loads are sums over ranks in another order: round-off (1e-9 relative measured ~1e-13).
    EXPECT_NEAR(r.world.particles[0].z, r.self.particles[0].z, 1e-12);
    EXPECT_NEAR(r.world.particles[0].vz / r.self.particles[0].vz, 1.0, 1e-9);
    EXPECT_NEAR(r.world.loads[0].fz / r.self.loads[0].fz, 1.0, 1e-9);
  }
}
