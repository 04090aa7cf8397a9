// Single-precision populations (FluidParameters::precision = Precision::Single): what the
// rounding of the stored deviations does to what the update conserves (mass; momentum given to
// disks and spheres), to one step against the double step, to a checkpoint's restart and to a
// decomposition over ranks (issue 37). Their accuracy against the double tests' flows:
// test_single_precision.cpp, whose head says where the rounding sits.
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

#include "flow_benchmarks.h"
#include "fluid_solver.h"
#include "lattice_test_support.h"
#include "solid_field.h"

using namespace lbdem::lbm;
using namespace lbdem::test;

namespace {

// The rounding's budget of a run: each step's stored deviations v, weighted (1 for mass,
// c_i,k for momentum along k), as sum |v| (what the roundings' sum cannot exceed) and sum v^2
// (the variance of that sum where the roundings are independent and unbiased: each uniform
// within +- half a unit, at most 2^-24 |v|, so of variance at most (2^-24 v)^2 / 3). Over
// several steps: `random`, the rms where every rounding of every step is independent (a flow
// that changes), and `coherent`, the sum of each step's rms, where a step's roundings are
// independent but repeat from step to step (a settled flow rounds the same way at every step).
struct RoundingBudget {
  double hard = 0, randomVariance = 0, coherent = 0, step = 0;
  void add(double weighted) {
    hard += kHalfUlp * std::abs(weighted);
    step += kHalfUlp * kHalfUlp * weighted * weighted / 3.0;
  }
  void endStep() {
    randomVariance += step;
    coherent += std::sqrt(step);
    step = 0;
  }
  double random() const { return std::sqrt(randomVariance); }
};

// The stored state of the local block, one vector per direction (population(i, ...)): in single
// precision f_i - w_i, exact.
std::vector<std::vector<double>> storedState(const FluidSolver& solver) {
  const Box& b = solver.decomposition().local();
  std::vector<std::vector<double>> f(solver.velocities(),
                                     std::vector<double>(std::size_t(b.cells())));
  for (int i = 0; i < solver.velocities(); ++i) solver.population(i, f[i].data());
  return f;
}

// Runs `steps` steps and checks the mass change against the rounding's budget.
void checkMassDrift(FluidSolver& solver, int steps, const char* what) {
  const double m0 = solver.totalMass();
  RoundingBudget budget;
  for (int s = 0; s < steps; ++s) {
    solver.step();
    for (const auto& direction : storedState(solver))
      for (double v : direction) budget.add(v);
    budget.endStep();
  }
  const double change = solver.totalMass() - m0;
  std::printf(
      "%s, %d steps: relative mass change %+.3e; rounding bound %.3e, rms random %.3e "
      "coherent %.3e (change %.2f and %.3f of them)\n",
      what, steps, change / m0, budget.hard / m0, budget.random() / m0, budget.coherent / m0,
      std::abs(change) / budget.random(), std::abs(change) / budget.coherent);
  // The sum of the roundings cannot exceed their bound. Unbiased, they stay within a few rms:
  // of the random walk while the flow changes (the 2D boxes: 0.3 to 1.8 measured), and of the
  // coherent sum once it has settled (the 3D boxes, a lid-driven steady flow and a uniformly
  // accelerated one: 6 to 40 random rms measured, 0.1 to 0.9 coherent ones). 6 coherent rms,
  // each rounding taken at its largest (2^-24 |v|, up to twice the actual half unit): a bias (a
  // rounding toward zero, a lost population) would grow as the steps times the N Q roundings
  // of a step, not as their square root.
  EXPECT_LE(std::abs(change), budget.hard) << what;
  EXPECT_LT(std::abs(change), 6.0 * budget.coherent) << what;
}

}  // namespace

