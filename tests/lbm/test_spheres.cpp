// Spheres in the D3Q19 fluid by the immersed moving boundary (eq. 10 and 11, cell by cell in
// CellBoundary), against conservation laws and published Stokes-flow results:
//   - a sphere's volume fractions sum to 4/3 pi r^3 (exact sphere-cube overlaps), across
//     periodic axes too, and its solid velocities are V + omega x r;
//   - a sphere moving with a uniform flow feels no force and leaves the flow uniform;
//   - the momentum the fluid loses each step is what the spheres receive;
//   - the drag on a sphere of a periodic simple cubic array against Zick & Homsy (1982), Table 2;
//   - the torque on a sphere turning inside a resting concentric spherical container,
//     T = 8 pi mu Omega a^3 b^3 / (b^3 - a^3).
// Each study fixes tau (the method's drag depends on it) and refines the lattice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "drag_benchmarks.h"
#include "fluid_solver.h"
#include "measured_note.h"
#include "solid_field.h"

using namespace lbdem::lbm;
using lbdem::test::pi;

namespace {

SideConditions periodicBox() {
  SideConditions s;
  for (auto& side : s) side.type = BoundaryType::Periodic;
  return s;
}

Disk sphere(double x, double y, double z, double r) {
  Disk d;
  d.x = x;
  d.y = y;
  d.z = z;
  d.r = r;
  return d;
}

// Total momentum and mass of the stored populations (what streaming carries), lattice units.
// Summed in long double, so that the sums' own round-off stays below the conservation checked.
struct Totals {
  std::array<long double, 3> momentum{0, 0, 0};
  long double mass = 0;
};
Totals totals(const BasicLattice<D3Q19>& lattice) {
  Totals t;
  for (int i = 0; i < D3Q19::Q; ++i) {
    long double sum = 0;
    for (int z = 0; z < lattice.nz(); ++z)
      for (int y = 0; y < lattice.ny(); ++y)
        for (int x = 0; x < lattice.nx(); ++x) sum += lattice.f(i, x, y, z);
    for (int d = 0; d < 3; ++d) t.momentum[d] += D3Q19::c[i][d] * sum;
    t.mass += sum;
  }
  return t;
}

const std::vector<std::pair<SolidOperator, SolidWeighting>> allVariants = {
    {SolidOperator::NobleTorczynski, SolidWeighting::TauDependent},
    {SolidOperator::NobleTorczynski, SolidWeighting::Fraction},
    {SolidOperator::Superposition, SolidWeighting::TauDependent},
    {SolidOperator::Superposition, SolidWeighting::Fraction},
};

}  // namespace

TEST(SphereField, FractionsSumToTheSphereVolumeAcrossPeriodicAxes) {
  // Exact overlaps: the sum is 4/3 pi r^3 to round-off of the cell sums (~1e-15 per cell).
  // The second sphere crosses the periodic x and z boundaries and must keep all its volume.
  Decomposition d(MPI_COMM_SELF, {30, 26, 28}, {true, false, true});
  BasicLattice<D3Q19> lattice(30, 26, 28);
  SolidField field(d, lattice);
  const std::vector<Disk> spheres = {sphere(12.31, 13.07, 14.77, 5.3),
                                     sphere(0.42, 12.5, 27.1, 4.15)};
  field.build(spheres);
  std::vector<double> volume(2, 0.0);
  for (const SolidField::Cell& cell : field.cells()) {
    for (int e = cell.first; e < cell.first + cell.count; ++e)
      volume[std::size_t(field.entries()[std::size_t(e)].disk)] +=
          field.entries()[std::size_t(e)].eps;
  }
  double worst = 0;
  for (int s = 0; s < 2; ++s) {
    const double exact = 4.0 / 3.0 * pi * std::pow(spheres[std::size_t(s)].r, 3);
    worst = std::max(worst, std::abs(volume[std::size_t(s)] / exact - 1.0));
  }
  lbdem::test::note("relative error of a sphere's summed fractions", worst);
  EXPECT_LT(worst, 1e-12);
}

