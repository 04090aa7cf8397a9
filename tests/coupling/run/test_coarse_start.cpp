// Grid sequencing (coupling/run/coarse_start.h).
// - The hand-over from a coarse lattice to the fine one is exact for linear fields (the
//   interpolation is linear between node centres and extended linearly past the outermost ones;
//   the units convert the pressure with C^2 and the velocity with C = dx / dt), in 2D and 3D,
//   and wraps around a periodic axis with the weights 3/4 and 1/4 of the node centres' distances.
// - A coarse-started seepage run (the default column at dx = 0.6 mm, irrigated through the
//   controlled pressure inlet) ends at the steady flow of the run started from rest, with
//   fewer node updates. The two runs stop where the flux error is below irrigation.tolerance and
//   the change of u over the window below run.steady_tolerance; their fields differ by what those
//   two stops leave: at most the sum of the two flux errors (the flow is linear in the inlet
//   pressure at this Reynolds number) plus the velocity change the steady stop lets through,
//   tol x (decay time / window) for each run, the decay time taken from the plain run's own
//   residuals at two tolerances.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "case_config.h"
#include "coarse_start.h"
#include "lattice_setup.h"
#include "simulation.h"

using namespace lbdem;
using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

CaseConfig box(int dimension, bool periodicX) {
  std::string text = fmt::format(R"(
[domain]
dimension = {}
dx = 1e-3
width = 0.016
height = 0.024
depth = {}
[fluid]
nu = 1e-6
tau = 0.8
)",
                                 dimension, dimension == 3 ? "0.016" : "1.0");
  if (periodicX)
    text += "[boundary.left]\ntype = \"periodic\"\n[boundary.right]\ntype = \"periodic\"\n";
  return parseCase(text, "box.toml");
}

// A linear field in SI, at a node centre (i + 1/2) dx.
struct Linear {
  double p0, px, py, pz;
  std::array<double, 3> u0, ux, uy, uz;
  double pressure(const std::array<double, 3>& r) const {
    return p0 + px * r[0] + py * r[1] + pz * r[2];
  }
  double velocity(int a, const std::array<double, 3>& r) const {
    return u0[a] + ux[a] * r[0] + uy[a] * r[1] + uz[a] * r[2];
  }
};

// The block's fields of `c` at the nodes of the linear field.
lbm::MacroscopicFields sample(const CaseConfig& c, const lbm::Decomposition& d, const Linear& f) {
  const lbm::Box& b = d.local();
  lbm::MacroscopicFields m;
  m.resize(b.nx, b.ny, b.nz);
  const double dx = c.domain.dx;
  for (int z = 0; z < b.nz; ++z)
    for (int y = 0; y < b.ny; ++y)
      for (int x = 0; x < b.nx; ++x) {
        const std::array<double, 3> r{(b.x0 + x + 0.5) * dx, (b.y0 + y + 0.5) * dx,
                                      c.domain.threeD() ? (b.z0 + z + 0.5) * dx : 0.0};
        const std::size_t k = m.at(x, y, z);
        m.rho[k] = c.units.pressureToLatticeDensity(f.pressure(r));
        m.ux[k] = c.units.velocityToLattice(f.velocity(0, r));
        m.uy[k] = c.units.velocityToLattice(f.velocity(1, r));
        if (m.threeD()) m.uz[k] = c.units.velocityToLattice(f.velocity(2, r));
      }
  return m;
}

double largestDifference(const lbm::MacroscopicFields& a, const lbm::MacroscopicFields& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    d = std::max({d, std::abs(a.rho[k] - b.rho[k]), std::abs(a.ux[k] - b.ux[k]),
                  std::abs(a.uy[k] - b.uy[k]), a.threeD() ? std::abs(a.uz[k] - b.uz[k]) : 0.0});
  }
  return d;
}

