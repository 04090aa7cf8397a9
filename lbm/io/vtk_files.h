#pragma once
// Helpers shared by the VTK writers (internal to lbdem_io).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace lbdem::io::detail {

// Escapes the characters that may not appear inside an XML attribute value.
std::string xmlEscape(const std::string& s);
// The temporary name a file is written under before it is renamed into place.
std::filesystem::path tmpName(const std::filesystem::path& p);
// Writes text to path atomically (temporary file, then rename); returns an error or "".
std::string writeTextAtomic(const std::filesystem::path& path, const std::string& text);
// Whether this machine stores numbers little-endian (for the byte_order attribute).
bool littleEndian();
// The text of the .pvd collection listing (time, file) entries.
std::string pvdText(const std::vector<std::pair<double, std::string>>& entries);
// The (time, file) entries of a .pvd written by pvdText (none if the file does not exist).
std::vector<std::pair<double, std::string>> readPvd(const std::filesystem::path& path);

}  // namespace lbdem::io::detail