TEST(SinglePrecisionMass, PeriodicAndClosedBoxes) {
  // test_conservation's boxes (40 x 30, tau 0.7, 2000 steps; periodic, and closed by resting
  // walls) with BGK and TRT, and test_lattice3d's 12 x 10 x 8 boxes (periodic and forced;
  // closed, with a moving lid and a moving front wall) over 2000 steps.
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    const std::string name = model == CollisionModel::Bgk ? "BGK" : "TRT";
    for (bool periodic : {true, false}) {
      FluidParameters p;
      p.collision = model;
      p.tau = 0.7;
      if (periodic) p.sides = periodicSides();
      p.precision = Precision::Single;
      Decomposition d(MPI_COMM_SELF, 40, 30, {periodic, periodic});
      FluidSolver solver(d, p);
      solver.initialiseEquilibrium(perturbedState(40, 30));
      checkMassDrift(
          solver, 2000,
          ("2D " + std::string(periodic ? "periodic" : "closed") + " box, " + name).c_str());
    }
    for (bool periodic : {true, false}) {
      FluidParameters p;
      p.collision = model;
      p.tau = periodic ? 0.7 : 0.65;
      p.precision = Precision::Single;
      if (periodic) {
        p.force = {1e-5, -2e-5, 3e-5};
        p.sides = periodicSides();
      } else {
        p.force = {2e-5, -1e-5, 1e-5};
        p.sides[int(Side::Top)].velocity = {0.05, 0.0, 0.03};
        p.sides[int(Side::Front)].velocity = {-0.02, 0.04, 0.0};
      }
      Decomposition d(MPI_COMM_SELF, {12, 10, 8}, {periodic, periodic, periodic});
      FluidSolver solver(d, p);
      solver.initialiseEquilibrium(wavyStart(d));
      checkMassDrift(solver, 2000,
                     ("3D " + std::string(periodic ? "periodic forced" : "closed, moving walls") +
                      " box, " + name)
                         .c_str());
    }
  }
}

