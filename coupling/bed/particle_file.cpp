#include "particle_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "capped_read.h"
#include "case_config.h"
#include "io/checked_write.h"

namespace lbdem::coupling {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// The columns of a particle file of each dimension: name, required, and where it goes.
struct Column {
  const char* name;
  bool required;
  double Particle::*field;  // nullptr for the integer columns, id and clump
};
const std::vector<Column>& columnsOf(int dimension) {
  static const std::vector<Column> two = {{"id", true, nullptr},
                                          {"x", true, &Particle::x},
                                          {"y", true, &Particle::y},
                                          {"r", true, &Particle::radius},
                                          {"vx", false, &Particle::vx},
                                          {"vy", false, &Particle::vy},
                                          {"omega", false, &Particle::omega},
                                          {"clump", false, nullptr}};
  static const std::vector<Column> three = {{"id", true, nullptr},
                                            {"x", true, &Particle::x},
                                            {"y", true, &Particle::y},
                                            {"z", true, &Particle::z},
                                            {"r", true, &Particle::radius},
                                            {"vx", false, &Particle::vx},
                                            {"vy", false, &Particle::vy},
                                            {"vz", false, &Particle::vz},
                                            {"omega_x", false, &Particle::omegaX},
                                            {"omega_y", false, &Particle::omegaY},
                                            {"omega_z", false, &Particle::omega},
                                            {"clump", false, nullptr}};
  return dimension == 3 ? three : two;
}

// "id, x, y, r" and "vx, vy, omega": the required and the optional names.
std::string names(const std::vector<Column>& columns, bool required) {
  std::string out;
  for (const Column& c : columns) {
    if (c.required != required) continue;
    out += (out.empty() ? "" : ", ") + std::string(c.name);
  }
  return out;
}

// "id, x, y" as "id,x,y" (a header line as written).
std::string compact(std::string list) {
  for (std::size_t k; (k = list.find(", ")) != std::string::npos;) list.erase(k + 1, 1);
  return list;
}

}  // namespace

std::vector<Particle> readParticleFile(const std::string& path, int dimension) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, "", "cannot open the particle file: it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, "", "cannot open the particle file (does it exist and is it readable?)");
  return parseParticleFile(readCapped(in, path, "particle file", kParticleFileCap), path,
                           dimension);
}

std::vector<Particle> parseParticleFile(const std::string& text, const std::string& path,
                                        int dimension) {
  // A UTF-8 byte-order mark (spreadsheets write one) is not part of the header.
  const bool bom = text.rfind("\xEF\xBB\xBF", 0) == 0;
  std::istringstream in(bom ? text.substr(3) : text);
  const std::vector<Column>& known = columnsOf(dimension);
  const std::string required = names(known, true), optional = names(known, false);
  std::vector<int> column;  // for each known column: where it is in the file, or -1
  std::vector<Particle> particles;
  std::set<long> ids;
  std::string line;
  int lineNo = 0;
  std::size_t columns = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split(t);
    const std::string where = fmt::format("line {}", lineNo);
    if (column.empty()) {
      columns = cells.size();
      for (const Column& c : known) {
        auto it = std::find(cells.begin(), cells.end(), c.name);
        if (it == cells.end() && c.required) {
          throw InputError(
              path, where,
              fmt::format("the header must name the columns {} (and optionally {}){}; "
                          "\"{}\" is missing from \"{}\"",
                          required, optional, dimension == 3 ? " in a 3D case" : "", c.name, t));
        }
        column.push_back(it == cells.end() ? -1 : int(it - cells.begin()));
      }
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string& c = cells[i];
        if (std::find(cells.begin(), cells.begin() + i, c) != cells.begin() + i) {
          throw InputError(path, where, fmt::format("column \"{}\" appears twice in \"{}\"", c, t));
        }
        if (std::none_of(known.begin(), known.end(),
                         [&](const Column& k) { return c == k.name; })) {
          throw InputError(path, where,
                           fmt::format("unknown column \"{}\" (allowed{}: {}, {})", c,
                                       dimension == 3 ? " in a 3D case" : "", required, optional));
        }
      }
      continue;
    }
    if (cells.size() != columns) {
      throw InputError(
          path, where,
          fmt::format("{} values, but the header has {} columns", cells.size(), columns));
    }
    Particle p;
    double id = 0.0, clump = -1.0;
    for (std::size_t k = 0; k < known.size(); ++k) {
      if (column[k] < 0) continue;
      const std::string& cell = cells[std::size_t(column[k])];
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
        throw InputError(path, where,
                         fmt::format("{} = \"{}\" is not a finite number", known[k].name, cell));
      }
      if (known[k].field)
        p.*known[k].field = v;
      else if (k == 0)
        id = v;
      else
        clump = v;
    }
    if (id != std::floor(id) || std::abs(id) > 9e15) {
      throw InputError(path, where, fmt::format("id = {} is not an integer", id));
    }
    if (clump != std::floor(clump) || clump < -1.0 || clump > 2e9) {
      throw InputError(path, where,
                       fmt::format("clump = {} is not a clump number (an integer from 0, or -1 "
                                   "for a particle of its own)",
                                   clump));
    }
    p.clump = long(clump);
    if (!(p.radius > 0.0))
      throw InputError(path, where, fmt::format("r = {} must be positive", p.radius));
    p.id = long(id);
    if (!ids.insert(p.id).second)
      throw InputError(path, where, fmt::format("id {} appears twice", p.id));
    particles.push_back(p);
  }
  if (column.empty())
    throw InputError(path, "",
                     fmt::format("no header line ({}[,{}])", compact(required), compact(optional)));
  return particles;
}

void writeParticleFile(const std::string& path, const std::vector<Particle>& particles,
                       int dimension) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, "--out",
                     fmt::format("is a folder; name the particle file to write (e.g. "
                                 "{}/particles.csv)",
                                 path));
  }
  const std::vector<Column>& known = columnsOf(dimension);
  // The clump column only where a particle is part of one.
  const bool clumps = std::any_of(particles.begin(), particles.end(),
                                  [](const Particle& p) { return p.clump >= 0; });
  const std::size_t columns = known.size() - (clumps ? 0 : 1);
  std::string text = "# lbdem particle file: SI units (m, m/s, rad/s); r is the contact radius\n";
  for (std::size_t k = 0; k < columns; ++k) text += (k ? "," : "") + std::string(known[k].name);
  text += "\n";
  for (const Particle& p : particles) {
    text += fmt::format("{}", p.id);
    for (std::size_t k = 1; k + 1 < known.size(); ++k)
      text += fmt::format(",{:.17g}", p.*known[k].field);
    if (clumps) text += fmt::format(",{}", p.clump);
    text += "\n";
  }
  io::writeFileAtomic(path, text);  // PATH.tmp, flushed, renamed; throws io::WriteError
}

}  // namespace lbdem::coupling
