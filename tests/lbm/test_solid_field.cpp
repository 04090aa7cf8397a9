// The solid field of the immersed moving boundary: the exact disk-rectangle overlap (against a
// closed form evaluated in long double, a rigorous adaptive sub-sampling bracket, and the
// disk area summed over unit cells), and SolidField's per-cell fractions, periodic images,
// clipping, capping of over-full cells, solid velocities, ordering and rebuilds, on one rank
// and (test_solid_field_mpi) split over two.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "solid_field.h"

using namespace lbdem::lbm;

namespace {

constexpr double pi = 3.14159265358979323846;

// Prints a measured figure once (world rank 0), for the record of worst errors.
void note(const char* what, double value) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) std::printf("    [measured] %s: %.3e\n", what, value);
}

// --- Reference 1: the corner-function closed form in long double ---------------------------

using Real = long double;

// Antiderivative of sqrt(r^2 - t^2) at t, given s = sqrt(r^2 - t^2):
// G = (t s + r^2 atan2(t, s)) / 2. atan2 rather than asin(t / r), which loses half its digits
// near |t| = r, and s passed in where it is known exactly (the chord end at height Y).
Real antiderivative(Real r, Real t, Real s) { return 0.5L * (t * s + r * r * std::atan2(t, s)); }

// sqrt(r^2 - t^2) as sqrt((r - t)(r + t)).
Real halfChordRef(Real r, Real t) { return std::sqrt(std::max(Real(0), (r - t) * (r + t))); }

// Area of the disk of radius r about the origin within {x <= X, y <= Y}: for Y >= 0 the slice
// x <= X, 2 (G(X) - G(-r)), less the cap above y = Y, int_{-w}^{min(X, w)} (h - Y) dx with
// w = sqrt(r^2 - Y^2); for Y < 0 the slice less the mirror image F(X, -Y).
Real cornerArea(Real r, Real X, Real Y) {
  X = std::clamp(X, -r, r);
  Y = std::clamp(Y, -r, r);
  const Real sx = halfChordRef(r, X);
  const Real slice = 2.0L * (antiderivative(r, X, sx) - antiderivative(r, -r, 0.0L));
  if (Y < 0) return slice - cornerArea(r, X, -Y);
  const Real w = halfChordRef(r, Y);
  const Real m = std::min(X, w), sm = X < w ? sx : Y;
  const Real cap =
      m > -w ? antiderivative(r, m, sm) - antiderivative(r, -w, Y) - Y * (m + w) : 0.0L;
  return slice - cap;
}

// Overlap by inclusion-exclusion over the four corners, F(x1,y1) - F(x0,y1) - F(x1,y0) + F(x0,y0).
Real referenceOverlap(double cx, double cy, double r, double x0, double y0, double x1, double y1) {
  const Real R = r, u0 = Real(x0) - cx, u1 = Real(x1) - cx, v0 = Real(y0) - cy, v1 = Real(y1) - cy;
  return cornerArea(R, u1, v1) - cornerArea(R, u0, v1) - cornerArea(R, u1, v0) +
         cornerArea(R, u0, v0);
}

// Tolerance against the long-double reference for a rectangle of size ~1: 1e-14, the round-off
// target (the double formula works with half chords ~ r, so it loses ~ r ulp(1) absolute:
// measured 4.4e-15 worst over 2e6 boundary cells with r up to 20), plus the reference's own
// cancellation of four F ~ r^2 terms, 64 LDBL_EPSILON (r^2 + 1) (3e-15 at r = 20 with x86's
// 64-bit long double; the bound still holds, looser, where long double is double).
double referenceTolerance(double r) { return 1e-14 + 64.0 * LDBL_EPSILON * (r * r + 1.0); }

// --- Reference 2: rigorous bracket by adaptive sub-division ---------------------------------

struct Bracket {
  double inside = 0, boundary = 0;  // area of boxes surely inside / crossed by the circle
};

// Splits the box in four down to depth 0; a box whose farthest point is within r counts as
// inside, one whose nearest point is at least r away as outside, the rest recurse or, at the
// leaves, count as boundary: inside <= area <= inside + boundary.
void subdivide(double cx, double cy, double r, double x0, double y0, double x1, double y1,
               int depth, Bracket& b) {
  const double nx = std::max({x0 - cx, 0.0, cx - x1}), ny = std::max({y0 - cy, 0.0, cy - y1});
  const double fx = std::max(std::abs(x0 - cx), std::abs(x1 - cx));
  const double fy = std::max(std::abs(y0 - cy), std::abs(y1 - cy));
  const double area = (x1 - x0) * (y1 - y0);
  if (fx * fx + fy * fy <= r * r) {
    b.inside += area;
  } else if (nx * nx + ny * ny >= r * r) {
    return;
  } else if (depth == 0) {
    b.boundary += area;
  } else {
    const double xm = 0.5 * (x0 + x1), ym = 0.5 * (y0 + y1);
    subdivide(cx, cy, r, x0, y0, xm, ym, depth - 1, b);
    subdivide(cx, cy, r, xm, y0, x1, ym, depth - 1, b);
    subdivide(cx, cy, r, x0, ym, xm, y1, depth - 1, b);
    subdivide(cx, cy, r, xm, ym, x1, y1, depth - 1, b);
  }
}

