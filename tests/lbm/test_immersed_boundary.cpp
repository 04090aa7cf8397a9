// The immersed moving boundary (Noble & Torczynski 1998; paper eq. 10 and 11) against
// conservation laws and published or analytic results:
//   - a disk moving with a uniform flow feels no force and leaves the flow uniform;
//   - the momentum the fluid loses is exactly what the disks receive, and mass is conserved;
//   - the drag of the Schafer & Turek (1996) benchmark 2D-1 (a cylinder at Re = 20 in a
//     channel), whose reference c_D = 5.57953523384 and c_L = 0.010618948146 are from John
//     (2004), over 10, 20 (and, under the long label, 40) nodes per diameter;
//   - Stokes drag through a periodic square array of cylinders against Sangani & Acrivos
//     (1982), within 1 % at 20 nodes per diameter;
//   - the torque on a disk turning inside a resting circular container (Taylor-Couette),
//     T = 4 pi mu Omega a^2 b^2 / (b^2 - a^2) per unit depth.
// The PSM drag depends on tau almost as much as on resolution, so each study fixes tau and
// refines in diffusive scaling.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "drag_benchmarks.h"
#include "fluid_solver.h"
#include "solid_field.h"

using namespace lbdem::lbm;

namespace {

const std::vector<std::pair<SolidOperator, SolidWeighting>> allVariants = {
    {SolidOperator::NobleTorczynski, SolidWeighting::TauDependent},
    {SolidOperator::NobleTorczynski, SolidWeighting::Fraction},
    {SolidOperator::Superposition, SolidWeighting::TauDependent},
    {SolidOperator::Superposition, SolidWeighting::Fraction},
};

SideConditions periodicBox() {
  SideConditions s;
  for (auto& side : s) side.type = BoundaryType::Periodic;
  return s;
}

// Total momentum of the stored populations (what streaming carries), lattice units.
std::array<double, 2> fluidMomentum(const Lattice& lattice) {
  std::array<double, 2> p{0, 0};
  for (int i = 0; i < d2q9::Q; ++i) {
    double sum = 0;
    for (int y = 0; y < lattice.ny(); ++y) {
      for (int x = 0; x < lattice.nx(); ++x) sum += lattice.f(i, x, y);
    }
    p[0] += d2q9::cx[i] * sum;
    p[1] += d2q9::cy[i] * sum;
  }
  return p;
}

double mass(const Lattice& lattice) {
  double m = 0;
  for (int i = 0; i < d2q9::Q; ++i) {
    for (int y = 0; y < lattice.ny(); ++y) {
      for (int x = 0; x < lattice.nx(); ++x) m += lattice.f(i, x, y);
    }
  }
  return m;
}

}  // namespace

TEST(ImmersedBoundary, DiskMovingWithAUniformFlowFeelsNoForce) {
  // The fluid is the equilibrium at U everywhere and the solid moves at U, so both solid
  // operators vanish identically: any force is round-off (~1e-16 per cell).
  const double ux = 0.04, uy = -0.015;
  for (const auto& [op, weighting] : allVariants) {
    FluidParameters p;
    p.tau = 0.7;
    p.sides = periodicBox();
    Decomposition d(MPI_COMM_SELF, 48, 40, {true, true});
    FluidSolver solver(d, p);
    solver.initialiseEquilibrium(1.0, ux, uy);
    SolidField solids(d, solver.lattice());
    std::vector<Disk> disks = {{20.3, 17.8, 6.4, ux, uy, 0.0}};
    solids.build(disks);
    solver.setSolids(&solids, {op, weighting});
    double worst = 0;
    for (int s = 0; s < 300; ++s) {
      solver.step();
      const DiskLoad& load = solver.diskLoads()[0];
      worst = std::max({worst, std::abs(load.fx), std::abs(load.fy), std::abs(load.torque)});
      disks[0].x += ux;
      disks[0].y += uy;
      solids.build(disks);
    }
    EXPECT_LT(worst, 1e-13);
    MacroscopicFields m;
    solver.computeMoments(m);
    for (std::size_t k = 0; k < m.ux.size(); ++k) {
      ASSERT_NEAR(m.ux[k], ux, 1e-13);
      ASSERT_NEAR(m.uy[k], uy, 1e-13);
    }
  }
}

