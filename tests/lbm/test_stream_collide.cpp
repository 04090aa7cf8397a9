// The organisation of the lattice update, FluidSolver::streamCollide (in place by the AA
// pattern, fluid spans a cache line at a time with plain and masked stores, lines with covered
// cells in ImmersedBoundary's vectorised loops, cells shared by several disks one by one, rows
// shared among OpenMP threads) against a plain node-by-node step written here from the
// equations: BGK with Guo forcing on fluid nodes, eq. 10 (Noble & Torczynski) on covered ones.
// They must agree to round-off on every population and on the loads, for an even step and an
// odd one (the two layouts of the AA pattern) and any thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <vector>

#include "fluid_solver.h"
#include "solid_field.h"

using namespace lbdem::lbm;

namespace {

constexpr int nx = 61, ny = 47;  // odd sizes: spans start and end anywhere in a cache line
constexpr double tau = 0.7, fx = 2e-6, fy = -1e-6;

SideConditions periodicBox() {
  SideConditions s;
  for (auto& side : s) side.type = BoundaryType::Periodic;
  return s;
}

// Moving, turning disks: one wholly inside, two overlapping, one across the periodic edge, and
// one across the other edge wide enough (26 cells) for rows of two or three whole lines wholly
// inside it, which the update collides as one run. At rest (a fixed bed) they take the update's
// path for resting solids.
std::vector<Disk> bed(bool resting) {
  std::vector<Disk> disks(5);
  disks[0] = {20.3, 15.7, 9.2, 0.01, -0.004, 0.002};
  disks[1] = {42.0, 30.1, 6.4, -0.003, 0.0, -0.001};
  disks[2] = {48.5, 38.0, 5.1, 0.0, 0.002, 0.0};
  disks[3] = {2.0, 40.5, 7.3, 0.005, 0.005, 0.003};
  disks[4] = {44.3, 9.5, 13.0, -0.006, 0.003, 0.0015};
  if (resting) {
    for (Disk& d : disks) d.vx = d.vy = d.omega = 0.0;
  }
  return disks;
}

struct Bed {
  Decomposition decomposition{MPI_COMM_WORLD, nx, ny, {true, true}, {1, 1}};
  FluidParameters parameters;
  std::unique_ptr<FluidSolver> solver;
  std::unique_ptr<SolidField> solids;
  explicit Bed(SolidOperator op, bool resting = false) {
    parameters.collision = CollisionModel::Bgk;
    parameters.tau = tau;
    parameters.force = {fx, fy};
    parameters.sides = periodicBox();
    solver = std::make_unique<FluidSolver>(decomposition, parameters);
    MacroscopicFields m;
    m.resize(nx, ny);
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        m.rho[m.at(x, y)] = 1.0 + 0.01 * std::sin(0.3 * x);
        m.ux[m.at(x, y)] = 0.02 * std::sin(2 * M_PI * y / ny);
        m.uy[m.at(x, y)] = 0.01 * std::cos(2 * M_PI * x / nx);
      }
    }
    solver->initialiseEquilibrium(m);
    solids = std::make_unique<SolidField>(decomposition, solver->lattice());
    solids->build(bed(resting));
    solver->setSolids(solids.get(), {op, SolidWeighting::TauDependent});
  }
};