// One test placement of a disk and a rectangle.
struct Placement {
  double cx, cy, r, x0, y0, x1, y1;
};

// Placements with known traps: disk inside the cell, tangent inside and outside, centre on a
// corner, a corner of the cell inside the circle only, disk smaller than a cell on an edge, a
// large disk nipping a cell, the cell inside the disk.
std::vector<Placement> specialPlacements() {
  return {
      {0.5, 0.5, 0.3, 0, 0, 1, 1},             // disk inside the cell
      {0.37, 0.61, 0.2, 0, 0, 1, 1},           // off-centre, inside
      {0.5, 0.5, 0.5, 0, 0, 1, 1},             // inscribed: tangent to all four sides
      {0.5, 0.5, std::sqrt(0.5), 0, 0, 1, 1},  // circumscribed: through all four corners
      {1.5, 0.5, 0.5, 0, 0, 1, 1},             // tangent from outside
      {0, 0, 1, 0, 0, 1, 1},                   // centre on a corner, arc through two corners
      {0, 0, 0.5, 0, 0, 1, 1},                 // centre on a corner, small
      {0, 0, 1.2, 0, 0, 1, 1},                 // corner (1, 1) outside, sides cut
      {0, 0, 1, 0.5, 0.5, 1.5, 1.5},           // only the corner (0.5, 0.5) inside the circle
      {1.0, 0.5, 0.25, 0, 0, 1, 1},            // small disk centred on an edge
      {0.5, 1.1, 0.3, 0, 0, 1, 1},             // small disk across the top edge
      {-19.0, 0.5, 19.2, 0, 0, 1, 1},          // large disk nipping the cell
      {3.3, -15.2, 16.0, 3, 0, 4, 1},          // large disk, cell near its top
      {0.2, 0.3, 5.0, 0, 0, 1, 1},             // cell inside the disk
      {10.25, 7.75, 13.0, 0, 0, 1, 1},         // arc through a cell from far away
  };
}

// Random disk-boundary cells: r log-uniform in [0.3, 20], a unit cell near a random point of
// the circle, or a rectangle of random size 0.1..3 there.
std::vector<Placement> randomPlacements(int count, unsigned seed, bool unitCells) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Placement> out;
  for (int k = 0; k < count; ++k) {
    const double r = 0.3 * std::pow(20.0 / 0.3, unit(rng));
    const double cx = 40.0 * unit(rng), cy = 30.0 * unit(rng), t = 2.0 * pi * unit(rng);
    const double px = cx + r * std::cos(t) + unit(rng) - 0.5,
                 py = cy + r * std::sin(t) + unit(rng) - 0.5;
    if (unitCells) {
      const double x0 = std::floor(px), y0 = std::floor(py);
      out.push_back({cx, cy, r, x0, y0, x0 + 1, y0 + 1});
    } else {
      const double w = 0.1 + 2.9 * unit(rng), h = 0.1 + 2.9 * unit(rng);
      out.push_back({cx, cy, r, px - w * unit(rng), py - h * unit(rng), 0, 0});
      out.back().x1 = out.back().x0 + w;
      out.back().y1 = out.back().y0 + h;
    }
  }
  return out;
}

double overlap(const Placement& p) {
  return diskRectangleOverlap(p.cx, p.cy, p.r, p.x0, p.y0, p.x1, p.y1);
}

}  // namespace

// ------------------------------------------------------------------------------------------
// diskRectangleOverlap
// ------------------------------------------------------------------------------------------

TEST(DiskRectangleOverlap, RectangleContainingTheDiskGivesPiRSquared) {
  // Exact up to the rounding of pi r^2 itself: 1e-13 relative.
  for (const double r : {0.01, 0.3, 1.0, 2.75, 20.0}) {
    for (const auto& c : {std::array<double, 2>{0.0, 0.0}, {13.37, -2.5}, {39.9, 29.1}}) {
      const double full = pi * r * r;
      EXPECT_NEAR(diskRectangleOverlap(c[0], c[1], r, c[0] - r - 1, c[1] - r - 2, c[0] + r + 0.5,
                                       c[1] + r + 3),
                  full, 1e-13 * full);
      // Tangent on all four sides.
      EXPECT_NEAR(diskRectangleOverlap(c[0], c[1], r, c[0] - r, c[1] - r, c[0] + r, c[1] + r), full,
                  1e-13 * full);
      // The same through the general path: the four quadrants about the centre.
      double sum = 0;
      for (const int sx : {-1, 1}) {
        for (const int sy : {-1, 1}) {
          sum += diskRectangleOverlap(
              c[0], c[1], r, std::min(c[0], c[0] + sx * 2 * r), std::min(c[1], c[1] + sy * 2 * r),
              std::max(c[0], c[0] + sx * 2 * r), std::max(c[1], c[1] + sy * 2 * r));
        }
      }
      EXPECT_NEAR(sum, full, 1e-13 * full);
    }
  }
}

