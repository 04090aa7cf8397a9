// The irrigation rate through a bed (cases/fixed_bed.toml): Q [mL/s] maps to the superficial
// velocity U = Q / (pi D^2 / 4) over the column's cross-section (or Q / (width depth) over the
// slab), the section's target flux per unit depth is U * width, and
//   - the pressure inlet is adjusted until the outlet carries that flux (within the
//     controller's tolerance, 1e-3, well inside the 1 % asked for);
//   - the velocity inlet carries it exactly at the inlet nodes, and the outlet the same mass.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "case_config.h"
#include "scratch_dir.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

const std::string bed = std::string(LBDEM_SOURCE_DIR) + "/cases/fixed_bed.toml";

}  // namespace

TEST(Irrigation, RateMapsToTheSuperficialVelocity) {
  const CaseConfig c = loadCase(bed, {"irrigation.rate=0.5"});
  Simulation sim(c, MPI_COMM_SELF);
  const double u = 0.5e-6 / (M_PI * 0.03 * 0.03);
  EXPECT_NEAR(sim.irrigationVelocity() / u, 1.0, 1e-12);
  EXPECT_NEAR(sim.targetFlux() / (u * 0.02), 1.0, 1e-12);
  const CaseConfig slab =
      loadCase(bed, {"irrigation.rate=0.5", "irrigation.mapping=slab", "domain.depth=0.01"});
  EXPECT_NEAR(Simulation(slab, MPI_COMM_SELF).irrigationVelocity() / (0.5e-6 / (0.02 * 0.01)), 1.0,
              1e-12);
  // The inlet (top) and outlet (bottom) are set by the irrigation.
  EXPECT_EQ(c.sides[3].type, lbdem::lbm::BoundaryType::Pressure);
  EXPECT_EQ(c.sides[2].type, lbdem::lbm::BoundaryType::Pressure);
}

TEST(Irrigation, PressureInletSettlesOnTheTargetFlux) {
  const CaseConfig c =
      loadCase(bed, {"irrigation.rate=0.4", "output.vtk=false", "output.hdf5=false"});
  Simulation sim(c, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = scratchDir("pressure");
  o.quiet = true;
  const RunResult r = sim.run(o);
  ASSERT_TRUE(r.converged);
  const double outlet = r.outwardFlux[2];  // bottom, outward
  std::printf(
      "pressure inlet: outlet flux %.6e m^2/s, target %.6e, inlet pressure %.4g Pa after %d "
      "updates\n",
      outlet, sim.targetFlux(), r.inletPressure, r.pressureUpdates);
  EXPECT_NEAR(outlet / sim.targetFlux(), 1.0, 1e-3);
  EXPECT_GT(r.inletPressure, 0.0);
  fs::remove_all(o.outDir);
}

TEST(Irrigation, VelocityInletCarriesTheTargetFlux) {
  // Holdych's operator: with Noble-Torczynski's the disks' interiors take up about 1e-4 of the
  // inflow (see the README), which would hide the balance checked here.
  const CaseConfig c =
      loadCase(bed, {"irrigation.rate=0.4", "irrigation.inlet=velocity", "output.vtk=false",
                     "output.hdf5=false", "particles.solid_operator=superposition"});
  Simulation sim(c, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = scratchDir("velocity");
  o.quiet = true;
  const RunResult r = sim.run(o);
  ASSERT_TRUE(r.converged);
  // Inlet: Zou-He sets the node velocities to U, the flux is U * width to round-off.
  EXPECT_NEAR(-r.outwardFlux[3] / sim.targetFlux(), 1.0, 1e-9);
  // Outlet: the same mass leaves (steady), and the volume flux differs by the density ratio of
  // the two sides (1.4 % here: the bed needs about 0.0115 Pa, rho c_s^2 = 0.83 Pa).
  EXPECT_NEAR(r.outwardMassFlux[2] / -r.outwardMassFlux[3], 1.0, 1e-5);
  EXPECT_GT(r.sidePressure[3], 0.005);
  fs::remove_all(o.outDir);
}
