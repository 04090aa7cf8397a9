// A bed of voxels on the lattice (voxel_bed.h, SolidField::setFixedSolid): the resampling of a
// stack's solid onto the lattice's cells is exact for the voxels as boxes, so
//  - the fractions of voxels half a spacing wide, each holding the exact volume a sphere covers
//    in it, are the exact fractions of the cells (the overlap volume is additive);
//  - the solid volume is conserved at any ratio of voxel to spacing, anisotropic voxels too;
//  - a block's fractions are the whole lattice's there, bit for bit (what each rank computes);
//  - a voxel wider than a cell fills the cells inside it;
// and the solid field takes the fractions as the cells of one body at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "decomposition.h"
#include "fluid_solver.h"
#include "solid_field.h"
#include "stack_packing.h"
#include "voxel_bed.h"

using namespace lbdem::coupling;

namespace {

// A bed of the given voxels, fractions as given.
VoxelBed bedOf(std::array<int, 3> size, std::array<double, 3> spacing, std::vector<float> solid) {
  VoxelBed bed;
  bed.size = size;
  bed.spacing = spacing;
  bed.solid = std::move(solid);
  return bed;
}

// Random binary voxels, about 30 % solid.
std::vector<float> randomSolid(std::array<int, 3> size, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution solid(0.3);
  std::vector<float> v(static_cast<std::size_t>(size[0]) * size[1] * size[2]);
  for (float& x : v) x = solid(rng) ? 1.0f : 0.0f;
  return v;
}

double sum(const std::vector<float>& v) {
  double s = 0;
  for (float x : v) s += x;
  return s;
}

}  // namespace

TEST(VoxelBed, HalfSpacingVoxelsOfExactVolumesGiveTheCellsExactFractions) {
  const double dx = 1e-3;
  const std::array<int, 3> cells = {20, 16, 24};
  // Spheres apart from each other (a cell's volume in two would be capped, not added).
  std::vector<Particle> spheres(3);
  spheres[0].x = 6.3e-3, spheres[0].y = 7.1e-3, spheres[0].z = 5.2e-3, spheres[0].radius = 4.1e-3;
  spheres[1].x = 14.2e-3, spheres[1].y = 8.4e-3, spheres[1].z = 16.9e-3, spheres[1].radius = 3.3e-3;
  spheres[2].x = 5.5e-3, spheres[2].y = 9.0e-3, spheres[2].z = 17.4e-3, spheres[2].radius = 2.6e-3;
  const GreyVolume fine =
      renderSpheres(spheres, 0.5 * dx, {2 * cells[0], 2 * cells[1], 2 * cells[2]});
  const GreyVolume exact = renderSpheres(spheres, dx, cells);
  const VoxelBed bed = bedOf(fine.size, {0.5 * dx, 0.5 * dx, 0.5 * dx}, fine.grey);
  const std::vector<float> eps = voxelCellFractions(bed, dx, {0, 0, 0}, cells);
  ASSERT_EQ(eps.size(), exact.grey.size());
  double worst = 0;
  for (std::size_t i = 0; i < eps.size(); ++i)
    worst = std::max(worst, std::abs(double(eps[i]) - double(exact.grey[i])));
  std::printf("largest difference from the exact cell fractions: %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);  // 8 float fractions summed, each within 6e-8
  EXPECT_GT(sum(eps), 100.0);
}

TEST(VoxelBed, TheSolidVolumeIsConservedAtAnyVoxelSize) {
  const double dx = 1.0;
  const std::array<int, 3> cells = {30, 28, 26};
  for (const std::array<double, 3>& s : std::vector<std::array<double, 3>>{
           {0.37, 0.37, 0.37}, {1.0, 1.0, 1.0}, {1.7, 1.7, 1.7}, {0.5, 0.8, 1.3}}) {
    // As many voxels as fit in the lattice, less a voxel: the whole stack lies inside.
    std::array<int, 3> size{};
    for (int a = 0; a < 3; ++a) size[a] = int(cells[a] * dx / s[a]) - 1;
    const VoxelBed bed = bedOf(size, s, randomSolid(size, 7));
    const std::vector<float> eps = voxelCellFractions(bed, dx, {0, 0, 0}, cells);
    const double voxels = sum(bed.solid) * s[0] * s[1] * s[2], lattice = sum(eps) * dx * dx * dx;
    EXPECT_NEAR(lattice / voxels, 1.0, 1e-6) << s[0] << " x " << s[1] << " x " << s[2];
    for (const float e : eps) ASSERT_TRUE(e >= 0.0f && e <= 1.0f);
    // Beyond the stack the cells are pore.
    const int beyond = int(std::ceil(size[0] * s[0] / dx));
    for (int z = 0; z < cells[2]; ++z)
      for (int y = 0; y < cells[1]; ++y)
        for (int x = beyond; x < cells[0]; ++x)
          ASSERT_EQ(eps[std::size_t(x + cells[0] * (y + cells[1] * z))], 0.0f);
  }
}

TEST(VoxelBed, ABlockHoldsTheWholeLatticesFractionsThere) {
  const double dx = 2.0;
  const std::array<int, 3> cells = {17, 13, 11}, size = {40, 29, 25};
  const VoxelBed bed = bedOf(size, {0.81, 0.87, 0.9}, randomSolid(size, 11));
  const std::vector<float> whole = voxelCellFractions(bed, dx, {0, 0, 0}, cells);
  const std::array<int, 3> origin = {5, 3, 4}, count = {9, 8, 7};
  const std::vector<float> block = voxelCellFractions(bed, dx, origin, count);
  for (int z = 0; z < count[2]; ++z)
    for (int y = 0; y < count[1]; ++y)
      for (int x = 0; x < count[0]; ++x) {
        const std::size_t w = std::size_t(origin[0] + x) +
                              cells[0] * (std::size_t(origin[1] + y) +
                                          std::size_t(cells[1]) * std::size_t(origin[2] + z));
        ASSERT_EQ(block[std::size_t(x + count[0] * (y + count[1] * z))], whole[w]);
      }
}

TEST(VoxelBed, AVoxelWiderThanACellFillsTheCellsInsideIt) {
  const std::array<int, 3> size = {3, 2, 2};
  std::vector<float> solid(12, 0.0f);
  solid[1] = 1.0f;  // voxel (1, 0, 0): cells [2, 4) x [0, 2) x [0, 2) at two cells a voxel
  const std::vector<float> eps =
      voxelCellFractions(bedOf(size, {2.0, 2.0, 2.0}, solid), 1.0, {0, 0, 0}, {6, 4, 4});
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 6; ++x) {
        const bool inside = x >= 2 && x < 4 && y < 2 && z < 2;
        EXPECT_EQ(eps[std::size_t(x + 6 * (y + 4 * z))], inside ? 1.0f : 0.0f)
            << x << " " << y << " " << z;
      }
}

