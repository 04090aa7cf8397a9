// How the drag of the 2D immersed boundary (partially saturated cells, Noble & Torczynski 1998,
// B of paper eq. 11) depends on the relaxation time tau, which users pick for speed:
//   - the Schafer & Turek (1996) benchmark 2D-1, a cylinder at Re = 20 in a channel, reference
//     c_D = 5.57953523384 (John 2004). At fixed Re and diameter D the lattice velocity is
//     U_m = 30 nu / D = 10 (tau - 1/2) / D, so tau also sets the Mach number: the runs here keep
//     U_m <= 0.1 (Ma = sqrt(3) U_m <= 0.17). At 20 nodes per diameter the error grows with tau
//     (+1.5, +1.9, +4.4 % at tau 0.55, 0.6, 0.7), and at each tau it falls with resolution.
//   - Stokes flow through a square array of cylinders (one disk in a periodic box, Re = 0.1,
//     so that Mach and inertia play no part), driven by a body force g on every node, against
//     the dilute series of Sangani & Acrivos (1982),
//       F / (4 pi mu U) = 1 / (-ln(c)/2 - 0.738 + c - 0.887 c^2 + 2.038 c^3),
//     c the solid fraction and U the superficial (box-averaged) velocity. F is the total force
//     on a cylinder, the mean pressure gradient on its volume included, which in steady state
//     is g times the box area. The force lbdem reports (the solid term's momentum) leaves that
//     part out: it balances the body force on the fluid part of the box, g (A - sum B), to
//     ~1e-9 in steady state, because the body force acts on the fluid fraction (1 - B) of each
//     cell.
//   - Stokes flow through a simple cubic array of spheres (3D, D3Q19, one sphere in a periodic
//     cube of n nodes, u ~ 1e-6), K = F / (6 pi mu a U) against Zick & Homsy (1982), Table 2,
//     with U the superficial velocity and F = reported force + g 4/3 pi a^3 (the 3D study's
//     first tables; test_spheres.cpp takes F = g n^3, 1-4.5 points lower with eq. 11).
// The numbers are from the studies in docs/verification.md ("Accuracy across tau (2D)" and
// "(3D)"). Long label: 3 min 55 s on one thread (Release, a shared 2-core machine), 3 of them
// the cylinder; in a later run 54 s in all, of which 31 s the cylinder, 12 s the square array
// and 11 s the 3D array.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "drag_benchmarks.h"
#include "fluid_solver.h"
#include "solid_field.h"

using namespace lbdem::lbm;

namespace {

constexpr double referenceDrag = 5.57953523384;  // John (2004)

}  // namespace

TEST(TauDependence, CylinderDragErrorGrowsWithTauAndFallsWithResolution) {
  // Noble-Torczynski operator, eq. 11, BGK. Measured (D = 10 / 20 nodes): tau 0.55 +4.16 /
  // +1.47 %, tau 0.6 +6.52 / +1.92 %, tau 0.7 (D = 20 only: U_m would be 0.2 at D = 10)
  // +4.40 %. At fixed Re and D the growth with tau is the Mach number's (U_m grows as
  // tau - 1/2): with an incompressible equilibrium the same runs' error falls with tau, as the
  // drag on the Stokes array below does.
  const std::vector<double> taus = {0.55, 0.6, 0.7};
  std::vector<double> coarse, fine;
  for (double tau : taus) {
    for (int diameter : {10, 20}) {
      const double uMax = 10.0 * (tau - 0.5) / diameter;
      if (uMax > 0.1 + 1e-12) continue;
      const double cd =
          lbdem::test::schaferTurek(diameter, tau, CollisionModel::Bgk,
                                    SolidOperator::NobleTorczynski, SolidWeighting::TauDependent)
              .drag;
      const double error = cd / referenceDrag - 1.0;
      (diameter == 10 ? coarse : fine).push_back(error);
      std::printf(
          "Schafer-Turek 2D-1, NT + eq. 11, BGK, tau = %.2f, D = %d, U_m = %.3f (Ma %.3f): c_D = "
          "%.5f (error %+.2f %%)\n",
          tau, diameter, uMax, std::sqrt(3.0) * uMax, cd, 100 * error);
    }
  }
  ASSERT_EQ(coarse.size(), 2u);
  ASSERT_EQ(fine.size(), 3u);
  // Positive errors that grow with tau at 20 nodes: measured steps of 0.45 and 2.5 points,
  // asserted 0.2 (the converged c_D is repeatable to ~1e-6).
  for (std::size_t k = 0; k < fine.size(); ++k) {
    EXPECT_GT(fine[k], 0.0) << "tau = " << taus[k];
    if (k > 0) {
      EXPECT_GT(fine[k], fine[k - 1] + 0.002) << "tau = " << taus[k];
    }
  }
  // Halving the grid spacing cuts the error 2.8 to 3.4 times (measured); asserted 2.
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    EXPECT_LT(fine[k], 0.5 * coarse[k]) << "tau = " << taus[k];
  }
  // Bounds of 1.5 times the measured errors at 20 nodes.
  EXPECT_LT(fine[0], 0.022);
  EXPECT_LT(fine[1], 0.029);
  EXPECT_LT(fine[2], 0.066);
}