namespace {

// Momentum and mass of the stored state: sum_i c_i sum_x v (the w_i carry none) and the rest
// mass plus sum v; with their roundings added to the budgets.
struct Moments {
  std::array<double, 3> momentum{0, 0, 0};
  double mass = 0;
};
Moments storedMoments(const FluidSolver& solver, RoundingBudget* momentumBudget,
                      RoundingBudget* massBudget) {
  Moments m;
  const auto f = storedState(solver);
  for (int i = 0; i < solver.velocities(); ++i) {
    const std::array<int, 3>& c = solver.dimension() == 3 ? D3Q19::c[i] : D2Q9::c[i];
    for (double v : f[i]) {
      for (int k = 0; k < 3; ++k) {
        m.momentum[k] += c[k] * v;
        if (momentumBudget) momentumBudget[k].add(c[k] * v);
      }
      m.mass += v;
      if (massBudget) massBudget->add(v);
    }
  }
  if (massBudget) massBudget->endStep();
  for (int i = 0; i < solver.velocities(); ++i)
    m.mass += (solver.dimension() == 3 ? D3Q19::w[i] : D2Q9::w[i]) * double(f[i].size());
  return m;
}

// The solid terms' momentum exchange in single precision: two particles (one translating, one
// turning) that overlap in a few cells, in a periodic box, with a body force. Each step
// P(t+1) - P(t) + sum_p F_p - g sum (1 - B) is what the stored populations' rounding leaves
// (double: 1e-12 in test_spheres and test_immersed_boundary); checked step by step against
// that step's rounding budget, and the mass over the run against its budget.
void checkMomentumExchange(const Decomposition& d, FluidParameters p, std::vector<Disk> particles,
                           const MacroscopicFields& init, int steps) {
  const int dimension = d.dimension();
  const auto variants = {
      std::pair{SolidOperator::NobleTorczynski, SolidWeighting::TauDependent},
      std::pair{SolidOperator::NobleTorczynski, SolidWeighting::Fraction},
      std::pair{SolidOperator::Superposition, SolidWeighting::TauDependent},
      std::pair{SolidOperator::Superposition, SolidWeighting::Fraction},
  };
  for (const auto& [op, weighting] : variants) {
    p.precision = Precision::Single;
    FluidSolver solver(d, p);
    solver.initialiseEquilibrium(init);
    SolidField solids(d, solver.layout());
    std::vector<Disk> moving = particles;
    solids.build(moving);
    solver.setSolids(&solids, {op, weighting});
    RoundingBudget massBudget;
    const double m0 = storedMoments(solver, nullptr, nullptr).mass;
    double worstRatio = 0, worst = 0, worstSigma = 0;
    for (int step = 0; step < steps; ++step) {
      double fluidPart = double(d.globalCells());
      for (const SolidField::Cell& cell : solids.cells())
        fluidPart -= solidWeight(weighting, cell.eps, p.tau);
      const Moments before = storedMoments(solver, nullptr, nullptr);
      solver.step();
      RoundingBudget budget[3];
      const Moments after = storedMoments(solver, budget, &massBudget);
      for (RoundingBudget& b : budget) b.endStep();
      std::array<double, 3> f{0, 0, 0};
      for (const DiskLoad& l : solver.diskLoads()) f[0] += l.fx, f[1] += l.fy, f[2] += l.fz;
      for (int k = 0; k < dimension; ++k) {
        const double imbalance =
            after.momentum[k] - before.momentum[k] + f[k] - fluidPart * p.force[k];
        EXPECT_LE(std::abs(imbalance), budget[k].hard) << "step " << step << ", axis " << k;
        if (std::abs(imbalance) / budget[k].random() > worstRatio) {
          worstRatio = std::abs(imbalance) / budget[k].random();
          worst = imbalance;
          worstSigma = budget[k].random();
        }
      }
      moving[0].x += moving[0].vx;
      solids.build(moving);
    }
    const double massChange = storedMoments(solver, nullptr, nullptr).mass - m0;
    std::printf(
        "%dD, %s, %s weighting: worst momentum imbalance %+.3e (%.2f rms of its step's rounding, "
        "%.3e); relative mass change %+.3e (%.2f random rms, %.3f coherent; bound %.3e)\n",
        dimension, op == SolidOperator::NobleTorczynski ? "NT" : "superposition",
        weighting == SolidWeighting::TauDependent ? "tau-dependent" : "fraction", worst, worstRatio,
        worstSigma, massChange / m0, std::abs(massChange) / massBudget.random(),
        std::abs(massChange) / massBudget.coherent, massBudget.hard / m0);
    // A step's imbalance is the sum of that step's N Q roundings, independent and unbiased:
    // within 6 rms (each rounding taken at its largest, so some 8 to 12 standard deviations) at
    // each of the steps and axes (200 x 2 or 80 x 3 of them; measured 2 to 3). The mass as in
    // checkMassDrift.
    EXPECT_LT(worstRatio, 6.0);
    EXPECT_LE(std::abs(massChange), massBudget.hard);
    EXPECT_LT(std::abs(massChange), 6.0 * massBudget.coherent);
  }
}

}  // namespace

TEST(SinglePrecisionMomentum, DisksGiveWhatTheFluidLoses) {
  // test_immersed_boundary's case: 50 x 44, TRT tau 0.65, a translating and a turning disk.
  const int nx = 50, ny = 44;
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = 0.65;
  p.sides = periodicSides();
  p.force = {1e-5, -2e-5, 0.0};
  Decomposition d(MPI_COMM_SELF, nx, ny, {true, true});
  MacroscopicFields init;
  init.resize(nx, ny);
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      init.rho[init.at(x, y)] = 1.0 + 0.002 * std::sin(0.3 * x);
      init.ux[init.at(x, y)] = 0.03 * std::sin(2 * kPi * y / ny);
      init.uy[init.at(x, y)] = 0.01 * std::cos(2 * kPi * x / nx);
    }
  }
  checkMomentumExchange(
      d, p, {{15.0, 20.0, 7.2, 0.01, 0.0, 0.0}, {28.5, 24.0, 6.5, 0.0, 0.0, 0.004}}, init, 200);
}