TEST(SphereField, SolidVelocityIsTheRigidMotion) {
  // u = V + omega x r at each covered cell centre, r from the sphere's centre (nearest image).
  Decomposition d(MPI_COMM_SELF, {20, 20, 20}, {true, true, true});
  BasicLattice<D3Q19> lattice(20, 20, 20);
  SolidField field(d, lattice);
  Disk s = sphere(18.6, 10.2, 9.7, 3.4);  // reaches across x = 20
  s.vx = 0.01;
  s.vy = -0.02;
  s.vz = 0.005;
  s.omegaX = 0.001;
  s.omegaY = -0.002;
  s.omega = 0.003;
  field.build({s});
  ASSERT_FALSE(field.cells().empty());
  for (const SolidField::Cell& cell : field.cells()) {
    double rx = cell.x + 0.5 - s.x, ry = cell.y + 0.5 - s.y, rz = cell.z + 0.5 - s.z;
    rx -= 20.0 * std::nearbyint(rx / 20.0);
    const SolidField::Entry& e = field.entries()[std::size_t(cell.first)];
    EXPECT_NEAR(e.ux, s.vx + s.omegaY * rz - s.omega * ry, 1e-15);
    EXPECT_NEAR(e.uy, s.vy + s.omega * rx - s.omegaX * rz, 1e-15);
    EXPECT_NEAR(e.uz, s.vz + s.omegaX * ry - s.omegaY * rx, 1e-15);
    EXPECT_LE(std::hypot(rx, ry, rz), s.r + std::sqrt(3.0) / 2 + 1e-12);
  }
}

TEST(Spheres, SphereMovingWithAUniformFlowFeelsNoForce) {
  // The fluid is the equilibrium at U everywhere and the solid moves at U, so both solid
  // operators vanish identically: any force is round-off (~1e-16 per cell).
  const std::array<double, 3> u = {0.03, -0.012, 0.02};
  for (const auto& [op, weighting] : allVariants) {
    FluidParameters p;
    p.tau = 0.7;
    p.sides = periodicBox();
    Decomposition d(MPI_COMM_SELF, {24, 22, 20}, {true, true, true});
    FluidSolver solver(d, p);
    solver.initialiseEquilibrium(1.0, u[0], u[1], u[2]);
    SolidField solids(d, solver.solver<D3Q19>().lattice());
    Disk s = sphere(10.3, 11.8, 9.4, 4.6);
    s.vx = u[0];
    s.vy = u[1];
    s.vz = u[2];
    std::vector<Disk> spheres = {s};
    solids.build(spheres);
    solver.setSolids(&solids, {op, weighting});
    double worst = 0;
    for (int step = 0; step < 60; ++step) {
      solver.step();
      const DiskLoad& l = solver.diskLoads()[0];
      worst = std::max({worst, std::abs(l.fx), std::abs(l.fy), std::abs(l.fz), std::abs(l.torqueX),
                        std::abs(l.torqueY), std::abs(l.torque)});
      spheres[0].x += u[0];
      spheres[0].y += u[1];
      spheres[0].z += u[2];
      solids.build(spheres);
    }
    EXPECT_LT(worst, 1e-13);
    MacroscopicFields m;
    solver.computeMoments(m);
    for (std::size_t k = 0; k < m.ux.size(); ++k) {
      ASSERT_NEAR(m.ux[k], u[0], 1e-13);
      ASSERT_NEAR(m.uy[k], u[1], 1e-13);
      ASSERT_NEAR(m.uz[k], u[2], 1e-13);
    }
  }
}

