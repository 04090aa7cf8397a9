// Clumps, rigid bodies of overlapping spheres (disks) that the fluid sees as one body
// (lbm::Disk::body, union_overlap.h):
//   - the union's volume in a box against the closed form of two overlapping balls (the lens
//     taken once) and cell by cell against a fine midpoint sampling, in 3D and 2D;
//   - the solid field of a clump: every cell at most 1, the total the union's exact volume, one
//     entry per body and cell, the solid velocity the body's rigid motion;
//   - the Stokes drag of a doublet of touching spheres along and across its axis against
//     Stimson & Jeffery (1926) and Cooley & O'Neill (1969) (0.645 of 6 pi mu a U per sphere
//     along the line of centres) and Goldman, Cox & Brenner (1966) (0.716 across it), at two
//     resolutions, the error falling.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "fluid_solver.h"
#include "macroscopic_fields.h"
#include "solid_field.h"
#include "sphere_overlap.h"
#include "union_overlap.h"

using namespace lbdem::lbm;

namespace {

constexpr double pi = 3.14159265358979323846;

// The lens two balls share: 3D, pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2) / (12 d);
// 2D, the two circular segments r^2 acos(u / r) - u sqrt(r^2 - u^2), u = (d^2 + r^2 - r'^2) / 2d.
double lens(const Ball& a, const Ball& b, int dimension) {
  const double d = std::hypot(a.x - b.x, a.y - b.y, dimension == 3 ? a.z - b.z : 0.0);
  const double s = a.r + b.r - d;
  if (s <= 0) return 0;
  if (dimension == 3)
    return pi * s * s * (d * d + 2 * d * (a.r + b.r) - 3 * (a.r - b.r) * (a.r - b.r)) / (12 * d);
  const auto segment = [&](double r, double other) {
    const double u = (d * d + r * r - other * other) / (2 * d);
    return r * r * std::acos(u / r) - u * std::sqrt(r * r - u * u);
  };
  return segment(a.r, b.r) + segment(b.r, a.r);
}

double ballMeasure(const Ball& b, int dimension) {
  return dimension == 3 ? 4.0 / 3.0 * pi * b.r * b.r * b.r : pi * b.r * b.r;
}

// The union's share of the cell [x, x + 1] x ... by the midpoint rule on m^D points.
double sampled(const std::vector<Ball>& balls, int dimension, int x, int y, int z, int m) {
  long inside = 0;
  for (int k = 0; k < (dimension == 3 ? m : 1); ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const double p[3] = {x + (i + 0.5) / m, y + (j + 0.5) / m, z + (k + 0.5) / m};
        for (const Ball& b : balls) {
          const double dz = dimension == 3 ? p[2] - b.z : 0.0;
          if ((p[0] - b.x) * (p[0] - b.x) + (p[1] - b.y) * (p[1] - b.y) + dz * dz < b.r * b.r) {
            ++inside;
            break;
          }
        }
      }
  return double(inside) / std::pow(double(m), dimension);
}

}  // namespace

TEST(UnionOverlap, TwoOverlappingBallsCoverTheirUnionOnce) {
  for (int dimension : {2, 3}) {
    const std::vector<Ball> balls = {{10.3, 9.7, 10.1, 4.2}, {14.9, 11.2, 8.6, 3.1}};
    const double exact = ballMeasure(balls[0], dimension) + ballMeasure(balls[1], dimension) -
                         lens(balls[0], balls[1], dimension);
    ASSERT_GT(lens(balls[0], balls[1], dimension), 0.1 * ballMeasure(balls[1], dimension));
    double total = 0, worst = 0;
    int cells = 0;
    for (int z = 0; z < (dimension == 3 ? 20 : 1); ++z)
      for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x) {
          const double v =
              unionBoxOverlap(balls.data(), 2, dimension, x, y, z, x + 1.0, y + 1.0, z + 1.0);
          ASSERT_LE(v, 1.0);
          total += v;
          // Cells both surfaces cross, against 64^D midpoint samples (their own error is about
          // the surface's share of a sample, 1/64, times the cell's surface: under 1e-3 here).
          const double va = dimension == 3
                                ? sphereBoxOverlap(balls[0].x, balls[0].y, balls[0].z, balls[0].r,
                                                   x, y, z, x + 1.0, y + 1.0, z + 1.0)
                                : diskRectangleOverlap(balls[0].x, balls[0].y, balls[0].r, x, y,
                                                       x + 1.0, y + 1.0);
          const double vb = dimension == 3
                                ? sphereBoxOverlap(balls[1].x, balls[1].y, balls[1].z, balls[1].r,
                                                   x, y, z, x + 1.0, y + 1.0, z + 1.0)
                                : diskRectangleOverlap(balls[1].x, balls[1].y, balls[1].r, x, y,
                                                       x + 1.0, y + 1.0);
          if (va > 0 && va < 1 && vb > 0 && vb < 1 && cells < 40) {
            ++cells;
            worst = std::max(worst, std::abs(v - sampled(balls, dimension, x, y, z, 64)));
          }
        }
    std::printf(
        "%dD: union %.8f against %.8f exact (%.2e), %d cells crossed by both surfaces "
        "within %.2e of the sampling\n",
        dimension, total, exact, total / exact - 1, cells, worst);
    EXPECT_NEAR(total / exact, 1.0, 1e-5);
    EXPECT_GE(cells, dimension == 3 ? 20 : 2);  // the circles cross at two points
    EXPECT_LT(worst, 2e-3);
  }
}

