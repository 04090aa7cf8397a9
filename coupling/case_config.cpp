#include "case_config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "units.h"

namespace lbdem::coupling {

InputError::InputError(const std::string& file, const std::string& key, const std::string& message)
    : std::runtime_error(key.empty() ? fmt::format("{}: {}", file, message)
                                     : fmt::format("{}: {}: {}", file, key, message)),
      file_(file),
      key_(key) {}

namespace {

// Edit distance with adjacent transpositions counted as one edit (optimal string alignment),
// so that "tua" is nearer to "tau" than to "nu".
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string typeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date or time";
  }
}

// A value as the user typed it (near enough), cut to 80 characters.
std::string show(const toml::node& n) {
  std::ostringstream s;
  if (auto v = n.as_string()) {
    s << '"' << v->get() << '"';
  } else if (auto t = n.as_table()) {
    s << '{';
    bool first = true;
    for (auto&& [k, v] : *t) {
      s << (first ? " " : ", ") << k.str() << " = " << show(v);
      first = false;
      if (s.tellp() > 80) break;
    }
    s << (first ? "}" : " }");
  } else if (auto a = n.as_array()) {
    s << '[';
    for (std::size_t i = 0; i < a->size() && s.tellp() <= 80; ++i) s << (i ? ", " : "") << show(*a->get(i));
    s << ']';
  } else if (auto f = n.as_floating_point()) {
    s << fmt::format("{}", f->get());  // the shortest form that reads back the same
  } else {
    n.visit([&](auto&& x) { s << x; });
  }
  std::string out = s.str();
  if (out.size() > 80) out = out.substr(0, 77) + "...";
  return out;
}

// Reads the keys of one table, remembering which were asked for, so that whatever is left
// is an unknown key (with the nearest known one suggested).
class TableReader {
 public:
  TableReader(const toml::table* table, std::string path, std::string file)
      : table_(table), path_(std::move(path)), file_(std::move(file)) {}

  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  [[noreturn]] void fail(const std::string& k, const std::string& message) const {
    throw InputError(file_, key(k), message);
  }

  const toml::node* node(const std::string& k) {
    known_.insert(k);
    return table_ ? table_->get(k) : nullptr;
  }