TEST(DiskRectangleOverlap, DisjointAndDegenerateGiveZero) {
  EXPECT_EQ(diskRectangleOverlap(0, 0, 1, 2, 2, 3, 3), 0.0);           // far away
  EXPECT_EQ(diskRectangleOverlap(2, 0.5, 1.5, 3.5, 0, 4.5, 1), 0.0);   // tangent from outside (x)
  EXPECT_EQ(diskRectangleOverlap(0.5, 2, 1.5, 0, -1.5, 1, 0.5), 0.0);  // tangent from outside (y)
  EXPECT_EQ(diskRectangleOverlap(0, 0, 1, -2, -1, -1, 1), 0.0);        // tangent on the left
  // Bounding boxes overlap but the corner (0.8, 0.8) is 1.13 r away.
  EXPECT_EQ(diskRectangleOverlap(0, 0, 1, 0.8, 0.8, 2, 2), 0.0);
  EXPECT_EQ(diskRectangleOverlap(0, 0, 1, -2, -2, -0.75, -0.75), 0.0);
  // Degenerate input.
  EXPECT_EQ(diskRectangleOverlap(0.5, 0.5, 0.0, 0, 0, 1, 1), 0.0);
  EXPECT_EQ(diskRectangleOverlap(0.5, 0.5, -1.0, 0, 0, 1, 1), 0.0);
  EXPECT_EQ(diskRectangleOverlap(0.5, 0.5, 1.0, 1, 0, 1, 1), 0.0);  // zero width
  EXPECT_EQ(diskRectangleOverlap(0.5, 0.5, 1.0, 0, 1, 1, 0), 0.0);  // inverted
}

TEST(DiskRectangleOverlap, QuarterAndHalfPlanesThroughTheCentre) {
  // Relative 1e-13: each quarter is one quadrant piece, r^2/2 + (r^2/2)(pi/2 - 1).
  for (const double r : {0.3, 1.0, 7.1, 20.0}) {
    const double cx = 3.7, cy = -1.9, big = 3 * r, q = pi * r * r / 4;
    EXPECT_NEAR(diskRectangleOverlap(cx, cy, r, cx, cy, cx + big, cy + big), q, 1e-13 * q);
    EXPECT_NEAR(diskRectangleOverlap(cx, cy, r, cx - big, cy, cx, cy + big), q, 1e-13 * q);
    EXPECT_NEAR(diskRectangleOverlap(cx, cy, r, cx - big, cy - big, cx, cy), q, 1e-13 * q);
    EXPECT_NEAR(diskRectangleOverlap(cx, cy, r, cx, cy - big, cx + big, cy), q, 1e-13 * q);
    EXPECT_NEAR(diskRectangleOverlap(cx, cy, r, cx - big, cy, cx + big, cy + big), 2 * q,
                2e-13 * q);
    EXPECT_NEAR(diskRectangleOverlap(cx, cy, r, cx, cy - big, cx + big, cy + big), 2 * q,
                2e-13 * q);
  }
}

TEST(DiskRectangleOverlap, KnownValuesOfSpecialPlacements) {
  // Closed forms of the traps in the unit cell [0, 1]^2, to 2e-16 (one rounding of the value).
  const double tol = 2e-16;
  EXPECT_NEAR(diskRectangleOverlap(0.5, 0.5, 0.3, 0, 0, 1, 1), pi * 0.09, tol);  // inside
  EXPECT_NEAR(diskRectangleOverlap(0.5, 0.5, 0.5, 0, 0, 1, 1), pi / 4, tol);     // inscribed
  EXPECT_EQ(diskRectangleOverlap(0.5, 0.5, std::sqrt(0.5), 0, 0, 1, 1), 1.0);    // circumscribed
  EXPECT_NEAR(diskRectangleOverlap(0, 0, 0.5, 0, 0, 1, 1), pi / 16, tol);        // centre on corner
  EXPECT_NEAR(diskRectangleOverlap(0, 0, 1, 0, 0, 1, 1), pi / 4, tol);  // arc through 2 corners
  EXPECT_NEAR(diskRectangleOverlap(1, 0.5, 0.25, 0, 0, 1, 1), pi / 32, tol);  // half on an edge
  // Only the corner (0.5, 0.5) inside the unit circle: int_{1/2}^{sqrt 3/2} (sqrt(1 - x^2) -
  // 1/2) dx = pi / 12 - (sqrt 3 - 1) / 4.
  EXPECT_NEAR(diskRectangleOverlap(0, 0, 1, 0.5, 0.5, 1.5, 1.5), pi / 12 - (std::sqrt(3.0) - 1) / 4,
              2 * tol);
  // Cell inside the disk: exactly its area.
  EXPECT_EQ(diskRectangleOverlap(0.2, 0.3, 5.0, 0, 0, 1, 1), 1.0);
}

