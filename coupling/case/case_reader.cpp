#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "capped_read.h"
#include "case_config.h"
#include "table_reader.h"

namespace lbdem::coupling {

InputError::InputError(const std::string& file, const std::string& key, const std::string& message)
    : std::runtime_error(key.empty() ? fmt::format("{}: {}", file, message)
                                     : fmt::format("{}: {}: {}", file, key, message)),
      file_(file),
      key_(key) {}

namespace {

using detail::TableReader;

// Applies "a.b.c=value" to the table.
void applyOverride(toml::table& root, const std::string& text, const std::string& file) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(file, text, "--set expects section.key=value");
  }
  std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  path.erase(std::remove_if(path.begin(), path.end(),
                            [](unsigned char ch) { return std::isspace(ch) != 0; }),
             path.end());
  if (path.empty())
    throw InputError(file, text, "--set expects section.key=value; the key is empty");
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw InputError(file, path, "--set has an empty key component");
    parts.push_back(p);
  }
  if (path.back() == '.') throw InputError(file, path, "--set has an empty key component");
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table()) throw InputError(file, path, "--set: " + parts[i] + " is not a table");
    t = n->as_table();
  }
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};  // a bare word: take it as a string
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

// Reads every key into the struct, refusing what is wrong in itself (its type, its range);
// whatever involves several keys is validate()'s.
CaseConfig readCase(const toml::table& root, const std::string& file) {
  using lbm::BoundaryType;
  CaseConfig c;
  c.sourceFile = file;
  TableReader top(&root, "", file);
  auto positive = [](TableReader& t, const char* k, double value, const char* unit) {
    if (!(value > 0.0)) t.fail(k, fmt::format("{} must be positive{}", value, unit));
    return value;
  };

  {
    TableReader t = top.sub("domain");
    auto need = [&](const char* k) {
      auto v = t.number(k);
      if (!v) t.fail(k, "is required (in metres)");
      return positive(t, k, *v, " (in metres)");
    };
    const long dimension = t.integer("dimension").value_or(2);
    if (dimension != 2 && dimension != 3) {
      t.fail("dimension",
             fmt::format("{}: expected 2 (the D2Q9 section) or 3 (a D3Q19 box)", dimension));
    }
    c.domain.dimension = int(dimension);
    c.domain.dx = need("dx");
    c.domain.width = need("width");
    c.domain.height = need("height");
    if (c.domain.threeD()) {
      c.domain.depth = need("depth");
      if (t.has("cylinder_diameter")) c.domain.cylinderDiameter = need("cylinder_diameter");
    } else {
      if (t.has("cylinder_diameter")) {
        t.fail("cylinder_diameter",
               "is a 3D key (a column's wall along z): a 2D case's walls are its sides "
               "(boundary.<side>.type = \"wall\")");
      }
      c.domain.depth = positive(t, "depth", t.number("depth", 1.0), " (in metres)");
    }
    t.finish();
  }
  const int dimension = c.domain.dimension;
  {
    TableReader t = top.sub("fluid");
    c.fluid.rho = t.number("rho", c.fluid.rho);
    c.fluid.nu = t.number("nu");
    c.fluid.dt = t.number("dt");
    c.fluid.tau = t.number("tau");
    c.fluid.collision = t.choice<lbm::CollisionModel>("collision").value_or(c.fluid.collision);
    c.fluid.equilibrium =
        t.choice<lbm::EquilibriumModel>("equilibrium").value_or(c.fluid.equilibrium);
    c.fluid.precision = t.choice<lbm::Precision>("precision").value_or(c.fluid.precision);
    c.fluid.magic = positive(t, "magic", t.number("magic", c.fluid.magic), "");
    c.fluid.bodyAcceleration =
        t.array<3, double>("body_acceleration", dimension).value_or(c.fluid.bodyAcceleration);
    c.fluid.initialVelocity =
        t.array<3, double>("initial_velocity", dimension).value_or(c.fluid.initialVelocity);
    t.finish();
  }
  {
    TableReader b = top.sub("boundary");
    for (int index = 0; index < 2 * dimension; ++index) {
      const lbm::Side s = lbm::Side(index);
      TableReader t = b.sub(lbm::sideName(s));
      SideConfig& side = c.sides[int(s)];
      side.type = t.choice<BoundaryType>("type").value_or(BoundaryType::Wall);
      const std::string type = choiceName(side.type);
      const auto velocity = t.array<3, double>("velocity", dimension);
      const auto pressure = t.number("pressure");
      const auto profile = t.choice<lbm::Profile>("profile");
      if (velocity && side.type != BoundaryType::Wall && side.type != BoundaryType::Velocity) {
        t.fail("velocity", fmt::format("only a wall or a velocity side takes a velocity (this side "
                                       "is \"{}\")",
                                       type));
      }
      if (pressure && side.type != BoundaryType::Pressure) {
        t.fail("pressure",
               fmt::format("only a pressure side takes a pressure (this side is \"{}\")", type));
      }
      if (profile && side.type != BoundaryType::Velocity) {
        t.fail("profile",
               fmt::format("only a velocity side takes a profile (this side is \"{}\")", type));
      }
      if (side.type == BoundaryType::Velocity && !velocity) {
        t.fail("velocity", dimension == 3 ? "a velocity side needs velocity = [ux, uy, uz] in m/s"
                                          : "a velocity side needs velocity = [ux, uy] in m/s");
      }
      if (side.type == BoundaryType::Pressure && !pressure) {
        t.fail("pressure", "a pressure side needs pressure = p in Pa (gauge)");
      }
      side.velocity = velocity.value_or(side.velocity);
      side.pressure = pressure.value_or(0.0);
      side.profile = profile.value_or(lbm::Profile::Uniform);
      const int axis = lbm::axisOf(s);
      if (side.type == BoundaryType::Wall && side.velocity[axis] != 0.0) {
        t.fail("velocity", fmt::format("{}: a wall moves along itself only: its normal velocity "
                                       "component ({}) must be 0",
                                       vectorText(dimension, side.velocity), "xyz"[axis]));
      }
      t.finish();
    }
    b.finish();
  }
  {
    TableReader t = top.sub("particles");
    c.particles.file = t.path("file", "a particle file (CSV)");
    c.particles.motion = t.choice<ParticleMotion>("motion").value_or(c.particles.motion);
    c.particles.hydraulicRadiusRatio =
        t.number("hydraulic_radius_ratio", c.particles.hydraulicRadiusRatio);
    if (!(c.particles.hydraulicRadiusRatio > 0.0 && c.particles.hydraulicRadiusRatio <= 1.0)) {
      t.fail("hydraulic_radius_ratio",
             fmt::format("{} must be in (0, 1] (Table 1: 0.8)", c.particles.hydraulicRadiusRatio));
    }
    c.particles.solidOperator =
        t.choice<lbm::SolidOperator>("solid_operator").value_or(c.particles.solidOperator);
    c.particles.weighting =
        t.choice<lbm::SolidWeighting>("weighting").value_or(c.particles.weighting);
    c.particles.remapDistance = t.number("remap_distance");
    t.finish();
  }
  {
    TableReader t = top.sub("packing");
    c.packing.source = t.choice<PackingSource>("source").value_or(PackingSource::None);
    c.packing.deck = t.path("deck", "a LIGGGHTS pour deck");
    c.packing.file = t.path("file", "a particle file (CSV)");
    c.packing.image = t.path("image", "an image (PNG, TIFF or PGM) or an image stack");
    c.packing.pixelSize = t.number("pixel_size", 0.0);
    c.packing.threshold = t.number("threshold");
    c.packing.solidIsDark = t.boolean("solid_is_dark").value_or(false);
    c.packing.method = t.choice<ImageMethod>("method").value_or(c.packing.method);
    c.packing.levels = t.choice<VoxelLevels>("levels").value_or(c.packing.levels);
    c.packing.targetPorosity = t.number("target_porosity");
    c.packing.porosityOf = t.choice<PorosityOf>("porosity_of").value_or(c.packing.porosityOf);
    c.packing.relaxTime = t.number("relax_time", c.packing.relaxTime);
    c.packing.variables = t.variables("variables", &c.packing.integerVariables);
    t.finish();
    const auto& pk = c.packing;
    if (pk.threshold && !(*pk.threshold >= 0.0 && *pk.threshold <= 1.0)) {
      t.fail("threshold", fmt::format("{} must lie in [0, 1]", *pk.threshold));
    }
    if (pk.targetPorosity && !(*pk.targetPorosity > 0.0 && *pk.targetPorosity < 1.0)) {
      t.fail("target_porosity",
             fmt::format("{} must lie in (0, 1) (a fraction, e.g. 0.35)", *pk.targetPorosity));
    }
    if (!(pk.relaxTime >= 0.0)) {
      t.fail("relax_time", fmt::format("{} must be >= 0 (seconds)", pk.relaxTime));
    }
  }
  {
    TableReader t = top.sub("dem");
    c.dem.deck = t.path("deck", "a LIGGGHTS input deck");
    c.dem.dt = positive(t, "dt", t.number("dt", c.dem.dt), "");
    c.dem.density = positive(t, "density", t.number("density", c.dem.density), "");
    c.dem.young = positive(t, "young", t.number("young", c.dem.young), "");
    c.dem.poisson = t.number("poisson", c.dem.poisson);
    if (!(c.dem.poisson > -1.0 && c.dem.poisson < 0.5)) {
      t.fail("poisson", fmt::format("{} must lie in (-1, 0.5)", c.dem.poisson));
    }
    c.dem.restitution = t.number("restitution", c.dem.restitution);
    if (!(c.dem.restitution > 0.0 && c.dem.restitution <= 1.0)) {
      t.fail("restitution", fmt::format("{} must lie in (0, 1]", c.dem.restitution));
    }
    c.dem.friction = t.number("friction", c.dem.friction);
    if (!(c.dem.friction >= 0.0)) {
      t.fail("friction", fmt::format("{} must be >= 0", c.dem.friction));
    }
    if (dimension == 3) c.dem.gravity = {0.0, 0.0, -9.81};
    c.dem.gravity = t.array<3, double>("gravity", dimension).value_or(c.dem.gravity);
    c.dem.variables = t.variables("variables", &c.dem.integerVariables);
    t.finish();
  }
  {
    TableReader t = top.sub("run");
    c.run.endTime = t.number("end_time");
    if (c.run.endTime) positive(t, "end_time", *c.run.endTime, " (seconds)");
    const auto maxSteps = t.integer("max_steps");
    c.run.maxStepsGiven = maxSteps.has_value();
    c.run.maxSteps = maxSteps.value_or(c.run.maxSteps);
    if (c.run.maxSteps <= 0)
      t.fail("max_steps", fmt::format("{} must be positive", c.run.maxSteps));
    c.run.steadyTolerance = t.number("steady_tolerance", c.run.steadyTolerance);
    if (!(c.run.steadyTolerance >= 0.0)) {
      t.fail("steady_tolerance", fmt::format("{} must be >= 0 (0 disables the steady-state stop)",
                                             c.run.steadyTolerance));
    }
    c.run.steadyWindow = t.number("steady_window");
    if (c.run.steadyWindow) positive(t, "steady_window", *c.run.steadyWindow, " (seconds)");
    c.run.checkpointInterval = t.number("checkpoint_interval");
    if (c.run.checkpointInterval) {
      positive(t, "checkpoint_interval", *c.run.checkpointInterval, " (simulated seconds)");
    }
    if (const auto levels = t.integer("coarse_levels")) {
      if (*levels < 0 || *levels > 4) {
        t.fail("coarse_levels",
               fmt::format("{}: expected 0 (start from rest) to 4 coarser lattices", *levels));
      }
      c.run.coarseLevels = int(*levels);
    }
    c.run.progressInterval = t.number("progress_interval", c.run.progressInterval);
    positive(t, "progress_interval", c.run.progressInterval, " (wall-clock seconds)");
    t.finish();
  }
  {
    TableReader t = top.sub("irrigation");
    c.irrigation.rate = t.number("rate");
    if (c.irrigation.rate) positive(t, "rate", *c.irrigation.rate, " (mL/s)");
    c.irrigation.columnDiameterGiven = t.has("column_diameter");
    c.irrigation.columnDiameter =
        positive(t, "column_diameter", t.number("column_diameter", c.irrigation.columnDiameter),
                 " (in metres)");
    c.irrigation.mapping = t.choice<IrrigationMapping>("mapping").value_or(c.irrigation.mapping);
    c.irrigation.inlet = t.choice<IrrigationInlet>("inlet").value_or(c.irrigation.inlet);
    // The column's top: y = height in 2D, z = depth (front) in 3D, where beds stand along z.
    c.irrigation.side =
        t.choice<lbm::Side>("side").value_or(dimension == 3 ? lbm::Side::Front : c.irrigation.side);
    c.irrigation.tolerance = t.number("tolerance", c.irrigation.tolerance);
    if (!(c.irrigation.tolerance > 0.0 && c.irrigation.tolerance < 0.5)) {
      t.fail("tolerance", fmt::format("{} must lie in (0, 0.5) (a relative flux error)",
                                      c.irrigation.tolerance));
    }
    c.irrigation.controlInterval = t.number("control_interval");
    if (c.irrigation.controlInterval) {
      positive(t, "control_interval", *c.irrigation.controlInterval, " (seconds)");
    }
    t.finish();
  }
  {
    TableReader t = top.sub("tracer");
    c.tracer.enabled = top.has("tracer");
    c.tracer.diffusivity =
        positive(t, "diffusivity", t.number("diffusivity", c.tracer.diffusivity), " (m^2/s)");
    c.tracer.injection = t.choice<TracerInjection>("injection").value_or(c.tracer.injection);
    c.tracer.pulseDuration = positive(
        t, "pulse_duration", t.number("pulse_duration", c.tracer.pulseDuration), " (seconds)");
    c.tracer.concentration = positive(
        t, "concentration", t.number("concentration", c.tracer.concentration), " (at the inlet)");
    c.tracer.duration = t.number("duration");
    if (c.tracer.duration) positive(t, "duration", *c.tracer.duration, " (seconds)");
    c.tracer.timeStep = t.number("time_step");
    if (c.tracer.timeStep) positive(t, "time_step", *c.tracer.timeStep, " (seconds)");
    c.tracer.side = t.choice<lbm::Side>("side");
    c.tracer.maxGridPeclet =
        positive(t, "max_grid_peclet", t.number("max_grid_peclet", c.tracer.maxGridPeclet), "");
    c.tracer.snapshots = int(t.integerIn("snapshots", c.tracer.snapshots, 0, 10000,
                                         "a number of concentration fields from 0 (the last only) "
                                         "to 10000"));
    t.finish();
  }
  {
    TableReader t = top.sub("leach");
    CaseConfig::Leach& l = c.leach;
    l.enabled = top.has("leach");
    l.model = t.choice<LeachModel>("model").value_or(l.model);
    auto optionalPositive = [&](const char* k, const char* unit) {
      std::optional<double> v = t.number(k);
      if (v) positive(t, k, *v, unit);
      return v;
    };
    l.duration = optionalPositive("duration", " (seconds of leach)");
    l.reagentConcentration = optionalPositive("reagent_concentration", " (mol/m^3 at the inlet)");
    l.reagentDiffusivity = optionalPositive("reagent_diffusivity", " (m^2/s)");
    l.productDiffusivity = optionalPositive("product_diffusivity", " (m^2/s)");
    l.productPerMineral =
        positive(t, "product_per_mineral", t.number("product_per_mineral", l.productPerMineral),
                 " (mol of product per mol of mineral)");
    l.molarDensity = optionalPositive("molar_density", " (mol of mineral per m^3 of particle)");
    l.grade = t.number("grade");
    if (l.grade && !(*l.grade > 0.0 && *l.grade <= 1.0)) {
      t.fail("grade", fmt::format("{} must lie in (0, 1] (the mineral's mass fraction)", *l.grade));
    }
    l.mineralMolarMass = optionalPositive("mineral_molar_mass", " (kg/mol)");
    l.particleDensity = optionalPositive("particle_density", " (kg/m^3)");
    l.stoichiometry = positive(t, "stoichiometry", t.number("stoichiometry", l.stoichiometry),
                               " (mol of reagent per mol of mineral)");
    l.rateConstant = optionalPositive("rate_constant", " (m/s)");
    l.shellDiffusivity = optionalPositive("shell_diffusivity", " (m^2/s)");
    l.conversionStep = t.number("conversion_step", l.conversionStep);
    if (!(l.conversionStep > 0.0 && l.conversionStep <= 0.5)) {
      t.fail("conversion_step",
             fmt::format("{} must lie in (0, 0.5] (the most a particle's conversion grows in one "
                         "leach step)",
                         l.conversionStep));
    }
    l.gradeSpread = t.number("grade_spread", l.gradeSpread);
    if (!(l.gradeSpread >= 0.0 && l.gradeSpread <= 2.0)) {
      t.fail("grade_spread",
             fmt::format("{} must lie in [0, 2] (the coefficient of variation of the particles' "
                         "grades about the case's)",
                         l.gradeSpread));
    }
    l.gradeSeed = t.integerIn("grade_seed", l.gradeSeed, 0, 2147483647,
                              "a seed of the particles' grades from 0 to 2147483647");
    l.settleTime = positive(t, "settle_time", t.number("settle_time", l.settleTime),
                            " (seconds of DEM settling the shrunken bed after each leach step)");
    l.steadyTolerance = t.number("steady_tolerance", l.steadyTolerance);
    if (!(l.steadyTolerance > 0.0 && l.steadyTolerance <= 1e-3)) {
      t.fail("steady_tolerance",
             fmt::format("{} must lie in (0, 1e-3] (the relative change of the solute's rates "
                         "over a window at which a field is steady)",
                         l.steadyTolerance));
    }
    l.timeStep = optionalPositive("time_step", " (seconds)");
    l.side = t.choice<lbm::Side>("side");
    l.maxGridPeclet =
        positive(t, "max_grid_peclet", t.number("max_grid_peclet", l.maxGridPeclet), "");
    l.snapshots = int(t.integerIn("snapshots", l.snapshots, 0, 10000,
                                  "a number of species fields from 0 (the last only) to 10000"));
    t.finish();
  }
  {
    TableReader t = top.sub("output");
    c.output.interval = t.number("interval");
    if (c.output.interval) {
      positive(t, "interval", *c.output.interval,
               " (simulated seconds; leave it out for the final fields only)");
    }
    c.output.vtk = t.boolean("vtk").value_or(c.output.vtk);
    c.output.hdf5 = t.boolean("hdf5").value_or(c.output.hdf5);
    t.finish();
  }
  {
    TableReader t = top.sub("parallel");
    c.parallel.grid = t.array<3, int>("grid", dimension).value_or(c.parallel.grid);
    const auto& g = c.parallel.grid;
    bool negative = false, someZero = false, allZero = true;
    for (int a = 0; a < dimension; ++a) {
      negative = negative || g[a] < 0;
      someZero = someZero || g[a] == 0;
      allZero = allZero && g[a] == 0;
    }
    if (negative || (someZero && !allZero)) {
      t.fail("grid", dimension == 3
                         ? fmt::format("[{}, {}, {}]: expected [px, py, pz] with px, py, pz >= 1, "
                                       "or [0, 0, 0] for automatic",
                                       g[0], g[1], g[2])
                         : fmt::format("[{}, {}]: expected [px, py] with px, py >= 1, or [0, 0] "
                                       "for automatic",
                                       g[0], g[1]));
    }
    c.parallel.threads = int(t.integerIn("threads", c.parallel.threads, 0, 4096,
                                         "a number of threads per rank from 1 to 4096, or 0 for "
                                         "automatic"));
    t.finish();
  }
  top.finish();
  return c;
}

}  // namespace

CaseConfig parseCase(const std::string& text, const std::string& name,
                     const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    // The line as typed, for the message.
    std::string line;
    std::istringstream lines(text);
    for (std::size_t n = 0; n < where.line && std::getline(lines, line);) ++n;
    line.erase(std::remove_if(line.begin(), line.end(),
                              [](unsigned char ch) { return ch < 0x20 || ch == 0x7f; }),
               line.end());
    if (line.size() > 80) line = line.substr(0, 77) + "...";
    throw InputError(name, "",
                     fmt::format("line {}, column {}: {} (the line reads \"{}\")", where.line,
                                 where.column, e.description(), line));
  }
  for (const auto& o : overrides) applyOverride(root, o, name);
  CaseConfig c = readCase(root, name);
  validate(c);
  return c;
}

CaseConfig loadCase(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path, "", "cannot open the case file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, "", "cannot open the case file (does it exist and is it readable?)");
  return parseCase(readCapped(in, path, "case file", kCaseFileCap), path, overrides);
}

}  // namespace lbdem::coupling
