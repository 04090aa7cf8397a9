#include "sweep.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <toml++/toml.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "case_config.h"
#include "checked_write.h"
#include "memory_estimate.h"
#include "particle_file.h"

extern char** environ;

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

// A case name as one line of a message: control characters escaped, a long one cut.
std::string shownName(const std::string& name) {
  std::string out;
  for (const char ch : name) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += ch;
    }
  }
  if (out.size() > 40) out = out.substr(0, 32) + fmt::format("... ({} bytes)", name.size());
  return out;
}

// Why a case name cannot be a folder name and a field of cases.txt, or "".
std::string nameProblem(const std::string& name) {
  if (name.empty()) return "an empty name";
  if (name == "." || name == "..") return "names the folder itself or its parent";
  if (name.find_first_of("/\\") != std::string::npos) return "a slash or backslash";
  if (name.find(' ') != std::string::npos) return "a space";
  for (const char ch : name) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) {
      return ch == '\n' || ch == '\r'
                 ? "a line break (it would break the lines of cases.txt and the scripts)"
                 : "a control character (a tab, an escape ...: cases.txt separates its fields by "
                   "tabs)";
    }
  }
  // NAME_MAX of the usual file systems (ext4, xfs, btrfs, tmpfs, NFS).
  if (name.size() > 255) {
    return fmt::format("{} bytes, longer than the 255 a folder name can have", name.size());
  }
  return {};
}

}  // namespace

Sweep loadSweep(const std::string& path) {
  Sweep s;
  s.file = path;
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(
        path, "", fmt::format("line {}, column {}: {}", where.line, where.column, e.description()));
  }
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (key != "base" && key != "case")
      throw InputError(path, key, "unknown key (a sweep has base and [[case]] tables)");
  }
  const auto base = root["base"].value<std::string>();
  if (!base) throw InputError(path, "base", "the base case file is required");
  fs::path b = *base;
  if (b.is_relative()) b = fs::path(path).parent_path() / b;
  s.base = b.lexically_normal().string();
  std::error_code ec;
  if (fs::equivalent(s.base, path, ec)) {
    throw InputError(path, "base",
                     fmt::format("\"{}\" is this sweep file itself; base names the case file "
                                 "(TOML with [domain], [fluid], ...) that every case starts from",
                                 *base));
  }
  const toml::array* cases = root["case"].as_array();
  if (!cases || cases->empty()) throw InputError(path, "case", "no [[case]] tables");
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < cases->size(); ++i) {
    const std::string where = fmt::format("case[{}]", i);
    const toml::table* t = cases->get(i)->as_table();
    if (!t) throw InputError(path, where, "expected a table");
    SweepCase c;
    const auto name = (*t)["name"].value<std::string>();
    if (!name) {
      throw InputError(path, where + ".name",
                       "every case needs a name usable as a folder name (no spaces or slashes)");
    }
    if (const std::string why = nameProblem(*name); !why.empty()) {
      throw InputError(path, where + ".name",
                       fmt::format("\"{}\": {}: every case needs a name usable as a folder name "
                                   "(no spaces, slashes or control characters, at most 255 bytes)",
                                   shownName(*name), why));
    }
    c.name = *name;
    if (seen[c.name]++)
      throw InputError(path, where + ".name", fmt::format("\"{}\" is used twice", c.name));
    if (const toml::array* set = (*t)["set"].as_array()) {
      for (const auto& o : *set) {
        const auto text = o.value<std::string>();
        if (!text)
          throw InputError(path, where + ".set", "expected strings \"section.key = value\"");
        c.overrides.push_back(*text);
      }
    }
    for (auto&& [k, v] : *t) {
      const std::string key(k.str());
      if (key != "name" && key != "set")
        throw InputError(path, where + "." + key, "unknown key (name, set)");
    }
    // Validate now, so that a typo stops the sweep before anything runs.
    loadCase(s.base, c.overrides);
    s.cases.push_back(c);
  }
  return s;
}