TEST(VoxelBed, TheSolidFieldHoldsTheFractionsAsOneBodyAtRest) {
  using namespace lbdem::lbm;
  const int nx = 6, ny = 5, nz = 4;
  Decomposition d(MPI_COMM_SELF, {nx, ny, nz}, {false, false, false});
  FluidSolver solver(d, FluidParameters{});
  SolidField solids(d, solver.layout());
  std::vector<float> eps(std::size_t(nx * ny * nz), 0.0f);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& e : eps) e = u(rng) < 0.4f ? (u(rng) < 0.5f ? 1.0f : u(rng)) : 0.0f;
  solids.setFixedSolid(eps);
  Disk body;
  body.x = 3, body.y = 2.5, body.z = 2, body.r = 1, body.container = Container::Fixed;
  solids.build({body});
  std::size_t covered = 0;
  for (float e : eps) covered += e > 0.0f;
  ASSERT_EQ(solids.cells().size(), covered);
  for (const SolidField::Cell& c : solids.cells()) {
    EXPECT_EQ(c.eps, double(eps[std::size_t(c.x + nx * (c.y + ny * c.z))]));
    ASSERT_EQ(c.count, 1);
    const SolidField::Entry& e = solids.entries()[std::size_t(c.first)];
    EXPECT_EQ(e.disk, 0);
    EXPECT_EQ(e.ux, 0.0);
    EXPECT_EQ(e.uy, 0.0);
    EXPECT_EQ(e.uz, 0.0);
  }
  EXPECT_THROW(solids.setFixedSolid(std::vector<float>(10, 0.0f)), std::invalid_argument);
  std::vector<float> over(eps.size(), 0.0f);
  over[3] = 1.5f;
  EXPECT_THROW(solids.setFixedSolid(over), std::invalid_argument);
}