  std::optional<double> number(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      if (!std::isfinite(*v)) fail(k, fmt::format("{} is not a finite number", show(*n)));
      return *v;
    }
    fail(k, fmt::format("expected a number, got {} {}", typeName(*n), show(*n)));
  }
  double number(const std::string& k, double fallback) { return number(k).value_or(fallback); }

  std::optional<long> integer(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (auto v = n->as_integer()) return long(v->get());
    if (auto v = n->as_floating_point(); v && std::floor(v->get()) == v->get() &&
                                         std::abs(v->get()) < 9e15) {
      return long(v->get());
    }
    fail(k, fmt::format("expected an integer, got {} {}", typeName(*n), show(*n)));
  }

  std::optional<bool> boolean(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (auto v = n->as_boolean()) return v->get();
    fail(k, fmt::format("expected true or false, got {} {}", typeName(*n), show(*n)));
  }

  std::optional<std::string> choice(const std::string& k, const std::vector<std::string>& allowed) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    const auto v = n->as_string();
    const std::string list = fmt::format("\"{}\"", fmt::join(allowed, "\", \""));
    if (!v) fail(k, fmt::format("expected one of {}, got {} {}", list, typeName(*n), show(*n)));
    if (std::find(allowed.begin(), allowed.end(), v->get()) == allowed.end()) {
      fail(k, fmt::format("\"{}\" is not one of {}", v->get(), list));
    }
    return v->get();
  }

  template <std::size_t N, class T>
  std::optional<std::array<T, N>> array(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    const auto a = n->as_array();
    const char* what = std::is_integral_v<T> ? "integers" : "numbers";
    if (!a || a->size() != N) {
      fail(k, fmt::format("expected an array of {} {}, got {} {}", N, what, typeName(*n), show(*n)));
    }
    std::array<T, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      const toml::node& e = *a->get(i);
      const bool ok = std::is_integral_v<T> ? e.is_integer() : (e.is_integer() || e.is_floating_point());
      if (!ok) fail(k, fmt::format("expected an array of {} {}, got {}", N, what, show(*n)));
      if constexpr (std::is_integral_v<T>) {
        const auto v = e.as_integer()->get();
        if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max()) {
          fail(k, fmt::format("{} is out of range (at most {})", show(*n), std::numeric_limits<T>::max()));
        }
        out[i] = T(v);
      } else {
        out[i] = T(*e.value<double>());
        if (!std::isfinite(double(out[i]))) fail(k, fmt::format("{} is not finite", show(*n)));
      }
    }
    return out;
  }

  // A file path; a relative one is taken from the case file's folder. Empty when absent.
  std::string path(const std::string& k, const char* what) {
    const toml::node* n = node(k);
    if (!n) return {};
    if (!n->is_string() || n->as_string()->get().empty()) {
      fail(k, fmt::format("expected the path of {} (a non-empty string), got {} {}", what, typeName(*n), show(*n)));
    }
    std::filesystem::path p = n->as_string()->get();
    if (p.is_relative()) p = std::filesystem::absolute(std::filesystem::path(file_).parent_path() / p);
    return p.lexically_normal().string();
  }

  TableReader sub(const std::string& k) {
    const toml::node* n = node(k);
    if (n && !n->is_table()) fail(k, fmt::format("expected a table [{}], got {} {}", key(k), typeName(*n), show(*n)));
    return TableReader(n ? n->as_table() : nullptr, key(k), file_);
  }

  // Refuses every key that was not asked for.
  void finish() const {
    if (!table_) return;
    for (auto&& [k, v] : *table_) {
      const std::string name(k.str());
      if (known_.count(name)) continue;
      std::string best;
      std::size_t bestDistance = 1000;
      for (const auto& candidate : known_) {
        const std::size_t d = editDistance(name, candidate);
        if (d < bestDistance) bestDistance = d, best = candidate;
      }
      std::string hint;
      if (!best.empty() && bestDistance <= std::max<std::size_t>(2, name.size() / 3)) {
        hint = fmt::format("; did you mean \"{}\"?", key(best));
      } else {
        hint = fmt::format("; known keys here: {}", fmt::join(known_, ", "));
      }
      throw InputError(file_, key(name), fmt::format("unknown key{}", hint));
    }
  }

 private:
  const toml::table* table_;
  std::string path_, file_;
  std::set<std::string> known_;
};

// Applies "a.b.c=value" to the table.
void applyOverride(toml::table& root, const std::string& text, const std::string& file) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(file, text, "--set expects section.key=value");
  }
  std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  path.erase(std::remove_if(path.begin(), path.end(), [](unsigned char ch) { return std::isspace(ch) != 0; }),
             path.end());
  if (path.empty()) throw InputError(file, text, "--set expects section.key=value; the key is empty");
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

const std::vector<std::string> sideKeys = {"left", "right", "bottom", "top"};

