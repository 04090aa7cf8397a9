// The default case, cases/column.toml, on a grid twice as coarse (dx = 0.6 mm, 100 x 300
// nodes, tau kept): poured, brought to 35 % porosity, irrigated at 0.5 mL/s through the
// controlled pressure inlet, it reaches steady state with the outlet carrying the target flux
// (within 1 %), the porosity on target (within 0.5 points), and a mean fluid speed at least the
// superficial velocity (on every horizontal line the fluid carries the flux U W through at most
// the width W, so the fluid-averaged speed cannot be below U).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "case_config.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

TEST(Column, CoarseDefaultCaseReachesSteadyStateOnTarget) {
  const fs::path dir = fs::temp_directory_path() / ("lbdem_column_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CaseConfig config = loadCase(std::string(LBDEM_SOURCE_DIR) + "/cases/column.toml",
                                     {"domain.dx=6e-4", "output.vtk=false", "output.hdf5=false"});
  Simulation sim(config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = dir;
  o.quiet = true;
  const RunResult r = sim.run(o);
  std::ifstream in(dir / "summary.json");
  const auto s = nlohmann::json::parse(in);
  std::printf(
      "coarse column: %ld steps, converged %d, flux error %.2e, porosity %.4f, max %.4e mean %.4e "
      "m/s\n",
      r.steps, int(r.converged), s["irrigation"]["relative_flux_error"].get<double>(),
      s["packing"]["porosity_contact"].get<double>(), r.maxSpeed, r.meanSpeed);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(std::abs(s["irrigation"]["relative_flux_error"].get<double>()), 0.01);
  EXPECT_NEAR(s["packing"]["porosity_contact"].get<double>(), 0.35, 0.005);
  EXPECT_GE(r.meanSpeed, sim.irrigationVelocity());
  EXPECT_EQ(s["particles"].size(), 90u);
  fs::remove_all(dir);
}
