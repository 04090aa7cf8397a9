#include "packing.h"

#include <algorithm>
#include <cmath>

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

double porosityScale(double porosity, double target) {
  return std::sqrt((1.0 - target) / (1.0 - porosity));
}

}  // namespace lbdem::coupling
