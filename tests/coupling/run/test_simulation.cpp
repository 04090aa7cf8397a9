// The SI path end to end: a case in SI units runs through the units, the boundaries and the
// summary, and gives the analytic plane Poiseuille flow between walls a distance H apart,
// driven by a pressure drop dp over the length L between the Zou-He nodes:
//   u_max = dp / L * H^2 / (8 rho nu),  flux per unit depth q = (2/3) u_max H.
#include <fmt/format.h>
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

const char* channel = R"(
[domain]
dx = 1e-4            # m
width = 4e-3         # 40 nodes
height = 1e-3        # 10 nodes
[fluid]
rho = 1000.0
nu = 1e-6
tau = 0.8
collision = "trt"    # Lambda = 3/16: bounce-back Poiseuille without wall-slip error
[boundary.left]
type = "pressure"
pressure = 0.005     # Pa: a lattice density drop of 1.5e-3
[boundary.right]
type = "pressure"
pressure = 0.0
[run]
max_steps = 200000
steady_tolerance = 1e-10
[output]
vtk = false
hdf5 = false
)";

}  // namespace

TEST(Simulation, PressureDrivenChannelInSIUnits) {
  const CaseConfig config = parseCase(channel, "channel.toml");
  Simulation sim(config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = scratchDir("channel");
  o.quiet = true;
  const RunResult r = sim.run(o);
  ASSERT_TRUE(r.converged);

  const double dp = 0.005, length = 39 * 1e-4, h = 1e-3, rho = 1000.0, nu = 1e-6;
  const double umax = dp / length * h * h / (8.0 * rho * nu);
  // Nodes sit at cell centres: the fastest node is half a cell from the midline,
  // u = umax (1 - (dx/h)^2) at 10 nodes across.
  const double fastestNode = umax * (1.0 - 0.01);
  // What is left is compressibility: the density falls by 1.5e-3 along the channel, and the
  // fastest node (at the outlet, where the density is lowest) is faster by about half that.
  EXPECT_NEAR(r.maxSpeed / fastestNode, 1.0, 1.5e-3);

  // Flux per unit depth: the midpoint sum of the parabola over 10 nodes is (2/3) umax h
  // (1 + (dx/h)^2 / 2): the midpoint rule overshoots a concave parabola by 0.5 % here.
  const double q = 2.0 / 3.0 * umax * h * (1.0 + 0.005);
  EXPECT_NEAR(-r.outwardFlux[0] / q, 1.0, 1.5e-3);
  EXPECT_NEAR(r.outwardFlux[1] / q, 1.0, 1.5e-3);
  // Steady mass balance: the volume fluxes differ by the density ratio of the two sides.
  const double rhoIn = sim.units().pressureToLatticeDensity(dp), rhoOut = 1.0;
  EXPECT_NEAR(r.outwardFlux[1] / -r.outwardFlux[0], rhoIn / rhoOut, 1e-7);

  std::ifstream in(o.outDir / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_TRUE(summary["converged"].get<bool>());
  EXPECT_NEAR(summary["max_speed_m_per_s"].get<double>(), r.maxSpeed, 1e-15);
  EXPECT_NEAR(summary["units"]["dt_s"].get<double>(), (0.3 / 3.0) * 1e-8 / 1e-6, 1e-15);
  EXPECT_EQ(summary["units"]["derived"].get<std::string>(), "dt");
  EXPECT_NEAR(summary["inlet_flux_m2_per_s"].get<double>(), -r.outwardFlux[0], 1e-15);
  fs::remove_all(o.outDir);
}

TEST(Simulation, RefusesAnEarlierRunUnlessOverwriting) {
  CaseConfig config = parseCase(channel, "channel.toml", {"run.max_steps=10"});
  RunOptions o;
  o.outDir = scratchDir("overwrite");
  o.quiet = true;
  {
    Simulation sim(config, MPI_COMM_SELF);
    sim.run(o);
  }
  Simulation again(config, MPI_COMM_SELF);
  EXPECT_THROW(again.run(o), InputError);
  o.overwrite = true;
  EXPECT_NO_THROW(again.run(o));
  fs::remove_all(o.outDir);
}

TEST(Simulation, RefusesALatticeSpeedAboveThreeTenths) {
  // dx = 1e-4 m and dt = 1e-3 s make the lattice speed C = 0.1 m/s: an inlet at 0.04 m/s is 0.4.
  EXPECT_THROW(
      Simulation(parseCase(channel, "channel.toml",
                           {"boundary.left.type=velocity", "boundary.left.velocity=[0.04, 0]"}),
                 MPI_COMM_SELF),
      InputError);
}

// summary.json's fluxes at steady state (coupling/run/flow_statistics.cpp, run_summary.cpp): a
// no-slip (bounce-back) wall carries no flux by construction, so it reports exactly 0; and the
// balance of a pressure-driven flow is its mass flux, which the inlet and outlet carry equally,
// while their volume fluxes differ by the density ratio of the two sides.
TEST(FlowBalance, WallsCarryNoFluxAndTheMassFluxBalances) {
  const CaseConfig config =
      parseCase(channel, "balance.toml", {"domain.height=1.6e-3", "run.steady_tolerance=1e-11"});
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

namespace {

// cases/pipe3d.toml (a pipe of radius 10 mm, 29 mm between its pressure faces, water) run with
// the overrides into a scratch folder.
constexpr double pi = 3.14159265358979323846;
constexpr double length = 0.029, radius = 0.01, mu = 1000.0 * 1e-6;
struct PipeRun {
  CaseConfig config;
  fs::path outDir;
  RunResult result;
};
PipeRun runPipe(const std::vector<std::string>& overrides, const std::string& scratch) {
  PipeRun run{loadCase(std::string(LBDEM_SOURCE_DIR) + "/cases/pipe3d.toml", overrides),
              scratchDir(scratch),
              {}};
  Simulation sim(run.config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = run.outDir;
  o.quiet = true;
  run.result = sim.run(o);
  return run;
}

}  // namespace

TEST(Simulation, HagenPoiseuilleFluxThroughTheColumnsWall) {
  // cases/pipe3d.toml: a pipe of radius R = 10 nodes (domain.cylinder_diameter) driven by a
  // pressure difference dp over the L = 29 dx between the pressure nodes. Hagen-Poiseuille:
  // Q = pi (dp / L) R^4 / (8 mu). The wall's error is second order in 1 / R
  // (tests/lbm/test_cylinder_wall.cpp: +2.9 % at R = 8 and +0.7 % at R = 16 for a body force at
  // this tau, so at most 2 % here); measured +0.73 %.
  const PipeRun run = runPipe({}, "pipe3d");
  const RunResult& r = run.result;
  ASSERT_TRUE(r.converged);
  const double dp = 2.4e-5;
  const double exact = pi * dp / length * std::pow(radius, 4) / (8.0 * mu);
  const double outlet = r.outwardFlux[int(lbdem::lbm::Side::Back)];
  const double inlet = -r.outwardFlux[int(lbdem::lbm::Side::Front)];
  EXPECT_GT(outlet / exact - 1.0, 0.0);  // the partially covered cells widen the pipe
  EXPECT_LT(outlet / exact - 1.0, 0.02);
  // Steady mass balance: the volume fluxes differ by the density ratio of the two sides.
  EXPECT_NEAR(outlet / inlet, run.config.units.pressureToLatticeDensity(dp), 1e-6);
  // The walls of the box lie in the solid outside the pipe: no flux through them.
  for (lbdem::lbm::Side s : {lbdem::lbm::Side::Left, lbdem::lbm::Side::Right,
                             lbdem::lbm::Side::Bottom, lbdem::lbm::Side::Top}) {
    EXPECT_EQ(r.outwardFlux[int(s)], 0.0);
  }
}

TEST(Simulation, PouredColumnLayersAgainstItsWall) {
  // cases/pour_cylinder3d.toml with the column's wall at 60 mm: 150 beads of 10 mm poured and
  // settled by LIGGGHTS (D/d = 6), two lattice steps. A random bed against a wall is ordered
  // there: the porosity is near 1 in the shell at the wall (the beads touch it at points), falls
  // to a first minimum about half a diameter from it (the centres of the beads in contact with
  // it) and rises again near one diameter (Benenati and Brosilow 1962; every measurement since);
  // the band's mean lies in the range of loose random beds in narrow columns, 0.38-0.55.
  const fs::path dir = scratchDir("pour_radial");
  const CaseConfig config = loadCase(std::string(LBDEM_SOURCE_DIR) + "/cases/pour_cylinder3d.toml",
                                     {"domain.cylinder_diameter=0.06", "run.end_time=0.003",
                                      "output.vtk=false", "output.hdf5=false"});
  Simulation sim(config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = dir / "out";
  o.quiet = true;
  sim.run(o);
  std::ifstream in(dir / "out" / "summary.json");
  const nlohmann::json profile = nlohmann::json::parse(in)["radial_porosity"];
  const double band = profile["porosity_of_the_band"].get<double>();
  EXPECT_NEAR(profile["column_to_bead_diameter"].get<double>(), 6.0, 1e-9);
  // Benyahia and O'Neill's mean porosity at D/d = 6, by hand: 0.3528 + 1.0814 / 6.1226^2.
  EXPECT_NEAR(profile["correlation"]["mean_porosity"].get<double>(), 0.38165, 5e-5);
  const auto& shells = profile["shells"];
  ASSERT_EQ(shells.size(), 24u);  // d / 8 wide over R = 3 d
  EXPECT_GT(shells.back()["porosity"].get<double>(), 0.75);
  EXPECT_GT(band, 0.38);
  EXPECT_LT(band, 0.55);
  // The first minimum within a diameter of the wall, and the maximum after it.
  double lowest = 1.0, at = 0.0, after = 0.0;
  for (const auto& s : shells) {
    const double w = s["wall_distance_diameters"].get<double>(), n = s["porosity"].get<double>();
    if (w < 1.0 && n < lowest) lowest = n, at = w;
  }
  for (const auto& s : shells) {
    const double w = s["wall_distance_diameters"].get<double>();
    if (w > at && w < at + 1.0) after = std::max(after, s["porosity"].get<double>());
  }
  std::printf("band %.4f; first minimum %.4f at %.3f d from the wall, then up to %.4f\n", band,
              lowest, at, after);
  EXPECT_GT(at, 0.35);
  EXPECT_LT(at, 0.75);
  EXPECT_LT(lowest, band - 0.1);
  EXPECT_GT(after, lowest + 0.1);
}

TEST(Simulation, IrrigatedPipeFindsTheHagenPoiseuillePressure) {
  // cases/pipe3d.toml irrigated at Q through the pipe's section (the pressure inlet on the front
  // face, z = depth, by default in 3D): the control settles the outlet flux on Q, and the inlet
  // pressure it finds is Hagen-Poiseuille's dp = 8 mu Q L / (pi R^4) over the L = 29 dx between
  // the pressure nodes, less the wall's error (the flux at a given dp is 0.73 % high here:
  // HagenPoiseuilleFluxThroughTheColumnsWall), within 2 %.
  const double rate = 3.2e-3;  // mL/s: 1.02e-5 m/s over the 20 mm section
  const PipeRun run = runPipe({fmt::format("irrigation.rate = {}", rate)}, "pipe3d_irrigated");
  const RunResult& r = run.result;
  const CaseConfig& config = run.config;
  EXPECT_EQ(config.irrigation.side, lbdem::lbm::Side::Front);
  ASSERT_TRUE(r.converged);
  const double q = rate * 1e-6;
  EXPECT_NEAR(r.outwardFlux[int(lbdem::lbm::Side::Back)] / q, 1.0, config.irrigation.tolerance);
  const double dp = 8.0 * mu * q * length / (pi * std::pow(radius, 4));
  EXPECT_LT(r.inletPressure / dp, 1.0);
  EXPECT_GT(r.inletPressure / dp, 0.98);
  std::ifstream in(run.outDir / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_NEAR(summary["irrigation"]["target_flux_m3_per_s"].get<double>(), q, 1e-12 * q);
  EXPECT_NEAR(summary["irrigation"]["superficial_velocity_m_per_s"].get<double>(),
              q / (pi * radius * radius), 1e-12);
}