TEST(Spheres, MomentumLostByTheFluidIsWhatTheSpheresReceive) {
  // Streaming in a periodic box conserves momentum and the fluid collision conserves it in
  // every cell, so the only change per step is the solid term: P(t+1) - P(t) = -sum_p F_p, to
  // round-off; no solid term adds mass. Two spheres (one translating, one turning about a
  // tilted axis) that overlap in a few cells, under a body force (which adds sum (1 - B) g).
  for (const auto& [op, weighting] : allVariants) {
    FluidParameters p;
    p.collision = CollisionModel::Trt;
    p.tau = 0.65;
    p.sides = periodicBox();
    p.force = {1e-5, 2e-5, -1e-5};
    const int n[3] = {26, 24, 22};
    Decomposition d(MPI_COMM_SELF, {n[0], n[1], n[2]}, {true, true, true});
    FluidSolver solver(d, p);
    MacroscopicFields init;
    init.resize(n[0], n[1], n[2]);
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          const std::size_t k = init.at(x, y, z);
          init.rho[k] = 1.0 + 0.002 * std::sin(0.3 * x);
          init.ux[k] = 0.03 * std::sin(2 * pi * y / n[1]);
          init.uy[k] = 0.01 * std::cos(2 * pi * z / n[2]);
          init.uz[k] = 0.02 * std::sin(2 * pi * x / n[0]);
        }
    solver.initialiseEquilibrium(init);
    const long double m0 = totals(solver.solver<D3Q19>().lattice()).mass;
    SolidField solids(d, solver.solver<D3Q19>().lattice());
    Disk a = sphere(8.0, 11.0, 10.0, 5.2), b = sphere(16.9, 12.5, 11.0, 4.5);
    a.vx = 0.01;
    b.omegaX = 0.002;
    b.omegaY = -0.001;
    b.omega = 0.003;
    std::vector<Disk> spheres = {a, b};
    solids.build(spheres);
    solver.setSolids(&solids, {op, weighting});
    double worst = 0;
    for (int step = 0; step < 80; ++step) {
      // The body force acts on the fluid part of each node, 1 - B.
      long double fluidPart = double(n[0]) * n[1] * n[2];
      for (const SolidField::Cell& cell : solids.cells())
        fluidPart -= solidWeight(weighting, cell.eps, p.tau);
      const Totals before = totals(solver.solver<D3Q19>().lattice());
      solver.step();
      const Totals after = totals(solver.solver<D3Q19>().lattice());
      std::array<double, 3> f{0, 0, 0};
      for (const DiskLoad& l : solver.diskLoads()) f[0] += l.fx, f[1] += l.fy, f[2] += l.fz;
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, double(std::abs(after.momentum[k] - before.momentum[k] + f[k] -
                                                fluidPart * p.force[k])));
      spheres[0].x += spheres[0].vx;
      solids.build(spheres);
    }
    // Each node conserves momentum to ~1e-17; 14 000 nodes add ~1e-14.
    EXPECT_LT(worst, 1e-12);
    EXPECT_NEAR(double(totals(solver.solver<D3Q19>().lattice()).mass / m0), 1.0, 1e-13);
  }
}

