// flowStatistics' speeds over the fluid: every node weighted by its fluid fraction 1 - eps, the
// maximum over the nodes not wholly covered. The field below is chosen so that the covered nodes
// carry the largest speeds: a weight taken from the wrong node (in 3D, the z = 0 layer's, which
// no sphere of this bed touches) changes both figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "case_config.h"
#include "flow_statistics.h"
#include "fluid_solver.h"
#include "particle_file.h"

using namespace lbdem;
using namespace lbdem::coupling;

namespace {

TEST(FlowStatistics, WeightsEachNodeOfA3DBedByItsOwnFluidFraction) {
  const std::string cases = std::string(LBDEM_SOURCE_DIR) + "/cases/";
  const CaseConfig config = loadCase(cases + "fixed_bed3d.toml");
  const auto& d = config.domain;
  const lbm::Decomposition decomposition(MPI_COMM_SELF, {d.nx, d.ny, d.nz}, {false, false, false});
  lbm::FluidSolver solver(decomposition, lbm::FluidParameters{});
  lbm::SolidField solids(decomposition, solver.solver<lbm::D3Q19>().lattice());
  std::vector<lbm::Disk> spheres;
  for (const Particle& p : readParticleFile(cases + "fixed_bed3d_particles.csv", 3)) {
    lbm::Disk s;
    s.x = p.x / d.dx;
    s.y = p.y / d.dx;
    s.z = p.z / d.dx;
    s.r = config.particles.hydraulicRadiusRatio * p.radius / d.dx;
    spheres.push_back(s);
  }
  solids.build(spheres);
  const std::vector<double> eps = solids.fractionField();

  const lbm::Box& box = decomposition.local();
  lbm::MacroscopicFields m;
  m.resize(box.nx, box.ny, box.nz);
  // Speed 0.01 (1 + 3 eps) in lattice units along x: largest where the spheres are.
  double weighted = 0.0, weight = 0.0, largest = 0.0;
  std::size_t node = 0;
  for (int z = 0; z < box.nz; ++z) {
    for (int y = 0; y < box.ny; ++y) {
      for (int x = 0; x < box.nx; ++x, ++node) {
        const double e = eps[node];
        const std::size_t k = m.at(x, y, z);
        m.rho[k] = 1.0;
        m.ux[k] = 0.01 * (1.0 + 3.0 * e);
        weighted += (1.0 - e) * m.ux[k];
        weight += 1.0 - e;
        if (e < 1.0) largest = std::max(largest, m.ux[k]);
      }
    }
  }
  ASSERT_GT(*std::max_element(eps.begin(), eps.end()), 0.99);  // the bed covers whole nodes
  const FlowStatistics s = flowStatistics(config, decomposition, m, &solids);
  const double toSI = config.units.velocityToSI(1.0);
  // One rank: the sums are this test's, in another order (round-off only).
  EXPECT_NEAR(s.meanSpeed, toSI * weighted / weight, 1e-12 * toSI);
  EXPECT_DOUBLE_EQ(s.maxSpeed, toSI * largest);
  // Unweighted, the mean would be visibly lower: the weights matter at this tolerance.
  EXPECT_GT(weighted / weight - 0.01, 1e-5);
}

}  // namespace
