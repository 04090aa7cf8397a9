// CellBoundary (eq. 10 cell by cell for any descriptor, what the 3D lattice uses for spheres)
// against ImmersedBoundary (the 2D SIMD form the 2D suite verified against published results):
// on D2Q9 both collide the same covered cells from the same populations, so their
// post-collision populations and the loads on the disks agree to round-off, for BGK and TRT,
// with and without a body force, both solid operators and both weightings, with moving and
// turning disks that share cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "cell_boundary.h"
#include "immersed_boundary.h"
#include "solid_field.h"

using namespace lbdem::lbm;

namespace {

struct Result {
  std::vector<double> post;  // every covered cell's Q post-collision populations
  std::vector<DiskLoad> loads;
};

// Populations near the equilibrium of a slow flow, with noise (the same on every call).
void fill(Lattice& lattice) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  for (int i = 0; i < D2Q9::Q; ++i) {
    double* f = lattice.slot(i);
    for (std::size_t k = 0; k < lattice.cellsWithHalo(); ++k) f[k] = D2Q9::w[i] * (1 + noise(rng));
  }
}

template <class Boundary, class Collision, bool Forced, SolidOperator Op>
Result collide(Boundary& boundary, const SolidField& field, const Collision& collision, double tau,
               const ImmersedBoundaryParameters& parameters, double fx, double fy) {
  Lattice lattice(40, 34);
  fill(lattice);
  boundary.set(&field, parameters);
  boundary.build(lattice, tau);
  boundary.prepareLoads(1, lattice.ny());
  LoadAccumulator& loads = boundary.threadLoads(0);
  for (int y = 0; y < lattice.ny(); ++y) {
    boundary.template collideRow<Collision, Forced, Op>(collision, lattice, y, {fx, fy}, loads);
  }
  for (int band = 0; band < LoadSums::bandCount(lattice.ny()); ++band) boundary.endBand(0, band);
  boundary.sumLoads();
  Result r;
  for (const SolidField::Cell& cell : field.cells()) {
    for (int i = 0; i < D2Q9::Q; ++i) r.post.push_back(lattice.nextOutgoingBase(i)[cell.index]);
  }
  r.loads = boundary.loads();
  return r;
}

template <class Collision, bool Forced, SolidOperator Op>
void compare(const Collision& collision, double tau, SolidWeighting weighting) {
  Decomposition d(MPI_COMM_SELF, 40, 34, {true, true});
  Lattice layout(40, 34);
  SolidField field(d, layout);
  // A translating disk, a turning one overlapping it, and one at rest crossing the x period.
  field.build({{14.3, 16.2, 7.1, 0.01, -0.004, 0.0},
               {24.6, 17.5, 5.4, 0.0, 0.0, 0.003},
               {38.2, 6.0, 4.3, 0.0, 0.0, 0.0}});
  const ImmersedBoundaryParameters parameters{Op, weighting};
  const double fx = Forced ? 2e-5 : 0.0, fy = Forced ? -1e-5 : 0.0;
  ImmersedBoundary lines;
  CellBoundary<D2Q9> cells;
  const Result a = collide<ImmersedBoundary, Collision, Forced, Op>(lines, field, collision, tau,
                                                                    parameters, fx, fy);
  const Result b = collide<CellBoundary<D2Q9>, Collision, Forced, Op>(cells, field, collision, tau,
                                                                      parameters, fx, fy);
  ASSERT_EQ(a.post.size(), b.post.size());
  double worst = 0;
  for (std::size_t k = 0; k < a.post.size(); ++k)
    worst = std::max(worst, std::abs(a.post[k] - b.post[k]));
  // Populations ~0.1 and the same operations in another order: a few ulp.
  EXPECT_LT(worst, 1e-15);
  ASSERT_EQ(a.loads.size(), b.loads.size());
  for (std::size_t p = 0; p < a.loads.size(); ++p) {
    // Loads are sums over ~150 cells of terms ~1e-3 (torques ~1e-2).
    EXPECT_NEAR(a.loads[p].fx, b.loads[p].fx, 1e-15 * 150);
    EXPECT_NEAR(a.loads[p].fy, b.loads[p].fy, 1e-15 * 150);
    EXPECT_NEAR(a.loads[p].torque, b.loads[p].torque, 1e-14 * 150);
    EXPECT_NE(a.loads[p].fx, 0.0);
  }
}

}  // namespace

TEST(CellBoundary, AgreesWithTheTwoDimensionalLinesOnD2Q9) {
  for (SolidWeighting w : {SolidWeighting::TauDependent, SolidWeighting::Fraction}) {
    compare<Bgk<>, false, SolidOperator::NobleTorczynski>(Bgk(0.7), 0.7, w);
    compare<Bgk<>, true, SolidOperator::NobleTorczynski>(Bgk(0.7), 0.7, w);
    compare<Bgk<>, false, SolidOperator::Superposition>(Bgk(0.7), 0.7, w);
    compare<Bgk<>, true, SolidOperator::Superposition>(Bgk(0.7), 0.7, w);
    compare<Trt<>, true, SolidOperator::NobleTorczynski>(Trt(0.9, 3.0 / 16), 0.9, w);
    compare<Trt<>, true, SolidOperator::Superposition>(Trt(0.9, 3.0 / 16), 0.9, w);
    // He & Luo's incompressible equilibrium (rho0 in the velocity terms of both sides).
    using BgkI = Bgk<EquilibriumModel::Incompressible>;
    using TrtI = Trt<EquilibriumModel::Incompressible>;
    compare<BgkI, false, SolidOperator::NobleTorczynski>(BgkI(0.7), 0.7, w);
    compare<BgkI, true, SolidOperator::Superposition>(BgkI(0.7), 0.7, w);
    compare<TrtI, true, SolidOperator::NobleTorczynski>(TrtI(0.9, 3.0 / 16), 0.9, w);
    compare<TrtI, false, SolidOperator::Superposition>(TrtI(0.9, 3.0 / 16), 0.9, w);
  }
}