CaseConfig readCase(const toml::table& root, const std::string& file) {
  CaseConfig c;
  c.sourceFile = file;
  TableReader top(&root, "", file);
  lbm::Units units;

  {
    TableReader t = top.sub("domain");
    auto need = [&](const char* k) {
      auto v = t.number(k);
      if (!v) t.fail(k, "is required (in metres)");
      if (!(*v > 0.0)) t.fail(k, fmt::format("{} must be positive (in metres)", *v));
      return *v;
    };
    c.domain.dx = need("dx");
    c.domain.width = need("width");
    c.domain.height = need("height");
    c.domain.depth = t.number("depth", 1.0);
    if (!(c.domain.depth > 0.0)) t.fail("depth", fmt::format("{} must be positive (in metres)", c.domain.depth));
    auto nodes = [&](const char* k, double length) {
      const double n = length / c.domain.dx;
      const double r = std::round(n);
      if (std::abs(n - r) > 1e-6 * std::max(1.0, r) || r < 3) {
        t.fail(k, fmt::format("{} m is not a whole number (at least 3) of domain.dx = {} m "
                              "({:.6g} nodes)", length, c.domain.dx, n));
      }
      if (r > 1e8) t.fail(k, fmt::format("{} m gives {:.3g} nodes, more than lbdem handles", length, r));
      return int(r);
    };
    c.domain.nx = nodes("width", c.domain.width);
    c.domain.ny = nodes("height", c.domain.height);
    if (double(c.domain.nx) * c.domain.ny > 2e9) {
      t.fail("width", fmt::format("{} x {} nodes: the lattice exceeds 2e9 nodes", c.domain.nx, c.domain.ny));
    }
    t.finish();
  }
  {
    TableReader t = top.sub("fluid");
    c.fluid.rho = t.number("rho", c.fluid.rho);
    c.fluid.nu = t.number("nu");
    c.fluid.dt = t.number("dt");
    c.fluid.tau = t.number("tau");
    c.fluid.collision = t.choice("collision", {"bgk", "trt"}).value_or(c.fluid.collision);
    c.fluid.magic = t.number("magic", c.fluid.magic);
    if (!(c.fluid.magic > 0.0)) t.fail("magic", fmt::format("{} must be positive", c.fluid.magic));
    c.fluid.bodyAcceleration = t.array<2, double>("body_acceleration").value_or(c.fluid.bodyAcceleration);
    c.fluid.initialVelocity = t.array<2, double>("initial_velocity").value_or(c.fluid.initialVelocity);
    t.finish();
    try {
      units = lbm::Units::fromInput({c.domain.dx, c.fluid.rho, c.fluid.nu, c.fluid.dt, c.fluid.tau});
    } catch (const lbm::UnitsError& e) {
      throw InputError(file, "", e.what());
    }
  }
  {
    TableReader b = top.sub("boundary");
    for (int s = 0; s < 4; ++s) {
      TableReader t = b.sub(sideKeys[s]);
      SideConfig& side = c.sides[s];
      side.type = t.choice("type", {"wall", "periodic", "pressure", "velocity"}).value_or("wall");
      const auto velocity = t.array<2, double>("velocity");
      const auto pressure = t.number("pressure");
      const auto profile = t.choice("profile", {"uniform", "parabolic"});
      if (velocity && side.type != "wall" && side.type != "velocity") {
        t.fail("velocity", fmt::format("only a wall or a velocity side takes a velocity (this side is \"{}\")", side.type));
      }
      if (pressure && side.type != "pressure") {
        t.fail("pressure", fmt::format("only a pressure side takes a pressure (this side is \"{}\")", side.type));
      }
      if (profile && side.type != "velocity") {
        t.fail("profile", fmt::format("only a velocity side takes a profile (this side is \"{}\")", side.type));
      }
      if (side.type == "velocity" && !velocity) t.fail("velocity", "a velocity side needs velocity = [ux, uy] in m/s");
      if (side.type == "pressure" && !pressure) t.fail("pressure", "a pressure side needs pressure = p in Pa (gauge)");
      side.velocity = velocity.value_or(side.velocity);
      side.pressure = pressure.value_or(0.0);
      side.profile = profile.value_or("uniform");
      const bool vertical = s < 2;  // left, right
      if (side.type == "wall" && side.velocity[vertical ? 0 : 1] != 0.0) {
        t.fail("velocity", fmt::format("[{}, {}]: a wall moves along itself only: its normal velocity component "
                                       "({}) must be 0", side.velocity[0], side.velocity[1], vertical ? "x" : "y"));
      }
      t.finish();
    }
    b.finish();
    for (int axis = 0; axis < 2; ++axis) {
      const bool low = c.sides[2 * axis].type == "periodic";
      const bool high = c.sides[2 * axis + 1].type == "periodic";
      if (low != high) {
        throw InputError(file, "boundary." + sideKeys[2 * axis + (low ? 1 : 0)] + ".type",
                         fmt::format("boundary.{} is periodic, so boundary.{} must be periodic too",
                                     sideKeys[2 * axis + (low ? 0 : 1)], sideKeys[2 * axis + (low ? 1 : 0)]));
      }
    }
  }
  {
    TableReader t = top.sub("particles");
    c.particles.file = t.path("file", "a particle file (CSV)");
    c.particles.motion = t.choice("motion", {"fixed", "prescribed"}).value_or(c.particles.motion);
    c.particles.hydraulicRadiusRatio = t.number("hydraulic_radius_ratio", c.particles.hydraulicRadiusRatio);
    if (!(c.particles.hydraulicRadiusRatio > 0.0 && c.particles.hydraulicRadiusRatio <= 1.0)) {
      t.fail("hydraulic_radius_ratio", fmt::format("{} must be in (0, 1] (Table 1: 0.8)", c.particles.hydraulicRadiusRatio));
    }
    c.particles.solidOperator = t.choice("solid_operator", {"noble_torczynski", "superposition"}).value_or(c.particles.solidOperator);
    c.particles.weighting = t.choice("weighting", {"tau", "fraction"}).value_or(c.particles.weighting);
    c.particles.remapDistance = t.number("remap_distance");
    if (c.particles.remapDistance && !(*c.particles.remapDistance >= 0.0 && *c.particles.remapDistance <= 0.5 * c.domain.dx)) {
      t.fail("remap_distance", fmt::format("{} m must be in [0, dx / 2] = [0, {}] m", *c.particles.remapDistance,
                                           0.5 * c.domain.dx));
    }
    t.finish();
  }
  {
    TableReader t = top.sub("packing");
    c.packing.source = t.choice("source", {"liggghts", "file", "image"}).value_or("");
    c.packing.deck = t.path("deck", "a LIGGGHTS pour deck");
    c.packing.file = t.path("file", "a particle file (CSV)");
    c.packing.image = t.path("image", "an image (PNG, TIFF or PGM)");
    c.packing.pixelSize = t.number("pixel_size", 0.0);
    c.packing.threshold = t.number("threshold");
    c.packing.solidIsDark = t.boolean("solid_is_dark").value_or(false);
    c.packing.method = t.choice("method", {"distance", "hough"}).value_or(c.packing.method);
    c.packing.targetPorosity = t.number("target_porosity");
    c.packing.porosityOf = t.choice("porosity_of", {"contact", "hydraulic"}).value_or(c.packing.porosityOf);
    c.packing.relaxTime = t.number("relax_time", c.packing.relaxTime);
    TableReader v = t.sub("variables");
    if (const toml::node* n = t.node("variables")) {
      for (auto&& [k, value] : *n->as_table()) {
        const std::string name(k.str());
        c.packing.variables.emplace_back(name, *v.number(name));
      }
    }
    v.finish();
    t.finish();
    const auto& pk = c.packing;
    if (pk.source.empty() && (!pk.deck.empty() || !pk.file.empty() || !pk.image.empty() || pk.targetPorosity)) {
      t.fail("source", "say where the bed comes from: \"liggghts\", \"file\" or \"image\"");
    }
    if (pk.source == "liggghts" && pk.deck.empty()) t.fail("deck", "a LIGGGHTS packing needs the pour deck");
    if (pk.source == "file" && pk.file.empty()) t.fail("file", "a file packing needs the particle file");
    if (pk.source == "image" && pk.image.empty()) t.fail("image", "an image packing needs the image");
    if (pk.source == "image") {
      // Whether it reads as an image is seen when the packing is made (image_packing.h).
      std::error_code ec;
      const auto status = std::filesystem::status(pk.image, ec);
      if (!std::filesystem::exists(status)) {
        t.fail("image", fmt::format("{}: no such file (the image of the section: PNG, TIFF or PGM)", pk.image));
      }
      if (std::filesystem::is_directory(status)) t.fail("image", fmt::format("{}: a directory, not an image", pk.image));
    }
    if (pk.source == "image" && !(pk.pixelSize > 0.0)) {
      t.fail("pixel_size", pk.pixelSize == 0.0 ? std::string("an image packing needs the pixel size (positive, in metres)")
                                               : fmt::format("{} must be positive (in metres)", pk.pixelSize));
    }
    if (pk.threshold && !(*pk.threshold >= 0.0 && *pk.threshold <= 1.0)) t.fail("threshold", fmt::format("{} must lie in [0, 1]", *pk.threshold));
    if (pk.targetPorosity && !(*pk.targetPorosity > 0.0 && *pk.targetPorosity < 1.0)) {
      t.fail("target_porosity", fmt::format("{} must lie in (0, 1) (a fraction, e.g. 0.35)", *pk.targetPorosity));
    }
    if (!(pk.relaxTime >= 0.0)) t.fail("relax_time", fmt::format("{} must be >= 0 (seconds)", pk.relaxTime));
    if (!pk.source.empty() && !c.particles.file.empty()) {
      throw InputError(file, "particles.file", "the bed comes from [packing]; leave particles.file out");
    }
  }
  {
    TableReader t = top.sub("dem");
    c.dem.deck = t.path("deck", "a LIGGGHTS input deck");
    auto positive = [&](const char* k, double fallback) {
      const double v = t.number(k, fallback);
      if (!(v > 0.0)) t.fail(k, fmt::format("{} must be positive", v));
      return v;
    };
    c.dem.dt = positive("dt", c.dem.dt);
    c.dem.density = positive("density", c.dem.density);
    c.dem.young = positive("young", c.dem.young);
    c.dem.poisson = t.number("poisson", c.dem.poisson);
    if (!(c.dem.poisson > -1.0 && c.dem.poisson < 0.5)) t.fail("poisson", fmt::format("{} must lie in (-1, 0.5)", c.dem.poisson));
    c.dem.restitution = t.number("restitution", c.dem.restitution);
    if (!(c.dem.restitution > 0.0 && c.dem.restitution <= 1.0)) t.fail("restitution", fmt::format("{} must lie in (0, 1]", c.dem.restitution));
    c.dem.friction = t.number("friction", c.dem.friction);
    if (!(c.dem.friction >= 0.0)) t.fail("friction", fmt::format("{} must be >= 0", c.dem.friction));
    c.dem.gravity = t.array<2, double>("gravity").value_or(c.dem.gravity);
    TableReader v = t.sub("variables");
    if (const toml::node* n = t.node("variables")) {
      for (auto&& [k, value] : *n->as_table()) {
        const std::string name(k.str());
        const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char ch) { return std::isalnum((unsigned char)ch) || ch == '_'; });
        if (!ok) v.fail(name, "a LIGGGHTS variable name has letters, digits and '_' only");
        const auto number = v.number(name);
        c.dem.variables.emplace_back(name, *number);
      }
    }
    v.finish();
    t.finish();
    if (!c.dem.deck.empty() && c.particles.motion != "fixed") {
      throw InputError(file, "particles.motion", "with a [dem] deck the particles move as LIGGGHTS integrates them; leave motion out");
    }
  }
  {
    TableReader t = top.sub("run");
    c.run.endTime = t.number("end_time");
    if (c.run.endTime && !(*c.run.endTime > 0.0)) t.fail("end_time", fmt::format("{} must be positive (seconds)", *c.run.endTime));
    c.run.maxSteps = t.integer("max_steps").value_or(c.run.maxSteps);
    if (c.run.maxSteps <= 0) t.fail("max_steps", fmt::format("{} must be positive", c.run.maxSteps));
    c.run.steadyTolerance = t.number("steady_tolerance", c.run.steadyTolerance);
    if (!(c.run.steadyTolerance >= 0.0)) {
      t.fail("steady_tolerance", fmt::format("{} must be >= 0 (0 disables the steady-state stop)", c.run.steadyTolerance));
    }
    c.run.steadyWindow = t.number("steady_window");
    if (c.run.steadyWindow && !(*c.run.steadyWindow > 0.0)) {
      t.fail("steady_window", fmt::format("{} must be positive (seconds)", *c.run.steadyWindow));
    }
    c.run.checkpointInterval = t.number("checkpoint_interval");
    if (c.run.checkpointInterval && !(*c.run.checkpointInterval > 0.0)) {
      t.fail("checkpoint_interval", fmt::format("{} must be positive (simulated seconds)", *c.run.checkpointInterval));
    }
    c.run.progressInterval = t.number("progress_interval", c.run.progressInterval);
    if (!(c.run.progressInterval > 0.0)) {
      t.fail("progress_interval", fmt::format("{} must be positive (wall-clock seconds)", c.run.progressInterval));
    }
    t.finish();
  }
  {
    TableReader t = top.sub("irrigation");
    c.irrigation.rate = t.number("rate");
    if (c.irrigation.rate && !(*c.irrigation.rate > 0.0)) t.fail("rate", fmt::format("{} mL/s must be positive", *c.irrigation.rate));
    c.irrigation.columnDiameter = t.number("column_diameter", c.irrigation.columnDiameter);
    if (!(c.irrigation.columnDiameter > 0.0)) {
      t.fail("column_diameter", fmt::format("{} must be positive (in metres)", c.irrigation.columnDiameter));
    }
    c.irrigation.mapping = t.choice("mapping", {"superficial", "slab"}).value_or(c.irrigation.mapping);
    c.irrigation.inlet = t.choice("inlet", {"pressure", "velocity"}).value_or(c.irrigation.inlet);
    c.irrigation.side = t.choice("side", sideKeys).value_or(c.irrigation.side);
    c.irrigation.tolerance = t.number("tolerance", c.irrigation.tolerance);
    if (!(c.irrigation.tolerance > 0.0 && c.irrigation.tolerance < 0.5)) {
      t.fail("tolerance", fmt::format("{} must lie in (0, 0.5) (a relative flux error)", c.irrigation.tolerance));
    }
    c.irrigation.controlInterval = t.number("control_interval");
    if (c.irrigation.controlInterval && !(*c.irrigation.controlInterval > 0.0)) {
      t.fail("control_interval", fmt::format("{} must be positive (seconds)", *c.irrigation.controlInterval));
    }
    t.finish();
    if (c.irrigation.rate) {
      // The inlet and the outlet (the opposite side) are set by the irrigation.
      const int in = int(std::find(sideKeys.begin(), sideKeys.end(), c.irrigation.side) - sideKeys.begin());
      // The mean inflow speed (as Simulation::setUpIrrigation maps the rate) in lattice units.
      const double q = *c.irrigation.rate * 1e-6;  // m^3/s
      const double across = in < 2 ? c.domain.height : c.domain.width;
      const double speed = c.irrigation.mapping == "superficial"
                               ? q / (M_PI * c.irrigation.columnDiameter * c.irrigation.columnDiameter / 4.0)
                               : q / (across * c.domain.depth);
      const double lu = units.velocityToLattice(speed);
      if (!(lu <= 0.3)) {
        t.fail("rate", fmt::format("{} mL/s is a mean inflow of {:.3g} m/s ({} mapping), {:.3g} in lattice units, "
                                   "above the 0.3 the scheme tolerates; lower the rate, or reduce fluid.dt (or tau) "
                                   "or domain.dx", *c.irrigation.rate, speed, c.irrigation.mapping, lu));
      }
      const int out = in ^ 1;
      for (int sIdx : {in, out}) {
        if (c.sides[sIdx].type == "periodic") {
          throw InputError(file, "irrigation.side", fmt::format("the {} side is periodic; irrigation needs an inlet and an outlet", sideKeys[sIdx]));
        }
      }
      c.sides[in].type = c.irrigation.inlet;
      c.sides[in].pressure = 0.0;
      c.sides[in].velocity = {0.0, 0.0};
      c.sides[out].type = "pressure";
      c.sides[out].pressure = 0.0;
      c.sides[out].velocity = {0.0, 0.0};
    }
  }
  {
    TableReader t = top.sub("output");
    c.output.interval = t.number("interval");
    if (c.output.interval && !(*c.output.interval > 0.0)) {
      t.fail("interval", fmt::format("{} must be positive (simulated seconds; leave it out for the final fields only)",
                                     *c.output.interval));
    }
    c.output.vtk = t.boolean("vtk").value_or(c.output.vtk);
    c.output.hdf5 = t.boolean("hdf5").value_or(c.output.hdf5);
    t.finish();
  }
  {
    TableReader t = top.sub("parallel");
    c.parallel.grid = t.array<2, int>("grid").value_or(c.parallel.grid);
    if (c.parallel.grid[0] < 0 || c.parallel.grid[1] < 0 || (c.parallel.grid[0] == 0) != (c.parallel.grid[1] == 0)) {
      t.fail("grid", fmt::format("[{}, {}]: expected [px, py] with px, py >= 1, or [0, 0] for automatic",
                                 c.parallel.grid[0], c.parallel.grid[1]));
    }
    const long threads = t.integer("threads").value_or(c.parallel.threads);
    if (threads < 0 || threads > 4096) {
      t.fail("threads", fmt::format("{}: expected a number of threads per rank from 1 to 4096, or 0 for automatic",
                                    threads));
    }
    c.parallel.threads = int(threads);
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
    line.erase(std::remove_if(line.begin(), line.end(), [](unsigned char ch) { return ch < 0x20 || ch == 0x7f; }),
               line.end());
    if (line.size() > 80) line = line.substr(0, 77) + "...";
    throw InputError(name, "", fmt::format("line {}, column {}: {} (the line reads \"{}\")", where.line, where.column,
                                           e.description(), line));
  }
  for (const auto& o : overrides) applyOverride(root, o, name);
  return readCase(root, name);
}

