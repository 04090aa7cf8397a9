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

}  // namespace

std::vector<Particle> readParticleFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, "", "cannot open the particle file: it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, "", "cannot open the particle file (does it exist and is it readable?)");
  return parseParticleFile(readCapped(in, path, "particle file", kParticleFileCap), path);
}

std::vector<Particle> parseParticleFile(const std::string& text, const std::string& path) {
  // A UTF-8 byte-order mark (spreadsheets write one) is not part of the header.
  const bool bom = text.rfind("\xEF\xBB\xBF", 0) == 0;
  std::istringstream in(bom ? text.substr(3) : text);
  const std::vector<std::string> required = {"id", "x", "y", "r"};
  const std::vector<std::string> optional = {"vx", "vy", "omega"};
  std::vector<int> column;  // for each of id, x, y, r, vx, vy, omega: its column, or -1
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
      for (const auto& name : required) {
        auto it = std::find(cells.begin(), cells.end(), name);
        if (it == cells.end()) {
          throw InputError(
              path, where,
              fmt::format(
                  "the header must name the columns id, x, y, r (and optionally vx, vy, omega); "
                  "\"{}\" is missing from \"{}\"",
                  name, t));
        }
        column.push_back(int(it - cells.begin()));
      }
      for (const auto& name : optional) {
        auto it = std::find(cells.begin(), cells.end(), name);
        column.push_back(it == cells.end() ? -1 : int(it - cells.begin()));
      }
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string& c = cells[i];
        if (std::find(cells.begin(), cells.begin() + i, c) != cells.begin() + i) {
          throw InputError(path, where, fmt::format("column \"{}\" appears twice in \"{}\"", c, t));
        }
        if (std::find(required.begin(), required.end(), c) == required.end() &&
            std::find(optional.begin(), optional.end(), c) == optional.end()) {
          throw InputError(
              path, where,
              fmt::format("unknown column \"{}\" (allowed: id, x, y, r, vx, vy, omega)", c));
        }
      }
      continue;
    }
    if (cells.size() != columns) {
      throw InputError(
          path, where,
          fmt::format("{} values, but the header has {} columns", cells.size(), columns));
    }
    double v[7] = {0, 0, 0, 0, 0, 0, 0};
    static const char* names[7] = {"id", "x", "y", "r", "vx", "vy", "omega"};
    for (int k = 0; k < 7; ++k) {
      if (column[k] < 0) continue;
      const std::string& cell = cells[column[k]];
      char* end = nullptr;
      errno = 0;
      v[k] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v[k])) {
        throw InputError(path, where,
                         fmt::format("{} = \"{}\" is not a finite number", names[k], cell));
      }
    }
    if (v[0] != std::floor(v[0]) || std::abs(v[0]) > 9e15) {
      throw InputError(path, where, fmt::format("id = {} is not an integer", v[0]));
    }
    if (!(v[3] > 0.0)) throw InputError(path, where, fmt::format("r = {} must be positive", v[3]));
    Particle p;
    p.id = long(v[0]);
    if (!ids.insert(p.id).second)
      throw InputError(path, where, fmt::format("id {} appears twice", p.id));
    p.x = v[1];
    p.y = v[2];
    p.radius = v[3];
    p.vx = v[4];
    p.vy = v[5];
    p.omega = v[6];
    particles.push_back(p);
  }
  if (column.empty()) throw InputError(path, "", "no header line (id,x,y,r[,vx,vy,omega])");
  return particles;
}

void writeParticleFile(const std::string& path, const std::vector<Particle>& particles) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, "--out",
                     fmt::format("is a folder; name the particle file to write (e.g. "
                                 "{}/particles.csv)",
                                 path));
  }
  std::string text =
      "# lbdem particle file: SI units (m, m/s, rad/s); r is the contact radius\n"
      "id,x,y,r,vx,vy,omega\n";
  for (const Particle& p : particles) {
    text += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", p.id, p.x, p.y,
                        p.radius, p.vx, p.vy, p.omega);
  }
  io::writeFileAtomic(path, text);  // PATH.tmp, flushed, renamed; throws io::WriteError
}

}  // namespace lbdem::coupling