TEST(DiskRectangleOverlap, SymmetricPlacementsGiveEqualAreas) {
  // Centre and rectangle on a 1/1024 grid, so that mirrored and shifted coordinates are exact:
  // mirror images and shifts then differ only in the order of the quadrant sums, 4 ulp of the
  // area; the transpose swaps the roles of u and v in the formula, round-off of the half
  // chords ~ r ulp(1) each, 1e-14 of a unit area (the round-off target).
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> grid(0, 40 * 1024);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worstMirror = 0, worstTranspose = 0;
  for (int k = 0; k < 2000; ++k) {
    const double cx = grid(rng) / 1024.0, cy = grid(rng) / 1024.0;
    const double r = std::round((0.3 + 19.7 * unit(rng)) * 1024) / 1024;
    const double x0 = std::round((cx + (2 * unit(rng) - 1) * (r + 1)) * 1024) / 1024;
    const double y0 = std::round((cy + (2 * unit(rng) - 1) * (r + 1)) * 1024) / 1024;
    const double x1 = x0 + std::round((0.1 + 2.9 * unit(rng)) * 1024) / 1024;
    const double y1 = y0 + std::round((0.1 + 2.9 * unit(rng)) * 1024) / 1024;
    const double a = diskRectangleOverlap(cx, cy, r, x0, y0, x1, y1);
    const double mx = diskRectangleOverlap(cx, cy, r, 2 * cx - x1, y0, 2 * cx - x0, y1);
    const double my = diskRectangleOverlap(cx, cy, r, x0, 2 * cy - y1, x1, 2 * cy - y0);
    const double t = diskRectangleOverlap(cy, cx, r, y0, x0, y1, x1);
    const double shifted =
        diskRectangleOverlap(cx + 17, cy - 5, r, x0 + 17, y0 - 5, x1 + 17, y1 - 5);
    const double unitArea = std::max(1.0, a);
    for (const double b : {mx, my, shifted}) {
      EXPECT_NEAR(a, b, 4 * DBL_EPSILON * unitArea) << cx << " " << cy << " " << r << " " << x0;
      worstMirror = std::max(worstMirror, std::abs(a - b) / unitArea);
    }
    EXPECT_NEAR(a, t, 1e-14 * unitArea) << cx << " " << cy << " " << r << " " << x0 << " " << y0;
    worstTranspose = std::max(worstTranspose, std::abs(a - t) / unitArea);
  }
  note("mirror images and shifts, worst difference per unit area", worstMirror);
  note("transpose, worst difference per unit area", worstTranspose);
}

TEST(DiskRectangleOverlap, MatchesTheCornerClosedFormInLongDouble) {
  double worst = 0;
  auto check = [&](const Placement& p) {
    const double got = overlap(p);
    const double want = double(referenceOverlap(p.cx, p.cy, p.r, p.x0, p.y0, p.x1, p.y1));
    const double size = std::max(1.0, (p.x1 - p.x0) * (p.y1 - p.y0));
    EXPECT_NEAR(got, want, referenceTolerance(p.r) * size)
        << "disk (" << p.cx << ", " << p.cy << ", " << p.r << ") rect [" << p.x0 << ", " << p.x1
        << "] x [" << p.y0 << ", " << p.y1 << "]";
    EXPECT_GE(got, 0.0);
    EXPECT_LE(got, (p.x1 - p.x0) * (p.y1 - p.y0));
    worst = std::max(worst, std::abs(got - want) / size);
  };
  for (const Placement& p : specialPlacements()) check(p);
  for (const Placement& p : randomPlacements(20000, 11, true)) check(p);
  for (const Placement& p : randomPlacements(5000, 12, false)) check(p);
  note("vs long-double corner formula, worst error per unit area", worst);
}

TEST(DiskRectangleOverlap, LiesInsideTheAdaptiveSubsamplingBracket) {
  // Sub-division to depth 18 (boxes of 2^-18 ~ 3.8e-6): boxes surely inside give a lower
  // bound, adding those crossed by the circle an upper bound. The bracket is rigorous (up to
  // round-off in the classification, covered by 1e-13) and ~ 1.5 x arc length x 2^-18 wide.
  double worstMid = 0, widest = 0;
  std::vector<Placement> placements = specialPlacements();
  for (const Placement& p : randomPlacements(8, 21, true)) placements.push_back(p);
  for (const Placement& p : placements) {
    Bracket b;
    subdivide(p.cx, p.cy, p.r, p.x0, p.y0, p.x1, p.y1, 18, b);
    const double got = overlap(p);
    EXPECT_GE(got, b.inside - 1e-13);
    EXPECT_LE(got, b.inside + b.boundary + 1e-13);
    widest = std::max(widest, b.boundary);
    worstMid = std::max(worstMid, std::abs(got - (b.inside + 0.5 * b.boundary)));
  }
  note("adaptive bracket, widest bracket", widest);
  note("adaptive bracket, worst distance to its midpoint", worstMid);
}