// One step, node by node, from the populations now on the lattice: what the next state must be.
std::vector<double> referenceStep(const Lattice& lattice, const SolidField& solids,
                                  SolidOperator op, std::vector<DiskLoad>& loads) {
  using namespace d2q9;
  const Bgk bgk(tau);
  std::vector<double> next(std::size_t(Q) * nx * ny);
  loads.assign(solids.disks().size(), DiskLoad{});
  std::vector<int> cellAt(std::size_t(nx) * ny, -1);
  for (std::size_t c = 0; c < solids.cells().size(); ++c) {
    cellAt[std::size_t(solids.cells()[c].x + nx * solids.cells()[c].y)] = int(c);
  }
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      double f[Q];
      for (int i = 0; i < Q; ++i) f[i] = lattice.f(i, (x - cx[i] + nx) % nx, (y - cy[i] + ny) % ny);
      double post[Q];
      for (int i = 0; i < Q; ++i) post[i] = f[i];
      const int c = cellAt[std::size_t(x + nx * y)];
      if (c < 0) {
        bgk.relax<true>(post, moments(post, fx, fy), fx, fy);
      } else {
        const SolidField::Cell& cell = solids.cells()[std::size_t(c)];
        const Moments raw = moments(f);
        const double b = solidWeight(SolidWeighting::TauDependent, cell.eps, tau);
        double fluid[Q], fluidRaw[Q];
        for (int i = 0; i < Q; ++i) fluid[i] = fluidRaw[i] = f[i];
        bgk.relax<true>(fluid, moments(f, fx, fy), fx, fy);
        bgk.relax<false>(fluidRaw, raw, 0.0, 0.0);
        for (int i = 0; i < Q; ++i) post[i] = f[i] + (1 - b) * (fluid[i] - f[i]);
        for (int e = cell.first; e < cell.first + cell.count; ++e) {
          const SolidField::Entry& entry = solids.entries()[std::size_t(e)];
          const double share = b * entry.eps / cell.eps;
          double jx = 0, jy = 0;
          for (int i = 0; i < Q; ++i) {
            const int o = opposite[i];
            const double omega = op == SolidOperator::NobleTorczynski
                                     ? (f[o] - equilibrium(o, raw.rho, raw.ux, raw.uy)) -
                                           (f[i] - equilibrium(i, raw.rho, entry.ux, entry.uy))
                                     : (fluidRaw[i] - f[i]) +
                                           equilibrium(i, raw.rho, entry.ux, entry.uy) -
                                           equilibrium(i, raw.rho, raw.ux, raw.uy);
            post[i] += share * omega;
            jx += share * omega * cx[i];
            jy += share * omega * cy[i];
          }
          const Disk& d = solids.disks()[std::size_t(entry.disk)];
          double rx = x + 0.5 - d.x, ry = y + 0.5 - d.y;
          rx -= nx * std::round(rx / nx);
          ry -= ny * std::round(ry / ny);
          loads[std::size_t(entry.disk)].fx -= jx;
          loads[std::size_t(entry.disk)].fy -= jy;
          loads[std::size_t(entry.disk)].torque -= rx * jy - ry * jx;
        }
      }
      for (int i = 0; i < Q; ++i) next[std::size_t(i + Q * (x + nx * y))] = post[i];
    }
  }
  return next;
}

void expectStepMatchesReference(SolidOperator op, int threads, int before, bool resting) {
  SCOPED_TRACE(before % 2 ? "odd step" : "even step");
  SCOPED_TRACE(resting ? "resting disks" : "moving disks");
  omp_set_num_threads(threads);
  Bed s(op, resting);
  for (int k = 0; k < before; ++k) s.solver->step();  // populations off equilibrium
  std::vector<DiskLoad> expectedLoads;
  const std::vector<double> expected =
      referenceStep(s.solver->lattice(), *s.solids, op, expectedLoads);
  s.solver->step();
  double worst = 0.0;
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      for (int i = 0; i < d2q9::Q; ++i) {
        worst = std::max(worst, std::abs(s.solver->lattice().f(i, x, y) -
                                         expected[std::size_t(i + 9 * (x + nx * y))]));
      }
    }
  }
  // Populations are O(0.1): the two orders of the same sums differ by a few ulps.
  EXPECT_LT(worst, 1e-15) << threads << " thread(s)";
  const auto& loads = s.solver->diskLoads();
  ASSERT_EQ(loads.size(), expectedLoads.size());
  for (std::size_t d = 0; d < loads.size(); ++d) {
    // Sums of a few hundred terms in another order; lever arms of up to ~13 cells.
    const double scale = std::abs(expectedLoads[d].fx) + std::abs(expectedLoads[d].fy);
    EXPECT_NEAR(loads[d].fx, expectedLoads[d].fx, 1e-11 * scale) << "disk " << d;
    EXPECT_NEAR(loads[d].fy, expectedLoads[d].fy, 1e-11 * scale) << "disk " << d;
    EXPECT_NEAR(loads[d].torque, expectedLoads[d].torque, 1e-10 * scale) << "disk " << d;
  }
  omp_set_num_threads(1);
}

