// The local sweep (runSweep): its cases run here as lbdem processes, at most `jobs` at once,
// each with its command.sh and exit_status; SIGINT and SIGTERM passed to the running cases,
// which stop after their checkpoints.
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <thread>

#include "checked_write.h"
#include "sweep.h"
#include "sweep_internal.h"

extern char** environ;

namespace lbdem::coupling {

namespace fs = std::filesystem;

using namespace detail;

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

void writeExitStatus(const fs::path& dir, int status) {
  try {
    io::writeFileAtomic(dir / kExitStatusFile, fmt::format("{}\n", status));
  } catch (const io::WriteError& e) {
    fmt::print(stderr, "lbdem: warning: {}\n", e.what());
  }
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

}  // namespace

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

}  // namespace lbdem::coupling
