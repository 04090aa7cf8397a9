// Single-precision populations (FluidParameters::precision = Precision::Single, lbm/precision.h)
// against the same cases in double, their accuracy (issue 37): the convergence studies of the
// double tests and the drag on a cubic array. What the rounding does to conservation, to one
// step, to restarts and to decompositions: test_single_precision_rounding.cpp.
//
//
// Where the rounding sits. Each step stores every population as v = f_i - w_i rounded to the
// nearest float: an error e with |e| <= 2^-24 |v| (half a unit in the last place of a 24-bit
// significand), unbiased; in these flows v ~ w_i (drho + 3 c_i . u) is 1e-2 or less. What that
// does:
//   - to one step: nothing more (SinglePrecisionStep: the update is the double one, rounded
//     once; the side conditions that compute what they put beside the block round once more);
//   - to a steady flow: the rounding of a settled flow is the same at every step, and the run
//     settles on a fixed point of the rounded update, off the double steady state by up to the
//     rounding of a step times the relaxation time, 2^-24 / lambda of the flow (roundingFloor).
//     In diffusive scaling that grows as N^2 while the discretisation error falls as N^-2: far
//     below it in the square duct, the Zou-He channel and the drag on a cubic array at the
//     double tests' resolutions (the single errors are the double ones within 1e-3 relative or
//     less, K within 2e-6 percentage points), but a third of it in the body-force channel at 64
//     nodes, whose slowest mode is the slowest of all (SinglePrecisionConvergence);
//   - to what the update conserves (mass; momentum up to the solid terms and the body force):
//     the rounding alone, the sum of the N Q roundings of every step, bounded by 2^-24 sum |v|
//     and, unbiased, within a few rms of a random walk (a flow that changes) or of a sum of
//     per-step rms (a settled flow, rounding alike at every step);
//   - to restarts and decompositions: nothing. The stored floats are exact as doubles (a
//     checkpoint restores them bit for bit) and the halo copies floats, so two ranks give the
//     bits of one.
// The convergence studies use the setups of the double tests (flow_benchmarks.h,
// drag_benchmarks.h, with their precision argument) and the same resolutions.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drag_benchmarks.h"
#include "flow_benchmarks.h"
#include "fluid_solver.h"
#include "lattice_test_support.h"
#include "solid_field.h"

using namespace lbdem::lbm;
using namespace lbdem::test;

namespace {

// What single precision can add to a steady flow's error. The rounding of a step (at most
// 2^-24 of each population's departure from rest) is, once the flow has settled, the same at
// every step: the run stops at a fixed point of the rounded update (or near one), which is off
// the double run's steady state by that rounding accumulated over the relaxation, the rounding
// of one step divided by the slowest decay rate lambda of the flow. So the single flow differs
// from the double one by at most ~2^-24 / lambda of itself (when all of the roundings push the
// slowest mode the same way; they mostly cancel, and the measured differences are 3 to 250
// times less), and the L2 error against the analytic flow by as much. In diffusive scaling that
// grows as N^2 while the discretisation error falls as N^-2.
double roundingFloor(double lambda) { return kHalfUlp / lambda; }

// The errors of one study at each size in both precisions: prints them, their orders and the
// floor, and checks that the single error is the double one within the floor, and the single
// order within the double test's bounds [minOrder, maxOrder], widened by what the floor can do
// to the two errors (nothing, where it is small against them).
void checkStudy(const char* name, const std::vector<int>& sizes,
                const std::function<double(int, Precision)>& error,
                const std::function<double(int)>& slowestRate, double minOrder, double maxOrder) {
  std::vector<double> d, s, floor;
  for (int n : sizes) {
    d.push_back(error(n, Precision::Double));
    s.push_back(error(n, Precision::Single));
    floor.push_back(roundingFloor(slowestRate(n)));
  }
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    std::printf(
        "%s, %d nodes: L2 error double %.6e single %.6e (single / double - 1 = %+.2e; "
        "|single - double| %.2e, %.3f of the rounding floor %.2e)",
        name, sizes[k], d[k], s[k], s[k] / d[k] - 1.0, std::abs(s[k] - d[k]),
        std::abs(s[k] - d[k]) / floor[k], floor[k]);
    if (k) {
      std::printf(", orders double %.4f single %.4f", order(d[k - 1], d[k]), order(s[k - 1], s[k]));
    }
    std::printf("\n");
  }
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    EXPECT_LE(std::abs(s[k] - d[k]), floor[k]) << name << ", " << sizes[k] << " nodes";
    if (!k) continue;
    const double coarse = floor[k - 1] / d[k - 1], fine = floor[k] / d[k];
    const double low = coarse < 1 ? minOrder - std::log2((1 + fine) / (1 - coarse)) : -1e9;
    const double high = fine < 1 ? maxOrder + std::log2((1 + coarse) / (1 - fine)) : 1e9;
    const double o = order(s[k - 1], s[k]);
    EXPECT_GE(o, low) << name << ", " << sizes[k] << " nodes";
    EXPECT_LE(o, high) << name << ", " << sizes[k] << " nodes";
    if (std::abs(low - minOrder) > 0.01 || std::abs(high - maxOrder) > 0.01)
      std::printf(
          "  %s, order to %d nodes: the floor widens the double bounds [%.2f, %.2f] to "
          "[%.2f, %.2f]\n",
          name, sizes[k], minOrder, std::min(maxOrder, 99.0), low, std::min(high, 99.0));
  }
}