void linearFieldCarriesOver(int dimension) {
  const CaseConfig fine = box(dimension, false);
  const CaseConfig coarse = coarserCase(fine);
  ASSERT_EQ(coarse.domain.nx * 2, fine.domain.nx);
  ASSERT_DOUBLE_EQ(coarse.units.dt(), 4.0 * fine.units.dt());
  ASSERT_DOUBLE_EQ(coarse.units.tau(), fine.units.tau());
  const Linear f{1e-3,
                 0.02,
                 -0.05,
                 0.03,
                 {1e-4, -2e-4, 3e-5},
                 {2e-3, 1e-3, -4e-3},
                 {-1e-3, 5e-3, 2e-3},
                 {3e-3, -2e-3, 1e-3}};
  const auto dc = makeDecomposition(coarse, MPI_COMM_WORLD);
  const auto df = makeDecomposition(fine, MPI_COMM_WORLD);
  const lbm::MacroscopicFields got =
      interpolateFlow(coarse, *dc, sample(coarse, *dc, f), fine, *df);
  const lbm::MacroscopicFields want = sample(fine, *df, f);
  // Lattice densities near 1 and velocities near 1e-3: round-off of a few 1e-16.
  EXPECT_LT(largestDifference(got, want), 1e-14) << dimension << "D";
}

}  // namespace

TEST(CoarseStart, LinearFieldsCarryOverExactly2D) { linearFieldCarriesOver(2); }
TEST(CoarseStart, LinearFieldsCarryOverExactly3D) { linearFieldCarriesOver(3); }

TEST(CoarseStart, PeriodicAxisWraps) {
  const CaseConfig fine = box(2, true);
  const CaseConfig coarse = coarserCase(fine);
  const auto dc = makeDecomposition(coarse, MPI_COMM_WORLD);
  const auto df = makeDecomposition(fine, MPI_COMM_WORLD);
  // A velocity of 1 (lattice units of the coarse lattice) in the coarse column x = 0 only.
  lbm::MacroscopicFields c;
  c.resize(coarse.domain.nx, coarse.domain.ny);
  for (int y = 0; y < c.ny; ++y)
    for (int x = 0; x < c.nx; ++x) {
      c.rho[c.at(x, y)] = 1.0;
      c.ux[c.at(x, y)] = x == 0 ? 1e-3 : 0.0;
    }
  const lbm::MacroscopicFields m = interpolateFlow(coarse, *dc, c, fine, *df);
  // Fine nodes 0 and 1 sit a quarter of a coarse spacing either side of coarse node 0; nodes 2
  // and 2n - 1 three quarters from it, the last across the wrap. Fine lattice velocities are
  // half the coarse ones (C doubles with the coarse spacing).
  const int n = fine.domain.nx;
  const double half = 0.5e-3;
  for (int y = 0; y < m.ny; ++y) {
    EXPECT_NEAR(m.ux[m.at(0, y)], 0.75 * half, 1e-15);
    EXPECT_NEAR(m.ux[m.at(1, y)], 0.75 * half, 1e-15);
    EXPECT_NEAR(m.ux[m.at(2, y)], 0.25 * half, 1e-15);
    EXPECT_NEAR(m.ux[m.at(n - 1, y)], 0.25 * half, 1e-15);
    EXPECT_NEAR(m.ux[m.at(n / 2, y)], 0.0, 1e-15);
  }
}

TEST(CoarseStart, ObstaclesAreNamed) {
  const CaseConfig c = box(2, false);  // 16 x 24 nodes
  EXPECT_EQ(coarseStartObstacle(c, 1), "");
  EXPECT_NE(coarseStartObstacle(c, 2).find("8"), std::string::npos);  // 4 x 6 nodes: too small
  CaseConfig odd = c;
  odd.domain.nx = 18;
  EXPECT_NE(coarseStartObstacle(odd, 2).find("18 nodes, not a multiple of 4"), std::string::npos);
  CaseConfig unsteady = c;
  unsteady.run.steadyTolerance = 0.0;
  EXPECT_NE(coarseStartObstacle(unsteady, 1).find("steady"), std::string::npos);
  // Left out of a case that is not irrigated, it is 0; the irrigated column (200 x 600 nodes)
  // gets 2, down to 50 x 150; on 16 x 48 nodes 1 (8 x 24; 4 x 12 is too small).
  EXPECT_EQ(*c.run.coarseLevels, 0);
  const std::string column = std::string(LBDEM_SOURCE_DIR) + "/cases/column.toml";
  EXPECT_EQ(*loadCase(column).run.coarseLevels, 2);
  EXPECT_EQ(*loadCase(column, {"domain.dx=3.75e-3"}).run.coarseLevels, 1);
}