TEST(ImmersedBoundary, MomentumLostByTheFluidIsWhatTheDisksReceive) {
  // Streaming in a periodic box conserves momentum and the fluid collision conserves it in
  // every cell, so the only change per step is the solid term: P(t+1) - P(t) = -sum_p F_p,
  // to round-off. Two disks (one translating, one turning, overlapping in a few cells).
  for (const auto& [op, weighting] : allVariants) {
    FluidParameters p;
    p.collision = CollisionModel::Trt;
    p.tau = 0.65;
    p.sides = periodicBox();
    Decomposition d(MPI_COMM_SELF, 50, 44, {true, true});
    FluidSolver solver(d, p);
    MacroscopicFields init;
    init.resize(50, 44);
    for (int y = 0; y < 44; ++y) {
      for (int x = 0; x < 50; ++x) {
        init.rho[init.at(x, y)] = 1.0 + 0.002 * std::sin(0.3 * x);
        init.ux[init.at(x, y)] = 0.03 * std::sin(2 * M_PI * y / 44.0);
        init.uy[init.at(x, y)] = 0.01 * std::cos(2 * M_PI * x / 50.0);
      }
    }
    solver.initialiseEquilibrium(init);
    const double m0 = mass(solver.lattice());
    SolidField solids(d, solver.lattice());
    std::vector<Disk> disks = {{15.0, 20.0, 7.2, 0.01, 0.0, 0.0},
                               {28.5, 24.0, 6.5, 0.0, 0.0, 0.004}};
    solids.build(disks);
    solver.setSolids(&solids, {op, weighting});
    double worst = 0;
    for (int s = 0; s < 200; ++s) {
      const auto before = fluidMomentum(solver.lattice());
      solver.step();
      const auto after = fluidMomentum(solver.lattice());
      double fx = 0, fy = 0;
      for (const DiskLoad& l : solver.diskLoads()) fx += l.fx, fy += l.fy;
      worst = std::max(
          {worst, std::abs(after[0] - before[0] + fx), std::abs(after[1] - before[1] + fy)});
      disks[0].x += disks[0].vx;
      solids.build(disks);
    }
    // |P| ~ 0.03 * 2200 nodes ~ 70: round-off of the node sums is ~1e-13.
    EXPECT_LT(worst, 1e-11);
    // Both solid operators add no mass to a cell: sum_i Omega_i^s = 0.
    EXPECT_NEAR(mass(solver.lattice()) / m0, 1.0, 1e-13);
  }
}

namespace {

constexpr double referenceDrag = 5.57953523384;
constexpr double referenceLift = 0.010618948146;

}  // namespace

TEST(SchaferTurek, DragConvergesToTheBenchmark) {
  const double tau = 0.6;
  const bool longRun = std::getenv("LBDEM_LONG") != nullptr;
  std::vector<int> diameters = {10, 20};
  if (longRun) diameters.push_back(40);
  for (SolidOperator op : {SolidOperator::NobleTorczynski, SolidOperator::Superposition}) {
    const char* name = op == SolidOperator::NobleTorczynski ? "Noble-Torczynski" : "superposition";
    std::vector<double> errors;
    for (int dnodes : diameters) {
      const lbdem::test::Coefficients c = lbdem::test::schaferTurek(
          dnodes, tau, CollisionModel::Bgk, op, SolidWeighting::TauDependent);
      errors.push_back(std::abs(c.drag / referenceDrag - 1.0));
      std::printf(
          "Schafer-Turek 2D-1, %s, tau = %.2f, D = %d nodes: c_D = %.5f (error %.2f %%), c_L = "
          "%.5f\n",
          name, tau, dnodes, c.drag, 100 * errors.back(), c.lift);
    }
    // Noble-Torczynski's drag falls monotonically onto the reference (6.5, 1.9, 0.65 % at 10,
    // 20, 40 nodes); the superposition operator's crosses it between 20 and 40 nodes (+0.27 %,
    // -0.27 %), so for it only the bound is checked.
    if (op == SolidOperator::NobleTorczynski) {
      for (std::size_t k = 1; k < errors.size(); ++k)
        EXPECT_LT(errors[k], errors[k - 1]) << name << ", D = " << diameters[k];
    }
    // Published PSM studies report drag within a few % at 20 nodes per diameter, 1 % at 40.
    EXPECT_LT(errors[1], 0.05) << name;
    if (errors.size() > 2) {
      EXPECT_LT(errors[2], 0.01) << name;
    }
  }
}

