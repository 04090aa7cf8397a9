#pragma once
// The circle fit of the image packing (image_packing.cpp, step 6): the least-squares circle
// through the sub-pixel boundary points of one disk. Kasa's algebraic fit about the points'
// mean gives a start, Gauss-Newton on the geometric distances |p - c| - r refines it, and
// outliers (the necks between touching disks, points of a neighbour) are trimmed in rounds.
// Pixel units and image coordinates as in image_packing.h.
//
// Internal to lbdem_bed (tests may include it). Eigen, which does the linear algebra, stays in
// circle_fit.cpp.

#include <vector>

namespace lbdem::coupling::detail {

struct EdgePoint {
  double u, v;    // sub-pixel boundary point
  double nu, nv;  // outward direction (solid to background), an axis unit vector
};

struct Circle {
  double u = 0, v = 0, r = 0;  // centre (image coordinates) and radius [px]
};

struct FitResult {
  Circle circle;     // the fit where ok, the start otherwise
  double sigma = 0;  // robust spread of the residuals [px]
  bool ok = false;
};

// Kasa's algebraic fit to pts[idx]: least squares of x^2 + y^2 + D x + E y + F about the
// points' mean. False (c untouched) for fewer than 3 points, a singular system (collinear
// points) or no real circle.
bool kasaFit(const std::vector<EdgePoint>& pts, const std::vector<int>& idx, Circle& c);

// Gauss-Newton on the geometric distances |p - c| - r of pts[idx], from c (at most 30 steps).
// False (c untouched) for a singular step or a radius that does not stay > 0.
bool geometricFit(const std::vector<EdgePoint>& pts, const std::vector<int>& idx, Circle& c);

// The circle through pts, from start, trimming outliers (|residual| > max(3 sigma, 0.3 px),
// sigma = 1.4826 median |residual|; at most 6 rounds). ok when at least 8 points remain, they
// cover at least a quarter of the circle, and centre and radius each stay within half the
// start's radius plus 1 px of the start.
FitResult robustFit(const std::vector<EdgePoint>& pts, const Circle& start);

}  // namespace lbdem::coupling::detail
