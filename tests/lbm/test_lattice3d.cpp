// The D3Q19 lattice on its own: the viscosity it carries (decay of a shear wave), conservation
// of mass in periodic and closed boxes, and independence of the result from the decomposition
// (the same populations to the last bit on 1, 2 and 4 ranks, split along x, y and z). Run
// under mpirun with 1, 2 and 4 ranks; the single-rank tests run on rank 0 alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "fluid_solver.h"
#include "lattice_test_support.h"

using namespace lbdem::lbm;
using lbdem::test::periodicSides;
using lbdem::test::wavyStart;
using lbdem::test::worldRank;
using lbdem::test::worldSize;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Amplitude of the mode sin(k q), k = 2 pi / n, of velocity component `component` along axis
// `axis` (q the node index): |sum u e^{i k q}| * 2 / cells, whatever the phase.
double modeAmplitude(const MacroscopicFields& m, int component, int axis, int n) {
  const std::vector<double>* u[3] = {&m.ux, &m.uy, &m.uz};
  double s = 0, c = 0;
  for (int z = 0; z < m.nz; ++z) {
    for (int y = 0; y < m.ny; ++y) {
      for (int x = 0; x < m.nx; ++x) {
        const int q[3] = {x, y, z};
        const double phase = 2.0 * kPi * q[axis] / n;
        const double v = (*u[component])[m.at(x, y, z)];
        s += v * std::sin(phase);
        c += v * std::cos(phase);
      }
    }
  }
  return 2.0 * std::hypot(s, c) / double(m.size());
}

// Decay rate of a shear wave u_component = U sin(2 pi q_axis / n) in a fully periodic box n
// long along `axis` and 4 nodes across the other two: ln(A(t1) / A(t2)) / (t2 - t1), from
// t1 = 100 (n / 32)^2 on (the non-hydrodynamic part of the equilibrium start has then died out)
// to t2 = 6 t1 (the amplitude falls by e^{-1.9 (tau - 1/2) / 0.3}).
double shearWaveDecayRate(CollisionModel model, double tau, int component, int axis, int n) {
  std::array<int, 3> size = {4, 4, 4};
  size[axis] = n;
  FluidParameters p;
  p.collision = model;
  p.tau = tau;
  p.sides = periodicSides();
  Decomposition d(MPI_COMM_SELF, size, {true, true, true});
  FluidSolver solver(d, p);
  MacroscopicFields init;
  init.resize(size[0], size[1], size[2]);
  std::vector<double>* u[3] = {&init.ux, &init.uy, &init.uz};
  const double amplitude = 1e-4;  // small: the u^2 terms of the equilibrium stay at 1e-8
  for (int z = 0; z < size[2]; ++z) {
    for (int y = 0; y < size[1]; ++y) {
      for (int x = 0; x < size[0]; ++x) {
        const int q[3] = {x, y, z};
        init.rho[init.at(x, y, z)] = 1.0;
        (*u[component])[init.at(x, y, z)] = amplitude * std::sin(2.0 * kPi * q[axis] / n);
      }
    }
  }
  solver.initialiseEquilibrium(init);
  const int t1 = 100 * (n / 32) * (n / 32), t2 = 6 * t1;
  MacroscopicFields m;
  for (int t = 0; t < t1; ++t) solver.step();
  solver.computeMoments(m);
  const double a1 = modeAmplitude(m, component, axis, n);
  for (int t = t1; t < t2; ++t) solver.step();
  solver.computeMoments(m);
  const double a2 = modeAmplitude(m, component, axis, n);
  return std::log(a1 / a2) / (t2 - t1);
}

}  // namespace