namespace {

pid_t launch(const std::string& self, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv = {self};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, self.c_str(), &actions, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot start {}: error {}", self, rc));
  return pid;
}

// A number of a summary's object, or "" when the summary, the key or its value is missing or
// null (a case that failed before writing it).
std::string number(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number()
             ? fmt::format("{:.6g}", j[key].get<double>())
             : "";
}

nlohmann::json object(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_object() ? j[key] : nlohmann::json::object();
}

// The outlet's volume flux: the irrigation's outlet side where the case has [irrigation], else
// the summary's own (the open sides' total, at its top level).
std::string outletFlux(const nlohmann::json& s, const nlohmann::json& irrigation, const char* key) {
  const std::string own = number(irrigation, key);
  return own.empty() ? number(s, key) : own;
}

// The line command.sh writes into a case's log before each run it makes (a --restart appends
// to the log of the runs before it), and the lines of an emitted sweep.slurm: before each run
// of its task, and when a sweep is emitted with --overwrite over a case folder that holds a log
// (the runs above it are an earlier sweep's).
constexpr const char* kAttemptMark = "command.sh: running";
constexpr const char* kTaskMark = "sweep.slurm: running";
constexpr const char* kEmittedMark = "sweep.slurm: emitted";

bool startsWith(const std::string& line, const char* prefix) { return line.rfind(prefix, 0) == 0; }

// A line of MPI's or the scheduler's own banners rather than the case's: blank, a rule of
// dashes, equals signs or asterisks, Open MPI's "[host:pid] *** An error occurred in MPI_Init"
// block and its "[host:pid] Local abort before MPI_INIT completed ..." line, a line of srun's
// or slurmstepd's ("srun: error: node7: task 0: Exited with exit code 1"), or a line of the
// sweep's scripts.
bool bannerLine(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  if (first == std::string::npos) return true;
  // Open MPI's lines may start with "[host:pid] ".
  std::string rest = line.substr(first);
  if (rest[0] == '[') {
    const auto close = rest.find("] ");
    if (close != std::string::npos) rest = rest.substr(close + 2);
  }
  if (rest.empty() || rest[0] == '*') return true;
  if (line.find_first_not_of("-=* \t\r") == std::string::npos) return true;
  if (line.find("Local abort before MPI_INIT completed") != std::string::npos) return true;
  if (line.find("Local abort after MPI_FINALIZE") != std::string::npos) return true;
  return startsWith(line, "sweep.slurm: ") || startsWith(line, "command.sh: ") ||
         startsWith(line, "srun: ") || startsWith(line, "slurmstepd");
}

// The first line of a failed case's error in its log ("lbdem: error: ..." without the prefix);
// without one (a failure outside lbdem: MPI that could not start, a crash), the first line that
// is not a banner (bannerLine), else the last line; "" if the log says nothing. Of the last run
// the log holds.
std::string firstError(const fs::path& log) {
  std::ifstream in(log);
  std::string line, first, last, error;
  const std::string prefix = "lbdem: error: ";
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (startsWith(line, kAttemptMark) || startsWith(line, kTaskMark) ||
        startsWith(line, kEmittedMark)) {
      first.clear();
      last.clear();
      error.clear();
      continue;
    }
    const auto at = line.find(prefix);
    if (at != std::string::npos && error.empty()) error = line.substr(at + prefix.size());
    if (first.empty() && !bannerLine(line)) first = line;
    if (!line.empty()) last = line;
  }
  return !error.empty() ? error : !first.empty() ? first : last;
}

// #SBATCH --mem: this much more than the estimate of the largest case.
constexpr double kMemoryMargin = 1.25;

// A case stopped by SIGINT or SIGTERM after its checkpoint (lbdem's 130 and 143).
bool interrupted(int status) { return status == 130 || status == 143; }

// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out + "\"";
}

// What a case's folder says of its run: its exit status, or -1 when it has none (it has not
// run or not finished).
int readExitStatus(const fs::path& dir) {
  std::ifstream in(dir / kExitStatusFile);
  std::string text;
  if (!(in >> text) || text.empty() || text.size() > 3 ||
      text.find_first_not_of("0123456789") != std::string::npos) {
    return -1;
  }
  return std::stoi(text);
}

void writeExitStatus(const fs::path& dir, int status) {
  try {
    io::writeFileAtomic(dir / kExitStatusFile, fmt::format("{}\n", status));
  } catch (const io::WriteError& e) {
    fmt::print(stderr, "lbdem: warning: {}\n", e.what());
  }
}