TEST(Clumps, TheSolidFieldCoversTheUnionOnceAndMovesItRigidly) {
  for (int dimension : {2, 3}) {
    const bool threeD = dimension == 3;
    const auto d =
        threeD ? std::make_unique<Decomposition>(MPI_COMM_SELF, std::array<int, 3>{24, 24, 24},
                                                 std::array<bool, 3>{false, false, false})
               : std::make_unique<Decomposition>(MPI_COMM_SELF, 24, 24,
                                                 std::array<bool, 2>{false, false});
    FluidSolver solver(*d, FluidParameters{});
    SolidField solids(*d, solver.layout());
    // A three-sphere clump, a chain whose neighbours overlap (the ends do not meet), turning
    // about z at omega and moving at V: each sphere's velocity V + omega x (c - X).
    const double X[3] = {12.0, 12.0, 12.0}, V[3] = {1e-3, -2e-3, 5e-4}, omega = 1e-4;
    const std::vector<Ball> balls = {
        {8.4, 11.1, 12.3, 3.6}, {12.2, 12.6, 11.5, 3.2}, {15.8, 13.4, 12.2, 2.8}};
    std::vector<Disk> disks;
    for (const Ball& b : balls) {
      Disk k;
      k.x = b.x, k.y = b.y, k.z = threeD ? b.z : 0.0, k.r = b.r;
      k.vx = V[0] - omega * (b.y - X[1]);
      k.vy = V[1] + omega * (b.x - X[0]);
      k.vz = threeD ? V[2] : 0.0;
      k.omega = omega;
      k.body = 0;
      disks.push_back(k);
    }
    solids.build(disks);
    const double exact = ballMeasure(balls[0], dimension) + ballMeasure(balls[1], dimension) +
                         ballMeasure(balls[2], dimension) - lens(balls[0], balls[1], dimension) -
                         lens(balls[1], balls[2], dimension);
    ASSERT_EQ(lens(balls[0], balls[2], dimension), 0.0);
    double total = 0, sumAsParts = 0;
    for (const SolidField::Cell& c : solids.cells()) {
      ASSERT_LE(c.eps, 1.0);
      ASSERT_EQ(c.count, 1) << "one entry per body and cell";
      total += c.eps;
      const SolidField::Entry& e = solids.entries()[std::size_t(c.first)];
      const double rx = c.x + 0.5 - X[0], ry = c.y + 0.5 - X[1];
      EXPECT_NEAR(e.ux, V[0] - omega * ry, 1e-15);
      EXPECT_NEAR(e.uy, V[1] + omega * rx, 1e-15);
    }
    for (const Ball& b : balls) sumAsParts += ballMeasure(b, dimension);
    std::printf("%dD clump: covered %.6f, union %.6f (%.2e), the spheres apart %.6f\n", dimension,
                total, exact, total / exact - 1, sumAsParts);
    EXPECT_NEAR(total / exact, 1.0, 1e-5);
  }
}

