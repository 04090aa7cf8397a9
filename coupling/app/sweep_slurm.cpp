// lbdem sweep --emit slurm (emitSlurm): sweep.slurm (a job array, one task per case), cases.txt,
// each case's folder and command.sh, and #SBATCH --mem from the memory estimate of the largest
// case (caseMemory).
#include <fmt/format.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "case_config.h"
#include "checked_write.h"
#include "decomposition.h"
#include "memory_estimate.h"
#include "particle_file.h"
#include "sweep.h"
#include "sweep_internal.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

using namespace detail;

namespace {

// #SBATCH --mem: this much more than the estimate of the largest case.
constexpr double kMemoryMargin = 1.25;

// The memory lbdem check estimates for a case on `ranks` ranks, all on one node (what Slurm's
// --mem, per node, must cover when the tasks share a node): estimateMemory's figures
// (memory_estimate.h) without MPI, each rank the largest block of the split the run makes
// (lbm::Decomposition: parallel.grid, else the split with the least halo per rank, blocks at
// least 2 nodes wide), its halo included, plus 1 KiB per particle of particles.file and 100 MiB
// for the libraries.
double caseMemory(const CaseConfig& c, int ranks) {
  const int d = c.domain.threeD() ? 3 : 2;
  const std::array<int, 3> n{c.domain.nx, c.domain.ny, d == 3 ? c.domain.nz : 1};
  std::array<int, 3> grid{c.parallel.grid[0], c.parallel.grid[1], d == 3 ? c.parallel.grid[2] : 1};
  if (grid[0] <= 0 || grid[1] <= 0 || grid[2] <= 0) {
    grid = lbm::Decomposition::leastHaloGrid(ranks, n, d);
    // where no split fits, the run refuses; the whole lattice bounds it
    if (grid[0] == 0) grid = {1, 1, 1};
  }
  const std::size_t particles =
      c.particles.file.empty() ? 0 : readParticleFile(c.particles.file, c.domain.dimension).size();
  return estimatePerRank(c, grid, particles, ranks) * ranks;
}

}  // namespace

