// Files shared by the VTK series writers: atomic text files and the .pvd collection.
#include "vtk_files.h"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <optional>
#include <system_error>

#include "checked_write.h"

namespace lbdem::io::detail {

namespace fs = std::filesystem;

// Escapes the characters that may not appear inside an XML attribute value.
std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The temporary name a file is written under before it is renamed into place.
fs::path tmpName(const fs::path& p) { return fs::path(p.string() + ".tmp"); }

// Writes text to path atomically (checked_write.h); returns an error or "".
std::string writeTextAtomic(const fs::path& path, const std::string& text) {
  try {
    writeFileAtomic(path, text);
  } catch (const WriteError& e) {
    return e.what();
  }
  return {};
}

// Whether this machine stores numbers little-endian (for the byte_order attribute).
bool littleEndian() {
  const unsigned one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// The text of the .pvd collection listing (time, file) entries.
std::string pvdText(const std::vector<std::pair<double, std::string>>& entries) {
  std::string s = fmt::format(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"{}\">\n"
      "  <Collection>\n",
      littleEndian() ? "LittleEndian" : "BigEndian");
  for (const auto& [time, file] : entries) {
    s += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", time,
                     xmlEscape(file));
  }
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

std::vector<std::pair<double, std::string>> readPvd(const std::filesystem::path& path) {
  std::vector<std::pair<double, std::string>> entries;
  std::ifstream in(path);
  std::string line;
  auto attribute = [](const std::string& text,
                      const std::string& name) -> std::optional<std::string> {
    const std::string key = name + "=\"";
    const auto at = text.find(key);
    if (at == std::string::npos) return std::nullopt;
    const auto end = text.find('"', at + key.size());
    if (end == std::string::npos) return std::nullopt;
    return text.substr(at + key.size(), end - at - key.size());
  };
  while (std::getline(in, line)) {
    if (line.find("<DataSet") == std::string::npos) continue;
    const auto time = attribute(line, "timestep"), file = attribute(line, "file");
    if (!time || !file) continue;
    try {
      entries.emplace_back(std::stod(*time), *file);
    } catch (const std::exception&) {
    }
  }
  return entries;
}

}  // namespace lbdem::io::detail
