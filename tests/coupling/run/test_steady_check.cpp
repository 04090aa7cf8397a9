// The steady-state stop (SteadyCheck) on a flow whose change per window is known. The solver's
// populations are set, before each call of afterStep(), to the equilibrium of a prescribed
// uniform field
//   u(t) = U (phi0 + a e^(-t / T) phi1),
// whose moments computeMoments() returns to round-off, so the check's residual is known at every
// window: on the mean m(t) of steps t - 1 and t,
//   R(t) = sqrt(sum w |m(t) - m(t - W)|^2 / sum w |m(t)|^2),
// and the run stops at the first whole window at which R < run.steady_tolerance. In 2D on a bare
// periodic box with the default window, and in 3D inside the column's cylindrical wall with a
// window given in seconds. (The fluid weights w = 1 - eps cancel for a uniform field.)
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "case_config.h"
#include "coupler.h"
#include "irrigation.h"
#include "lattice_setup.h"
#include "steady_check.h"

using namespace lbdem::coupling;

namespace {

const char* box2d = R"(
[domain]
dx = 1e-4
width = 2.4e-3     # 24 nodes
height = 1.6e-3    # 16 nodes
[fluid]
nu = 1e-6
tau = 0.8
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.bottom]
type = "periodic"
[boundary.top]
type = "periodic"
[run]
steady_tolerance = 1e-6
)";

const char* cylinder3d = R"(
[domain]
dimension = 3
dx = 1e-3
width = 0.014      # 14 x 14 x 8 nodes
height = 0.014
depth = 0.008
cylinder_diameter = 0.012
[fluid]
nu = 1e-6
tau = 0.8
[boundary.front]
type = "periodic"
[boundary.back]
type = "periodic"
[run]
steady_tolerance = 1e-6
steady_window = 15.0   # s: 150 steps of 0.1 s
)";

// The prescribed field: a stream phi0 along x, and a decaying transverse part phi1, both
// uniform. (The populations set are those a step streams from: the moments at a node come from
// its neighbours' populations, so only a uniform field is returned exactly.)
struct Prescribed {
  double U = 0.01, a = 0.5, T = 400.0;  // T [steps]
  std::array<double, 3> at(int, int, int, int, int nz, double t) const {
    const double decay = a * std::exp(-t / T);
    return {U * (1.0 + 0.3 * decay), U * decay, nz > 1 ? -0.7 * U * decay : 0.0};
  }
};

struct Harness {
  CaseConfig config;
  std::unique_ptr<lbdem::lbm::Decomposition> decomposition;
  std::unique_ptr<lbdem::lbm::FluidSolver> solver;
  std::unique_ptr<Coupler> coupler;
  std::unique_ptr<Irrigation> irrigation;
  std::vector<double> weight;  // 1 - eps per node

  explicit Harness(const char* text, const char* name) : config(parseCase(text, name)) {
    decomposition = makeDecomposition(config, MPI_COMM_SELF);
    solver = std::make_unique<lbdem::lbm::FluidSolver>(*decomposition, fluidParameters(config));
    coupler = std::make_unique<Coupler>(config, *solver);
    irrigation = std::make_unique<Irrigation>(config);
    const auto n = size();
    weight.assign(std::size_t(n[0]) * n[1] * n[2], 1.0);
    if (coupler->solids()) {
      weight = coupler->solids()->fractionField();
      for (double& w : weight) w = 1.0 - w;
    }
  }
  // One rank: the block is the whole domain.
  std::array<int, 3> size() const {
    return {decomposition->globalNx(), decomposition->globalNy(), decomposition->globalNz()};
  }

  void set(const Prescribed& f, double t) {
    const auto n = size();
    lbdem::lbm::MacroscopicFields m;
    m.resize(n[0], n[1], n[2]);
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          const std::size_t k = m.at(x, y, z);
          const auto u = f.at(x, y, z, n[0], n[2], t);
          m.rho[k] = 1.0;
          m.ux[k] = u[0];
          m.uy[k] = u[1];
          if (m.threeD()) m.uz[k] = u[2];
        }
    solver->initialiseEquilibrium(m);
  }

  // R at check step t, from its definition (the mean of two steps, the fluid weights).
  double expected(const Prescribed& f, long t, long window) const {
    const auto n = size();
    long double change = 0, norm = 0;
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          const std::size_t k = std::size_t(x) + std::size_t(n[0]) * (y + std::size_t(n[1]) * z);
          const auto a = f.at(x, y, z, n[0], n[2], t), b = f.at(x, y, z, n[0], n[2], t - 1);
          const auto c = f.at(x, y, z, n[0], n[2], t - window);
          const auto d = f.at(x, y, z, n[0], n[2], t - window - 1);
          for (int i = 0; i < 3; ++i) {
            const long double now = 0.5L * (a[i] + b[i]), before = 0.5L * (c[i] + d[i]);
            change += weight[k] * (now - before) * (now - before);
            norm += weight[k] * now * now;
          }
        }
    return double(std::sqrt(change / norm));
  }
};