namespace {

// K = F / (6 pi mu a U) of a body of spheres of radius a at rest in a periodic cube of n nodes
// (a simple cubic array of it), the flow driven along x by a body force g on every node, F = g n^3
// (all of the driving); U the superficial velocity, the flux through the face x = 0, which the
// body does not reach (the mean of u over all nodes would count the moments inside the solid,
// which are no flow); TRT, tau 0.8, Noble-Torczynski, the tau-dependent weighting. The mean flow
// settles over the array's Darcy time n^3 / (6 pi nu a K), far longer than the viscous modes'
// n^2 / (4 pi^2 nu): once those have gone, U nears its limit as one exponential, which Aitken's
// extrapolation of three checks a tenth of a viscous time apart gives; steady when two
// extrapolations agree to 1e-7.
double arrayK(int n, double a, const std::vector<std::array<double, 3>>& centres) {
  const double tau = 0.8, nu = (tau - 0.5) / 3.0, g = 1e-6 * nu / (a * a);
  FluidParameters p;
  p.tau = tau;
  p.collision = CollisionModel::Trt;
  for (auto& side : p.sides) side.type = BoundaryType::Periodic;
  p.force = {g, 0.0, 0.0};
  Decomposition d(MPI_COMM_SELF, {n, n, n}, {true, true, true});
  FluidSolver solver(d, p);
  SolidField solids(d, solver.layout());
  std::vector<Disk> disks;
  for (const auto& c : centres) {
    Disk s;
    s.x = c[0], s.y = c[1], s.z = c[2], s.r = a, s.body = 0;
    disks.push_back(s);
  }
  solids.build(disks);
  solver.setSolids(&solids, {SolidOperator::NobleTorczynski, SolidWeighting::TauDependent});
  const long check = std::max(10L, long(0.1 * n * n / (4 * pi * pi * nu)));
  MacroscopicFields m;
  double u[3] = {0, 0, 0}, limit = 0, last = 0;
  for (long s = 1; s <= 2000 * check; ++s) {
    solver.step();
    if (s % check) continue;
    solver.computeMoments(m);
    double flux = 0;
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y) flux += m.rho[m.at(0, y, z)] * m.ux[m.at(0, y, z)];
    u[0] = u[1], u[1] = u[2], u[2] = flux / (double(n) * n);
    if (s < 20 * check) continue;  // the viscous modes first
    const double d1 = u[1] - u[0], d2 = u[2] - u[1];
    limit = d1 != d2 && d2 / d1 > 0 && d2 / d1 < 1 ? u[2] + d2 * (d2 / d1) / (1 - d2 / d1) : u[2];
    if (!std::isfinite(limit) || std::abs(limit - last) < 1e-7 * std::abs(limit)) break;
    last = limit;
  }
  return g * double(n) * n * n / (6 * pi * nu * a * limit);
}

// The unbounded body's K from the array's (Hasimoto 1959): a periodic array's mean flow past a
// body of drag F falls short of the unbounded one's by F 2.8373 / (6 pi mu L) to first order in
// 1/L, and the solid's volume fraction c enters next (+c for a sphere: 1/K = 1 - 1.7601 c^(1/3)
// + c, 1.7601 c^(1/3) = 2.8373 a / L), taken alike for the doublet.
double unbounded(double k, double a, int n, double c) {
  return 1.0 / (1.0 / k + 2.8373 * a / n - c);
}

}  // namespace

TEST(Clumps, DoubletDragAlongAndAcrossItsAxis) {
  // Per sphere of a touching doublet, in units of 6 pi mu a U: 0.645 along the line of centres
  // (Stimson & Jeffery 1926; Cooley & O'Neill 1969, 0.6451), 0.716 across it (Goldman, Cox &
  // Brenner 1966). The lattice's own error is taken out by the single sphere's K at the same
  // resolution and box (both converge from below at second order: test_spheres), so the ratio
  // lambda = K_doublet / (2 K_sphere) is what the test measures.
  struct Motion {
    const char* name;
    double reference;
    std::array<double, 3> axis;
  };
  for (const Motion& motion :
       {Motion{"along", 0.645, {1, 0, 0}}, Motion{"across", 0.716, {0, 1, 0}}}) {
    std::vector<double> errors;
    for (double a : {3.0, 5.0}) {
      const int n = int(std::lround(10 * a));
      const double h = 0.5 * n, c1 = 4.0 / 3.0 * pi * a * a * a / (double(n) * n * n);
      const double single = unbounded(arrayK(n, a, {{h, h, h}}), a, n, c1);
      const std::array<double, 3>& e = motion.axis;
      const double doublet = unbounded(
          arrayK(n, a, {{h - a * e[0], h - a * e[1], h}, {h + a * e[0], h + a * e[1], h}}), a, n,
          2 * c1);
      const double lambda = doublet / (2 * single);
      errors.push_back(std::abs(lambda / motion.reference - 1));
      std::printf(
          "doublet %s, a = %.0f nodes, cube %d: K sphere %.4f, K doublet %.4f, lambda "
          "%.4f (published %.3f, %+.2f %%)\n",
          motion.name, a, n, single, doublet, lambda, motion.reference,
          100 * (lambda / motion.reference - 1));
    }
    // Measured: along +0.88 % (a = 3) and -0.44 % (a = 5); across +3.02 % and +1.97 %. The
    // bound leaves room for the box's next order (the doublet's images at 2.5 lengths), which
    // the correction above takes as a sphere's.
    EXPECT_LT(errors[1], errors[0]) << motion.name;
    EXPECT_LT(errors[1], 0.025) << motion.name;
  }
}