namespace {

struct Outcome {
  RunResult r;
  nlohmann::json summary;
  lbm::MacroscopicFields m;   // the final moments
  std::vector<double> fluid;  // 1 - the solid fraction of each node
};

Outcome runColumn(const std::string& name, std::vector<std::string> overrides) {
  const fs::path dir =
      fs::temp_directory_path() / ("lbdem_coarse_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  overrides.insert(overrides.end(), {"domain.dx=6e-4", "output.vtk=false", "output.hdf5=false",
                                     "irrigation.tolerance=1e-4", "run.end_time=1000"});
  const CaseConfig config =
      loadCase(std::string(LBDEM_SOURCE_DIR) + "/cases/column.toml", overrides);
  Simulation sim(config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = dir;
  o.quiet = true;
  Outcome out;
  out.r = sim.run(o);
  std::ifstream in(dir / "summary.json");
  out.summary = nlohmann::json::parse(in);
  sim.solver().computeMoments(out.m);
  out.fluid = sim.solids()->fractionField();
  for (double& w : out.fluid) w = 1.0 - w;
  fs::remove_all(dir);
  return out;
}

// Relative L2 difference of the fluid-weighted velocities.
double difference(const Outcome& a, const Outcome& b) {
  double change = 0.0, size = 0.0;
  for (std::size_t k = 0; k < a.m.size(); ++k) {
    const double dx = a.m.ux[k] - b.m.ux[k], dy = a.m.uy[k] - b.m.uy[k];
    change += a.fluid[k] * (dx * dx + dy * dy);
    size += a.fluid[k] * (a.m.ux[k] * a.m.ux[k] + a.m.uy[k] * a.m.uy[k]);
  }
  return std::sqrt(change / size);
}

}  // namespace

TEST(CoarseStart, SeepageEndsAtThePlainRunsSteadyFlowInFewerSteps) {
  const Outcome loose = runColumn("loose", {"run.coarse_levels=0", "run.steady_tolerance=1e-5"});
  const Outcome plain = runColumn("plain", {"run.coarse_levels=0", "run.steady_tolerance=1e-6"});
  const Outcome coarse = runColumn("coarse", {"run.coarse_levels=1", "run.steady_tolerance=1e-6"});
  ASSERT_TRUE(loose.r.converged && plain.r.converged && coarse.r.converged);
  ASSERT_TRUE(coarse.r.coarseStart && coarse.r.coarseStart->converged);
  EXPECT_FALSE(plain.r.coarseStart);
  EXPECT_EQ(coarse.summary["coarse_start"]["lattice"], nlohmann::json({50, 150}));
  // The residual falls tenfold in (plain - loose) steps: its decay time in windows.
  const double window = 3.0 / 6e-3;  // run.steady_window = 3 s in steps of dt = 6 ms
  const double decay = double(plain.r.steps - loose.r.steps) / std::log(10.0) / window;
  const double fluxErrors =
      std::abs(plain.summary["irrigation"]["relative_flux_error"].get<double>()) +
      std::abs(coarse.summary["irrigation"]["relative_flux_error"].get<double>());
  const double bound = fluxErrors + 2.0 * 1e-6 * decay;
  const double d = difference(plain, coarse);
  std::printf(
      "plain %ld steps (%ld to 1e-5), coarse start %ld + %ld coarse steps; decay %.1f windows; "
      "fields differ by %.3g (bound %.3g: flux errors %.2g)\n",
      plain.r.steps, loose.r.steps, coarse.r.steps, coarse.r.coarseStart->steps, decay, d, bound,
      fluxErrors);
  EXPECT_LT(d, bound);
  // Fewer node updates in all: a coarse step updates a quarter of the nodes. (At this spacing
  // the coarse lattice's beads are 5-7 nodes across and its flow is further from the fine one
  // than at the default 0.3 mm, where the fine lattice needs 0.35 of the plain run's steps.)
  EXPECT_LT(double(coarse.r.steps) + 0.25 * double(coarse.r.coarseStart->steps),
            double(plain.r.steps));
  EXPECT_NEAR(coarse.r.maxSpeed / plain.r.maxSpeed, 1.0, bound);
  EXPECT_NEAR(coarse.r.meanSpeed / plain.r.meanSpeed, 1.0, bound);
}