// outDir/sweep.csv: one row per case, from its summary; a failed case with its status and the
// first line of its error; a case that has not finished (status -1) as `unfinished`. Prints
// the totals and a line per case that failed; returns how many failed or have not finished.
int writeTable(const Sweep& sweep, const fs::path& outDir, const std::vector<int>& status) {
  const fs::path table = outDir / "sweep.csv";
  std::string out = fmt::format(
      "# lbdem sweep {}; SI units, 2D per unit depth (the outlet flux of a 2D case in "
      "m^2/s, of a 3D case in m^3/s)\n",
      sweep.file);
  out +=
      "case,status,rate_ml_per_s,target_porosity,porosity_contact,porosity_hydraulic,steps,"
      "converged,max_speed_m_per_s,mean_speed_m_per_s,outlet_flux_m2_per_s,outlet_flux_m3_per_s,"
      "wall_time_s,tracer_hydraulic_residence_time_s,tracer_mean_residence_time_s,"
      "tracer_mean_over_hydraulic,tracer_peclet,tracer_dispersion_m2_per_s,"
      "tracer_mobile_fraction,tracer_exchange_rate_per_s,tracer_recovered_fraction,error\n";
  int failed = 0, unfinished = 0, stopped = 0;
  for (std::size_t k = 0; k < sweep.cases.size(); ++k) {
    const SweepCase& c = sweep.cases[k];
    const fs::path dir = outDir / c.name;
    nlohmann::json s;
    if (status[k] == 0) {
      std::ifstream in(dir / "summary.json");
      if (in) {
        try {
          s = nlohmann::json::parse(in);
        } catch (const std::exception&) {
        }
      }
    }
    std::string error;
    if (status[k] < 0) {
      ++unfinished;
      error = fmt::format("not finished: no {} in its folder", kExitStatusFile);
    } else if (interrupted(status[k])) {
      ++stopped;
      error = fmt::format(
          "interrupted: stopped by signal {} after its checkpoint; {} --restart {} continues it",
          status[k] - 128, (dir / "command.sh").string(), dir.string());
    } else if (status[k] != 0) {
      ++failed;
      error = firstError(dir / "lbdem.log");
      if (error.empty()) error = fmt::format("exit status {}", status[k]);
    }
    const nlohmann::json irrigation = object(s, "irrigation");
    const nlohmann::json packing = object(s, "packing");
    // A case with a [tracer] section: its residence times and fitted models (summary.json).
    const nlohmann::json tracer = object(s, "tracer");
    const nlohmann::json ade = object(tracer, "advection_dispersion_fit");
    const nlohmann::json mim = object(tracer, "mobile_immobile_fit");
    const bool converged = s.is_object() && s.contains("converged") && s["converged"].is_boolean();
    out += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csvField(c.name),
        status[k] < 0            ? std::string("unfinished")
        : interrupted(status[k]) ? std::string("interrupted")
                                 : std::to_string(status[k]),
        number(irrigation, "rate_ml_per_s"), number(packing, "target_porosity"),
        number(packing, "porosity_contact"), number(packing, "porosity_hydraulic"),
        number(s, "steps"), converged ? (s["converged"].get<bool>() ? "true" : "false") : "",
        number(s, "max_speed_m_per_s"), number(s, "mean_speed_m_per_s"),
        outletFlux(s, irrigation, "outlet_flux_m2_per_s"),
        outletFlux(s, irrigation, "outlet_flux_m3_per_s"), number(s, "wall_time_s"),
        number(tracer, "hydraulic_residence_time_s"), number(tracer, "mean_residence_time_s"),
        number(tracer, "mean_over_hydraulic"), number(ade, "peclet"),
        number(ade, "dispersion_m2_per_s"), number(mim, "mobile_fraction"),
        number(mim, "exchange_rate_per_s"), number(tracer, "recovered_fraction"), csvField(error));
  }
  io::writeFileAtomic(table, out);
  if (stopped > 0) {
    fmt::print(
        "sweep: {} cases, {} failed, {} interrupted, {} not started or not finished; table "
        "{}\n",
        sweep.cases.size(), failed, stopped, unfinished, table.string());
  } else if (unfinished > 0) {
    fmt::print("sweep: {} cases, {} failed, {} not finished; table {}\n", sweep.cases.size(),
               failed, unfinished, table.string());
  } else {
    fmt::print("sweep: {} cases, {} failed; table {}\n", sweep.cases.size(), failed,
               table.string());
  }
  for (std::size_t k = 0; k < sweep.cases.size(); ++k) {
    const fs::path dir = outDir / sweep.cases[k].name;
    if (status[k] < 0) {
      fmt::print("sweep: {} has not finished (no {})\n", sweep.cases[k].name,
                 (dir / kExitStatusFile).string());
    } else if (interrupted(status[k])) {
      fmt::print("sweep: {} was interrupted (signal {}); {} --restart {} continues it\n",
                 sweep.cases[k].name, status[k] - 128, (dir / "command.sh").string(), dir.string());
    } else if (status[k] != 0) {
      fmt::print("sweep: {} failed (status {}); its log: {}\n", sweep.cases[k].name, status[k],
                 (dir / "lbdem.log").string());
    }
  }
  return failed + unfinished + stopped;
}

