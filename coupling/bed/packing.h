#pragma once
// Measures of a packed bed used to bring it to a target porosity.

#include <vector>

#include "dem_engine.h"

namespace lbdem::coupling {

// Porosity of a bed in a domain of the given width: 1 - (area of the disks of radius
// radiusFactor * r inside the band) / (band area), over the band from the bottom of the domain
// to the top of the highest disk (clipped to the domain height). Exact for disks that do not
// overlap; overlaps count twice.
double bedPorosity(const std::vector<Particle>& bed, double radiusFactor, double width,
                   double height);

// The radius scale factor that brings a bed of porosity n to the target n_t when the band stays
// the same: the solid area goes as s^2, so s = sqrt((1 - n_t) / (1 - n)).
double porosityScale(double porosity, double target);

}  // namespace lbdem::coupling
