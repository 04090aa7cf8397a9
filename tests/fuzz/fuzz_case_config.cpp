// Fuzz target: the case-file parser (coupling/case_config.h, parseCase).
// Input: the TOML text of a case, then optionally NUL-separated "--set" overrides
// ("section.key=value"), so that the override path is fuzzed too. Seeds: cases/*.toml.
// An accepted case must print (toToml, what `lbdem check --print` shows) as a case that is
// accepted again and prints the same.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "case_config.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lbdem::coupling;
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t end = input.find('\0', begin);
    parts.push_back(
        input.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  const std::string text = parts.front();
  const std::vector<std::string> overrides(parts.begin() + 1, parts.end());
  lbdem::fuzz::expectRefusalOnly("fuzz_case_config", [&] {
    const CaseConfig c = parseCase(text, "/fuzz/case.toml", overrides);
    lbdem::fuzz::require(c.domain.nx >= 3 && c.domain.ny >= 3, "fuzz_case_config",
                         "accepted a lattice under 3 x 3");
    const std::string printed = toToml(c);
    CaseConfig again;
    try {
      again = parseCase(printed, "/fuzz/printed.toml");
    } catch (const InputError& e) {
      lbdem::fuzz::require(
          false, "fuzz_case_config",
          std::string("the printed case (--print) is refused: ") + e.what() + "\n" + printed);
    }
    // The same case, bar the header line that names the file.
    auto body = [](const std::string& s) { return s.substr(s.find('\n') + 1); };
    lbdem::fuzz::require(body(toToml(again)) == body(printed), "fuzz_case_config",
                         "the printed case prints differently when read back:\n" + printed +
                             "\n---\n" + toToml(again));
  });
  return 0;
}