TEST(Spheres, DragInAPeriodicCubicArrayMatchesZickHomsy) {
  // Zick & Homsy (1982), Table 2, simple cubic: K = 2.810 at c = 0.064, 7.442 at c = 0.216, with
  // F = g n^3 and U the superficial velocity (tests/lbm/drag_benchmarks.h); TRT, tau 0.8.
  const double tau = 0.8;
  struct Reference {
    double fraction, k;
  };
  for (const Reference ref : {Reference{0.064, 2.810}, Reference{0.216, 7.442}}) {
    for (SolidOperator op : {SolidOperator::NobleTorczynski, SolidOperator::Superposition}) {
      std::vector<double> k;
      for (int n : {16, 32}) {
        const lbdem::test::CubicArray r = lbdem::test::cubicArrayDrag(
            n, ref.fraction, tau, CollisionModel::Trt, op, SolidWeighting::TauDependent);
        k.push_back(r.k);
        // The stop leaves the force within ~1e-5 of the body force on the fluid part.
        EXPECT_LT(std::abs(r.balanceError), 1e-4) << n;
        std::printf(
            "cubic array c = %.3f, %s, n = %d (a = %.2f): K = %.4f (Zick-Homsy %.3f, %.2f %%), "
            "%ld steps\n",
            ref.fraction, op == SolidOperator::NobleTorczynski ? "NT" : "superposition", n, r.a,
            r.k, ref.k, 100 * (r.k / ref.k - 1), r.steps);
      }
      // Both operators converge from below onto Zick & Homsy's K: NT at second order (the error
      // falls 3.6-3.7 times from 16 to 32 nodes: 10.6 -> 2.9 % and 11.5 -> 3.1 % measured),
      // the superposition operator at first order (2.0 times: 20.1 -> 9.8 %, 24.6 -> 12.3 %).
      // Extrapolated at that order (Richardson) both land within 0.5 % of the reference
      // (measured: NT -0.39 and -0.36 %, superposition +0.48 and +0.09 %); 1 % allows for the
      // next order and Zick & Homsy's own 3 digits.
      const bool nt = op == SolidOperator::NobleTorczynski;
      const double e16 = 1.0 - k[0] / ref.k, e32 = 1.0 - k[1] / ref.k;
      EXPECT_GT(e32, 0.0);
      EXPECT_GT(e16 / e32, nt ? 3.0 : 1.8);
      const double factor = nt ? 4.0 : 2.0;  // 2^order
      const double extrapolated = (factor * k[1] - k[0]) / (factor - 1.0);
      std::printf("  extrapolated K = %.4f (%.2f %%)\n", extrapolated,
                  100 * (extrapolated / ref.k - 1));
      EXPECT_NEAR(extrapolated / ref.k, 1.0, 0.01);
    }
  }
}

TEST(Spheres, TorqueOnASphereTurningInsideASphericalContainer) {
  // Inner sphere of radius a turning at Omega about z inside a resting concentric container of
  // radius b = 2 a: T = 8 pi mu Omega a^3 b^3 / (b^3 - a^3) (rho = 1, mu = nu). The surface speed
  // is kept at 0.002 (Stokes flow, Re = 0.04 a).
  const double tau = 0.8, nu = (tau - 0.5) / 3.0;
  std::vector<double> errors;
  for (int a : {5, 10}) {
    const int b = 2 * a, n = 2 * b + 4;
    const double omega = 0.002 / a;
    FluidParameters p;
    p.tau = tau;
    Decomposition d(MPI_COMM_SELF, {n, n, n}, {false, false, false});
    FluidSolver solver(d, p);
    SolidField solids(d, solver.solver<D3Q19>().lattice());
    const double c = 0.5 * n;
    Disk inner = sphere(c, c, c, a), outer = sphere(c, c, c, b);
    inner.omega = omega;
    outer.container = Container::Round;
    solids.build({inner, outer});
    solver.setSolids(&solids);
    double last = 0;
    const long maxSteps = long(3.0 * b * b / nu);
    for (long s = 1; s <= maxSteps; ++s) {
      solver.step();
      // The slowest mode decays in ~b^2 / (pi^2 nu) = 400 steps at a = 10: a change below 1e-5
      // per 100 steps leaves the torque within ~1e-4 of its steady value.
      if (s % 100 == 0) {
        const double t = solver.diskLoads()[0].torque;
        if (std::abs(t - last) < 1e-5 * std::abs(t)) break;
        last = t;
      }
    }
    const double exact = -8.0 * pi * nu * omega * std::pow(a, 3) * std::pow(b, 3) /
                         (std::pow(b, 3) - std::pow(a, 3));
    const DiskLoad& load = solver.diskLoads()[0];
    errors.push_back(std::abs(load.torque / exact - 1.0));
    std::printf(
        "sphere in a spherical container, tau = %.2f, a = %d: torque %.6e, exact %.6e "
        "(%.2f %%); off-axis %.1e, %.1e\n",
        tau, a, load.torque, exact, 100 * (load.torque / exact - 1), load.torqueX, load.torqueY);
    // By symmetry the torque has no x or y part, nor is there a net force.
    EXPECT_LT(std::abs(load.torqueX), 1e-6 * std::abs(exact));
    EXPECT_LT(std::abs(load.torqueY), 1e-6 * std::abs(exact));
  }
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[1], 0.03);
}
