#pragma once
// Batch runs: a sweep file names a base case and the cases derived from it by --set overrides;
// each case runs as its own `lbdem run` process in its own folder (so that cases can run side
// by side), and the sweep writes one table row per case.
//
//   base = "column.toml"          # relative to the sweep file
//   [[case]]
//   name = "Q0.3_n35"
//   set = ["irrigation.rate = 0.3", "packing.target_porosity = 0.35"]

#include <string>
#include <vector>

namespace lbdem::coupling {

struct SweepCase {
  std::string name;
  std::vector<std::string> overrides;
};

struct Sweep {
  std::string file;
  std::string base;  // resolved path of the base case
  std::vector<SweepCase> cases;
};

// Throws InputError naming the sweep file, the key and what is wrong.
Sweep loadSweep(const std::string& path);

// Runs every case (at most `jobs` at once) with the lbdem executable at `self`, into
// outDir/<name> (its whole output in outDir/<name>/lbdem.log), then writes outDir/sweep.csv: a
// case that failed does not stop the others and has its exit status and the first line of its
// error (column `error`) in its row. Returns the number of cases that failed.
int runSweep(const Sweep& sweep, const std::string& self, const std::string& outDir, bool overwrite,
             int jobs);

}  // namespace lbdem::coupling