TEST(TauDependence, CylinderDragOfTrtWithTheIncompressibleEquilibriumIsWithinOnePercent) {
  // The variant to use where tau is large: TRT (Lambda = 3/16) with He & Luo's incompressible
  // equilibrium, which removes the Mach-number part of the error above. Measured at D = 20:
  //   tau   0.55   0.6    0.7    0.8    0.9    1.0
  //   %    +0.24  +0.19  +0.08  -0.01  -0.11  -0.19
  // against +0.46 ... +33.7 % for TRT with the standard equilibrium (docs/verification.md).
  // Asserted: within 0.5 % at every tau (the target is 1 %).
  for (double tau : {0.55, 0.6, 0.7, 0.8, 0.9, 1.0}) {
    const int diameter = 20;
    const double cd = lbdem::test::schaferTurek(
                          diameter, tau, CollisionModel::Trt, SolidOperator::NobleTorczynski,
                          SolidWeighting::TauDependent, EquilibriumModel::Incompressible)
                          .drag;
    const double error = cd / referenceDrag - 1.0;
    std::printf(
        "Schafer-Turek 2D-1, NT + eq. 11, TRT, incompressible equilibrium, tau = %.2f, D = %d: "
        "c_D = %.5f (error %+.2f %%)\n",
        tau, diameter, cd, 100 * error);
    EXPECT_LT(std::abs(error), 0.005) << "tau = " << tau;
  }
}

TEST(TauDependence, SquareArrayDragFallsWithTau) {
  // c = 0.1, where the series is accurate to ~0.1 % (its next term ~ c^4 against a
  // denominator of 0.51). Measured errors (D = 10 / 20 nodes), NT + eq. 11, BGK:
  //   tau   0.55   0.6    0.7    0.8    0.9    1.0
  //   D 10 +0.33  -0.36  -1.59  -2.76  -3.93  -5.13 %
  //   D 20 +0.45  +0.18  -0.26  -0.63  -0.99  -1.37 %
  // sum B grows with tau (0.0915 to 0.0966 of the box at 20 nodes, against c = 0.1), yet the
  // drag falls: at larger tau more flow passes through the covered cells. It falls by 1.2
  // points per 0.1 of tau at 10 nodes and 0.37 at 20.
  const double c = 0.1;
  const std::vector<double> taus = {0.55, 0.6, 0.7, 0.8, 0.9, 1.0};
  std::vector<double> coarse, fine;
  for (double tau : taus) {
    for (double diameter : {10.0, 20.0}) {
      const lbdem::test::ArrayDrag r = lbdem::test::squareArray(diameter, c, tau);
      const double error = r.drag / r.reference - 1.0;
      (diameter < 15 ? coarse : fine).push_back(error);
      std::printf(
          "Square array, c = %.2f, NT + eq. 11, BGK, tau = %.2f, D = %.2f: F/(4 pi mu U) = %.5f, "
          "Sangani-Acrivos %.5f (error %+.2f %%), force balance %.1e\n",
          c, tau, r.diameter, r.drag, r.reference, 100 * error, r.balanceError);
      // The reported force is the body force on the fluid part of the box: measured to <= 1.6e-9
      // (what is left of the approach to the steady state), asserted 1e-8.
      EXPECT_LT(r.balanceError, 1e-8) << "tau = " << tau;
    }
  }
  for (std::size_t k = 0; k < taus.size(); ++k) {
    // Bounds: the worst measured error at each resolution (5.1 and 1.4 %) plus ~1/4.
    EXPECT_LT(std::abs(coarse[k]), 0.065) << "tau = " << taus[k];
    EXPECT_LT(std::abs(fine[k]), 0.018) << "tau = " << taus[k];
    // Monotone fall with tau: measured steps >= 0.27 points (D = 20), asserted 0.1.
    if (k > 0) {
      EXPECT_LT(coarse[k], coarse[k - 1] - 0.001) << "tau = " << taus[k];
      EXPECT_LT(fine[k], fine[k - 1] - 0.001) << "tau = " << taus[k];
    }
    // From tau 0.7 on the error falls with resolution (3 to 6 times at 2 x the nodes); below
    // it both are under 0.5 % and cross.
    if (taus[k] >= 0.7 - 1e-12) {
      EXPECT_LT(std::abs(fine[k]), 0.5 * std::abs(coarse[k])) << "tau = " << taus[k];
    }
  }
}

