// The integrity of checkpoints: a folder's completeness, the size and checksum (64-bit FNV-1a)
// of each file state.json lists and of state.json itself, and findCheckpoint's choice of the
// newest intact checkpoint of this format.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "checked_write.h"
#include "checkpoint_detail.h"
#include "mpi_text.h"
#include "run_checkpoint.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace detail {

bool complete(const fs::path& p) {
  return fs::is_regular_file(p / "state.json") && fs::is_regular_file(p / "lattice.h5");
}

nlohmann::json digestJson(const io::FileDigest& d) {
  return {{"bytes", d.bytes}, {"fnv1a64", io::hex64(d.fnv1a)}};
}

std::string stateChecksum(const nlohmann::json& withoutIt) {
  return io::hex64(io::fnv1a(withoutIt.dump()));
}

}  // namespace detail

using namespace detail;

namespace {

// A damaged checkpoint: "" when every file state.json lists has its recorded size and
// checksum (a checkpoint without checksums, of an older lbdem, passes), else what is wrong.
std::string damage(const fs::path& checkpoint) {
  nlohmann::json state;
  try {
    std::ifstream in(checkpoint / "state.json");
    state = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return fmt::format("{}: unreadable or empty", (checkpoint / "state.json").string());
  }
  const fs::path stateFile = checkpoint / "state.json";
  if (state.is_object() && state.contains(kStateChecksum)) {
    const nlohmann::json recorded = state[kStateChecksum];
    state.erase(kStateChecksum);
    if (!recorded.is_string() || recorded.get<std::string>() != stateChecksum(state)) {
      return fmt::format("{}: its contents differ from the checksum it records (damaged)",
                         stateFile.string());
    }
  }
  if (!state.is_object() || !state.contains("checksums")) return {};
  if (!state["checksums"].is_object()) {
    return fmt::format("{}: its checksums are not a table of files (damaged)", stateFile.string());
  }
  for (const auto& [name, want] : state["checksums"].items()) {
    const fs::path file = checkpoint / name;
    io::FileDigest got;
    try {
      got = io::digestFile(file);
    } catch (const std::exception& e) {
      return e.what();
    }
    const auto bytes = want.value("bytes", std::uintmax_t(0));
    if (got.bytes != bytes) {
      return fmt::format("{}: {} bytes, state.json records {} (truncated or damaged)",
                         file.string(), got.bytes, bytes);
    }
    if (io::hex64(got.fnv1a) != want.value("fnv1a64", std::string())) {
      return fmt::format("{}: its checksum differs from the one state.json records (damaged)",
                         file.string());
    }
  }
  return {};
}

}  // namespace

bool detail::writtenBefore(const fs::path& a, const fs::path& b) {
  // checkpoint_<step>[_tracer_<n> | _leach_<n>]: the phase's name ranked as its place in a run.
  auto key = [](const fs::path& p) {
    std::string n = p.filename().string();
    for (const auto& [phase, rank] : {std::pair{"_tracer_", "_1_"}, std::pair{"_leach_", "_2_"}}) {
      const std::size_t at = n.find(phase);
      if (at != std::string::npos) n.replace(at, std::string(phase).size(), rank);
    }
    return n;
  };
  return key(a) < key(b);
}

fs::path findCheckpoint(const fs::path& from, MPI_Comm comm) {
  std::string found, error;
  // What keeps a complete checkpoint from being used: damage, or another format ("" if none).
  // Another format first: its state.json need not checksum itself as this one's does.
  auto problem = [](const fs::path& p) -> std::string {
    try {
      std::ifstream in(p / "state.json");
      const nlohmann::json state = nlohmann::json::parse(in);
      const int format =
          state.is_object() && state.contains("format") && state["format"].is_number_integer()
              ? state["format"].get<int>()
              : kCheckpointFormat;
      if (format != kCheckpointFormat) {
        return fmt::format("{}: checkpoint format {}; this lbdem reads format {}", p.string(),
                           format, kCheckpointFormat);
      }
    } catch (const std::exception&) {
      // unreadable: damage() says so
    }
    std::string d = damage(p);
    if (!d.empty()) return d;
    try {
      std::ifstream in(p / "state.json");
      const int format = nlohmann::json::parse(in).at("format").get<int>();
      if (format != kCheckpointFormat) {
        return fmt::format("{}: checkpoint format {}; this lbdem reads format {}", p.string(),
                           format, kCheckpointFormat);
      }
    } catch (const std::exception& e) {
      return fmt::format("{}/state.json: unreadable ({})", p.string(), e.what());
    }
    return {};
  };
  if (isRoot(comm)) {
    if (!fs::is_directory(from)) {
      error = "no such folder";
    } else if (complete(from)) {
      const std::string d = problem(from);
      if (d.empty()) {
        found = from.string();
      } else if (d.find("checkpoint format") != std::string::npos) {
        error = d;
      } else {
        error = fmt::format("a damaged checkpoint: {}", d);
      }
    } else if (fs::exists(from / "state.json") || fs::exists(from / "lattice.h5") ||
               from.filename().string().rfind("checkpoint_", 0) == 0) {
      error =
          fmt::format("an incomplete checkpoint: {} is missing (a run killed while writing it?)",
                      fs::exists(from / "state.json") ? "lattice.h5" : "state.json");
    } else {
      std::vector<fs::path> all;
      for (const auto& entry : fs::directory_iterator(from)) {
        const std::string n = entry.path().filename().string();
        if (entry.is_directory() && n.rfind("checkpoint_", 0) == 0 &&
            entry.path().extension() != ".tmp") {
          all.push_back(entry.path());
        }
      }
      std::sort(all.rbegin(), all.rend(), writtenBefore);
      std::vector<std::string> passed;  // the newer ones passed over, and why
      for (const fs::path& p : all) {
        const std::string why = complete(p) ? problem(p) : "lacks state.json or lattice.h5";
        if (why.empty()) {
          found = p.string();
          break;
        }
        passed.push_back(fmt::format("{} ({})", p.filename().string(), why));
      }
      if (found.empty()) {
        error = all.empty()
                    ? "holds no checkpoint (checkpoint_<step>/ folders; write them with "
                      "run.checkpoint_interval, or they are written at the end of every run)"
                    : fmt::format("holds no intact checkpoint: {}", fmt::join(passed, "; "));
      } else if (!passed.empty()) {
        fmt::print(stderr,
                   "lbdem: warning: --restart: continuing from {}, the newest intact checkpoint; "
                   "passed over {}\n",
                   fs::path(found).filename().string(), fmt::join(passed, "; "));
        std::fflush(stderr);
      }
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(from.string(), "--restart", error);
  return broadcast(found, comm);
}

}  // namespace lbdem::coupling
