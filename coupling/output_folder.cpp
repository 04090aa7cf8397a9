#include "output_folder.h"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

#include "mpi_text.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

void prepareOutputFolder(const CaseConfig& config, const fs::path& outDir, bool overwrite,
                         const fs::path& restart, MPI_Comm comm) {
  std::string error;
  if (isRoot(comm)) {
    std::error_code ec;
    // Continuing a run in its own folder: its outputs stay and go on.
    auto same = [](const fs::path& a, const fs::path& b) {
      std::error_code ignore;
      return fs::exists(a) && fs::exists(b) && fs::equivalent(a, b, ignore);
    };
    const bool continuing =
        !restart.empty() && (same(outDir, restart) || same(outDir, restart.parent_path()));
    if (!continuing && fs::exists(outDir / "summary.json") && !overwrite) {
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
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(config.sourceFile, "--out", error);
}

void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace lbdem::coupling
