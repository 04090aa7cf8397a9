#include "output_folder.h"

#include <fmt/format.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <stdexcept>
#include <vector>

#include "checked_write.h"
#include "mpi_text.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

// The manifest of the run folder this process writes (root only).
struct Manifest {
  fs::path dir;
  std::vector<std::string> entries;
  std::set<std::string> seen;
} manifest;

void writeManifest() {
  std::string text =
      "# lbdem: what runs in this folder wrote (relative paths, one a line); lbdem run "
      "--overwrite removes exactly these\n";
  for (const std::string& e : manifest.entries) text += e + "\n";
  io::writeFileAtomic(manifest.dir / kManifest, text);
}

void add(const std::string& entry) {
  if (entry.empty() || !manifest.seen.insert(entry).second) return;
  manifest.entries.push_back(entry);
}

// io::writtenHook: the first component of a path written under the folder joins the list.
void noteOutput(const fs::path& path) {
  if (manifest.dir.empty()) return;
  const fs::path rel = path.lexically_normal().lexically_relative(manifest.dir.lexically_normal());
  if (rel.empty() || *rel.begin() == "..") return;
  const std::string first = rel.begin()->string();
  if (first == "." || (first.size() > 4 && first.compare(first.size() - 4, 4, ".tmp") == 0)) {
    return;
  }
  if (manifest.seen.count(first)) return;
  add(first);
  writeManifest();
}

}  // namespace

std::string outputPathProblem(const fs::path& path, std::size_t lastSuffix, std::size_t inside) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  // The file system the path would be on: that of its nearest existing folder.
  fs::path existing = ec ? fs::path(".") : absolute;
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path())
    existing = existing.parent_path();
  const long nameMax = ::pathconf(existing.c_str(), _PC_NAME_MAX);
  const long pathMax = ::pathconf(existing.c_str(), _PC_PATH_MAX);
  const std::size_t mostName = nameMax > 0 ? std::size_t(nameMax) : 255;
  const std::size_t mostPath = pathMax > 0 ? std::size_t(pathMax) : 4096;
  std::vector<std::string> parts;
  for (const auto& part : path) {
    if (part != path.root_path() && !part.empty()) parts.push_back(part.string());
  }
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& name = parts[k];
    const bool last = k + 1 == parts.size();
    const std::size_t bytes = name.size() + (last ? lastSuffix : 0);
    if (bytes <= mostName) continue;
    const std::string shown =
        name.size() > 40 ? name.substr(0, 24) + "..." + name.substr(name.size() - 8) : name;
    return fmt::format(
        "{}: the name \"{}\" is {} bytes{}, more than the {} a file or folder name may have "
        "here (NAME_MAX)",
        path.string(), shown, name.size(),
        last && lastSuffix > 0 && name.size() <= mostName
            ? fmt::format(" and {} with the temporary name it is written under", bytes)
            : std::string(),
        mostName);
  }
  const std::size_t total = absolute.string().size() + (inside > 0 ? inside + 1 : lastSuffix);
  if (total >= mostPath) {
    return fmt::format(
        "{}: {} bytes as an absolute path{}, more than the {} a path may have here (PATH_MAX)",
        path.string(), absolute.string().size(),
        inside > 0 ? fmt::format(" and {} with the names written in it", total) : std::string(),
        mostPath - 1);
  }
  return {};
}

std::vector<std::string> readManifest(const fs::path& outDir) {
  std::vector<std::string> entries;
  std::ifstream in(outDir / kManifest);
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const fs::path p(line);
    bool safe = p.is_relative();
    for (const auto& part : p) safe = safe && part != ".." && part != ".";
    if (safe) entries.push_back(line);
  }
  return entries;
}

void recordOutput(const fs::path& path) { noteOutput(path); }

void prepareOutputFolder(const CaseConfig& config, const fs::path& outDir, bool overwrite,
                         const fs::path& restart, MPI_Comm comm) {
  std::string error;
  if (isRoot(comm)) error = outputPathProblem(outDir, 0, kLongestNameInRunFolder);
  if (error.empty() && isRoot(comm)) {
    std::error_code ec;
    // Continuing a run in its own folder: its outputs stay and go on.
    auto same = [](const fs::path& a, const fs::path& b) {
      std::error_code ignore;
      return fs::exists(a, ignore) && fs::exists(b, ignore) && fs::equivalent(a, b, ignore);
    };
    const bool continuing =
        !restart.empty() && (same(outDir, restart) || same(outDir, restart.parent_path()));
    if (!continuing && fs::exists(outDir / "summary.json", ec) && !overwrite) {
      error = fmt::format(
          "{}: holds an earlier run (summary.json); choose another --out or pass "
          "--overwrite",
          outDir.string());
    } else if (!continuing) {
      fs::create_directories(outDir, ec);
      if (ec) {
        error =
            fmt::format("{}: cannot create the output folder: {}", outDir.string(), ec.message());
      }
      if (error.empty() && overwrite) {
        if (fs::exists(outDir / kManifest)) {
          // Exactly what the earlier runs (and their reports) listed; nothing else.
          for (const std::string& entry : readManifest(outDir)) fs::remove_all(outDir / entry, ec);
          fs::remove(outDir / kManifest, ec);
        } else if (fs::exists(outDir / "summary.json", ec)) {
          fmt::print(stderr,
                     "lbdem: warning: {}: no {} (an earlier run by an older lbdem): --overwrite "
                     "removes what it would have written (fields*, particles*, checkpoint_*, "
                     "summary.json)\n",
                     outDir.string(), kManifest);
          for (const auto& entry : fs::directory_iterator(outDir)) {
            const std::string n = entry.path().filename().string();
            if (n.rfind("fields", 0) == 0 || n.rfind("particles", 0) == 0 ||
                n.rfind("checkpoint_", 0) == 0 || n == "summary.json") {
              fs::remove_all(entry.path(), ec);
            }
          }
        }
      }
    }
    // The folder must take files: a probe made and removed before anything runs.
    if (error.empty()) {
      const fs::path probe = outDir / fmt::format(".lbdem_probe_{}", ::getpid());
      try {
        io::writeFileAtomic(probe, "probe\n");
        fs::remove(probe, ec);
      } catch (const io::WriteError& e) {
        const std::string what = e.what();  // "PROBE: reason"
        error = fmt::format("{}: cannot write in the output folder: {}", outDir.string(),
                            what.substr(what.rfind(": ") + 2));
      }
    }
    if (error.empty()) {
      // The manifest: what this folder held of lbdem's before (continuing), MANIFEST itself,
      // the logs LIGGGHTS will write, then every output as it is written.
      manifest = Manifest{};
      manifest.dir = outDir;
      for (const std::string& e : readManifest(outDir)) add(e);
      add(kManifest);
      if (!config.dem.deck.empty()) add("liggghts.log");
      if (!config.packing.deck.empty()) add("liggghts_packing.log");
      try {
        writeManifest();
        io::writtenHook() = &noteOutput;
      } catch (const io::WriteError& e) {
        error = fmt::format("cannot write in the output folder: {}", e.what());
      }
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(config.sourceFile, "--out", error);
}

void writeAtomically(const fs::path& path, const std::string& text) {
  io::writeFileAtomic(path, text);
}

}  // namespace lbdem::coupling