TEST(TauDependence, CubicArrayDragFallsWithTauIn3D) {
  // Spheres of a simple cubic array at c = 0.216 against Zick & Homsy (1982), Table 2,
  // K = 7.442. Measured errors (n = 16 / 32 nodes, a = 5.96 / 11.91), NT + eq. 11, BGK:
  //   tau   0.55   0.6    0.7    0.8    0.9    1.0
  //   n 16 +2.65  +0.37  -3.45  -6.90  -10.20 -13.43 %
  //   n 32 +2.90  +1.84  +0.28  -1.00  -2.21  -3.41 %
  // As on the 2D array, the drag falls as tau grows (3.4 points per 0.1 of tau at 16 nodes,
  // 1.3 at 32), although sum B grows towards c (0.177 to 0.196 of the box at 16 nodes, 0.196 to
  // 0.206 at 32, tau 0.6 to 1.0). From tau 0.8 on the error falls 3.9 to 6.9 times from 16 to 32
  // nodes; at small tau it does not fall (+2.7 / +3.2 / +2.9 % at tau 0.55 and 16 / 24 / 32).
  // 11 s on one thread.
  const double c = 0.216, reference = 7.442;
  const std::vector<double> taus = {0.6, 0.8, 1.0};
  std::vector<double> coarse, fine;
  for (double tau : taus) {
    for (int n : {16, 32}) {
      // K with F = reported force + g 4/3 pi a^3, the study's first tables.
      const lbdem::test::CubicArray r =
          lbdem::test::cubicArrayDrag(n, c, tau, CollisionModel::Bgk,
                                      SolidOperator::NobleTorczynski, SolidWeighting::TauDependent);
      const double error = r.kWithVolume / reference - 1.0;
      (n == 16 ? coarse : fine).push_back(error);
      std::printf(
          "Cubic array, c = %.3f, NT + eq. 11, BGK, tau = %.2f, n = %d: K = %.5f, Zick-Homsy %.3f "
          "(error %+.2f %%), force balance %.1e\n",
          c, tau, n, r.kWithVolume, reference, 100 * error, r.balanceError);
      // The reported force is the body force on the fluid part of the box: measured to
      // <= 2.2e-5, what the 1e-6 stop leaves of the transient (8e-9 with a 1e-10 stop),
      // asserted 1e-4.
      EXPECT_LT(std::abs(r.balanceError), 1e-4) << "tau = " << tau << ", n = " << n;
    }
  }
  // Bounds of 1.5 times the measured errors at 32 nodes, and 1.25 times the worst at 16.
  const std::vector<double> fineBounds = {0.028, 0.015, 0.052};
  for (std::size_t k = 0; k < taus.size(); ++k) {
    EXPECT_LT(std::abs(coarse[k]), 0.17) << "tau = " << taus[k];
    EXPECT_LT(std::abs(fine[k]), fineBounds[k]) << "tau = " << taus[k];
    // Monotone fall with tau: measured steps >= 6.5 (n = 16) and 2.4 points (n = 32) per 0.2
    // of tau, asserted 1.
    if (k > 0) {
      EXPECT_LT(coarse[k], coarse[k - 1] - 0.01) << "tau = " << taus[k];
      EXPECT_LT(fine[k], fine[k - 1] - 0.01) << "tau = " << taus[k];
    }
    // From tau 0.8 on the error falls with resolution: 6.9 and 3.9 times at 2 x the nodes
    // (measured), asserted 2.
    if (taus[k] >= 0.8 - 1e-12) {
      EXPECT_LT(std::abs(fine[k]), 0.5 * std::abs(coarse[k])) << "tau = " << taus[k];
    }
  }
}