void checkStop(const char* text, const char* name, long window) {
  Harness h(text, name);
  SteadyCheck steady(h.config, *h.solver, *h.coupler, *h.irrigation);
  ASSERT_EQ(steady.window(), window);
  const double tolerance = h.config.run.steadyTolerance;
  const Prescribed f;
  // The first window at which R falls below the tolerance. R decays as e^(-t / T): at T = 400
  // steps and a window of 150-200 steps it falls by 1.5-1.6 per window, so R at the stop is
  // between tol / 1.65 and tol and a check ten times too small or large stops windows apart.
  long expectedStop = -1;
  for (long t = 2 * window; t < 100 * window; t += window) {
    if (h.expected(f, t, window) < tolerance) {
      expectedStop = t;
      break;
    }
  }
  ASSERT_GT(expectedStop, 4 * window);
  long stop = -1;
  for (long step = 1; step <= expectedStop + 3 * window && stop < 0; ++step) {
    h.set(f, double(step));
    steady.afterStep(step);
    if (step % window == 0 && step >= 2 * window) {
      // Equilibrium populations give back their velocity to ~1e-17 of U; R is a ratio of
      // differences of order U R, so a relative 1e-6 is far above its round-off at R ~ 1e-6.
      EXPECT_NEAR(steady.residual() / h.expected(f, step, window), 1.0, 1e-6)
          << name << ", step " << step;
    }
    if (steady.converged()) stop = step;
  }
  EXPECT_EQ(stop, expectedStop) << name;
  std::printf("%s: window %ld steps, stopped at step %ld (R = %.3e < %.1e)\n", name, window, stop,
              steady.residual(), tolerance);
}

}  // namespace

TEST(SteadyCheck, StopsAtTheFirstWindowBelowTheTolerance2D) { checkStop(box2d, "box2d.toml", 200); }

TEST(SteadyCheck, StopsAtTheFirstWindowBelowTheToleranceInACylinder3D) {
  checkStop(cylinder3d, "cylinder3d.toml", 150);
}

TEST(SteadyCheck, AZeroToleranceNeverStops) {
  Harness h(box2d, "box2d.toml");
  h.config.run.steadyTolerance = 0.0;
  SteadyCheck steady(h.config, *h.solver, *h.coupler, *h.irrigation);
  const Prescribed f;
  h.set(f, 0.0);  // a field that never changes: R = 0 from the second check on
  for (long step = 1; step <= 5 * steady.window(); ++step) {
    steady.afterStep(step);
    EXPECT_FALSE(steady.converged()) << step;
  }
  EXPECT_EQ(steady.residual(), 0.0);
}

TEST(SteadyCheck, WeighsEachNodeByItsFluidFractionOnANonUniformFlow) {
  // A field that varies from node to node inside the cylinder's wall cells: the populations
  // set each step are the equilibrium of it, and the residual expected is computed here from
  // the moments the solver gives at the steps the check reads (t - 1 and t of this window and of
  // the last) and from the wall's solid fractions, so that a weight put on the wrong node or a
  // half-way field kept wrongly shows. The check keeps the half-way field as its difference from
  // the last checked one in single precision: 2^-24 of a difference of the size of the change,
  // far inside the relative 1e-6 asserted.
  Harness h(cylinder3d, "cylinder3d.toml");
  SteadyCheck steady(h.config, *h.solver, *h.coupler, *h.irrigation);
  const long window = steady.window();
  const auto n = h.size();
  auto field = [&](double t) {
    lbdem::lbm::MacroscopicFields m;
    m.resize(n[0], n[1], n[2]);
    const double decay = 0.5 * std::exp(-t / 300.0);
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          const std::size_t k = m.at(x, y, z);
          m.rho[k] = 1.0;
          m.ux[k] = 0.01 * (1.0 + 0.4 * std::sin(0.5 * x) + decay * std::cos(0.3 * y + 0.2 * z));
          m.uy[k] = 0.004 * std::cos(0.4 * x + 0.1 * z) * (1.0 + decay * std::sin(0.7 * x));
          m.uz[k] = -0.006 * decay * std::sin(0.6 * y) + 0.002 * std::cos(0.25 * x);
        }
    return m;
  };
  ASSERT_TRUE(h.coupler->solids());
  const std::vector<double> eps = h.coupler->solids()->fractionField();
  long covered = 0;
  for (double e : eps) covered += e > 0.0 && e < 1.0;
  ASSERT_GT(covered, 20);  // partly covered cells: weights between 0 and 1
  lbdem::lbm::MacroscopicFields before, now, previousMean, mean;
  for (long step = 1; step <= 4 * window; ++step) {
    h.solver->initialiseEquilibrium(field(double(step)));
    if ((step + 1) % window == 0) h.solver->computeMoments(before);
    steady.afterStep(step);
    if (step % window != 0) continue;
    h.solver->computeMoments(now);
    mean = now;
    long double change = 0, norm = 0;
    for (std::size_t k = 0; k < now.size(); ++k) {
      const double w = 1.0 - eps[k];
      const double u[3] = {0.5 * (now.ux[k] + before.ux[k]), 0.5 * (now.uy[k] + before.uy[k]),
                           0.5 * (now.uz[k] + before.uz[k])};
      const double p[3] = {previousMean.size() ? previousMean.ux[k] : 0.0,
                           previousMean.size() ? previousMean.uy[k] : 0.0,
                           previousMean.size() ? previousMean.uz[k] : 0.0};
      mean.ux[k] = u[0];
      mean.uy[k] = u[1];
      mean.uz[k] = u[2];
      for (int d = 0; d < 3; ++d) {
        change += w * (u[d] - p[d]) * (u[d] - p[d]);
        norm += w * u[d] * u[d];
      }
    }
    previousMean = mean;
    if (step < 2 * window) continue;  // the first check compares with nothing
    const double expected = double(std::sqrt(change / norm));
    EXPECT_NEAR(steady.residual() / expected, 1.0, 1e-6) << "step " << step;
  }
}