TEST(SinglePrecisionMomentum, SpheresGiveWhatTheFluidLoses) {
  // test_spheres' case: 26 x 24 x 22, TRT tau 0.65, a translating sphere and one turning about
  // a tilted axis, under a body force.
  const int n[3] = {26, 24, 22};
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = 0.65;
  p.sides = periodicSides();
  p.force = {1e-5, 2e-5, -1e-5};
  Decomposition d(MPI_COMM_SELF, {n[0], n[1], n[2]}, {true, true, true});
  const MacroscopicFields init = spheresCaseStart(n);
  Disk a = sphere(8.0, 11.0, 10.0, 5.2), b = sphere(16.9, 12.5, 11.0, 4.5);
  a.vx = 0.01;
  b.omegaX = 0.002;
  b.omegaY = -0.001;
  b.omega = 0.003;
  checkMomentumExchange(d, p, {a, b}, init, 80);
}

namespace {

// The cases of the restart and decomposition tests: side conditions of every kind (a parabolic
// Zou-He inlet, a Zou-He outlet, a resting and a moving wall, periodic sides), a body force, TRT,
// and a particle (a disk, a sphere) on the lattice, turning.
FluidParameters restartCase(int dimension) {
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = 0.7;
  p.precision = Precision::Single;
  p.force = {1e-5, -2e-5, dimension == 3 ? 1e-5 : 0.0};
  p.sides[int(Side::Left)].type = BoundaryType::Velocity;
  p.sides[int(Side::Left)].velocity = {0.02, 0.0, 0.0};
  p.sides[int(Side::Left)].profile = Profile::Parabolic;
  p.sides[int(Side::Right)].type = BoundaryType::Pressure;
  p.sides[int(Side::Right)].density = 0.999;
  p.sides[int(Side::Top)].velocity = {0.03, 0.0, dimension == 3 ? 0.01 : 0.0};
  if (dimension == 3) {
    p.sides[int(Side::Back)].type = BoundaryType::Periodic;
    p.sides[int(Side::Front)].type = BoundaryType::Periodic;
  }
  return p;
}

std::unique_ptr<Decomposition> restartDecomposition(MPI_Comm comm, int dimension,
                                                    std::array<int, 3> grid) {
  if (dimension == 3) {
    return std::make_unique<Decomposition>(comm, std::array<int, 3>{20, 14, 12},
                                           std::array<bool, 3>{false, false, true}, grid);
  }
  return std::make_unique<Decomposition>(comm, 36, 22, std::array<bool, 2>{false, false},
                                         std::array<int, 2>{grid[0], grid[1]});
}

Disk restartParticle(int dimension) {
  Disk s = dimension == 3 ? sphere(9.3, 6.8, 5.6, 3.4) : Disk{15.2, 10.7, 4.6, 0, 0, 0};
  s.omega = 0.002;
  if (dimension == 3) s.omegaX = -0.001;
  return s;
}

// How many populations of two states differ (bitwise), and the first of them.
long differing(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
               std::string* first) {
  long count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t c = 0; c < a[i].size(); ++c) {
      if (a[i][c] == b[i][c]) continue;
      if (!count++)
        *first = "direction " + std::to_string(i) + ", node " + std::to_string(c) + ": " +
                 std::to_string(a[i][c]) + " vs " + std::to_string(b[i][c]);
    }
  }
  return count;
}

}  // namespace