// SIGINT and SIGTERM while a local sweep runs: only noted (no SA_RESTART: a wait returns).
volatile std::sig_atomic_t sweepSignal = 0;
extern "C" void onSweepSignal(int number) { sweepSignal = number; }

class SweepSignals {
 public:
  SweepSignals() {
    sweepSignal = 0;
    struct sigaction a {};
    a.sa_handler = onSweepSignal;
    sigemptyset(&a.sa_mask);
    sigaction(SIGINT, &a, &int_);
    sigaction(SIGTERM, &a, &term_);
  }
  ~SweepSignals() { restore(); }
  SweepSignals(const SweepSignals&) = delete;
  SweepSignals& operator=(const SweepSignals&) = delete;
  void restore() {
    sigaction(SIGINT, &int_, nullptr);
    sigaction(SIGTERM, &term_, nullptr);
  }

 private:
  struct sigaction int_ {
  }, term_{};
};

// A word for bash: as it is when it holds only characters bash takes literally, else in single
// quotes.
std::string shellWord(const std::string& text) {
  static const char* plain =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%^";
  if (!text.empty() && text.find_first_not_of(plain) == std::string::npos) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string shellWords(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + shellWord(w);
  return out;
}

void makeFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw io::WriteError(
        fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message()));
  }
}

// An absolute, normal path without a trailing separator.
fs::path absolutePath(const std::string& path) {
  fs::path p = fs::absolute(path).lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

// DIR/command.sh: the case's command line, to be run by hand as its sweep runs it, with the
// options given to it added (--restart DIR). Its output goes on in lbdem.log and its exit
// status to exit_status, so that --tabulate reports the outcome of the run it makes.
void writeCommandScript(const fs::path& dir, const std::string& about, const std::string& line) {
  const std::string folder = shellWord(dir.string());
  io::writeFileAtomic(
      dir / "command.sh",
      fmt::format("#!/bin/bash\n# {}\n# Options given to this script are added: --restart {} "
                  "continues the case from its\n# newest checkpoint. Its output is added to "
                  "lbdem.log and its exit status written to\n# {}, as the sweep does, so that "
                  "--tabulate reads the outcome of this run.\n"
                  "dir={}\n"
                  "rm -f \"$dir/{}\"\n"
                  "echo \"{} $(date -u '+%Y-%m-%dT%H:%M:%SZ'): $0 $*\" >> \"$dir/lbdem.log\"\n"
                  "{} \"$@\" >> \"$dir/lbdem.log\" 2>&1\n"
                  "status=$?\n"
                  "echo \"$status\" > \"$dir/{}\"\n"
                  "exit \"$status\"\n",
                  about, folder, kExitStatusFile, folder, kExitStatusFile, kAttemptMark, line,
                  kExitStatusFile));
  std::error_code ec;
  fs::permissions(dir / "command.sh", fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add, ec);
}

// A command line as one line of a comment: its words for bash, line breaks and other control
// characters escaped.
std::string commentLine(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    for (const char ch : shellWord(w)) {
      const unsigned char u = static_cast<unsigned char>(ch);
      out += u < 0x20 || u == 0x7f ? fmt::format("\\x{:02x}", u) : std::string(1, ch);
    }
  }
  return out;
}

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
    grid = {1, 1, 1};  // where no split fits, the run refuses; the whole lattice bounds it
    double best = std::numeric_limits<double>::max();
    for (int px = 1; px <= ranks; ++px) {
      if (ranks % px) continue;
      for (int py = 1; py <= ranks / px; ++py) {
        if ((ranks / px) % py) continue;
        const int pz = ranks / px / py;
        if (d == 2 && pz != 1) continue;
        if (n[0] / px < 2 || n[1] / py < 2 || (d == 3 && n[2] / pz < 2)) continue;
        const double cost = double(px) * n[1] * n[2] + double(py) * n[0] * n[2] +
                            (d == 3 ? double(pz) * n[0] * n[1] : 0.0);
        if (cost < best) {
          best = cost;
          grid = {px, py, pz};
        }
      }
    }
  }
  double nodes = 1;
  for (int a = 0; a < d; ++a) nodes *= double((n[a] + grid[a] - 1) / grid[a] + 2);
  const double particles =
      c.particles.file.empty()
          ? 0.0
          : double(readParticleFile(c.particles.file, c.domain.dimension).size());
  const double perRank = bytesPerNode(c, c.run.coarseLevels.value_or(0), ranks) * nodes +
                         1024.0 * particles + 100.0 * 1024 * 1024;
  return perRank * ranks;
}

}  // namespace

