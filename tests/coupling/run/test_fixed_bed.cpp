// A fixed bed through the whole driver, SI units end to end.
// Momentum balance of a periodic bed driven by a body force g: at steady state the fluid's
// momentum gain per step, the Guo force on the fluid part (1 - B) of every node, is exactly what
// the disks take, so sum_p F_p = rho g dx^2 sum_nodes (1 - B) [N/m per unit depth].
// Under MPI a disk cut by the rank boundaries gets the sum of all its cells once: the loads on
// 2 ranks equal those on 1 rank to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "case_config.h"
#include "scratch_dir.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

std::string bedCase(const fs::path& dir) {
  // Rank 0 writes the files; every rank reads them (collective over MPI_COMM_WORLD).
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) {
    {
      std::ofstream bed(dir / "bed.csv");
      bed << "# three disks, one across the periodic corner\nid,x,y,r\n"
          << "1,0.0031,0.0042,0.0012\n2,0.0072,0.0061,0.0015\n3,0.0098,0.0005,0.0010\n";
    }
    const std::string text = R"(
[domain]
dx = 1e-4
width = 0.01
height = 0.008
[fluid]
rho = 1000.0
nu = 1e-6
tau = 0.7
body_acceleration = [2e-3, -1e-3]   # m/s^2
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.bottom]
type = "periodic"
[boundary.top]
type = "periodic"
[particles]
file = "bed.csv"
hydraulic_radius_ratio = 0.8
# Holdych's operator: with Noble-Torczynski's the disks' interiors slowly take up mass from a
# flow (see the README), so this periodic bed would never become exactly steady.
solid_operator = "superposition"
[run]
max_steps = 300000
steady_tolerance = 1e-8   # the remaining acceleration is ~20 times this relative to the drag
[output]
vtk = false
hdf5 = false
)";
    std::ofstream((dir / "bed.toml")) << text;
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return (dir / "bed.toml").string();
}

}  // namespace

TEST(FixedBed, DisksTakeTheBodyForceOfThePeriodicBed) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size > 1) GTEST_SKIP() << "serial test";
  const fs::path dir = scratchDir("bed_balance");
  const CaseConfig config = loadCase(bedCase(dir));
  Simulation sim(config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = dir / "out";
  o.quiet = true;
  const RunResult r = sim.run(o);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.loads.size(), 3u);

  // sum over nodes of (1 - B), with B from eq. 11 at tau = 0.7.
  double fluidNodes = 0;
  const lbdem::lbm::SolidField& solids = *sim.solids();
  for (int y = 0; y < config.domain.ny; ++y) {
    for (int x = 0; x < config.domain.nx; ++x) {
      fluidNodes += 1.0 - lbdem::lbm::solidWeight(lbdem::lbm::SolidWeighting::TauDependent,
                                                  solids.fraction(x, y), 0.7);
    }
  }
  const double dx = 1e-4, rho = 1000.0;
  double fx = 0, fy = 0;
  for (const auto& l : r.loads) fx += l.fx, fy += l.fy;
  EXPECT_NEAR(fx / (rho * 2e-3 * dx * dx * fluidNodes), 1.0, 1e-6);
  EXPECT_NEAR(fy / (rho * -1e-3 * dx * dx * fluidNodes), 1.0, 1e-6);

  // The summary carries the same loads, SI per unit depth.
  std::ifstream in(o.outDir / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  ASSERT_EQ(summary["particles"].size(), 3u);
  EXPECT_EQ(summary["particles"][1]["id"].get<long>(), 2);
  EXPECT_NEAR(summary["particles"][1]["radius_m"].get<double>(), 0.0015, 1e-15);
  EXPECT_NEAR(summary["particles"][1]["hydraulic_radius_m"].get<double>(), 0.0012, 1e-15);
  EXPECT_NEAR(summary["particles"][1]["force_N_per_m"][0].get<double>(), r.loads[1].fx, 1e-20);
  fs::remove_all(dir);
}

TEST(FixedBed, RanksAgreeOnTheLoads) {
  int size = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const fs::path dir = scratchDir("bed_ranks");
  CaseConfig config = loadCase(bedCase(dir), {"run.max_steps=300", "run.steady_tolerance=0"});
  RunOptions o;
  o.quiet = true;
  o.outDir = dir / "world";
  Simulation world(config, MPI_COMM_WORLD);
  const RunResult a = world.run(o);
  if (rank == 0) {
    o.outDir = dir / "self";
    Simulation self(config, MPI_COMM_SELF);
    const RunResult b = self.run(o);
    for (std::size_t k = 0; k < a.loads.size(); ++k) {
      const double scale = std::hypot(b.loads[k].fx, b.loads[k].fy);
      EXPECT_NEAR(a.loads[k].fx, b.loads[k].fx, 1e-12 * scale)
          << "disk " << k << " on " << size << " ranks";
      EXPECT_NEAR(a.loads[k].fy, b.loads[k].fy, 1e-12 * scale);
      EXPECT_NEAR(a.loads[k].torque, b.loads[k].torque, 1e-12 * scale * 1e-3);
    }
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) fs::remove_all(dir);
}