TEST(SchaferTurek, TrtWithTheIncompressibleEquilibriumHoldsAtLargeTau) {
  // At tau = 1 and 20 nodes the peak lattice speed is 0.25 (Ma 0.43): TRT with the standard
  // equilibrium is +33.7 % off, with He & Luo's incompressible one -0.19 % (measured; the
  // sweep over tau is test_tau_dependence's, label long). Asserted 0.5 %.
  const lbdem::test::Coefficients c =
      lbdem::test::schaferTurek(20, 1.0, CollisionModel::Trt, SolidOperator::NobleTorczynski,
                                SolidWeighting::TauDependent, EquilibriumModel::Incompressible);
  const double error = c.drag / referenceDrag - 1.0;
  std::printf(
      "Schafer-Turek 2D-1, TRT, incompressible equilibrium, tau = 1, D = 20: c_D = %.5f "
      "(error %+.2f %%)\n",
      c.drag, 100 * error);
  EXPECT_LT(std::abs(error), 0.005);
}

TEST(SquareArray, StokesDragWithinOnePercentOfSanganiAcrivos) {
  // The default suite's close drag check (the Schafer-Turek runs above allow 5 % at 20 nodes;
  // their 1 % check at 40 nodes is under the long label). Stokes flow through a square array of
  // cylinders at c = 0.1 with 20 nodes across a cylinder, NT + eq. 11, BGK, against Sangani &
  // Acrivos' dilute series (accurate to ~0.1 % at c = 0.1). Measured: +0.18 % at tau = 0.6,
  // -0.63 % at tau = 0.8 (test_tau_dependence's sweep); asserted 1 %. The drag at tau = 0.8
  // is the one that sees B: B / 1.1 in every covered cell moves it to -1.44 % (and at tau = 0.6
  // only to -0.25 %).
  for (double tau : {0.6, 0.8}) {
    const lbdem::test::ArrayDrag r = lbdem::test::squareArray(20.0, 0.1, tau);
    const double error = r.drag / r.reference - 1.0;
    std::printf(
        "Square array, c = 0.10, NT + eq. 11, BGK, tau = %.2f, D = %.2f: F/(4 pi mu U) = %.5f, "
        "Sangani-Acrivos %.5f (error %+.2f %%)\n",
        tau, r.diameter, r.drag, r.reference, 100 * error);
    EXPECT_LT(std::abs(error), 0.01) << "tau = " << tau;
    EXPECT_LT(r.balanceError, 1e-8) << "tau = " << tau;
  }
}

TEST(TaylorCouette, TorqueOnATurningDiskConverges) {
  // Inner disk of radius a turning at Omega inside a resting container of radius b = 2 a:
  // T = 4 pi mu Omega a^2 b^2 / (b^2 - a^2) per unit depth (rho = 1, mu = nu).
  // Not checked: the container's own torque. Its solid region reaches the domain edge, and the
  // B = 1 cells keep the non-equilibrium (stress) part of the populations, only reversed, so part
  // of the shear stress on the container is carried through it to the domain walls. Disks that
  // fluid surrounds (every particle of a bed) keep all of it.
  // Also known and left alone: inside a turning disk the rigid rotation's second-order streaming
  // term, (1/2) div div (rho V V) = -rho Omega^2 per step, drains mass from the interior (here
  // Omega^2 = 2.5e-7 per step at a = 10); the surface speed is kept at 0.005 so that it stays
  // small.
  const double tau = 0.8, nu = (tau - 0.5) / 3.0;
  std::vector<double> errors;
  for (int a : {5, 10, 20}) {
    const int b = 2 * a, n = 2 * b + 4;
    const double omega = 0.005 / a;
    FluidParameters p;
    p.tau = tau;
    Decomposition d(MPI_COMM_SELF, n, n, {false, false});
    FluidSolver solver(d, p);
    SolidField solids(d, solver.lattice());
    const double c = 0.5 * n;
    Disk inner{c, c, double(a), 0, 0, omega};
    Disk outer{c, c, double(b), 0, 0, 0};
    outer.container = Container::Round;
    solids.build({inner, outer});
    solver.setSolids(&solids);
    double last = 0;
    const long maxSteps = long(6.0 * b * b / nu);
    for (long s = 1; s <= maxSteps; ++s) {
      solver.step();
      if (s % 500 == 0) {
        const double t = solver.diskLoads()[0].torque;
        if (std::abs(t - last) < 1e-6 * std::abs(t)) break;
        last = t;
      }
    }
    const double exact = -4.0 * M_PI * nu * omega * a * a * b * b / double(b * b - a * a);
    const double torque = solver.diskLoads()[0].torque;
    errors.push_back(std::abs(torque / exact - 1.0));
    std::printf(
        "Taylor-Couette, tau = %.2f, a = %d nodes: torque %.6e, exact %.6e (error %.2f %%)\n", tau,
        a, torque, exact, 100 * errors.back());
  }
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[2], errors[1]);
  EXPECT_LT(errors[2], 0.01);
}