void expectStepMatchesReference(SolidOperator op, int threads) {
  for (bool resting : {false, true}) {
    for (int before : {3, 4}) expectStepMatchesReference(op, threads, before, resting);
  }
}

}  // namespace

TEST(StreamCollide, NobleTorczynskiStepIsTheNodeByNodeStep) {
  expectStepMatchesReference(SolidOperator::NobleTorczynski, 1);
}
TEST(StreamCollide, SuperpositionStepIsTheNodeByNodeStep) {
  expectStepMatchesReference(SolidOperator::Superposition, 1);
}
TEST(StreamCollide, TwoThreadsGiveTheNodeByNodeStep) {
  expectStepMatchesReference(SolidOperator::NobleTorczynski, 2);
}

// Rows shared among threads: each node's update is the same arithmetic whatever thread does it,
// so the populations are bitwise those of one thread; the loads are summed band by band in the
// same order on any team (particle_loads.h), so they are bitwise the same too (with the sums
// per thread of before, they differed in the last bits on 2 and 3 threads).
TEST(StreamCollide, ThreadsChangeNoPopulationAndNoLoad) {
  std::vector<std::vector<double>> state;
  std::vector<std::vector<DiskLoad>> loads;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    Bed s(SolidOperator::NobleTorczynski);
    for (int k = 0; k < 40; ++k) s.solver->step();
    std::vector<double> f;
    for (int i = 0; i < d2q9::Q; ++i) {
      for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) f.push_back(s.solver->lattice().f(i, x, y));
      }
    }
    state.push_back(f);
    loads.push_back(s.solver->diskLoads());
  }
  omp_set_num_threads(1);
  for (std::size_t t = 1; t < state.size(); ++t) {
    EXPECT_EQ(state[t], state[0]) << "threads " << t + 1;
    ASSERT_EQ(loads[t].size(), loads[0].size());
    for (std::size_t d = 0; d < loads[0].size(); ++d) {
      EXPECT_EQ(loads[t][d].fx, loads[0][d].fx) << "disk " << d << ", threads " << t + 1;
      EXPECT_EQ(loads[t][d].fy, loads[0][d].fy) << "disk " << d << ", threads " << t + 1;
      EXPECT_EQ(loads[t][d].torque, loads[0][d].torque) << "disk " << d << ", threads " << t + 1;
    }
  }
}

// The update holds one pointer per direction (streamPointers, line_kernel.h): node k's f*_i goes
// where its f_-i came from, in both layouts of the AA pattern, in 2D and 3D.
template <class L>
void expectOutgoingWhereTheOppositeCameFrom() {
  BasicLattice<L> lattice(7, 5, L::D == 3 ? 4 : 1);
  for (int step = 0; step < 2; ++step) {
    for (int i = 0; i < L::Q; ++i) {
      EXPECT_EQ(lattice.nextOutgoingBase(i), lattice.incomingBase(L::opposite[i]))
          << L::name << " direction " << i << (lattice.oddNext() ? ", odd step" : ", even step");
    }
    lattice.flip();
  }
}

TEST(StreamCollide, PostCollisionGoesWhereTheOppositeCameFrom) {
  expectOutgoingWhereTheOppositeCameFrom<D2Q9>();
  expectOutgoingWhereTheOppositeCameFrom<D3Q19>();
}