// The slowest decay rates: the channel's first mode across, nu pi^2 / H^2; the square duct's,
// 2 nu pi^2 / n^2; the pressure-driven channel's, its flow rate along the channel between the
// two density columns, an acoustic mode damped at half the rate across, nu pi^2 / (2 H^2).
double channelRate(int ny, double tau) { return (tau - 0.5) / 3.0 * kPi * kPi / (double(ny) * ny); }

}  // namespace

TEST(SinglePrecisionConvergence, BodyForcePoiseuilleKeepsSecondOrder) {
  // test_channel_flows' study: BGK, tau 0.8, 16, 32, 64 nodes, order 2 +- 0.1. The floor is
  // 1.5e-5, 6.2e-5, 2.5e-4 here: 0.5 %, 9 % and 140 % of the error; so the order to 32 nodes is
  // kept, and the one to 64 need not be (measured: single some 30 % above double at 64 nodes,
  // order 1.65; at 128 nodes the single error, 2.6e-4 measured, is 6 times the double one: in
  // this channel single precision stops converging between 64 and 128 nodes).
  const double tau = 0.8;
  checkStudy(
      "BGK body-force Poiseuille", {16, 32, 64},
      [&](int n, Precision p) { return bodyForcePoiseuilleError(n, CollisionModel::Bgk, tau, p); },
      [&](int n) { return channelRate(n, tau); }, 1.9, 2.1);
}

TEST(SinglePrecisionConvergence, RoundingFloorOfTheExactChannel) {
  // TRT with Lambda = 3/16 carries the body-force Poiseuille parabola exactly (1e-12 in double,
  // test_channel_flows): in single precision its error is the rounding floor alone, measured
  // here against the bound above at tau 0.8 (nu 0.1) and 0.6 (nu 1/30).
  for (double tau : {0.8, 0.6}) {
    std::vector<double> e;
    for (int n : {16, 32, 64}) {
      e.push_back(bodyForcePoiseuilleError(n, CollisionModel::Trt, tau, Precision::Single));
      const double floor = roundingFloor(channelRate(n, tau));
      std::printf(
          "TRT (exact) body-force Poiseuille in single, tau %.2f, %d nodes: L2 error %.3e "
          "(%.3f of the rounding floor %.2e)",
          tau, n, e.back(), e.back() / floor, floor);
      if (e.size() > 1) std::printf(", grows as N^%.2f", -order(e[e.size() - 2], e.back()));
      std::printf("\n");
      EXPECT_LE(e.back(), floor) << "tau " << tau << ", " << n << " nodes";
    }
  }
}

TEST(SinglePrecisionConvergence, BodyForceDuctKeepsSecondOrder) {
  // test_duct_flows' study: BGK, tau 0.8, 6, 12, 24 nodes across, order above 1.8. The floor
  // stays below 1.1 % of the error.
  const double tau = 0.8;
  checkStudy(
      "BGK body-force square duct", {6, 12, 24},
      [&](int n, Precision p) { return bodyForceDuctError(n, CollisionModel::Bgk, tau, p); },
      [&](int n) { return 2.0 * channelRate(n, tau); }, 1.8, 1e9);
}

TEST(SinglePrecisionConvergence, ZouHePressurePoiseuilleKeepsSecondOrder) {
  // test_channel_flows' study: BGK, tau 0.8, Zou-He density columns, 8, 16, 32 nodes, order
  // above 1.8. The floor stays below 16 % of the error.
  const double tau = 0.8;
  checkStudy(
      "BGK Zou-He pressure Poiseuille", {8, 16, 32},
      [&](int n, Precision p) { return pressurePoiseuilleError(n, tau, p); },
      [&](int n) { return 0.5 * channelRate(n, tau); }, 1.8, 1e9);
}

namespace {

// Zick & Homsy's simple cubic array at c = 0.216 on n nodes, TRT and Noble-Torczynski, tau 0.8
// (test_spheres' case), in both precisions: the K of each and their difference in percentage
// points of the reference, 7.442.
double zickHomsyDifference(int n) {
  const double reference = 7.442, c = 0.216, tau = 0.8;
  CubicArray r[2];
  for (Precision p : {Precision::Double, Precision::Single}) {
    r[p == Precision::Single] =
        cubicArrayDrag(n, c, tau, CollisionModel::Trt, SolidOperator::NobleTorczynski,
                       SolidWeighting::TauDependent, EquilibriumModel::Compressible, p);
    const CubicArray& a = r[p == Precision::Single];
    std::printf(
        "cubic array c = %.3f, NT, n = %d, %s: K = %.6f (Zick-Homsy %.3f, %+.4f %%), force "
        "balance %+.2e, %ld steps\n",
        c, n, precisionName(p).data(), a.k, reference, 100 * (a.k / reference - 1), a.balanceError,
        a.steps);
    EXPECT_LT(std::abs(a.balanceError), 1e-4) << precisionName(p);
  }
  const double points = 100 * (r[1].k - r[0].k) / reference;
  std::printf("  single - double: %+.2e percentage points\n", points);
  return points;
}

}  // namespace

TEST(SinglePrecisionDrag, ZickHomsyMatchesDouble) {
  // The target: single K within 0.05 percentage points of double at 32 nodes (and at
  // 16). The floor of a periodic cube, whose slowest mode decays at nu (2 pi / n)^2, is
  // 2^-24 n^2 / (4 pi^2 nu) = 1.5e-5 of the flow at 32 nodes, 0.0015 points of K; the
  // discretisation error is 3 % (32 nodes) and 11 % (16).
  for (int n : {16, 32}) EXPECT_LT(std::abs(zickHomsyDifference(n)), 0.05) << n << " nodes";
}
