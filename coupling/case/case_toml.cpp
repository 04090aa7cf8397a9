// The resolved case as TOML: every key, defaults included, choices as their text (choices.h).
// Read back by parseCase, it gives the same case (checkpoints store it; `check --print`).
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "case_config.h"

namespace lbdem::coupling {

namespace {

// A deck variable as it was given: an integer stays an integer.
void insertVariable(toml::table& t, const std::string& name, double value,
                    const std::vector<std::string>& integers) {
  if (std::find(integers.begin(), integers.end(), name) != integers.end() &&
      std::abs(value) < 9e15 && value == std::floor(value)) {
    t.insert(name, int64_t(value));
  } else {
    t.insert(name, value);
  }
}

bool numberChar(char ch) {
  return std::isdigit(static_cast<unsigned char>(ch)) || ch == '.' || ch == 'e' || ch == 'E' ||
         ch == '+' || ch == '-';
}

// toml++ prints a float with 17 digits (0.00029999999999999997): each float of the values is
// printed again as the shortest text that reads back to the same number (0.0003), keeping the
// ".0" that makes it a float. Strings, keys, comments and integers are left as they are.
std::string shortestNumbers(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    const auto trimmed = line.find_first_not_of(" \t");
    if (eq == std::string::npos || (trimmed != std::string::npos && line[trimmed] == '#')) {
      out += line + "\n";
      continue;
    }
    out.append(line, 0, eq + 1);
    char quote = 0;
    for (std::size_t i = eq + 1; i < line.size();) {
      const char ch = line[i];
      if (quote) {
        out += ch;
        if (ch == '\\' && quote == '"' && i + 1 < line.size()) {
          out += line[i + 1];
          i += 2;
          continue;
        }
        if (ch == quote) quote = 0;
        ++i;
        continue;
      }
      if (ch == '"' || ch == '\'') {
        quote = ch;
        out += ch;
        ++i;
        continue;
      }
      const bool start = std::isdigit(static_cast<unsigned char>(ch)) ||
                         ((ch == '-' || ch == '+') && i + 1 < line.size() &&
                          std::isdigit(static_cast<unsigned char>(line[i + 1])));
      if (!start) {
        out += ch;
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < line.size() && numberChar(line[j])) ++j;
      const std::string token = line.substr(i, j - i);
      if (token.find_first_of(".eE") != std::string::npos) {
        char* end = nullptr;
        const double v = std::strtod(token.c_str(), &end);
        if (end == token.c_str() + token.size() && std::isfinite(v)) {
          std::string shortest = fmt::format("{}", v);
          if (shortest.find_first_of(".e") == std::string::npos) shortest += ".0";
          out += shortest;
          i = j;
          continue;
        }
      }
      out += token;
      i = j;
    }
    out += "\n";
  }
  return out;
}

}  // namespace