void emitSlurm(const Sweep& input, const std::string& self, const std::string& outDir,
               bool overwrite, const BatchOptions& o) {
  // Every path absolute: the job runs on another node, from wherever sbatch was called.
  Sweep sweep = input;
  sweep.base = absolutePath(sweep.base).string();
  const fs::path out = absolutePath(outDir);
  const std::string sweepFile = absolutePath(sweep.file).string();
  // Slurm reads #SBATCH --output=PATH as it is (% starts its patterns; no quoting).
  if (out.string().find_first_of(" \t\n\r\"'\\%#") != std::string::npos) {
    throw InputError(sweep.file, "--out",
                     fmt::format("{}: a space, quote, backslash, % or # in the path; Slurm's "
                                 "#SBATCH --output line cannot name it (choose another --out)",
                                 out.string()));
  }
  const char* reserved[] = {"logs", "sweep.slurm", "cases.txt", "sweep.csv"};
  for (std::size_t k = 0; k < sweep.cases.size(); ++k) {
    for (const char* r : reserved) {
      if (sweep.cases[k].name == r) {
        throw InputError(sweep.file, fmt::format("case[{}].name", k),
                         fmt::format("\"{}\" is a name the batch script's folder uses itself "
                                     "(logs, sweep.slurm, cases.txt, sweep.csv)",
                                     r));
      }
    }
  }
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw InputError(sweep.file, "--out", fmt::format("{}: is a file, not a folder", out.string()));
  }
  // Never over an earlier sweep's results unless asked: its folders stay as they are.
  if (!overwrite && fs::is_directory(out, ec) && !fs::is_empty(out, ec)) {
    throw InputError(sweep.file, "--out",
                     fmt::format("{}: is not empty (an earlier sweep?); choose another --out or "
                                 "pass --overwrite",
                                 out.string()));
  }

  const std::size_t n = sweep.cases.size();
  if (n > 1001) {
    fmt::print(stderr,
               "lbdem: warning: {} cases: a Slurm cluster with the default MaxArraySize (1001) "
               "refuses array indices above 1000; split the sweep or ask its administrators\n",
               n);
  }
  // The memory of the largest case, for #SBATCH --mem (unless --mem was given), before
  // anything is written: a particle file that cannot be read is refused.
  double largest = 0;
  std::string largestCase;
  for (const SweepCase& c : sweep.cases) {
    if (!o.memory.empty()) break;
    const double bytes = caseMemory(loadCase(sweep.base, c.overrides), o.ranks);
    if (bytes > largest) {
      largest = bytes;
      largestCase = c.name;
    }
  }
  const std::string memory =
      !o.memory.empty()
          ? o.memory
          : fmt::format("{}M", std::uint64_t(std::ceil(kMemoryMargin * largest / 1048576.0)));

  const std::string tabulate =
      shellWords({self, "sweep", sweepFile, "--out", out.string(), "--tabulate"});
  const std::string script = (out / "sweep.slurm").string();
  const fs::path logs = out / "logs";
  makeFolder(out);
  makeFolder(logs);

  std::string names, commands, list;
  for (std::size_t k = 0; k < n; ++k) {
    const SweepCase& c = sweep.cases[k];
    const fs::path dir = out / c.name;
    makeFolder(dir);
    fs::remove(dir / kExitStatusFile, ec);  // an earlier run's: this case has not run yet
    // An earlier sweep's log stays, marked: the task does not continue the runs above the mark.
    if (fs::exists(dir / "lbdem.log", ec)) {
      std::ofstream log(dir / "lbdem.log", std::ios::app);
      log << fmt::format(
          "{} by lbdem sweep --emit slurm --overwrite: the runs above are an "
          "earlier sweep's; its task starts this case afresh\n",
          kEmittedMark);
    }
    std::vector<std::string> command = {self};
    const std::vector<std::string> args = caseArguments(sweep, c, dir.string(), overwrite);
    command.insert(command.end(), args.begin(), args.end());
    const std::string line = shellWords(command);
    writeCommandScript(dir,
                       fmt::format("lbdem sweep {}: case {}, task {} of {}; the command its task "
                                   "runs\n# (under srun, with OMP_NUM_THREADS={}).",
                                   sweepFile, c.name, k, script, o.threads),
                       line);
    names += (k ? " " : "") + shellWord(c.name);
    commands += fmt::format("  {}) command=({}) ;;\n", k, line);
    list += fmt::format("{}\t{}\t{}\n", k, c.name, dir.string());
  }

  io::writeFileAtomic(out / "cases.txt",
                      fmt::format("# lbdem sweep {}: the cases of {}, one Slurm array task each\n"
                                  "# submit:   sbatch {}\n"
                                  "# tabulate: {}   (when every task has finished; writes {})\n"
                                  "task\tcase\tfolder\n{}",
                                  sweepFile, script, shellWord(script), tabulate,
                                  (out / "sweep.csv").string(), list));

  std::string jobName = "lbdem_" + fs::path(sweep.file).stem().string();
  for (char& ch : jobName) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-' && ch != '.')
      ch = '_';
  }
  const std::string memoryNote =
      !o.memory.empty()
          ? fmt::format("# --mem={}: as given (lbdem sweep --mem).\n", o.memory)
          : fmt::format(
                "# --mem={}: {:.0f} % of the memory lbdem check estimates for the largest "
                "case, {} ({} on {} rank(s)\n#   on one node); lbdem sweep --mem SIZE "
                "writes another.\n",
                memory, 100.0 * kMemoryMargin, shownName(largestCase), formatBytes(largest),
                o.ranks);
  std::string text = fmt::format(
      "#!/bin/bash\n"
      "# lbdem sweep {sweep}: {n} cases as a Slurm job array, one task per case\n"
      "# (written by lbdem sweep --emit slurm; the list: {list}).\n"
      "# Called as: {called}\n"
      "# Submit:   sbatch {script}\n"
      "# Resubmit (a task stopped at its time limit, or some of them): sbatch --array=0,3 "
      "{script}\n"
      "#   a case that finished (exit_status 0) is skipped; one with a checkpoint continues "
      "from it.\n"
      "# Tabulate when every task has finished (writes {table}):\n"
      "#   {tabulate}\n"
      "{memory_note}"
      "#SBATCH --job-name={job}\n"
      "#SBATCH --array=0-{last}\n"
      "#SBATCH --ntasks={ranks}\n"
      "#SBATCH --cpus-per-task={threads}\n"
      "#SBATCH --mem={memory}\n"
      "#SBATCH --time={time}\n",
      fmt::arg("sweep", sweepFile), fmt::arg("n", n),
      fmt::arg("list", (out / "cases.txt").string()),
      fmt::arg("called", o.calledAs.empty() ? std::string("lbdem sweep --emit slurm")
                                            : commentLine(o.calledAs)),
      fmt::arg("script", shellWord(script)), fmt::arg("table", (out / "sweep.csv").string()),
      fmt::arg("tabulate", tabulate), fmt::arg("memory_note", memoryNote), fmt::arg("job", jobName),
      fmt::arg("last", n - 1), fmt::arg("ranks", o.ranks), fmt::arg("threads", o.threads),
      fmt::arg("memory", memory), fmt::arg("time", o.time));
  if (!o.partition.empty()) text += fmt::format("#SBATCH --partition={}\n", o.partition);
  if (!o.account.empty()) text += fmt::format("#SBATCH --account={}\n", o.account);
  text += fmt::format(
      "#SBATCH --output={logs}/task_%a_job_%A.out\n"
      "\n"
      "# The case of this array task; its lbdem output is added to its folder's lbdem.log and "
      "its\n"
      "# exit status written to its folder's exit_status (what --tabulate reads).\n"
      "cases=({names})\n"
      "task=${{SLURM_ARRAY_TASK_ID:?is not set: submit this script with sbatch (a job array)}}\n"
      "case $task in\n"
      "{commands}"
      "  *) echo \"sweep.slurm: no case has array task $task (0 to {last})\" >&2; exit 2 ;;\n"
      "esac\n"
      "name=${{cases[$task]}}\n"
      "dir={out}/$name\n"
      "log=$dir/lbdem.log\n"
      "mkdir -p \"$dir\" || exit 1\n"
      "# Resubmitted: a case that finished is not run again.\n"
      "if [ \"$(cat \"$dir/{status}\" 2>/dev/null)\" = 0 ]; then\n"
      "  echo \"sweep.slurm: task $task: case $name finished earlier (exit_status 0); skipped\" "
      "| tee -a \"$log\"\n"
      "  exit 0\n"
      "fi\n"
      "# A case a run of this sweep started (its last mark in the log a run's, not an emission's)"
      "\n# and that left a complete checkpoint continues from its newest one (lbdem run "
      "--restart).\n"
      "restart=()\n"
      "last=$(grep -E '^(sweep\\.slurm|command\\.sh): (running|emitted)' \"$log\" 2>/dev/null "
      "| tail -n 1)\n"
      "resumable=no\n"
      "case $last in 'sweep.slurm: running'*|'command.sh: running'*) resumable=yes ;; esac\n"
      "for state in \"$dir\"/checkpoint_*/state.json; do\n"
      "  case $state in *.tmp/*) continue ;; esac\n"
      "  if [ -f \"$state\" ] && [ $resumable = yes ]; then restart=(--restart \"$dir\"); fi\n"
      "done\n"
      "rm -f \"$dir/{status}\"\n"
      "# The threads of each rank: sbatch --cpus-per-task on the command line overrides the line "
      "above.\n"
      "threads=${{SLURM_CPUS_PER_TASK:-{threads}}}\n"
      "export OMP_NUM_THREADS=$threads\n"
      "# srun's MPI plugin: pmix starts Open MPI (Debian's and most others'); MPICH and Intel MPI\n"
      "# take pmi2 (srun --mpi=list shows the cluster's). LBDEM_SRUN_MPI=pmi2 sbatch ... "
      "chooses another.\n"
      "mpi=${{LBDEM_SRUN_MPI:-pmix}}\n"
      "# At the time limit Slurm sends SIGTERM to this script and to the case: the case stops "
      "after\n"
      "# its step and writes a checkpoint (exit status 143); this script waits for it and records "
      "that.\n"
      "trap 'echo \"sweep.slurm: task $task: SIGTERM; waiting for case $name to stop\"' TERM\n"
      "mark=\"{mark} $(date -u '+%Y-%m-%dT%H:%M:%SZ'): task $task of job "
      "${{SLURM_ARRAY_JOB_ID:-?}}: case $name on {ranks} rank(s) x $threads thread(s)"
      "${{restart:+, continued from its checkpoint}}\"\n"
      "echo \"$mark; its log: $log\"\n"
      "echo \"$mark\" >> \"$log\"\n"
      "srun --mpi=\"$mpi\" --ntasks={ranks} --cpus-per-task=\"$threads\" \"${{command[@]}}\" "
      "\"${{restart[@]}}\" >> \"$log\" 2>&1\n"
      "status=$?\n"
      "echo \"$status\" > \"$dir/{status}\"\n"
      "echo \"sweep.slurm: task $task: case $name finished with status $status\"\n"
      "exit \"$status\"\n",
      fmt::arg("logs", logs.string()), fmt::arg("names", names), fmt::arg("commands", commands),
      fmt::arg("last", n - 1), fmt::arg("out", shellWord(out.string())),
      fmt::arg("status", kExitStatusFile), fmt::arg("threads", o.threads),
      fmt::arg("ranks", o.ranks), fmt::arg("mark", kTaskMark));
  io::writeFileAtomic(script, text);  // last: a script means every case folder is in place

  fmt::print("sweep: wrote {}: {} cases as a Slurm job array (tasks 0-{}; the list in {})\n",
             script, n, n - 1, (out / "cases.txt").string());
  fmt::print("sweep: submit with: sbatch {}\n", shellWord(script));
  fmt::print("sweep: when every task has finished, tabulate with: {}\n", tabulate);
}

}  // namespace lbdem::coupling
