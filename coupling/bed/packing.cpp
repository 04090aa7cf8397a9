#include "packing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "radial_porosity.h"
#include "solid_field.h"

namespace lbdem::coupling {

double bedPorosity(const std::vector<Particle>& bed, double radiusFactor, double width,
                   double height) {
  if (bed.empty()) return 1.0;
  double top = 0.0;
  for (const Particle& p : bed) top = std::max(top, p.y + p.radius);
  top = std::min(top, height);
  double solid = 0.0;
  for (const Particle& p : bed) {
    solid += lbm::diskRectangleOverlap(p.x, p.y, radiusFactor * p.radius, 0.0, 0.0, width, top);
  }
  return 1.0 - solid / (width * top);
}

namespace {

// The volume of a sphere (centre height z, radius r) below the plane at height top.
double sphereBelow(double z, double r, double top) {
  const double h = std::clamp(top - (z - r), 0.0, 2.0 * r);  // height of the part below
  return M_PI * h * h * (3.0 * r - h) / 3.0;
}

}  // namespace

double bedPorosity3D(const std::vector<Particle>& bed, double radiusFactor, double width,
                     double height, double depth, std::optional<double> cylinderDiameter) {
  if (bed.empty()) return 1.0;
  double top = 0.0;
  for (const Particle& p : bed) top = std::max(top, p.z + p.radius);
  top = std::min(top, depth);
  const double x0 = 0.5 * width, y0 = 0.5 * height;
  double solid = 0.0;
  for (const Particle& p : bed) {
    const double r = radiusFactor * p.radius;
    solid += cylinderDiameter
                 ? sphereInCylinder(p.x, p.y, p.z, r, x0, y0, 0.5 * *cylinderDiameter, 0.0, top)
                 : sphereBelow(p.z, r, top);
  }
  const double section =
      cylinderDiameter ? M_PI * 0.25 * *cylinderDiameter * *cylinderDiameter : width * height;
  return 1.0 - solid / (section * top);
}

double unionPorosity(const std::vector<Particle>& bed, double radiusFactor, int dimension,
                     const std::array<double, 3>& extent, std::optional<double> cylinderDiameter,
                     const std::array<bool, 3>& periodic, double spacing) {
  if (bed.empty()) return 1.0;
  const bool threeD = dimension == 3;
  const int up = threeD ? 2 : 1;  // the axis the band runs along
  double top = 0.0;
  for (const Particle& p : bed) top = std::max(top, (threeD ? p.z : p.y) + p.radius);
  top = std::min(top, extent[std::size_t(up)]);
  // Whole numbers of samples along each axis, at most `spacing` apart: a periodic axis's samples
  // repeat exactly with its length.
  std::array<double, 3> span = extent, h{spacing, spacing, spacing};
  span[std::size_t(up)] = top;
  std::array<long, 3> n{1, 1, 1};
  for (int a = 0; a < dimension; ++a) {
    n[std::size_t(a)] = std::max(1L, long(std::ceil(span[std::size_t(a)] / spacing)));
    h[std::size_t(a)] = span[std::size_t(a)] / double(n[std::size_t(a)]);
  }
  const auto at = [&](long i, int a) { return (double(i) + 0.5) * h[std::size_t(a)]; };
  std::vector<std::uint8_t> covered(std::size_t(n[0] * n[1] * n[2]), 0);
  for (const Particle& p : bed) {
    const double r = radiusFactor * p.radius;
    const double c[3] = {p.x, p.y, threeD ? p.z : at(0, 2)};
    long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int a = 0; a < dimension; ++a) {
      const double step = h[std::size_t(a)];
      lo[a] = long(std::ceil((c[a] - r) / step - 0.5));
      hi[a] = long(std::floor((c[a] + r) / step - 0.5));
      if (!periodic[std::size_t(a)] || a == up) {
        lo[a] = std::max(lo[a], 0L);
        hi[a] = std::min(hi[a], n[std::size_t(a)] - 1);
      }
    }
    const auto wrap = [&](long i, int a) {
      const long m = n[std::size_t(a)];
      return ((i % m) + m) % m;
    };
    for (long k = lo[2]; k <= hi[2]; ++k) {
      const double dz = threeD ? at(k, 2) - c[2] : 0.0;
      for (long j = lo[1]; j <= hi[1]; ++j) {
        const double dy = at(j, 1) - c[1];
        const double left = r * r - dz * dz - dy * dy;
        if (left < 0) continue;
        const std::size_t row = std::size_t((wrap(k, 2) * n[1] + wrap(j, 1)) * n[0]);
        for (long i = lo[0]; i <= hi[0]; ++i) {
          const double dx = at(i, 0) - c[0];
          if (dx * dx <= left) covered[row + std::size_t(wrap(i, 0))] = 1;
        }
      }
    }
  }
  // The samples inside the section: the cylinder's circle about the box's axis, or the box.
  const double x0 = 0.5 * extent[0], y0 = 0.5 * extent[1];
  const double R2 = cylinderDiameter ? 0.25 * *cylinderDiameter * *cylinderDiameter : 0.0;
  double inside = 0.0, solid = 0.0;
  for (long k = 0; k < n[2]; ++k) {
    for (long j = 0; j < n[1]; ++j) {
      for (long i = 0; i < n[0]; ++i) {
        const double x = at(i, 0) - x0, y = at(j, 1) - y0;
        if (cylinderDiameter && x * x + y * y > R2) continue;
        inside += 1.0;
        solid += covered[std::size_t((k * n[1] + j) * n[0] + i)];
      }
    }
  }
  return inside > 0.0 ? 1.0 - solid / inside : 1.0;
}

double porosityScale(double porosity, double target, int dimension) {
  const double ratio = (1.0 - target) / (1.0 - porosity);
  return dimension == 3 ? std::cbrt(ratio) : std::sqrt(ratio);
}

}  // namespace lbdem::coupling
