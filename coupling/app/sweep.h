#pragma once
// Batch runs: a sweep file names a base case and the cases derived from it by --set overrides;
// each case runs as its own `lbdem run` process in its own folder (so that cases can run side
// by side), and the sweep writes one table row per case. Or the sweep writes a batch script
// that runs the same commands on a cluster (emitSlurm) and tabulates their folders afterwards.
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

// The arguments after the lbdem executable that run one case into the folder dir: `run BASE
// --out DIR [--overwrite] [--set OVERRIDE ...]`, what the local sweep runs and what an emitted
// batch script names.
std::vector<std::string> caseArguments(const Sweep& sweep, const SweepCase& c,
                                       const std::string& dir, bool overwrite);

// A case's folder holds, once its run has ended, its exit status in this file (one line).
inline constexpr const char* kExitStatusFile = "exit_status";

// Runs every case (at most `jobs` at once) with the lbdem executable at `self`, into
// outDir/<name> (its whole output in outDir/<name>/lbdem.log, its exit status in
// outDir/<name>/exit_status), then writes outDir/sweep.csv: a case that failed does not stop the
// others and has its exit status and the first line of its error (column `error`) in its row.
// Returns the number of cases that failed.
int runSweep(const Sweep& sweep, const std::string& self, const std::string& outDir, bool overwrite,
             int jobs);

// A sweep run by a batch scheduler instead (lbdem sweep --emit slurm).
struct BatchOptions {
  int ranks = 1;                  // MPI ranks of each case (srun --ntasks)
  int threads = 1;                // OpenMP threads of each rank (--cpus-per-task, OMP_NUM_THREADS)
  std::string time = "01:00:00";  // wall-time limit of each case, HH:MM:SS
  std::string partition;          // none: the cluster's default
  std::string account;
  // #SBATCH --mem (Slurm's SIZE[K|M|G|T], per node); none: 1.25 times the memory lbdem check
  // estimates for the largest case on `ranks` ranks of one node, in MiB.
  std::string memory;
  // The command line that emitted the script, for a comment line in it (the script itself
  // names the lbdem executable by its absolute path).
  std::vector<std::string> calledAs;
};

// Writes, without running anything, outDir/sweep.slurm (a Slurm job array with one task per
// case, each running `srun --mpi=pmix self caseArguments(...)` into outDir/<name>, its output
// added to outDir/<name>/lbdem.log and its exit status in outDir/<name>/exit_status; submitted
// again, a task skips a case whose exit_status is 0 and continues one that holds a checkpoint of
// its runs with --restart; #SBATCH --mem 1.25 times the estimate of the largest case unless
// options.memory), outDir/cases.txt (task, case, folder), outDir/<name>/command.sh (the case's
// command line) and the folder outDir/logs (Slurm's own output of each task); paths in them
// are absolute. Prints how to submit and tabulate. Refuses (InputError for --out) an outDir
// that is not empty unless overwrite, which replaces these files, marks the cases' logs (their
// runs are not continued) and passes --overwrite to the runs (nothing else in the folder is
// removed). Throws io::WriteError when a folder or file cannot be written.
void emitSlurm(const Sweep& sweep, const std::string& self, const std::string& outDir,
               bool overwrite, const BatchOptions& options);

// Writes outDir/sweep.csv, the table runSweep writes, from the case folders of a sweep that ran
// elsewhere (emitSlurm): each case's exit_status, summary.json and lbdem.log; a case without an
// exit_status has not run or not finished (status `unfinished`). Returns the number of cases
// that failed or have not finished. Refuses (InputError for --out) a missing outDir.
int tabulateSweep(const Sweep& sweep, const std::string& outDir);

}  // namespace lbdem::coupling
