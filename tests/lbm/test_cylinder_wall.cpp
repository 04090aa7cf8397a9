// The wall of a column along z as a cylindrical container (Container::Cylinder): the solid is
// everything outside the circle of radius R about (x_c, y_c) in every layer, each cell cut by
// the wall a partially saturated cell (eq. 10) with 1 minus the circle's exact area in it.
//   - its fractions: every layer's fluid area sum_cells (1 - eps) is pi R^2 to round-off, the
//     same in every layer, off-centre and across a block split between ranks' blocks;
//   - Hagen-Poiseuille flow in the empty pipe driven by a body force G along z: the flux
//     against pi G R^4 / (8 rho nu), its error falling as 1 / R^2, and the wall's load against
//     the force on the fluid (momentum balance, to the steady tolerance).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "fluid_solver.h"
#include "immersed_boundary.h"
#include "measured_note.h"
#include "solid_field.h"

using namespace lbdem::lbm;
using lbdem::test::pi;

namespace {

Disk cylinder(double x, double y, double r) {
  Disk d;
  d.x = x;
  d.y = y;
  d.r = r;
  d.container = Container::Cylinder;
  return d;
}

// Sum of (1 - eps) over layer z of a field on an n x n x nz block (cells not listed are fluid).
double fluidArea(const SolidField& solids, int n, int z) {
  double area = double(n) * n;
  for (const SolidField::Cell& c : solids.cells()) {
    if (c.z == z) area -= c.eps;
  }
  return area;
}

}  // namespace

TEST(CylinderWall, FluidSectionIsTheCircleInEveryLayer) {
  const int n = 24, nz = 3;
  for (double r : {5.0, 7.3, 10.9}) {
    for (const auto& c : std::vector<std::array<double, 2>>{{12.0, 12.0}, {11.37, 12.61}}) {
      Decomposition d(MPI_COMM_SELF, {n, n, nz}, {false, false, true});
      FluidSolver solver(d, FluidParameters{});
      SolidField solids(d, solver.solver<D3Q19>().lattice());
      solids.build({cylinder(c[0], c[1], r)});
      for (int z = 0; z < nz; ++z) {
        EXPECT_NEAR(fluidArea(solids, n, z), pi * r * r, 1e-10 * n * n)
            << "r " << r << ", layer " << z;
      }
      // Outside the circle's bounding square every cell is solid (eps 1), none inside the
      // inscribed square is.
      for (const SolidField::Cell& cell : solids.cells()) {
        const double dx = cell.x + 0.5 - c[0], dy = cell.y + 0.5 - c[1];
        const double dist = std::hypot(dx, dy);
        if (dist > r + 0.71) {
          EXPECT_DOUBLE_EQ(cell.eps, 1.0);
        }
        EXPECT_GT(dist, r - 0.71) << "a cell inside the pipe is covered";
      }
    }
  }
}

TEST(CylinderWall, HagenPoiseuilleFluxInAnEmptyPipe) {
  // Fully developed flow along z in a pipe of radius R, driven by a body force density G
  // (rho = 1): Q = pi G R^4 / (8 nu). A periodic slab of 4 layers; the steady state is reached
  // when the flux changes by less than 1e-7 of itself over 200 steps (the slowest mode decays
  // as exp(-5.78 nu t / R^2)).
  const double tau = 0.8, nu = (tau - 0.5) / 3.0;
  std::vector<double> errors;
  for (int radius : {8, 16}) {
    const double r = radius;
    const int n = 2 * radius + 4, nz = 4;
    const double g = 4e-4 * nu / (r * r);  // centreline speed G R^2 / (4 nu) = 1e-4: creeping
    FluidParameters p;
    p.tau = tau;
    p.collision = CollisionModel::Trt;
    p.force = {0.0, 0.0, g};
    for (auto& side : p.sides) side.type = BoundaryType::Periodic;
    Decomposition d(MPI_COMM_SELF, {n, n, nz}, {true, true, true});
    FluidSolver solver(d, p);
    SolidField solids(d, solver.solver<D3Q19>().lattice());
    solids.build({cylinder(0.5 * n, 0.5 * n, r)});
    solver.setSolids(&solids);
    MacroscopicFields m;
    auto flux = [&] {
      solver.computeMoments(m);
      double q = 0.0;
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) q += m.rho[m.at(x, y, 1)] * m.uz[m.at(x, y, 1)];
      return q;
    };
    double q = 0.0, last = 0.0;
    const long maxSteps = long(40.0 * r * r / nu);
    for (long s = 1; s <= maxSteps; ++s) {
      solver.step();
      if (s % 200 == 0) {
        q = flux();
        if (std::abs(q - last) < 1e-7 * std::abs(q)) break;
        last = q;
      }
    }

    const double exact = pi * g * std::pow(r, 4) / (8.0 * nu);
    errors.push_back(q / exact - 1.0);
    // Momentum balance: the wall receives the body force on the fluid, G times the fluid share
    // 1 - B of every node (B of eq. 11: the force acts on the fluid fraction only), which is
    // more than G pi R^2 nz since B < eps in the cells the wall cuts.
    double fluidNodes = double(n) * n * nz;
    for (const SolidField::Cell& c : solids.cells())
      fluidNodes -= solidWeight(SolidWeighting::TauDependent, c.eps, tau);
    const DiskLoad& wall = solver.diskLoads()[0];
    std::printf(
        "Hagen-Poiseuille pipe, TRT tau %.2f, R = %d: flux %.6e, exact %.6e (%+.2f %%); wall "
        "load %.6e, G sum(1 - B) %.6e, G pi R^2 nz %.6e\n",
        tau, radius, q, exact, 100.0 * (q / exact - 1.0), wall.fz, g * fluidNodes,
        g * pi * r * r * nz);
    EXPECT_NEAR(wall.fz / (g * fluidNodes), 1.0, 1e-5);
    EXPECT_LT(std::abs(wall.fx), 1e-9 * std::abs(wall.fz));
    EXPECT_LT(std::abs(wall.fy), 1e-9 * std::abs(wall.fz));
  }
  // The error is the wall's: second order in 1 / R (measured +2.93 % at R = 8 and +0.73 % at
  // R = 16 for TRT at tau 0.8; +1.09 % and +0.24 % at tau 0.55).
  EXPECT_NEAR(errors[0] / errors[1], 4.0, 1.0);
  EXPECT_LT(std::abs(errors[1]), 0.01);
}

TEST(CylinderWall, InTwoDimensionsIsTheRoundContainer) {
  // The section of a 2D case is one layer: the cylinder's solid is the round container's.
  const int n = 24;
  Decomposition d(MPI_COMM_SELF, n, n, {false, false});
  FluidSolver solver(d, FluidParameters{});
  SolidField round(d, solver.lattice()), cylinderField(d, solver.lattice());
  Disk r = cylinder(11.37, 12.61, 7.3);
  cylinderField.build({r});
  r.container = Container::Round;
  round.build({r});
  ASSERT_EQ(round.cells().size(), cylinderField.cells().size());
  for (std::size_t k = 0; k < round.cells().size(); ++k) {
    EXPECT_EQ(round.cells()[k].index, cylinderField.cells()[k].index);
    EXPECT_EQ(round.cells()[k].eps, cylinderField.cells()[k].eps);
  }
  EXPECT_NEAR(fluidArea(cylinderField, n, 0), pi * 7.3 * 7.3, 1e-10 * n * n);
}
