#pragma once
// Reads a whole input file with a cap on its size, checked while reading (a device such as
// /dev/zero has no size to stat and never ends). The caps are documented in docs/case_keys.md.

#include <fmt/format.h>

#include <cstddef>
#include <fstream>
#include <string>

#include "case_config.h"

namespace lbdem::coupling {

inline constexpr std::size_t kCaseFileCap = std::size_t(16) << 20;       // 16 MiB
inline constexpr std::size_t kParticleFileCap = std::size_t(256) << 20;  // 256 MiB

// The text of `in` (opened on `path`, a `what` such as "case file"); InputError naming the file
// and the cap beyond `cap` bytes, or when the read fails.
inline std::string readCapped(std::ifstream& in, const std::string& path, const char* what,
                              std::size_t cap) {
  std::string text;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    const std::size_t got = std::size_t(in.gcount());
    if (text.size() + got > cap) {
      throw InputError(path, "",
                       fmt::format("the {} is larger than the {} MiB a {} may have (reading "
                                   "stopped there; is this the right file?)",
                                   what, cap >> 20, what));
    }
    text.append(buffer, got);
  }
  if (in.bad()) throw InputError(path, "", fmt::format("cannot read the {}", what));
  return text;
}

}  // namespace lbdem::coupling