TEST(SinglePrecisionRestart, CheckpointedStateContinuesBitwise) {
  // N steps, the state by direction (population(i, ...)) into vectors, restored into a fresh
  // single-precision solver (restorePopulations(step, fill)), and both run M more steps: the
  // same populations to the last bit, after the restore and after the M steps. N odd and even
  // (the two layouts of the in-place update).
  for (int dimension : {2, 3}) {
    for (int n : {25, 24}) {
      const FluidParameters p = restartCase(dimension);
      const auto d = restartDecomposition(MPI_COMM_SELF, dimension, {1, 1, 1});
      const std::vector<Disk> particle = {restartParticle(dimension)};
      FluidSolver run(*d, p);
      run.initialiseEquilibrium(wavyStart(*d));
      SolidField solids(*d, run.layout());
      solids.build(particle);
      run.setSolids(&solids);
      for (int s = 0; s < n; ++s) run.step();
      const auto saved = storedState(run);
      FluidSolver restored(*d, p);
      SolidField restoredSolids(*d, restored.layout());
      restoredSolids.build(particle);
      restored.setSolids(&restoredSolids);
      restored.restorePopulations(run.stepCount(), [&](int i, double* values) {
        std::copy(saved[i].begin(), saved[i].end(), values);
      });
      std::string first;
      EXPECT_EQ(differing(storedState(restored), saved, &first), 0)
          << dimension << "D after the restore; first at " << first;
      EXPECT_EQ(restored.stepCount(), n);
      for (int s = 0; s < 30; ++s) {
        run.step();
        restored.step();
      }
      const long count = differing(storedState(restored), storedState(run), &first);
      std::printf("%dD restart after %d steps, 30 more: %ld populations differ\n", dimension, n,
                  count);
      EXPECT_EQ(count, 0) << dimension << "D, " << n << " steps; first at " << first;
      const DiskLoad &a = run.diskLoads()[0], &b = restored.diskLoads()[0];
      EXPECT_EQ(a.fx, b.fx);
      EXPECT_EQ(a.torque, b.torque);
    }
  }
}

TEST(SinglePrecisionStep, EachPopulationIsTheDoubleUpdateRounded) {
  // The update loads the stored floats into double, collides in double and rounds each result
  // once. So from one state (the single run's after 5 steps, given to a double run as
  // f = w_i + v, exact to 1e-17), one step of each leaves every stored value of the single run
  // within half a unit of itself of the double run's f - w_i: |v_s - (f_d - w_i)| <=
  // 2^-24 |v_s|, plus the double run's own round-off (~1e-16 of f; 1e-15 allowed). A float
  // operation anywhere in the update (the force, the solid terms, the collision) would leave
  // some populations several units off.
  // Except beside the side conditions that compute what they write beside the block before the
  // update (the Zou-He faces' unknowns, a moving wall's bounce-back with Ladd's term; a resting
  // wall only copies): those values are stored, so rounded, once more, and the node's update
  // passes that rounding on. The nodes of those sides are within 2^-24 (|v_s| + K max |v|),
  // max |v| the largest departure stored at the node before or after the step, K = 5 (up to
  // 5 rounded unknowns, each passed on with a weight below 1).
  // The particle's load, computed in double from the same populations, is the double run's to
  // the double round-off.
  for (int dimension : {2, 3}) {
    FluidParameters p = restartCase(dimension);
    const auto d = restartDecomposition(MPI_COMM_SELF, dimension, {1, 1, 1});
    const Box& box = d->local();
    const std::vector<Disk> particle = {restartParticle(dimension)};
    FluidSolver single(*d, p);
    single.initialiseEquilibrium(wavyStart(*d));
    SolidField singleSolids(*d, single.layout());
    singleSolids.build(particle);
    single.setSolids(&singleSolids);
    for (int s = 0; s < 5; ++s) single.step();
    const auto start = storedState(single);
    p.precision = Precision::Double;
    FluidSolver twin(*d, p);
    SolidField twinSolids(*d, twin.layout());
    twinSolids.build(particle);
    twin.setSolids(&twinSolids);
    const auto weight = [&](std::size_t i) { return dimension == 3 ? D3Q19::w[i] : D2Q9::w[i]; };
    twin.restorePopulations(single.stepCount(), [&](int i, double* values) {
      for (std::size_t c = 0; c < start[i].size(); ++c) values[c] = weight(i) + start[i][c];
    });
    single.step();
    twin.step();
    const auto s1 = storedState(single), d1 = storedState(twin);
    double worst[2] = {0, 0};  // in units of each bound's rounding
    long off[2] = {0, 0}, twice = 0;
    for (std::size_t c = 0; c < s1[0].size(); ++c) {
      const int x = int(c % std::size_t(box.nx)), y = int(c / std::size_t(box.nx)) % box.ny;
      // Zou-He faces on the left and right, the moving wall on top (restartCase).
      const bool side = x == 0 || x == box.nx - 1 || y == box.ny - 1;
      double largest = 0;
      for (std::size_t i = 0; i < s1.size(); ++i)
        largest = std::max({largest, std::abs(s1[i][c]), std::abs(start[i][c])});
      for (std::size_t i = 0; i < s1.size(); ++i) {
        const double difference = std::abs(s1[i][c] - (d1[i][c] - weight(i)));
        const double unit = kHalfUlp * (std::abs(s1[i][c]) + (side ? 5.0 * largest : 0.0));
        if (difference > unit + 1e-15) ++off[side];
        if (side && difference > kHalfUlp * std::abs(s1[i][c]) + 1e-15) ++twice;
        worst[side] = std::max(worst[side], difference / (unit + 1e-15));
      }
    }
    const DiskLoad &a = single.diskLoads()[0], &b = twin.diskLoads()[0];
    const double load =
        std::hypot(a.fx - b.fx, a.fy - b.fy, a.fz - b.fz) / std::hypot(b.fx, b.fy, b.fz);
    std::printf(
        "%dD step in single against double: inside, worst |v_s - (f_d - w_i)| %.3f of its bound "
        "(%ld beyond); at the computed sides %.3f (%ld beyond; %ld beyond half a unit of v_s); "
        "particle load differs by %.2e\n",
        dimension, worst[0], off[0], worst[1], off[1], twice, load);
    EXPECT_EQ(off[0], 0) << dimension << "D, inside";
    EXPECT_EQ(off[1], 0) << dimension << "D, beside the side conditions";
    EXPECT_LT(load, 1e-12) << dimension << "D";
  }
}