CaseConfig loadCase(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "", "cannot open the case file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the case file (does it exist and is it readable?)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseCase(buffer.str(), path, overrides);
}

std::string toToml(const CaseConfig& c) {
  auto arr = [](auto a) { return toml::array{a[0], a[1]}; };
  toml::table fluid{{"rho", c.fluid.rho}, {"collision", c.fluid.collision}, {"magic", c.fluid.magic},
                    {"body_acceleration", arr(c.fluid.bodyAcceleration)},
                    {"initial_velocity", arr(c.fluid.initialVelocity)}};
  if (c.fluid.nu) fluid.insert("nu", *c.fluid.nu);
  if (c.fluid.dt) fluid.insert("dt", *c.fluid.dt);
  if (c.fluid.tau) fluid.insert("tau", *c.fluid.tau);
  toml::table boundary;
  for (int s = 0; s < 4; ++s) {
    const SideConfig& side = c.sides[s];
    toml::table t{{"type", side.type}};
    if (side.type == "wall" || side.type == "velocity") t.insert("velocity", arr(side.velocity));
    if (side.type == "pressure") t.insert("pressure", side.pressure);
    if (side.type == "velocity") t.insert("profile", side.profile);
    boundary.insert(sideKeys[s], t);
  }
  toml::table run{{"max_steps", int64_t(c.run.maxSteps)}, {"steady_tolerance", c.run.steadyTolerance},
                  {"progress_interval", c.run.progressInterval}};
  if (c.run.endTime) run.insert("end_time", *c.run.endTime);
  if (c.run.steadyWindow) run.insert("steady_window", *c.run.steadyWindow);
  if (c.run.checkpointInterval) run.insert("checkpoint_interval", *c.run.checkpointInterval);
  toml::table output{{"vtk", c.output.vtk}, {"hdf5", c.output.hdf5}};
  if (c.output.interval) output.insert("interval", *c.output.interval);
  toml::table particles{{"motion", c.particles.motion},
                        {"hydraulic_radius_ratio", c.particles.hydraulicRadiusRatio},
                        {"solid_operator", c.particles.solidOperator},
                        {"weighting", c.particles.weighting}};
  if (!c.particles.file.empty()) particles.insert("file", c.particles.file);
  if (c.particles.remapDistance) particles.insert("remap_distance", *c.particles.remapDistance);
  toml::table dem{{"dt", c.dem.dt}, {"density", c.dem.density}, {"young", c.dem.young},
                  {"poisson", c.dem.poisson}, {"restitution", c.dem.restitution},
                  {"friction", c.dem.friction}, {"gravity", arr(c.dem.gravity)}};
  if (!c.dem.deck.empty()) dem.insert("deck", c.dem.deck);
  toml::table variables;
  for (const auto& [k, v] : c.dem.variables) variables.insert(k, v);
  dem.insert("variables", variables);
  toml::table irrigation{{"column_diameter", c.irrigation.columnDiameter}, {"mapping", c.irrigation.mapping},
                         {"inlet", c.irrigation.inlet}, {"side", c.irrigation.side},
                         {"tolerance", c.irrigation.tolerance}};
  if (c.irrigation.rate) irrigation.insert("rate", *c.irrigation.rate);
  if (c.irrigation.controlInterval) irrigation.insert("control_interval", *c.irrigation.controlInterval);
  toml::table packing{{"porosity_of", c.packing.porosityOf}, {"relax_time", c.packing.relaxTime},
                      {"method", c.packing.method}, {"solid_is_dark", c.packing.solidIsDark}};
  if (!c.packing.source.empty()) packing.insert("source", c.packing.source);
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
      {"domain", toml::table{{"dx", c.domain.dx}, {"width", c.domain.width}, {"height", c.domain.height},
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
  s << fmt::format("# resolved case from {} ({} x {} nodes)\n", c.sourceFile, c.domain.nx, c.domain.ny);
  s << root << "\n";
  return s.str();
}

}  // namespace lbdem::coupling