TEST(DiskRectangleOverlap, UnitCellsAddUpToTheDiskArea) {
  // 300 random disks, r uniform in [0.3, 20]: the unit cells of the bounding box add up to
  // pi r^2 within 1e-12 relative (each of the ~2 pi r boundary cells is exact to ~1e-15).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const double r = 0.3 + 19.7 * unit(rng);
    const double cx = 100.0 * unit(rng) - 50.0, cy = 100.0 * unit(rng) - 50.0;
    double sum = 0;
    for (int gy = int(std::floor(cy - r)); gy < int(std::ceil(cy + r)); ++gy) {
      for (int gx = int(std::floor(cx - r)); gx < int(std::ceil(cx + r)); ++gx) {
        const double eps = diskRectangleOverlap(cx, cy, r, gx, gy, gx + 1, gy + 1);
        ASSERT_GE(eps, 0.0);
        ASSERT_LE(eps, 1.0);
        sum += eps;
      }
    }
    const double full = pi * r * r;
    EXPECT_NEAR(sum, full, 1e-12 * full) << "disk (" << cx << ", " << cy << ", " << r << ")";
    worst = std::max(worst, std::abs(sum - full) / full);
  }
  note("unit cells summed vs pi r^2, worst relative error", worst);
}

// ------------------------------------------------------------------------------------------
// SolidField on one rank
// ------------------------------------------------------------------------------------------

namespace {

constexpr int NX = 40, NY = 30;

// A single-rank field over the 40 x 30 lattice.
struct SerialField {
  Decomposition decomposition;
  Lattice lattice;
  SolidField field;
  SerialField(std::array<bool, 2> periodic)
      : decomposition(MPI_COMM_SELF, NX, NY, periodic, {1, 1}),
        lattice(NX, NY),
        field(decomposition, lattice) {}
};

double totalFraction(const SolidField& f) {
  double sum = 0;
  for (const auto& c : f.cells()) sum += c.eps;
  return sum;
}

// A disk's share of one cell by brute force over the whole lattice: every image k in
// {-1, 0, 1} along the periodic axes, velocity V + omega x (x_c - X_image).
struct Expected {
  int disk;
  double eps, ux, uy;
};
std::vector<std::vector<Expected>> bruteForce(const std::vector<Disk>& disks,
                                              std::array<bool, 2> periodic) {
  std::vector<std::vector<Expected>> out(std::size_t(NX) * NY);
  for (int i = 0; i < int(disks.size()); ++i) {
    const Disk& d = disks[i];
    for (int ky = periodic[1] ? -1 : 0; ky <= (periodic[1] ? 1 : 0); ++ky) {
      for (int kx = periodic[0] ? -1 : 0; kx <= (periodic[0] ? 1 : 0); ++kx) {
        const double X = d.x + kx * NX, Y = d.y + ky * NY;
        for (int gy = 0; gy < NY; ++gy) {
          for (int gx = 0; gx < NX; ++gx) {
            const double eps = diskRectangleOverlap(X, Y, d.r, gx, gy, gx + 1, gy + 1);
            if (eps <= 1e-14) continue;
            out[gx + NX * gy].push_back(
                {i, eps, d.vx - d.omega * (gy + 0.5 - Y), d.vy + d.omega * (gx + 0.5 - X)});
          }
        }
      }
    }
  }
  return out;
}

// Checks the field's cells against the brute force: same covered cells, in increasing memory
// index, contiguous entries in disk order with the right disk, fraction and velocity (1e-15:
// the same arithmetic; the cap of over-full cells to 1 redone here).
void checkAgainstBruteForce(const SolidField& f, const Lattice& lattice,
                            const std::vector<Disk>& disks, std::array<bool, 2> periodic) {
  const auto expected = bruteForce(disks, periodic);
  std::size_t covered = 0;
  for (const auto& e : expected) covered += !e.empty();
  ASSERT_EQ(f.cells().size(), covered);
  int next = 0;
  std::ptrdiff_t previous = -1;
  for (const auto& c : f.cells()) {
    EXPECT_GT(c.index, previous);
    previous = c.index;
    EXPECT_EQ(c.index, lattice.index(c.x, c.y));
    EXPECT_EQ(c.first, next);
    next += c.count;
    const auto& want = expected[c.x + NX * c.y];
    ASSERT_EQ(c.count, int(want.size())) << "cell " << c.x << ", " << c.y;
    double raw = 0;
    for (const auto& w : want) raw += w.eps;
    const double scale = raw > 1 ? 1 / raw : 1;
    double sum = 0;
    for (int k = 0; k < c.count; ++k) {
      const auto& e = f.entries()[c.first + k];
      EXPECT_EQ(e.disk, want[k].disk);
      EXPECT_NEAR(e.eps, want[k].eps * scale, 1e-15);
      EXPECT_NEAR(e.ux, want[k].ux, 1e-15);
      EXPECT_NEAR(e.uy, want[k].uy, 1e-15);
      if (k > 0) {
        EXPECT_GE(e.disk, f.entries()[c.first + k - 1].disk);
      }
      sum += e.eps;
    }
    EXPECT_EQ(c.eps, sum) << "cell total is not the sum of its entries";
    EXPECT_LE(c.eps, 1.0);
    EXPECT_EQ(f.fraction(c.x, c.y), c.eps);
  }
  EXPECT_EQ(next, int(f.entries().size()));
}

}  // namespace

