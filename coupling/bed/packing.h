#pragma once
// Measures of a packed bed used to bring it to a target porosity.

#include <array>
#include <optional>
#include <vector>

#include "dem_engine.h"

namespace lbdem::coupling {

// Porosity of a bed in a domain of the given width: 1 - (area of the disks of radius
// radiusFactor * r inside the band) / (band area), over the band from the bottom of the domain
// to the top of the highest disk (clipped to the domain height). Exact for disks that do not
// overlap; overlaps count twice.
double bedPorosity(const std::vector<Particle>& bed, double radiusFactor, double width,
                   double height);

// The same for a 3D bed: 1 - (volume of the spheres of radius radiusFactor * r inside the band)
// / (band volume), the band from z = 0 to the top of the highest sphere (clipped to the depth),
// inside the column's wall (a cylinder of the given diameter about the box's vertical axis) or
// the box's section without one. Exact for spheres that do not overlap.
double bedPorosity3D(const std::vector<Particle>& bed, double radiusFactor, double width,
                     double height, double depth, std::optional<double> cylinderDiameter);

// The porosity of the union of the disks (2D) or spheres (3D) of radius radiusFactor * r, over
// the band and the section bedPorosity and bedPorosity3D use (to the top of the highest
// particle's contact radius, inside the column's wall where there is one): overlapping parts
// count once, as the fluid sees them. Sampled at the centres of a grid of the given spacing
// (dx / 2 in the run's report); on a periodic axis (periodic[a]) the parts beyond a face come
// in through the opposite one. extent: width, height (and depth in 3D).
double unionPorosity(const std::vector<Particle>& bed, double radiusFactor, int dimension,
                     const std::array<double, 3>& extent, std::optional<double> cylinderDiameter,
                     const std::array<bool, 3>& periodic, double spacing);

// The radius scale factor that brings a bed of porosity n to the target n_t when the band stays
// the same: the solid area (2D) or volume (3D) goes as s^dimension, so
// s = ((1 - n_t) / (1 - n))^(1 / dimension).
double porosityScale(double porosity, double target, int dimension = 2);

}  // namespace lbdem::coupling
