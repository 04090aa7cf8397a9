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
#include <array>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <vector>

#include "drag_benchmarks.h"
#include "fluid_solver.h"
#include "lattice_test_support.h"
#include "measured_note.h"
#include "solid_field.h"

using namespace lbdem::lbm;
using lbdem::test::periodicSides;
using lbdem::test::pi;
using lbdem::test::sphere;

namespace {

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

TEST(Spheres, OneStepFromRestGivesTheFluidTheRigidMotionOfEachCoveredCell) {
  // The solid velocity the collision kernel gives each covered cell, seen through the fluid.
  // From rest (f_i = w_i, rho = 1) the fluid's own collision changes nothing and the solid term
  // adds B rho u_s to a covered cell's momentum exactly (the first moment of the equilibrium at
  // u_s less that of rest; its second-order part has no first moment), for both operators and
  // both weightings. Streaming keeps the total momentum and the moment sum_x X x c_i f_i (a
  // population moves along its own c_i). So after one step the fluid holds
  //   P = sum_cells B u_s,   L = sum_cells X x (B u_s),   u_s = V + omega x (X - centre),
  // with u_s computed here from the sphere's motion: a component of the solid velocity measured
  // from anywhere but the sphere's centre, or with a wrong sign, shows in P or L. Rotation about
  // each axis in turn, an oblique one, and a translating sphere turning obliquely.
  struct Motion {
    const char* name;
    std::array<double, 3> v, omega;
  };
  const Motion motions[] = {
      {"about x", {0, 0, 0}, {0.003, 0, 0}},
      {"about y", {0, 0, 0}, {0, 0.003, 0}},
      {"about z", {0, 0, 0}, {0, 0, 0.003}},
      {"oblique", {0, 0, 0}, {0.001, -0.002, 0.002}},
      {"translating, oblique", {0.01, -0.004, 0.006}, {-0.002, 0.001, 0.0025}},
  };
  const int n = 24;
  for (const auto& [op, weighting] : allVariants) {
    for (const Motion& m : motions) {
      FluidParameters p;
      p.tau = 0.7;
      p.sides = periodicSides();
      Decomposition d(MPI_COMM_SELF, {n, n, n}, {true, true, true});
      FluidSolver solver(d, p);
      SolidField solids(d, solver.solver<D3Q19>().lattice());
      // Off the lattice's planes, so that the covered cells are not symmetric about the centre.
      Disk s = sphere(11.3, 12.6, 10.8, 5.2);
      s.vx = m.v[0], s.vy = m.v[1], s.vz = m.v[2];
      s.omegaX = m.omega[0], s.omegaY = m.omega[1], s.omega = m.omega[2];
      solids.build({s});
      solver.setSolids(&solids, {op, weighting});
      std::array<long double, 3> expectedP{0, 0, 0}, expectedL{0, 0, 0};
      for (const SolidField::Cell& cell : solids.cells()) {
        const double b = solidWeight(weighting, cell.eps, p.tau);
        const double X[3] = {cell.x + 0.5, cell.y + 0.5, cell.z + 0.5};
        const double r[3] = {X[0] - s.x, X[1] - s.y, X[2] - s.z};
        const double u[3] = {m.v[0] + m.omega[1] * r[2] - m.omega[2] * r[1],
                             m.v[1] + m.omega[2] * r[0] - m.omega[0] * r[2],
                             m.v[2] + m.omega[0] * r[1] - m.omega[1] * r[0]};
        for (int k = 0; k < 3; ++k) expectedP[k] += b * u[k];
        expectedL[0] += b * (X[1] * u[2] - X[2] * u[1]);
        expectedL[1] += b * (X[2] * u[0] - X[0] * u[2]);
        expectedL[2] += b * (X[0] * u[1] - X[1] * u[0]);
      }
      solver.step();
      const BasicLattice<D3Q19>& lattice = solver.solver<D3Q19>().lattice();
      std::array<long double, 3> P{0, 0, 0}, L{0, 0, 0};
      for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
          for (int x = 0; x < n; ++x)
            for (int i = 0; i < D3Q19::Q; ++i) {
              const long double f = lattice.f(i, x, y, z);
              const auto& c = D3Q19::c[i];
              const double X[3] = {x + 0.5, y + 0.5, z + 0.5};
              for (int k = 0; k < 3; ++k) P[k] += c[k] * f;
              L[0] += (X[1] * c[2] - X[2] * c[1]) * f;
              L[1] += (X[2] * c[0] - X[0] * c[2]) * f;
              L[2] += (X[0] * c[1] - X[1] * c[0]) * f;
            }
      // Populations ~0.1 added over 19 n^3 = 263 000 terms in long double (1e-19 each), the
      // kernel's own round-off ~1e-17 per covered cell (~600): P to 1e-13, L (arms up to 24) to
      // 1e-11. A wrong arm or sign moves P or L by omega r B ~ 1e-2 times the covered cells.
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(double(P[k]), double(expectedP[k]), 1e-13) << m.name << ", P[" << k << "]";
        EXPECT_NEAR(double(L[k]), double(expectedL[k]), 1e-11) << m.name << ", L[" << k << "]";
      }
    }
  }
}