std::string toToml(const CaseConfig& c) {
  using lbm::BoundaryType;
  const bool threeD = c.domain.threeD();
  // A vector of the case: two components in 2D, three in 3D.
  auto vec = [threeD](auto a) {
    return threeD ? toml::array{a[0], a[1], a[2]} : toml::array{a[0], a[1]};
  };
  toml::table fluid{{"rho", c.fluid.rho},
                    {"collision", choiceName(c.fluid.collision)},
                    {"equilibrium", choiceName(c.fluid.equilibrium)},
                    {"precision", choiceName(c.fluid.precision)},
                    {"magic", c.fluid.magic},
                    {"body_acceleration", vec(c.fluid.bodyAcceleration)},
                    {"initial_velocity", vec(c.fluid.initialVelocity)}};
  if (c.fluid.nu) fluid.insert("nu", *c.fluid.nu);
  if (c.fluid.dt) fluid.insert("dt", *c.fluid.dt);
  if (c.fluid.tau) fluid.insert("tau", *c.fluid.tau);
  toml::table boundary;
  for (int s = 0; s < 2 * c.domain.dimension; ++s) {
    const SideConfig& side = c.sides[s];
    toml::table t{{"type", choiceName(side.type)}};
    if (side.type == BoundaryType::Wall || side.type == BoundaryType::Velocity) {
      t.insert("velocity", vec(side.velocity));
    }
    if (side.type == BoundaryType::Pressure) t.insert("pressure", side.pressure);
    if (side.type == BoundaryType::Velocity) t.insert("profile", choiceName(side.profile));
    boundary.insert(lbm::sideName(lbm::Side(s)), t);
  }
  toml::table run{{"max_steps", int64_t(c.run.maxSteps)},
                  {"steady_tolerance", c.run.steadyTolerance},
                  {"progress_interval", c.run.progressInterval}};
  if (c.run.endTime) run.insert("end_time", *c.run.endTime);
  if (c.run.steadyWindow) run.insert("steady_window", *c.run.steadyWindow);
  if (c.run.checkpointInterval) run.insert("checkpoint_interval", *c.run.checkpointInterval);
  if (c.run.coarseLevels) run.insert("coarse_levels", int64_t(*c.run.coarseLevels));
  toml::table output{{"vtk", c.output.vtk}, {"hdf5", c.output.hdf5}};
  if (c.output.interval) output.insert("interval", *c.output.interval);
  toml::table particles{{"motion", choiceName(c.particles.motion)},
                        {"hydraulic_radius_ratio", c.particles.hydraulicRadiusRatio},
                        {"solid_operator", choiceName(c.particles.solidOperator)},
                        {"weighting", choiceName(c.particles.weighting)}};
  if (!c.particles.file.empty()) particles.insert("file", c.particles.file);
  if (c.particles.remapDistance) particles.insert("remap_distance", *c.particles.remapDistance);
  toml::table dem{{"dt", c.dem.dt},
                  {"density", c.dem.density},
                  {"young", c.dem.young},
                  {"poisson", c.dem.poisson},
                  {"restitution", c.dem.restitution},
                  {"friction", c.dem.friction},
                  {"gravity", vec(c.dem.gravity)}};
  if (!c.dem.deck.empty()) dem.insert("deck", c.dem.deck);
  toml::table variables;
  for (const auto& [k, v] : c.dem.variables)
    insertVariable(variables, k, v, c.dem.integerVariables);
  dem.insert("variables", variables);
  toml::table irrigation{{"column_diameter", c.irrigation.columnDiameter},
                         {"mapping", choiceName(c.irrigation.mapping)},
                         {"inlet", choiceName(c.irrigation.inlet)},
                         {"side", choiceName(c.irrigation.side)},
                         {"tolerance", c.irrigation.tolerance}};
  if (c.irrigation.rate) irrigation.insert("rate", *c.irrigation.rate);
  if (c.irrigation.controlInterval)
    irrigation.insert("control_interval", *c.irrigation.controlInterval);
  toml::table tracer{
      {"diffusivity", c.tracer.diffusivity},       {"injection", choiceName(c.tracer.injection)},
      {"pulse_duration", c.tracer.pulseDuration},  {"concentration", c.tracer.concentration},
      {"max_grid_peclet", c.tracer.maxGridPeclet}, {"snapshots", c.tracer.snapshots}};
  if (c.tracer.duration) tracer.insert("duration", *c.tracer.duration);
  if (c.tracer.timeStep) tracer.insert("time_step", *c.tracer.timeStep);
  if (c.tracer.side) tracer.insert("side", choiceName(*c.tracer.side));
  const CaseConfig::Leach& l = c.leach;
  toml::table leach{{"model", choiceName(l.model)},
                    {"product_per_mineral", l.productPerMineral},
                    {"stoichiometry", l.stoichiometry},
                    {"conversion_step", l.conversionStep},
                    {"steady_tolerance", l.steadyTolerance},
                    {"max_grid_peclet", l.maxGridPeclet},
                    {"snapshots", l.snapshots}};
  for (const auto& [key, value] : {std::pair{"duration", l.duration},
                                   {"reagent_concentration", l.reagentConcentration},
                                   {"reagent_diffusivity", l.reagentDiffusivity},
                                   {"product_diffusivity", l.productDiffusivity},
                                   {"molar_density", l.molarDensity},
                                   {"grade", l.grade},
                                   {"mineral_molar_mass", l.mineralMolarMass},
                                   {"particle_density", l.particleDensity},
                                   {"rate_constant", l.rateConstant},
                                   {"shell_diffusivity", l.shellDiffusivity},
                                   {"time_step", l.timeStep}}) {
    if (value) leach.insert(key, *value);
  }
  if (l.side) leach.insert("side", choiceName(*l.side));
  if (l.model == LeachModel::ShrinkingParticle) leach.insert("settle_time", l.settleTime);
  if (l.gradeSpread > 0.0) {
    leach.insert("grade_spread", l.gradeSpread);
    leach.insert("grade_seed", l.gradeSeed);
  }
  toml::table packing{{"porosity_of", choiceName(c.packing.porosityOf)},
                      {"relax_time", c.packing.relaxTime},
                      {"method", choiceName(c.packing.method)},
                      {"solid_is_dark", c.packing.solidIsDark},
                      {"levels", choiceName(c.packing.levels)}};
  if (c.packing.source != PackingSource::None) {
    packing.insert("source", choiceName(c.packing.source));
  }
  if (!c.packing.deck.empty()) packing.insert("deck", c.packing.deck);
  if (!c.packing.file.empty()) packing.insert("file", c.packing.file);
  if (!c.packing.image.empty()) packing.insert("image", c.packing.image);
  if (c.packing.pixelSize > 0) packing.insert("pixel_size", c.packing.pixelSize);
  if (c.packing.threshold) packing.insert("threshold", *c.packing.threshold);
  if (c.packing.targetPorosity) packing.insert("target_porosity", *c.packing.targetPorosity);
  toml::table packingVariables;
  for (const auto& [k, v] : c.packing.variables)
    insertVariable(packingVariables, k, v, c.packing.integerVariables);
  packing.insert("variables", packingVariables);
  toml::table root{
      {"domain", toml::table{{"dx", c.domain.dx},
                             {"width", c.domain.width},
                             {"height", c.domain.height},
                             {"depth", c.domain.depth}}},
      {"fluid", fluid},
      {"boundary", boundary},
      {"particles", particles},
      {"packing", packing},
      {"dem", dem},
      {"irrigation", irrigation},
      {"run", run},
      {"output", output},
      {"parallel", toml::table{{"grid", vec(c.parallel.grid)}, {"threads", c.parallel.threads}}},
  };
  if (threeD) root["domain"].as_table()->insert("dimension", 3);
  if (c.domain.cylinderDiameter)
    root["domain"].as_table()->insert("cylinder_diameter", *c.domain.cylinderDiameter);
  if (c.tracer.enabled) root.insert("tracer", tracer);
  if (c.leach.enabled) root.insert("leach", leach);
  std::ostringstream s;
  s << fmt::format("# resolved case from {} ({} nodes)\n", c.sourceFile, c.domain.sizeText());
  std::ostringstream body;
  body << root << "\n";
  s << shortestNumbers(body.str());
  return s.str();
}

std::string tomlSection(const CaseConfig& config, const std::string& section) {
  std::istringstream in(toToml(config));
  std::string line, keys;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[')
      inside = line == "[" + section + "]" || line.rfind("[" + section + ".", 0) == 0;
    if (inside) keys += line + "\n";
  }
  return keys;
}

}  // namespace lbdem::coupling
