// The leach's checks of validate() (case_validate_detail.h): the keys a leach cannot run
// without, the mineral given one way (molar_density, or grade with the mineral's molar mass and
// the particle's density), the product's diffusivity (the reagent's by default), the inlet side
// and the diffusivities' grid Peclet numbers at the irrigation's speed, a bed to leach, and the
// shrinking-particle model, which needs the DEM to settle the bed.

#include <fmt/format.h>

#include <string>

#include "case_config.h"
#include "case_validate_detail.h"
#include "grade_spread.h"

namespace lbdem::coupling::detail {

namespace {

void require(const CaseConfig& c, const std::optional<double>& value, const char* key,
             const char* what) {
  if (value) return;
  throw InputError(c.sourceFile, fmt::format("leach.{}", key), fmt::format("not given: {}", what));
}

}  // namespace

void validateLeach(CaseConfig& c) {
  CaseConfig::Leach& l = c.leach;
  if (!l.enabled) return;
  const std::string& file = c.sourceFile;
  if (!c.hasParticles()) {
    throw InputError(file, "leach",
                     "the case has no particles to leach (give particles.file, a [packing] or a "
                     "DEM deck)");
  }
  if (l.model == LeachModel::ShrinkingParticle) {
    if (c.packing.source != PackingSource::Liggghts) {
      throw InputError(file, "leach.model",
                       "\"shrinking_particle\": the particles shrink and the bed settles under "
                       "gravity in the DEM, and this case has none to settle it (a [packing] "
                       "with source = \"liggghts\", whose pour deck settles the shrunken bed); "
                       "\"shrinking_core\" keeps the particles' size");
    }
    if (!c.dem.deck.empty()) {
      throw InputError(file, "leach.model",
                       fmt::format("\"shrinking_particle\" with dem.deck = \"{}\": the bed "
                                   "settles on the packing's LIGGGHTS (packing.deck), not on a "
                                   "coupled deck; leave dem.deck out",
                                   c.dem.deck));
    }
  }
  require(c, l.duration, "duration", "the leach time in seconds (30 days are 2.592e6 s)");
  require(c, l.reagentConcentration, "reagent_concentration",
          "the reagent's concentration in the feed, mol/m^3 (10 g/L of H2SO4 is 102 mol/m^3)");
  require(c, l.reagentDiffusivity, "reagent_diffusivity",
          "the reagent's diffusivity on the lattice, m^2/s");
  require(c, l.rateConstant, "rate_constant",
          "the first-order rate constant at the core's surface, m/s");
  if (l.model == LeachModel::ShrinkingCore) {
    require(c, l.shellDiffusivity, "shell_diffusivity",
            "the reagent's effective diffusivity in the reacted shell, m^2/s");
  }
  if (!l.productDiffusivity) l.productDiffusivity = l.reagentDiffusivity;
  // The mineral: its molar density, or the grade it follows from (rhoB = grade rho_p / M).
  const bool byGrade = l.grade || l.mineralMolarMass || l.particleDensity;
  if (l.molarDensity && byGrade) {
    throw InputError(file, "leach.molar_density",
                     fmt::format("{} mol/m^3 given with {}: give the mineral one way, its molar "
                                 "density or its grade with the mineral's molar mass",
                                 *l.molarDensity,
                                 l.grade              ? "leach.grade"
                                 : l.mineralMolarMass ? "leach.mineral_molar_mass"
                                                      : "leach.particle_density"));
  }
  if (!l.molarDensity) {
    require(c, l.grade, "grade",
            "the mineral's mass fraction in the particles (or leach.molar_density, mol/m^3)");
    require(c, l.mineralMolarMass, "mineral_molar_mass", "the mineral's molar mass, kg/mol");
    if (!l.particleDensity) l.particleDensity = c.dem.density;
    // The richest particle a spread can draw (3 standard deviations of its normal deviate) may not
    // hold more than itself.
    const double richest = *l.grade * leach::largestGradeFactor(l.gradeSpread);
    if (richest > 1.0) {
      throw InputError(file, "leach.grade_spread",
                       fmt::format("{}: about a grade of {}, the richest particles (3 standard "
                                   "deviations of the spread's normal deviate) would have a "
                                   "grade of {:.4g}, above 1; lower the spread",
                                   l.gradeSpread, *l.grade, richest));
    }
  }
  l.side = soluteInlet(c, "leach", l.side);
  refuseUnresolvedDiffusivity(c, "leach", *l.reagentDiffusivity, l.maxGridPeclet, *l.side,
                              "reagent_diffusivity");
  refuseUnresolvedDiffusivity(c, "leach", *l.productDiffusivity, l.maxGridPeclet, *l.side,
                              "product_diffusivity");
}

}  // namespace lbdem::coupling::detail