TEST(ShearWave3D, DecaysAtTheLatticeViscosity) {
  // u decays as exp(-nu k^2 t), nu = c_s^2 (tau - 1/2) (Chapman-Enskog). The lattice's own
  // dispersion adds a relative error of order (k dx)^2 times an O(1) function of tau (and of
  // Lambda for TRT): at 32 nodes per wavelength, (k dx)^2 = 0.039, it stays within 0.5 %, and
  // it falls as 1/n^2 (checked at 64 nodes: by more than 3, 4 being the asymptotic factor).
  // Each of the three axes carries the wave once, with a velocity component normal to it, so
  // that every family of D3Q19 links takes part.
  if (worldRank() != 0) return;
  const int cases[3][2] = {{0, 2}, {1, 0}, {2, 1}};  // {velocity component, wave axis}
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    const char* name = model == CollisionModel::Bgk ? "BGK" : "TRT";
    for (double tau : {0.6, 0.8, 1.2}) {
      double error32 = 0;
      for (int n : {32, 64}) {
        const double k = 2.0 * kPi / n;
        const double expected = kCs2 * (tau - 0.5) * k * k;
        for (const auto& c : cases) {
          if (n == 64 && &c != &cases[0]) continue;
          const double rate = shearWaveDecayRate(model, tau, c[0], c[1], n);
          const double error = rate / expected - 1.0;
          std::printf("shear wave %s tau %.2f n %d u_%c(%c): rate %.6e, nu k^2 %.6e, error %+.3e\n",
                      name, tau, n, "xyz"[c[0]], "xyz"[c[1]], rate, expected, error);
          if (n == 32) {
            EXPECT_LT(std::abs(error), 5e-3) << name << " tau " << tau;
            error32 = error;
          } else {
            EXPECT_LT(std::abs(error), std::abs(error32) / 3.0) << name << " tau " << tau;
          }
        }
      }
    }
  }
}

TEST(TaylorGreen3D, KineticEnergyDecaysAtTheViscousRate) {
  // u = U sin(kx) cos(ky) cos(kz), v = -U cos(kx) sin(ky) cos(kz), w = 0 in a periodic cube of
  // n = 32 nodes, k = 2 pi / n: divergence-free, and at U = 1e-4 (Re = U n / nu ~ 0.03) the
  // advection is negligible, so the flow is a Stokes mode |k|^2 = 3 k^2 and its energy decays
  // as exp(-6 nu k^2 t). The lattice's relative dispersion error is of order |k dx|^2, here
  // 3 (k dx)^2 = 0.12: checked within 1.5 % (three times the shear waves' bound), and, the
  // leading term being isotropic, within 10 % of three times the shear wave's error at the same
  // k and tau (the rest is of order |k dx|^4).
  if (worldRank() != 0) return;
  const int n = 32;
  const double k = 2.0 * kPi / n, amplitude = 1e-4;
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    const char* name = model == CollisionModel::Bgk ? "BGK" : "TRT";
    const double tau = 0.8;
    FluidParameters p;
    p.collision = model;
    p.tau = tau;
    p.sides = periodicSides();
    Decomposition d(MPI_COMM_SELF, {n, n, n}, {true, true, true});
    FluidSolver solver(d, p);
    MacroscopicFields init;
    init.resize(n, n, n);
    for (int z = 0; z < n; ++z) {
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          const std::size_t c = init.at(x, y, z);
          init.rho[c] = 1.0;
          init.ux[c] = amplitude * std::sin(k * x) * std::cos(k * y) * std::cos(k * z);
          init.uy[c] = -amplitude * std::cos(k * x) * std::sin(k * y) * std::cos(k * z);
        }
      }
    }
    solver.initialiseEquilibrium(init);
    auto energy = [&]() {
      MacroscopicFields m;
      solver.computeMoments(m);
      double e = 0;
      for (std::size_t c = 0; c < m.size(); ++c) {
        e += m.ux[c] * m.ux[c] + m.uy[c] * m.uy[c] + m.uz[c] * m.uz[c];
      }
      return e;
    };
    const int t1 = 50, t2 = 200;
    for (int t = 0; t < t1; ++t) solver.step();
    const double e1 = energy();
    for (int t = t1; t < t2; ++t) solver.step();
    const double e2 = energy();
    const double rate = std::log(e1 / e2) / (2.0 * (t2 - t1));
    const double expected = 3.0 * kCs2 * (tau - 0.5) * k * k;
    const double error = rate / expected - 1.0;
    const double shear = shearWaveDecayRate(model, tau, 0, 2, n) / (kCs2 * (tau - 0.5) * k * k) - 1;
    std::printf(
        "Taylor-Green 3D %s: rate %.6e, 3 nu k^2 %.6e, error %+.3e (3 x shear wave's %+.3e)\n",
        name, rate, expected, error, 3.0 * shear);
    EXPECT_LT(std::abs(error), 1.5e-2) << name;
    EXPECT_NEAR(error, 3.0 * shear, 0.1 * std::abs(3.0 * shear)) << name;
  }
}

