// The resolved case as TOML: every key, defaults included, choices as their text (choices.h).
// Read back by parseCase, it gives the same case (checkpoints store it; `check --print`).
#include <fmt/format.h>
#include <toml++/toml.h>

#include <sstream>

#include "case_config.h"

namespace lbdem::coupling {

std::string toToml(const CaseConfig& c) {
  using lbm::BoundaryType;
  auto arr = [](auto a) { return toml::array{a[0], a[1]}; };
  toml::table fluid{{"rho", c.fluid.rho},
                    {"collision", choiceName(c.fluid.collision)},
                    {"magic", c.fluid.magic},
                    {"body_acceleration", arr(c.fluid.bodyAcceleration)},
                    {"initial_velocity", arr(c.fluid.initialVelocity)}};
  if (c.fluid.nu) fluid.insert("nu", *c.fluid.nu);
  if (c.fluid.dt) fluid.insert("dt", *c.fluid.dt);
  if (c.fluid.tau) fluid.insert("tau", *c.fluid.tau);
  toml::table boundary;
  for (int s = 0; s < 4; ++s) {
    const SideConfig& side = c.sides[s];
    toml::table t{{"type", choiceName(side.type)}};
    if (side.type == BoundaryType::Wall || side.type == BoundaryType::Velocity) {
      t.insert("velocity", arr(side.velocity));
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
                  {"gravity", arr(c.dem.gravity)}};
  if (!c.dem.deck.empty()) dem.insert("deck", c.dem.deck);
  toml::table variables;
  for (const auto& [k, v] : c.dem.variables) variables.insert(k, v);
  dem.insert("variables", variables);
  toml::table irrigation{{"column_diameter", c.irrigation.columnDiameter},
                         {"mapping", choiceName(c.irrigation.mapping)},
                         {"inlet", choiceName(c.irrigation.inlet)},
                         {"side", choiceName(c.irrigation.side)},
                         {"tolerance", c.irrigation.tolerance}};
  if (c.irrigation.rate) irrigation.insert("rate", *c.irrigation.rate);
  if (c.irrigation.controlInterval)
    irrigation.insert("control_interval", *c.irrigation.controlInterval);
  toml::table packing{{"porosity_of", choiceName(c.packing.porosityOf)},
                      {"relax_time", c.packing.relaxTime},
                      {"method", choiceName(c.packing.method)},
                      {"solid_is_dark", c.packing.solidIsDark}};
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
  for (const auto& [k, v] : c.packing.variables) packingVariables.insert(k, v);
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
      {"parallel", toml::table{{"grid", arr(c.parallel.grid)}, {"threads", c.parallel.threads}}},
  };
  std::ostringstream s;
  s << fmt::format("# resolved case from {} ({} x {} nodes)\n", c.sourceFile, c.domain.nx,
                   c.domain.ny);
  s << root << "\n";
  return s.str();
}

}  // namespace lbdem::coupling