TEST(Spheres, SphereMovingWithAUniformFlowFeelsNoForce) {
  // The fluid is the equilibrium at U everywhere and the solid moves at U, so both solid
  // operators vanish identically: any force is round-off (~1e-16 per cell).
  const std::array<double, 3> u = {0.03, -0.012, 0.02};
  for (const auto& [op, weighting] : allVariants) {
    FluidParameters p;
    p.tau = 0.7;
    p.sides = periodicSides();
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
    p.sides = periodicSides();
    p.force = {1e-5, 2e-5, -1e-5};
    const int n[3] = {26, 24, 22};
    Decomposition d(MPI_COMM_SELF, {n[0], n[1], n[2]}, {true, true, true});
    FluidSolver solver(d, p);
    solver.initialiseEquilibrium(lbdem::test::spheresCaseStart(n));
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
  // Inner sphere of radius a turning at Omega inside a resting concentric container of radius
  // b = 2 a: T = -8 pi mu a^3 b^3 / (b^3 - a^3) Omega (rho = 1, mu = nu), about z, x, y and an
  // oblique axis. The surface speed is kept at 0.002 (Stokes flow, Re = 0.04 a). Box, spheres
  // and lattice are unchanged by a permutation of the axes (the centre is the box's, the walls
  // all bounce back), so the torques about x and y are the one about z to round-off, while the
  // kernels see an x turn along their lines and a z turn across them; a sphere turning in place
  // feels no net force.
  const double tau = 0.8, nu = (tau - 0.5) / 3.0;
  struct Axis {
    const char* name;
    std::array<double, 3> e;  // unit vector
  };
  const Axis axes[] = {{"z", {0, 0, 1}},
                       {"x", {1, 0, 0}},
                       {"y", {0, 1, 0}},
                       {"oblique", {1.0 / 3.0, -2.0 / 3.0, 2.0 / 3.0}}};
  std::vector<double> errors[2];
  for (int a : {5, 10}) {
    const int b = 2 * a, n = 2 * b + 4;
    const double omega = 0.002 / a;
    const double exact = -8.0 * pi * nu * omega * std::pow(a, 3) * std::pow(b, 3) /
                         (std::pow(b, 3) - std::pow(a, 3));
    double aboutZ = 0;
    for (const Axis& axis : axes) {
      FluidParameters p;
      p.tau = tau;
      Decomposition d(MPI_COMM_SELF, {n, n, n}, {false, false, false});
      FluidSolver solver(d, p);
      SolidField solids(d, solver.solver<D3Q19>().lattice());
      const double c = 0.5 * n;
      Disk inner = sphere(c, c, c, a), outer = sphere(c, c, c, b);
      inner.omegaX = omega * axis.e[0];
      inner.omegaY = omega * axis.e[1];
      inner.omega = omega * axis.e[2];
      outer.container = Container::Round;
      solids.build({inner, outer});
      solver.setSolids(&solids);
      const auto torque = [&] {
        const DiskLoad& l = solver.diskLoads()[0];
        return std::array<double, 3>{l.torqueX, l.torqueY, l.torque};
      };
      const auto along = [&](const std::array<double, 3>& t) {
        return t[0] * axis.e[0] + t[1] * axis.e[1] + t[2] * axis.e[2];
      };
      double last = 0;
      const long maxSteps = long(3.0 * b * b / nu);
      for (long s = 1; s <= maxSteps; ++s) {
        solver.step();
        // The slowest mode decays in ~b^2 / (pi^2 nu) = 400 steps at a = 10: a change below
        // 1e-5 per 100 steps leaves the torque within ~1e-4 of its steady value.
        if (s % 100 == 0) {
          const double t = along(torque());
          if (std::abs(t - last) < 1e-5 * std::abs(t)) break;
          last = t;
        }
      }
      const std::array<double, 3> t = torque();
      const double tAlong = along(t);
      const std::array<double, 3> across = {t[0] - tAlong * axis.e[0], t[1] - tAlong * axis.e[1],
                                            t[2] - tAlong * axis.e[2]};
      const DiskLoad& load = solver.diskLoads()[0];
      const double force = std::hypot(load.fx, load.fy, load.fz);
      std::printf(
          "sphere in a spherical container, tau = %.2f, a = %d, about %s: torque %.6e, exact "
          "%.6e (%.2f %%); across the axis %.1e, force %.1e\n",
          tau, a, axis.name, tAlong, exact, 100 * (tAlong / exact - 1),
          std::hypot(across[0], across[1], across[2]), force);
      errors[a == 5 ? 0 : 1].push_back(std::abs(tAlong / exact - 1.0));
      // The z case's tolerance: within 3 % at a = 10, closer than at a = 5 (below).
      if (a == 10) EXPECT_LT(std::abs(tAlong / exact - 1.0), 0.03) << axis.name;
      if (axis.name[0] == 'z') aboutZ = tAlong;
      // Cubic symmetry: the same torque about x and y as about z, to the round-off of ~1000
      // steps over the covered cells (1e-12 relative here; a solid velocity measured from the
      // wrong point is a translation omega x d, which changes the torque by percents).
      if (axis.e[2] == 0.0) EXPECT_NEAR(tAlong / aboutZ, 1.0, 1e-9) << axis.name;
      // No torque across the axis: the resistance tensor of a sphere in a cubic lattice is
      // isotropic; what inertia adds about the oblique axis (Re = 0.04 a) is 2e-8 of T here.
      EXPECT_LT(std::hypot(across[0], across[1], across[2]), 1e-6 * std::abs(exact)) << axis.name;
      // No net force on a sphere turning in place; the force scale of a torque T on a sphere of
      // radius a is T / a (a translation at omega a would feel ~6 pi mu a omega a).
      EXPECT_LT(force, 1e-9 * std::abs(exact) / a) << axis.name;
    }
  }
  // The error falls with resolution about every axis, as about z.
  for (std::size_t k = 0; k < std::size(axes); ++k) EXPECT_LT(errors[1][k], errors[0][k]);
}