namespace {

// Relative change of the total mass over `steps` steps from the wavy start.
double massDrift(const FluidParameters& p, std::array<bool, 3> periodic, int steps) {
  Decomposition d(MPI_COMM_SELF, {12, 10, 8}, periodic);
  FluidSolver solver(d, p);
  solver.initialiseEquilibrium(wavyStart(d));
  const double m0 = solver.totalMass();
  for (int s = 0; s < steps; ++s) solver.step();
  return std::abs(solver.totalMass() / m0 - 1.0);
}

}  // namespace

TEST(MassConservation3D, PeriodicBoxKeepsItsMass) {
  // Streaming moves populations and the collisions conserve mass: what is left is the
  // round-off of summing 960 x 19 populations, some 1e-16 relative per step, well under 1e-12
  // after 200 steps.
  if (worldRank() != 0) return;
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    FluidParameters p;
    p.collision = model;
    p.tau = 0.7;
    p.force = {1e-5, -2e-5, 3e-5};
    p.sides = periodicSides();
    const double drift = massDrift(p, {true, true, true}, 200);
    std::printf("periodic box, %s: relative mass change over 200 steps %.3e\n",
                model == CollisionModel::Bgk ? "BGK" : "TRT", drift);
    EXPECT_LT(drift, 1e-12);
  }
}

TEST(MassConservation3D, ClosedBoxWithAMovingLidKeepsItsMass) {
  // Bounce-back returns every population that meets a wall to its node, and Ladd's correction
  // 6 w_i rho_0 c_i . u_w sums to zero over the links crossing a wall for a tangential u_w:
  // the box's mass is conserved to round-off on all six walls, the top one moving.
  if (worldRank() != 0) return;
  for (CollisionModel model : {CollisionModel::Bgk, CollisionModel::Trt}) {
    FluidParameters p;
    p.collision = model;
    p.tau = 0.65;
    p.force = {2e-5, -1e-5, 1e-5};
    p.sides[int(Side::Top)].velocity = {0.05, 0.0, 0.03};
    p.sides[int(Side::Front)].velocity = {-0.02, 0.04, 0.0};
    const double drift = massDrift(p, {false, false, false}, 200);
    std::printf("closed box, %s: relative mass change over 200 steps %.3e\n",
                model == CollisionModel::Bgk ? "BGK" : "TRT", drift);
    EXPECT_LT(drift, 1e-12);
  }
}

namespace {

// The populations of the whole lattice after `steps` steps from the wavy start, on rank 0 of
// comm (one gathered field per direction).
std::vector<std::vector<double>> runPopulations(MPI_Comm comm, const FluidParameters& p,
                                                std::array<int, 3> n, std::array<bool, 3> periodic,
                                                std::array<int, 3> grid, int steps) {
  Decomposition d(comm, n, periodic, grid);
  FluidSolver solver(d, p);
  solver.initialiseEquilibrium(wavyStart(d));
  for (int s = 0; s < steps; ++s) solver.step();
  std::vector<double> f;
  solver.populations(f);
  const int q = solver.velocities();
  const std::size_t cells = f.size() / q;
  std::vector<std::vector<double>> out(q);
  std::vector<double> component(cells);
  for (int i = 0; i < q; ++i) {
    for (std::size_t c = 0; c < cells; ++c) component[c] = f[i + q * c];
    out[i] = d.gather(component);
  }
  return out;
}

// Runs the case on every grid of the world's ranks (blocks at least 2 nodes wide) and compares
// its populations bit for bit with a single-rank run: every node does the same arithmetic in
// the same order whatever block it is in, and the halo only copies.
void compareDecompositions(const FluidParameters& p, std::array<bool, 3> periodic,
                           const char* what) {
  const std::array<int, 3> n = {12, 10, 8};
  const int steps = 61;  // odd: ends in the layout of an even step's output, crossed both
  const int size = worldSize(), rank = worldRank();
  std::vector<std::vector<double>> reference;
  if (rank == 0) reference = runPopulations(MPI_COMM_SELF, p, n, periodic, {1, 1, 1}, steps);
  int grids = 0;
  for (int px = 1; px <= size; ++px) {
    for (int py = 1; px * py <= size; ++py) {
      if (size % (px * py)) continue;
      const int pz = size / (px * py);
      if (n[0] / px < 2 || n[1] / py < 2 || n[2] / pz < 2) continue;
      const std::array<int, 3> grid = {px, py, pz};
      const auto f = runPopulations(MPI_COMM_WORLD, p, n, periodic, grid, steps);
      ++grids;
      if (rank != 0) continue;
      long differing = 0, first = -1;
      for (std::size_t i = 0; i < f.size(); ++i) {
        ASSERT_EQ(f[i].size(), reference[i].size());
        for (std::size_t c = 0; c < f[i].size(); ++c) {
          if (f[i][c] != reference[i][c]) {
            if (first < 0) first = long(c * f.size() + i);
            ++differing;
          }
        }
      }
      EXPECT_EQ(differing, 0) << what << " on a " << px << " x " << py << " x " << pz
                              << " grid; first at f[i + Q cell] = " << first;
    }
  }
  EXPECT_GE(grids, size == 1 ? 1 : 3);
}

}  // namespace