TEST(SolidField, DiskInsideTheDomainSumsToItsArea) {
  SerialField s({false, false});
  EXPECT_EQ(s.field.fraction(20, 14), 0.0);  // nothing before the first build
  EXPECT_TRUE(s.field.cells().empty());
  const Disk d{20.3, 14.6, 6.2};
  s.field.build({d});
  const double full = pi * d.r * d.r;
  EXPECT_NEAR(totalFraction(s.field), full, 1e-12 * full);
  note("SolidField disk inside, relative error of the sum",
       std::abs(totalFraction(s.field) - full) / full);
  // Cells fully inside are exactly 1; the field agrees with fraction().
  EXPECT_EQ(s.field.fraction(20, 14), 1.0);
  const auto field = s.field.fractionField();
  ASSERT_EQ(field.size(), std::size_t(NX * NY));
  double sum = 0;
  for (int y = 0; y < NY; ++y) {
    for (int x = 0; x < NX; ++x) {
      EXPECT_EQ(field[x + NX * y], s.field.fraction(x, y));
      sum += field[x + NX * y];
    }
  }
  EXPECT_NEAR(sum, full, 1e-12 * full);
  checkAgainstBruteForce(s.field, s.lattice, {d}, {false, false});
}

TEST(SolidField, DiskAcrossAPeriodicBoundaryCoversBothSides) {
  {  // periodic x: the disk at x = 1.2 also covers x = 36..39 through its image at 41.2
    SerialField s({true, false});
    const Disk d{1.2, 15.3, 4.5, 0.01, -0.02, 0.003};
    s.field.build({d});
    const double full = pi * d.r * d.r;
    EXPECT_NEAR(totalFraction(s.field), full, 1e-12 * full);
    EXPECT_GT(s.field.fraction(0, 15), 0.0);
    EXPECT_GT(s.field.fraction(39, 15), 0.0);
    EXPECT_GT(s.field.fraction(37, 15), 0.0);
    checkAgainstBruteForce(s.field, s.lattice, {d}, {true, false});
  }
  {  // both periodic: a disk on the corner covers all four corners (diagonal images)
    SerialField s({true, true});
    const Disk d{39.6, 0.3, 3.7, 0.0, 0.0, -0.01};
    s.field.build({d});
    const double full = pi * d.r * d.r;
    EXPECT_NEAR(totalFraction(s.field), full, 1e-12 * full);
    EXPECT_GT(s.field.fraction(0, 0), 0.0);
    EXPECT_GT(s.field.fraction(39, 0), 0.0);
    EXPECT_GT(s.field.fraction(0, 29), 0.0);
    EXPECT_GT(s.field.fraction(39, 29), 0.0);
    checkAgainstBruteForce(s.field, s.lattice, {d}, {true, true});
  }
  {  // a centre given outside the domain is the same disk
    SerialField a({true, true}), b({true, true});
    a.field.build({{39.6, 0.3, 3.7}});
    b.field.build({{-0.4, 30.3, 3.7}});
    EXPECT_NEAR(totalFraction(b.field), totalFraction(a.field), 1e-12);
    for (int y = 0; y < NY; ++y) {
      for (int x = 0; x < NX; ++x)
        EXPECT_NEAR(a.field.fraction(x, y), b.field.fraction(x, y), 1e-13);
    }
  }
}

TEST(SolidField, NonPeriodicBoundaryClipsTheDisk) {
  SerialField s({false, false});
  const Disk d{1.2, 15.3, 4.5};
  s.field.build({d});
  const double inDomain = diskRectangleOverlap(d.x, d.y, d.r, 0, 0, NX, NY);
  EXPECT_LT(totalFraction(s.field), pi * d.r * d.r - 1.0);
  EXPECT_NEAR(totalFraction(s.field), inDomain, 1e-12 * inDomain);
  for (const auto& c : s.field.cells()) EXPECT_LT(c.x, 10);
  EXPECT_EQ(s.field.fraction(39, 15), 0.0);
  checkAgainstBruteForce(s.field, s.lattice, {d}, {false, false});
  // A disk wholly outside the domain, and a degenerate one, give nothing.
  s.field.build({{-10.0, 15.0, 3.0}, {20.0, 15.0, 0.0}, {20.0, 15.0, -1.0}});
  EXPECT_TRUE(s.field.cells().empty());
  EXPECT_TRUE(s.field.entries().empty());
}