std::vector<std::string> caseArguments(const Sweep& sweep, const SweepCase& c,
                                       const std::string& dir, bool overwrite) {
  // Not --quiet: the case's log holds its whole output (units, progress, the last line).
  std::vector<std::string> args = {"run", sweep.base, "--out", dir};
  if (overwrite) args.push_back("--overwrite");
  if (!c.overrides.empty()) {
    args.push_back("--set");
    args.insert(args.end(), c.overrides.begin(), c.overrides.end());
  }
  return args;
}

int runSweep(const Sweep& sweep, const std::string& self, const std::string& outDir, bool overwrite,
             int jobs) {
  // The cases share the cores: each child runs cores / jobs OpenMP threads unless told otherwise.
  if (!std::getenv("OMP_NUM_THREADS")) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    setenv("OMP_NUM_THREADS",
           std::to_string(std::max(1u, cores / unsigned(std::max(1, jobs)))).c_str(), 1);
  }
  fs::create_directories(outDir);
  std::map<pid_t, std::size_t> running;
  std::vector<int> status(sweep.cases.size(), -1);
  std::size_t next = 0;
  SweepSignals signals;
  bool forwarded = false;
  // One case that ended, or none after a short wait (a signal cuts it short).
  auto reap = [&]() {
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, WNOHANG);
    if (pid == 0) {
      const timespec pause{0, 50'000'000};
      nanosleep(&pause, nullptr);
      return;
    }
    if (pid < 0) {
      if (errno == ECHILD) running.clear();  // none left to wait for
      return;
    }
    if (!running.count(pid)) return;
    const std::size_t k = running[pid];
    running.erase(pid);
    status[k] = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : 1;
    writeExitStatus(fs::path(outDir) / sweep.cases[k].name, status[k]);
    fmt::print("sweep: {} finished with status {}\n", sweep.cases[k].name, status[k]);
    std::fflush(stdout);
  };
  while ((next < sweep.cases.size() && !sweepSignal) || !running.empty()) {
    // A signal: the running cases are given it (they stop after their step with a
    // checkpoint), no other case starts, and the sweep waits for them.
    if (sweepSignal && !forwarded) {
      forwarded = true;
      fmt::print(
          "sweep: signal {}: passed to the {} running case(s); waiting for their "
          "checkpoints\n",
          int(sweepSignal), running.size());
      std::fflush(stdout);
      for (const auto& [pid, k] : running) ::kill(pid, sweepSignal);
    }
    while (!sweepSignal && next < sweep.cases.size() && int(running.size()) < std::max(1, jobs)) {
      const SweepCase& c = sweep.cases[next];
      const fs::path dir = fs::path(outDir) / c.name;
      fs::create_directories(dir);
      std::error_code ignore;
      fs::remove(dir / kExitStatusFile, ignore);  // an earlier run's, until this one ends
      fmt::print("sweep: starting {} (log {})\n", c.name, (dir / "lbdem.log").string());
      std::fflush(stdout);
      {
        // Its command by absolute paths, to continue it by hand (command.sh --restart DIR).
        Sweep absolute = sweep;
        absolute.base = absolutePath(sweep.base).string();
        const fs::path where = absolutePath(dir.string());
        std::vector<std::string> command = {self};
        const auto args = caseArguments(absolute, c, where.string(), overwrite);
        command.insert(command.end(), args.begin(), args.end());
        writeCommandScript(where,
                           fmt::format("lbdem sweep {}: case {}; the command the local sweep runs.",
                                       absolutePath(sweep.file).string(), c.name),
                           shellWords(command));
      }
      running[launch(self, caseArguments(sweep, c, dir.string(), overwrite), dir / "lbdem.log")] =
          next;
      ++next;
    }
    if (!running.empty()) reap();
  }
  const int failed = writeTable(sweep, outDir, status);
  if (const int number = sweepSignal) {
    // Ended as the signal ends a process (a shell sees 128 + its number: 130, 143).
    fmt::print("sweep: stopped by signal {}\n", number);
    std::fflush(stdout);
    std::fflush(stderr);
    signals.restore();
    std::signal(number, SIG_DFL);
    std::raise(number);
  }
  return failed;
}

int tabulateSweep(const Sweep& sweep, const std::string& outDir) {
  if (!fs::is_directory(outDir)) {
    throw InputError(sweep.file, "--out",
                     fmt::format("{}: no such folder; --tabulate reads the case folders of a "
                                 "sweep emitted there (--emit slurm) and run",
                                 outDir));
  }
  std::vector<int> status;
  for (const SweepCase& c : sweep.cases)
    status.push_back(readExitStatus(fs::path(outDir) / c.name));
  return writeTable(sweep, outDir, status);
}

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
