// summary.json's fluxes at steady state (coupling/flow_statistics.cpp, run_summary.cpp): a
// no-slip (bounce-back) wall carries no flux by construction, so it reports exactly 0; and the
// balance of a pressure-driven flow is its mass flux, which the inlet and outlet carry equally,
// while their volume fluxes differ by the density ratio of the two sides.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "case_config.h"
#include "scratch_dir.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

// A channel between two no-slip walls (bottom, top), driven by a pressure difference between the
// left and the right side. The first layer of nodes along a wall lies half a cell inside it.
const char* channel = R"(
[domain]
dx = 1e-4            # m
width = 4e-3         # 40 nodes
height = 1.6e-3      # 16 nodes
[fluid]
rho = 1000.0
nu = 1e-6
tau = 0.8
collision = "trt"
[boundary.left]
type = "pressure"
pressure = 0.005     # Pa
[boundary.right]
type = "pressure"
pressure = 0.0
[run]
max_steps = 200000
steady_tolerance = 1e-11
[output]
vtk = false
hdf5 = false
)";

}  // namespace

TEST(FlowBalance, WallsCarryNoFluxAndTheMassFluxBalances) {
  const CaseConfig config = parseCase(channel, "balance.toml");
  Simulation sim(config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = scratchDir("flow_balance");
  o.quiet = true;
  const RunResult r = sim.run(o);
  ASSERT_TRUE(r.converged);

  // left = 0, right = 1, bottom = 2, top = 3: the walls report exactly zero
  EXPECT_EQ(r.outwardFlux[2], 0.0);
  EXPECT_EQ(r.outwardFlux[3], 0.0);
  EXPECT_EQ(r.outwardMassFlux[2], 0.0);
  EXPECT_EQ(r.outwardMassFlux[3], 0.0);
  ASSERT_GT(-r.outwardFlux[0], 0.0);

  std::ifstream in(o.outDir / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  for (const char* wall : {"bottom", "top"}) {
    EXPECT_EQ(summary["boundaries"][wall]["outward_flux_m2_per_s"].get<double>(), 0.0) << wall;
    EXPECT_EQ(summary["boundaries"][wall]["outward_mass_flux_kg_per_m_s"].get<double>(), 0.0)
        << wall;
  }
  const auto& mb = summary["mass_balance"];
  const double inMass = mb["inlet_mass_flux_kg_per_m_s"].get<double>();
  const double outMass = mb["outlet_mass_flux_kg_per_m_s"].get<double>();
  EXPECT_NEAR(inMass, -r.outwardMassFlux[0] * 1000.0, 1e-15);
  EXPECT_NEAR(outMass, r.outwardMassFlux[1] * 1000.0, 1e-15);
  // steady state: what enters leaves, to round-off and the steady tolerance
  EXPECT_LT(std::abs(mb["relative_difference"].get<double>()), 1e-9);
  EXPECT_NEAR(mb["relative_difference"].get<double>(), (outMass - inMass) / inMass, 1e-15);
  // while the volume fluxes differ by the density ratio (here 1.5e-3), which is no leak
  const double in_v = summary["inlet_flux_m2_per_s"].get<double>();
  const double out_v = summary["outlet_flux_m2_per_s"].get<double>();
  EXPECT_GT(out_v / in_v - 1.0, 1e-3);
  EXPECT_NE(summary["note"].get<std::string>().find("mass_balance"), std::string::npos);
  fs::remove_all(o.outDir);
}