TEST(Decomposition3D, PressureFacesWallsAndForceMatchOneRank) {
  // Zou-He density faces on x, a resting bottom and a moving top wall, periodic along z, a
  // body force with components along x and z: BGK.
  FluidParameters p;
  p.collision = CollisionModel::Bgk;
  p.tau = 0.7;
  p.force = {1e-5, 0.0, 2e-5};
  p.sides[int(Side::Left)].type = BoundaryType::Pressure;
  p.sides[int(Side::Left)].density = 1.002;
  p.sides[int(Side::Right)].type = BoundaryType::Pressure;
  p.sides[int(Side::Right)].density = 0.998;
  p.sides[int(Side::Top)].velocity = {0.03, 0.0, 0.01};
  p.sides[int(Side::Back)].type = BoundaryType::Periodic;
  p.sides[int(Side::Front)].type = BoundaryType::Periodic;
  compareDecompositions(p, {false, false, true}, "pressure duct (BGK)");
}

TEST(Decomposition3D, VelocityFaceAlongZMatchesOneRank) {
  // A parabolic Zou-He inlet on the back face (normal z), a density outlet on the front, walls
  // on y (the top one moving), periodic along x, a body force: TRT.
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = 0.8;
  p.force = {1e-5, 2e-6, 0.0};
  p.sides[int(Side::Left)].type = BoundaryType::Periodic;
  p.sides[int(Side::Right)].type = BoundaryType::Periodic;
  p.sides[int(Side::Top)].velocity = {0.02, 0.0, -0.01};
  p.sides[int(Side::Back)].type = BoundaryType::Velocity;
  p.sides[int(Side::Back)].velocity = {0.0, 0.0, 0.02};
  p.sides[int(Side::Back)].profile = Profile::Parabolic;
  p.sides[int(Side::Front)].type = BoundaryType::Pressure;
  p.sides[int(Side::Front)].density = 1.0;
  compareDecompositions(p, {true, false, false}, "velocity face along z (TRT)");
}

TEST(Decomposition3D, FullyPeriodicForcedBoxMatchesOneRank) {
  FluidParameters p;
  p.collision = CollisionModel::Trt;
  p.tau = 0.9;
  p.force = {1e-5, -1e-5, 2e-5};
  p.sides = periodicSides();
  compareDecompositions(p, {true, true, true}, "periodic box (TRT, forced)");
}