TEST(SolidField, OverlappingDisksNeverExceedOne) {
  SerialField s({false, false});
  const std::vector<Disk> disks = {{15.0, 15.0, 5.0}, {16.5, 15.5, 5.0}};
  s.field.build(disks);
  int overfull = 0;
  for (const auto& c : s.field.cells()) {
    EXPECT_LE(c.eps, 1.0);
    double raw = 0, sum = 0;
    for (int k = 0; k < c.count; ++k) {
      const auto& e = s.field.entries()[c.first + k];
      const Disk& d = disks[e.disk];
      raw += diskRectangleOverlap(d.x, d.y, d.r, c.x, c.y, c.x + 1, c.y + 1);
      sum += e.eps;
    }
    if (raw > 1) {
      ++overfull;
      EXPECT_EQ(c.eps, 1.0);
      EXPECT_EQ(sum, 1.0) << "entries of a full shared cell must add to exactly 1";
      for (int k = 0; k < c.count; ++k) {  // shares in proportion to the raw overlaps
        const auto& e = s.field.entries()[c.first + k];
        const Disk& d = disks[e.disk];
        EXPECT_NEAR(e.eps, diskRectangleOverlap(d.x, d.y, d.r, c.x, c.y, c.x + 1, c.y + 1) / raw,
                    1e-15);
      }
    }
  }
  EXPECT_GT(overfull, 20);
  // Cell [15, 16] x [15, 16] lies inside both disks: two entries of exactly 1/2.
  const auto it = std::find_if(s.field.cells().begin(), s.field.cells().end(),
                               [](const SolidField::Cell& c) { return c.x == 15 && c.y == 15; });
  ASSERT_NE(it, s.field.cells().end());
  ASSERT_EQ(it->count, 2);
  EXPECT_EQ(s.field.entries()[it->first].disk, 0);
  EXPECT_EQ(s.field.entries()[it->first + 1].disk, 1);
  EXPECT_EQ(s.field.entries()[it->first].eps, 0.5);
  EXPECT_EQ(s.field.entries()[it->first + 1].eps, 0.5);
  EXPECT_EQ(it->eps, 1.0);
  checkAgainstBruteForce(s.field, s.lattice, disks, {false, false});
}

TEST(SolidField, SolidVelocityOfARotatingTranslatingDisk) {
  // u = V + omega e_z x (x_c - X) = (vx - omega (y_c - Y), vy + omega (x_c - X)).
  SerialField s({false, false});
  const Disk d{20.3, 14.6, 6.2, 0.013, -0.021, 0.0037};
  s.field.build({d});
  ASSERT_FALSE(s.field.cells().empty());
  for (const auto& c : s.field.cells()) {
    const auto& e = s.field.entries()[c.first];
    const double xc = c.x + 0.5, yc = c.y + 0.5;
    EXPECT_NEAR(e.ux, d.vx - d.omega * (yc - d.y), 1e-16);
    EXPECT_NEAR(e.uy, d.vy + d.omega * (xc - d.x), 1e-16);
  }
  // Across a periodic boundary the image's centre is used: X = 41.2 for the cells at x >= 36.
  SerialField p({true, false});
  const Disk e{1.2, 15.3, 4.5, 0.01, -0.02, 0.003};
  p.field.build({e});
  int images = 0;
  for (const auto& c : p.field.cells()) {
    const double X = c.x >= 20 ? e.x + NX : e.x;
    images += c.x >= 20;
    const auto& en = p.field.entries()[c.first];
    EXPECT_NEAR(en.ux, e.vx - e.omega * (c.y + 0.5 - e.y), 1e-16);
    EXPECT_NEAR(en.uy, e.vy + e.omega * (c.x + 0.5 - X), 1e-16);
  }
  EXPECT_GT(images, 0);
}

TEST(SolidField, CellsAreSortedAndEntriesPointAtTheirDisks) {
  // Six disks, some overlapping, some across the periodic x boundary or clipped in y.
  const std::vector<Disk> disks = {{5.5, 5.5, 3.2, 0.01, 0.0, 0.001},  {8.1, 7.0, 2.5, 0, 0.02, 0},
                                   {38.7, 20.2, 4.1, -0.01, 0, 0.002}, {1.0, 22.0, 2.0},
                                   {20.0, 28.9, 3.3, 0, 0, -0.004},    {21.7, 27.5, 0.4}};
  for (const auto periodic : {std::array<bool, 2>{true, false}, {false, false}, {true, true}}) {
    SerialField s(periodic);
    s.field.build(disks);
    checkAgainstBruteForce(s.field, s.lattice, disks, periodic);
  }
}

TEST(SolidField, RebuildingLeavesNoStaleCellsAndReusesStorage) {
  SerialField s({true, true}), fresh({true, true});
  const Disk a{10.3, 12.7, 4.0}, moved{27.1, 16.4, 4.0};
  s.field.build({a});
  s.field.build({moved});
  fresh.field.build({moved});
  ASSERT_EQ(s.field.cells().size(), fresh.field.cells().size());
  for (std::size_t k = 0; k < s.field.cells().size(); ++k) {
    const auto &c = s.field.cells()[k], &f = fresh.field.cells()[k];
    EXPECT_EQ(c.index, f.index);
    EXPECT_EQ(c.eps, f.eps);
    EXPECT_EQ(c.count, f.count);
    EXPECT_EQ(c.first, f.first);
  }
  EXPECT_EQ(s.field.entries().size(), fresh.field.entries().size());
  EXPECT_EQ(s.field.fraction(10, 12), 0.0);
  const auto field = s.field.fractionField();
  double sum = 0;
  for (const double e : field) sum += e;
  EXPECT_NEAR(sum, pi * 16.0, 1e-12 * pi * 16.0);

  // Once the sizes have settled, a rebuild with as many cells or fewer keeps the same storage.
  s.field.build({{20.0, 15.0, 8.0}});
  const auto* cells = s.field.cells().data();
  const auto* entries = s.field.entries().data();
  const std::size_t most = s.field.cells().size();
  for (const Disk& d : {Disk{20.0, 15.0, 8.0}, Disk{5.0, 5.0, 3.0}, Disk{20.5, 14.5, 7.5}}) {
    s.field.build({d});
    ASSERT_LE(s.field.cells().size(), most);
    EXPECT_EQ(s.field.cells().data(), cells);
    EXPECT_EQ(s.field.entries().data(), entries);
  }
}

