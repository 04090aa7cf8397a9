// The inputs a checkpoint records and a restart compares: the resolved case less the keys that
// may change on a restart, and the size and checksum of the bed, image and deck files
// (state.json "inputs"); checkInputs names the file or key that changed.
#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "checked_write.h"
#include "checkpoint_detail.h"
#include "mpi_text.h"
#include "run_checkpoint.h"

namespace lbdem::coupling::detail {

namespace fs = std::filesystem;

namespace {

// The keys of the case that may change on a restart (docs/checkpoints.md); every other key,
// and every input file, defines the state a checkpoint holds.
bool changeableOnRestart(const std::string& key) {
  static const char* const keys[] = {"run.end_time", "run.max_steps", "run.steady_tolerance",
                                     "run.progress_interval", "run.checkpoint_interval"};
  for (const char* k : keys) {
    if (key == k) return true;
  }
  return key.rfind("output.", 0) == 0 || key.rfind("parallel.", 0) == 0 ||
         key.rfind("tracer.", 0) == 0 ||  // the tracer test follows the flow; none of its state
         key.rfind("leach.", 0) == 0;     // a leach's checkpoint goes on only with the same keys
}

// A key that checkpoints of earlier lbdem versions do not record, with the value those runs
// had (null for any other key: then its absence is a change).
nlohmann::json addedLater(const std::string& key) {
  if (key == "fluid.equilibrium") return "'compressible'";  // as toToml writes it
  if (key == "fluid.precision") return "'double'";
  return nullptr;
}

// section.key -> value text of the resolved case (toToml's lines), less the changeable keys.
nlohmann::json caseKeys(const std::string& toml) {
  nlohmann::json keys = nlohmann::json::object();
  std::istringstream in(toml);
  std::string line, section;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    line = line.substr(first);
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    const std::string key = (section.empty() ? "" : section + ".") + line.substr(0, eq);
    if (!changeableOnRestart(key)) keys[key] = line.substr(eq + 3);
  }
  return keys;
}

// The input files of the case that define its state (the bed, the image, the decks).
std::vector<std::pair<std::string, std::string>> inputFiles(const CaseConfig& c) {
  std::vector<std::pair<std::string, std::string>> files;
  auto add = [&](const char* key, const std::string& path) {
    if (!path.empty()) files.emplace_back(key, path);
  };
  add("particles.file", c.particles.file);
  add("packing.file", c.packing.file);
  add("packing.image", c.packing.image);
  add("packing.deck", c.packing.deck);
  add("dem.deck", c.dem.deck);
  return files;
}

}  // namespace

// What the checkpoint records of the inputs (state.json "inputs").
nlohmann::json inputsOf(const CaseConfig& config) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [key, path] : inputFiles(config)) {
    nlohmann::json f = {{"path", path}};
    try {
      f.update(digestJson(io::digestFile(path)));
    } catch (const std::exception&) {
      f["bytes"] = nullptr;  // unreadable now: a restart compares it as such
    }
    files[key] = f;
  }
  return {{"case", caseKeys(toToml(config))}, {"files", files}};
}

// The inputs that define the state must be those the checkpoint recorded (collective); throws
// InputError naming the file or key that changed. Checkpoints without the record pass.
void checkInputs(const CaseConfig& config, const fs::path& checkpoint, MPI_Comm comm) {
  std::string error, file, key;
  if (isRoot(comm)) {
    nlohmann::json saved;
    try {
      std::ifstream in(checkpoint / "state.json");
      saved = nlohmann::json::parse(in).value("inputs", nlohmann::json());
    } catch (const std::exception&) {
    }
    const nlohmann::json now = inputsOf(config);
    const std::string allowed =
        "a restart continues the state the checkpoint holds, so only run.end_time, "
        "run.max_steps, run.steady_tolerance, run.progress_interval, run.checkpoint_interval, "
        "output.*, parallel.*, tracer.* and leach.* may change (docs/checkpoints.md)";
    if (saved.is_object() && saved.contains("files") && saved.contains("case")) {
      for (const auto& [k, f] : now["files"].items()) {
        const nlohmann::json was = saved["files"].value(k, nlohmann::json());
        if (was.is_null() || was.value("path", "") != f.value("path", "")) continue;  // a key
        if (was.value("bytes", nlohmann::json()) != f.value("bytes", nlohmann::json()) ||
            was.value("fnv1a64", "") != f.value("fnv1a64", "")) {
          file = f.value("path", "");
          key = k;
          error = fmt::format(
              "changed since {} was written ({} bytes then, {} now; its contents differ): {}",
              checkpoint.filename().string(), was.value("bytes", nlohmann::json()).dump(),
              f.value("bytes", nlohmann::json()).dump(), allowed);
          break;
        }
      }
      if (error.empty()) {
        nlohmann::json keys = saved["case"];
        for (const auto& [k, v] : now["case"].items()) {
          if (!keys.contains(k)) keys[k] = addedLater(k);
        }
        for (const auto& [k, was] : keys.items()) {
          const nlohmann::json is = now["case"].value(k, nlohmann::json());
          // A key changeable now that an earlier lbdem recorded (leach.*) is not the state.
          if (was == is || changeableOnRestart(k)) continue;
          file = config.sourceFile;
          key = k;
          error = fmt::format("{} then, {} now: changed since {} was written; {}",
                              was.is_null() ? "(absent)" : was.get<std::string>(),
                              is.is_null() ? "(absent)" : is.get<std::string>(),
                              checkpoint.filename().string(), allowed);
          break;
        }
      }
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(broadcast(file, comm), broadcast(key, comm), error);
}

}  // namespace lbdem::coupling::detail
