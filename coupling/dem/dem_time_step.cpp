#include "dem_time_step.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace lbdem::coupling {

double rayleighTimeStep(double radius, double density, double young, double poisson) {
  constexpr double pi = 3.14159265358979323846;
  const double shear = young / (2.0 * (1.0 + poisson));
  return pi * radius * std::sqrt(density / shear) / (0.1631 * poisson + 0.8766);
}

namespace {

// The smallest radius the deck variables of a pour give, and the variable's key.
std::optional<std::pair<double, std::string>> radiusFromVariables(
    const std::vector<std::pair<std::string, double>>& variables, const std::string& section) {
  // Diameters first (the shipped pour decks size by dmin / dmax, the single-particle decks by d).
  const std::pair<const char*, double> names[] = {{"dmin", 0.5}, {"d", 0.5}, {"diameter", 0.5},
                                                  {"rmin", 1.0}, {"r", 1.0}, {"radius", 1.0}};
  for (const auto& [name, toRadius] : names) {
    for (const auto& [key, value] : variables) {
      if (key == name && value > 0.0) return std::make_pair(value * toRadius, section + "." + key);
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<DemTimeStep> demTimeStep(const CaseConfig& config, const std::vector<Particle>& bed) {
  const bool pour = config.packing.source == PackingSource::Liggghts;
  if (config.dem.deck.empty() && !pour) return std::nullopt;
  DemTimeStep t;
  if (!bed.empty()) {
    t.radius = std::numeric_limits<double>::infinity();
    for (const Particle& p : bed) t.radius = std::min(t.radius, p.radius);
    t.from = "the bed's smallest particle";
  } else {
    auto r = radiusFromVariables(config.dem.variables, "dem.variables");
    if (!r && pour) r = radiusFromVariables(config.packing.variables, "packing.variables");
    if (!r) return std::nullopt;
    t.radius = r->first;
    t.from = r->second;
  }
  t.rayleigh = rayleighTimeStep(t.radius, config.dem.density, config.dem.young, config.dem.poisson);
  t.fraction = config.dem.dt / t.rayleigh;
  return t;
}

std::string describeDemTimeStep(const CaseConfig& config, const DemTimeStep& t) {
  return fmt::format(
      "DEM: dem.dt = {:g} s is {:.3g} of the Rayleigh time step {:.3g} s of a particle of radius "
      "{:g} m ({}; E = {:g} Pa, nu = {:g}, rho = {:g} kg/m^3); dense packings need at most {:g} "
      "of it ({:.3g} s)",
      config.dem.dt, t.fraction, t.rayleigh, t.radius, t.from, config.dem.young, config.dem.poisson,
      config.dem.density, kDenseRayleighFraction, kDenseRayleighFraction * t.rayleigh);
}

std::string demTimeStepWarning(const CaseConfig& config, const DemTimeStep& t) {
  if (t.fraction <= kDenseRayleighFraction) return {};
  return fmt::format(
      "{}: dem.dt = {:g} s is {:.3g} of the Rayleigh time step {:.3g} s of the smallest particle "
      "(r = {:g} m): above {:g}, the largest stable fraction for a dense packing (Li, Xu & "
      "Thornton 2005): a DEM step of {:.3g} s or less is within it (T_R grows as "
      "sqrt(rho / E))",
      config.sourceFile, config.dem.dt, t.fraction, t.rayleigh, t.radius, kDenseRayleighFraction,
      kDenseRayleighFraction * t.rayleigh);
}

}  // namespace lbdem::coupling