namespace {

// The whole lattice's stored state after `steps` steps on `grid`, gathered on rank 0 (one field
// per direction).
std::vector<std::vector<double>> runGathered(MPI_Comm comm, int dimension, std::array<int, 3> grid,
                                             int steps) {
  const FluidParameters p = restartCase(dimension);
  const auto d = restartDecomposition(comm, dimension, grid);
  FluidSolver solver(*d, p);
  solver.initialiseEquilibrium(wavyStart(*d));
  SolidField solids(*d, solver.layout());
  solids.build({restartParticle(dimension)});
  solver.setSolids(&solids);
  for (int s = 0; s < steps; ++s) solver.step();
  std::vector<std::vector<double>> out;
  for (const auto& direction : storedState(solver)) out.push_back(d->gather(direction));
  return out;
}

}  // namespace

TEST(SinglePrecisionRanks, TwoRanksGiveTheBitsOfOne) {
  // The restart case on every split of the world's ranks along x, y (and z) against one rank:
  // every node does the same arithmetic whatever block it is in and the halo copies floats, so
  // the populations are the same to the last bit. Run under mpirun -np 2
  // (test_single_precision_np2).
  if (worldSize() == 1) GTEST_SKIP() << "run under 2 ranks (test_single_precision_np2)";
  const int size = worldSize(), rank = worldRank();
  const int steps = 41;  // odd: ends in the other layout
  for (int dimension : {2, 3}) {
    std::vector<std::vector<double>> reference;
    if (rank == 0) reference = runGathered(MPI_COMM_SELF, dimension, {1, 1, 1}, steps);
    int grids = 0;
    for (int axis = 0; axis < dimension; ++axis) {
      std::array<int, 3> grid = {1, 1, 1};
      grid[axis] = size;
      const auto f = runGathered(MPI_COMM_WORLD, dimension, grid, steps);
      ++grids;
      if (rank != 0) continue;
      std::string first;
      const long count = differing(f, reference, &first);
      std::printf("%dD on %d x %d x %d ranks: %ld populations differ from one rank\n", dimension,
                  grid[0], grid[1], grid[2], count);
      EXPECT_EQ(count, 0) << dimension << "D, grid " << grid[0] << " x " << grid[1] << " x "
                          << grid[2] << "; first at " << first;
    }
    EXPECT_EQ(grids, dimension);
  }
}
