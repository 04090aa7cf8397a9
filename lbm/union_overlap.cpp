#include "union_overlap.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "solid_field.h"
#include "sphere_overlap.h"

namespace lbdem::lbm {

namespace {

constexpr int kMaxBalls = 64;  // balls of one body meeting one box (a clump of a few spheres)

struct Extent {
  double lo[3], hi[3];
};

double overlap(const Ball& b, const Extent& x, int dimension) {
  return dimension == 3 ? sphereBoxOverlap(b.x, b.y, b.z, b.r, x.lo[0], x.lo[1], x.lo[2], x.hi[0],
                                           x.hi[1], x.hi[2])
                        : diskRectangleOverlap(b.x, b.y, b.r, x.lo[0], x.lo[1], x.hi[0], x.hi[1]);
}

double measure(const Extent& x, int dimension) {
  double m = 1.0;
  for (int a = 0; a < dimension; ++a) m *= x.hi[a] - x.lo[a];
  return m;
}

// The union's measure in box x of the balls listed (indices into balls).
double unionIn(const Ball* balls, const int* list, int count, int dimension, const Extent& x,
               int depth) {
  int cut[kMaxBalls];
  int cuts = 0;
  for (int k = 0; k < count; ++k) {
    const Ball& b = balls[list[k]];
    const double c[3] = {b.x, b.y, b.z};
    double near = 0.0, far = 0.0;
    for (int a = 0; a < dimension; ++a) {
      const double d = std::max({x.lo[a] - c[a], 0.0, c[a] - x.hi[a]});
      const double e = std::max(std::abs(c[a] - x.lo[a]), std::abs(x.hi[a] - c[a]));
      near += d * d;
      far += e * e;
    }
    if (near >= b.r * b.r) continue;                     // outside
    if (far <= b.r * b.r) return measure(x, dimension);  // inside
    cut[cuts++] = list[k];
  }
  if (cuts == 0) return 0.0;
  if (cuts == 1) return overlap(balls[cut[0]], x, dimension);
  if (depth == 0) {
    double largest = 0.0, sum = 0.0;
    for (int k = 0; k < cuts; ++k) {
      const double v = overlap(balls[cut[k]], x, dimension);
      largest = std::max(largest, v);
      sum += v;
    }
    return 0.5 * (largest + std::min(sum, measure(x, dimension)));
  }
  double total = 0.0;
  const int children = 1 << dimension;
  for (int child = 0; child < children; ++child) {
    Extent y = x;
    for (int a = 0; a < dimension; ++a) {
      const double mid = 0.5 * (x.lo[a] + x.hi[a]);
      if (child >> a & 1)
        y.lo[a] = mid;
      else
        y.hi[a] = mid;
    }
    total += unionIn(balls, cut, cuts, dimension, y, depth - 1);
  }
  return total;
}

}  // namespace

double unionBoxOverlap(const Ball* balls, int count, int dimension, double x0, double y0, double z0,
                       double x1, double y1, double z1, int depth) {
  count = std::min(count, kMaxBalls);
  int list[kMaxBalls];
  for (int k = 0; k < count; ++k) list[k] = k;
  const Extent box{{x0, y0, z0}, {x1, y1, z1}};
  return std::min(unionIn(balls, list, count, dimension, box, depth), measure(box, dimension));
}

}  // namespace lbdem::lbm
