// The exact disk-rectangle overlap the solid field is built from, against a closed form
// evaluated in long double, a rigorous adaptive sub-sampling bracket, and the disk area summed
// over unit cells (SolidField itself: test_solid_field.cpp).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "measured_note.h"
#include "solid_field.h"

using namespace lbdem::lbm;

namespace {

using lbdem::test::note;
using lbdem::test::pi;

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