// ------------------------------------------------------------------------------------------
// SolidField split over the ranks of MPI_COMM_WORLD (one rank under test_solid_field)
// ------------------------------------------------------------------------------------------

TEST(SolidFieldMpi, RanksTogetherGiveTheSingleRankField) {
  // Disks across the rank boundaries (x = 20 and y = 15 for two ranks), one across the
  // periodic corner, two overlapping (capped cells). Each cell is computed by exactly the same
  // arithmetic on whichever rank owns it, so the gathered field must equal the single-rank one
  // bit for bit; the totals (summed in another order) agree to 1e-13 relative.
  const std::vector<Disk> disks = {
      {20.3, 14.6, 6.2, 0.01, 0, 0.002}, {24.9, 12.1, 4.0}, {39.2, 29.5, 3.3}, {19.5, 2.0, 1.7}};
  int size = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  for (const auto periodic : {std::array<bool, 2>{false, false}, {true, true}, {true, false}}) {
    SerialField single(periodic);
    single.field.build(disks);
    const auto reference = single.field.fractionField();
    const double refTotal = totalFraction(single.field);
    const double refCells = double(single.field.cells().size());
    const double refEntries = double(single.field.entries().size());
    for (int px = 1; px <= size; ++px) {
      if (size % px) continue;
      Decomposition d(MPI_COMM_WORLD, NX, NY, periodic, {px, size / px});
      Lattice lattice(d.local().nx, d.local().ny);
      SolidField f(d, lattice);
      f.build(disks);
      double sums[3] = {totalFraction(f), double(f.cells().size()), double(f.entries().size())};
      MPI_Allreduce(MPI_IN_PLACE, sums, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
      EXPECT_NEAR(sums[0], refTotal, 1e-13 * refTotal) << "grid " << px << " x " << size / px;
      EXPECT_EQ(sums[1], refCells) << "each covered cell must be counted once";
      EXPECT_EQ(sums[2], refEntries);
      for (const auto& c : f.cells()) {
        EXPECT_GE(c.x, 0);
        EXPECT_LT(c.x, d.local().nx);
        EXPECT_GE(c.y, 0);
        EXPECT_LT(c.y, d.local().ny);
        EXPECT_EQ(c.index, lattice.index(c.x, c.y));
      }
      const auto gathered = d.gather(f.fractionField());
      if (rank == 0) {
        ASSERT_EQ(gathered.size(), reference.size());
        int differing = 0;
        for (std::size_t k = 0; k < gathered.size(); ++k) differing += gathered[k] != reference[k];
        EXPECT_EQ(differing, 0) << "grid " << px << " x " << size / px;
        if (px == size && periodic[0]) {
          note("ranks vs single rank, relative difference of the total",
               std::abs(sums[0] - refTotal) / refTotal);
        }
      }
    }
  }
}

// The incremental rebuild: a disk that moved less than the tolerance keeps its cells and
// fractions (the version does not change) while its solid velocity follows it; one that moved
// more is mapped again, to exactly what a fresh field gives.
TEST(SolidField, IncrementalBuildRemapsOnlyDisksThatMoved) {
  SerialField s({true, false});
  std::vector<Disk> disks = {{10.3, 14.6, 5.2, 0.01, 0.0, 0.002},
                             {28.7, 12.1, 4.1, 0.0, -0.01, 0.0}};
  s.field.build(disks, 1e-3);
  const long version = s.field.version();
  const std::vector<double> before = s.field.fractionField();

  disks[0].x += 5e-4;  // under the tolerance
  disks[0].vx = 0.03;  // and a new velocity
  s.field.build(disks, 1e-3);
  EXPECT_EQ(s.field.version(), version);
  EXPECT_EQ(s.field.fractionField(), before);
  for (const auto& cell : s.field.cells()) {
    for (int k = cell.first; k < cell.first + cell.count; ++k) {
      const auto& e = s.field.entries()[std::size_t(k)];
      if (e.disk != 0) continue;
      EXPECT_DOUBLE_EQ(e.ux, 0.03 - 0.002 * (cell.y + 0.5 - disks[0].y));
      EXPECT_DOUBLE_EQ(e.uy, 0.002 * (cell.x + 0.5 - disks[0].x));
    }
  }

  disks[1].y += 0.3;  // beyond it: remapped, the other disk kept
  s.field.build(disks, 1e-3);
  EXPECT_GT(s.field.version(), version);
  SerialField fresh({true, false});
  std::vector<Disk> mapped = disks;
  mapped[0].x -= 5e-4;  // where disk 0 was last mapped
  fresh.field.build(mapped);
  EXPECT_EQ(s.field.fractionField(), fresh.field.fractionField());
  // Tolerance 0: any motion remaps.
  disks[0].x += 1e-9;
  s.field.build(disks);
  SerialField exact({true, false});
  exact.field.build(disks);
  EXPECT_EQ(s.field.fractionField(), exact.field.fractionField());
}
