// The same flows on several ranks and on one: the pull scheme does the same arithmetic at every
// node whatever the decomposition, so the gathered fields must agree to the last bit (the test
// allows 1e-15 relative, i.e. round-off, should a compiler reorder a sum). Run under mpirun
// with 2 and 4 ranks; every split the rank count allows is tried, so halos cross x, y and corners.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fluid_solver.h"

using namespace lbdem::lbm;

namespace {

struct Fields {
  std::vector<double> rho, ux, uy;
};

Fields run(MPI_Comm comm, int nx, int ny, const FluidParameters& p, std::array<bool, 2> periodic,
           std::array<int, 2> grid, int steps) {
  Decomposition d(comm, nx, ny, periodic, grid);
  FluidSolver solver(d, p);
  MacroscopicFields init;
  init.resize(d.local().nx, d.local().ny);
  for (int y = 0; y < init.ny; ++y) {
    for (int x = 0; x < init.nx; ++x) {
      const double gx = d.local().x0 + x, gy = d.local().y0 + y;
      init.rho[init.at(x, y)] = 1.0 + 1e-3 * std::sin(0.3 * gx + 0.2 * gy);
      init.ux[init.at(x, y)] = 0.01 * std::cos(0.25 * gy);
      init.uy[init.at(x, y)] = 0.01 * std::sin(0.15 * gx);
    }
  }
  solver.initialiseEquilibrium(init);
  for (int s = 0; s < steps; ++s) solver.step();
  MacroscopicFields m;
  solver.computeMoments(m);
  return {d.gather(m.rho), d.gather(m.ux), d.gather(m.uy)};
}

void compare(const FluidParameters& p, std::array<bool, 2> periodic, const char* what) {
  const int nx = 24, ny = 18, steps = 150;
  int size = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  Fields reference;
  if (rank == 0) reference = run(MPI_COMM_SELF, nx, ny, p, periodic, {1, 1}, steps);
  for (int px = 1; px <= size; ++px) {
    if (size % px) continue;
    const std::array<int, 2> grid = {px, size / px};
    const Fields f = run(MPI_COMM_WORLD, nx, ny, p, periodic, grid, steps);
    if (rank != 0) continue;
    double worst = 0;
    for (std::size_t k = 0; k < f.rho.size(); ++k) {
      worst = std::max({worst, std::abs(f.rho[k] - reference.rho[k]),
                        std::abs(f.ux[k] - reference.ux[k]), std::abs(f.uy[k] - reference.uy[k])});
    }
    EXPECT_LE(worst, 1e-15) << what << " on a " << grid[0] << " x " << grid[1] << " grid";
  }
}

}  // namespace

TEST(Decomposition, BlocksTileTheLattice) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  Decomposition d(MPI_COMM_WORLD, 37, 23, {false, false});
  long cells = d.local().cells();
  MPI_Allreduce(MPI_IN_PLACE, &cells, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(cells, 37L * 23L);
  EXPECT_EQ(d.grid()[0] * d.grid()[1], size);
}

TEST(Decomposition, LidDrivenCavityMatchesOneRank) {
  FluidParameters p;
  p.tau = 0.6;
  p.sides[int(Side::Top)].velocity = {0.05, 0.0};
  compare(p, {false, false}, "cavity (BGK)");
}

TEST(Decomposition, PeriodicBodyForceChannelMatchesOneRank) {
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = 0.7;
  p.force = {1e-5, 2e-6};
  p.sides[int(Side::Left)].type = BoundaryType::Periodic;
  p.sides[int(Side::Right)].type = BoundaryType::Periodic;
  compare(p, {true, false}, "periodic channel (TRT, forced)");
}

TEST(Decomposition, ZouHeInletAndOutletMatchOneRank) {
  FluidParameters p;
  p.tau = 0.8;
  p.sides[int(Side::Bottom)].type = BoundaryType::Velocity;
  p.sides[int(Side::Bottom)].velocity = {0.0, 0.02};
  p.sides[int(Side::Bottom)].profile = Profile::Parabolic;
  p.sides[int(Side::Top)].type = BoundaryType::Pressure;
  p.sides[int(Side::Top)].density = 1.0;
  compare(p, {false, false}, "Zou-He channel");
}

TEST(Decomposition, FullyPeriodicBoxMatchesOneRank) {
  FluidParameters p;
  p.tau = 0.9;
  for (auto& s : p.sides) s.type = BoundaryType::Periodic;
  compare(p, {true, true}, "periodic box");
}