namespace {

// Moments of a part of the block (the slabs and side layers that checks and writers read) equal
// the whole block's at the same nodes, bitwise: the same populations through the same sums.
void expectPartsMatchTheWhole(FluidSolver& solver) {
  const Box& b = solver.decomposition().local();
  const bool threeD = solver.dimension() == 3;
  MacroscopicFields whole, part;
  solver.computeMoments(whole);
  std::vector<Box> parts;
  for (int z = 0; z < b.nz; z += 3) parts.push_back({0, 0, b.nx, b.ny, z, std::min(3, b.nz - z)});
  parts.push_back({1, 2, b.nx - 2, 1, threeD ? 1 : 0, 1});  // one row, off the block's edges
  for (int s = 0; s < 2 * solver.dimension(); ++s) {
    const int axis = s / 2;
    Box layer{0, 0, b.nx, b.ny, 0, b.nz};
    const int first = s % 2 ? b.size(axis) - 1 : 0;
    if (axis == 0) layer.x0 = first, layer.nx = 1;
    if (axis == 1) layer.y0 = first, layer.ny = 1;
    if (axis == 2) layer.z0 = first, layer.nz = 1;
    parts.push_back(layer);
  }
  for (const Box& r : parts) {
    solver.computeMoments(part, r);
    ASSERT_EQ(part.size(), std::size_t(r.cells()));
    ASSERT_EQ(part.threeD(), threeD);  // a one-layer part of a 3D block is still 3D
    for (int z = 0; z < r.nz; ++z) {
      for (int y = 0; y < r.ny; ++y) {
        for (int x = 0; x < r.nx; ++x) {
          const std::size_t k = part.at(x, y, z), w = whole.at(r.x0 + x, r.y0 + y, r.z0 + z);
          ASSERT_EQ(part.rho[k], whole.rho[w]);
          ASSERT_EQ(part.ux[k], whole.ux[w]);
          ASSERT_EQ(part.uy[k], whole.uy[w]);
          if (threeD) {
            ASSERT_EQ(part.uz[k], whole.uz[w]);
          }
        }
      }
    }
  }
  EXPECT_THROW(solver.computeMoments(part, Box{0, 0, b.nx + 1, b.ny, 0, b.nz}),
               std::invalid_argument);
}

// The populations one direction at a time are those of the interleaved copy, and restoring
// them so into another solver continues the run bitwise.
void expectOneDirectionAtATimeRestarts(const Decomposition& d, const FluidParameters& p,
                                       FluidSolver& solver) {
  std::vector<double> f;
  solver.populations(f);
  const int q = solver.velocities();
  const std::size_t cells = f.size() / std::size_t(q);
  std::vector<std::vector<double>> byDirection(q, std::vector<double>(cells));
  for (int i = 0; i < q; ++i) {
    solver.population(i, byDirection[i].data());
    for (std::size_t c = 0; c < cells; ++c) ASSERT_EQ(byDirection[i][c], f[i + q * c]);
  }
  FluidSolver copy(d, p);
  int calls = 0;
  copy.restorePopulations(solver.stepCount(), [&](int i, double* values) {
    EXPECT_EQ(i, calls++);
    std::copy(byDirection[i].begin(), byDirection[i].end(), values);
  });
  EXPECT_EQ(calls, q);
  EXPECT_EQ(copy.stepCount(), solver.stepCount());
  for (int s = 0; s < 7; ++s) {
    solver.step();
    copy.step();
  }
  std::vector<double> a, b;
  solver.populations(a);
  copy.populations(b);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]);
}

}  // namespace

TEST(BlockParts, MomentsOfSlabsAndSideLayersAndPopulationsByDirectionMatchTheWholeBlock) {
  // Walls, a moving lid, a pressure face and a force: the side layers read what the side
  // conditions and the exchange put beside the halo. On every grid of the world's ranks.
  FluidParameters p;
  p.tau = 0.7;
  p.force = {1e-5, -2e-5, 1e-5};
  p.sides[int(Side::Top)].velocity = {0.03, 0.0, 0.01};
  p.sides[int(Side::Left)].type = BoundaryType::Pressure;
  p.sides[int(Side::Left)].density = 1.002;
  Decomposition d(MPI_COMM_WORLD, {14, 12, 10}, {false, false, true});
  FluidSolver solver(d, p);
  solver.initialiseEquilibrium(wavyStart(d));
  for (int s = 0; s < 11; ++s) solver.step();
  expectPartsMatchTheWhole(solver);
  expectOneDirectionAtATimeRestarts(d, p, solver);
}

TEST(BlockParts, TheSameOnATwoDimensionalLattice) {
  FluidParameters p;
  p.tau = 0.8;
  p.force = {2e-5, -1e-5, 0.0};
  p.sides[int(Side::Top)].velocity = {0.04, 0.0, 0.0};
  Decomposition d(MPI_COMM_WORLD, 16, 9, {true, false});
  FluidSolver solver(d, p);
  const Box& b = d.local();
  MacroscopicFields start;
  start.resize(b.nx, b.ny);
  for (int y = 0; y < b.ny; ++y) {
    for (int x = 0; x < b.nx; ++x) {
      const std::size_t k = start.at(x, y);
      start.rho[k] = 1.0 + 1e-3 * std::sin(0.4 * (b.x0 + x)) * std::cos(0.3 * (b.y0 + y));
      start.ux[k] = 0.01 * std::cos(0.2 * (b.y0 + y));
      start.uy[k] = 0.01 * std::sin(0.35 * (b.x0 + x));
    }
  }
  solver.initialiseEquilibrium(start);
  for (int s = 0; s < 9; ++s) solver.step();
  expectPartsMatchTheWhole(solver);
  expectOneDirectionAtATimeRestarts(d, p, solver);
}
