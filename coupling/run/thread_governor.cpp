#include "thread_governor.h"

#include <omp.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace lbdem::coupling {

namespace {

// The CPUs this process may run on.
std::vector<int> affinity() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

}  // namespace

TeamChoice chooseTeam(int requested, MPI_Comm comm) {
  if (requested > 0) return {requested, false};
  if (const char* env = std::getenv("OMP_NUM_THREADS"); env && *env) {
    return {omp_get_max_threads(), false};
  }
  MPI_Comm node;
  MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int local = 1;
  MPI_Comm_size(node, &local);
  MPI_Comm_free(&node);
  return {std::max(1, omp_get_num_procs() / local), true};
}

ThreadGovernor::ThreadGovernor(int maxThreads, bool active, double intervalSeconds)
    : max_(std::max(1, maxThreads)),
      threads_(max_),
      fewest_(max_),
      active_(active && max_ > 1),
      interval_(intervalSeconds) {
  if (!active_) return;
  cores_ = int(affinity().size());
  last_ = sample();
  if (!last_ || cores_ < 1) active_ = false;  // no /proc: the team stays as it is
}

double ThreadGovernor::freeCores(int cores, double busyTicks, double ownTicks,
                                 double elapsedTicks) {
  if (!(elapsedTicks > 0.0)) return cores;
  const double others = std::max(0.0, busyTicks - ownTicks) / elapsedTicks;
  return std::clamp(double(cores) - others, 0.0, double(cores));
}

int ThreadGovernor::teamFor(double freeCores, int maxThreads) {
  return std::clamp(int(std::floor(freeCores + 0.3)), 1, std::max(1, maxThreads));
}

std::optional<ThreadGovernor::Sample> ThreadGovernor::sample() const {
  Sample s;
  s.at = std::chrono::steady_clock::now();
  const std::vector<int> cpus = affinity();
  std::ifstream stat("/proc/stat");
  bool any = false;
  for (std::string line; std::getline(stat, line);) {
    if (line.compare(0, 3, "cpu") != 0 || line.size() < 4 || !std::isdigit(line[3])) continue;
    std::istringstream in(line.substr(3));
    int cpu = -1;
    double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
    in >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
    if (!in || std::find(cpus.begin(), cpus.end(), cpu) == cpus.end()) continue;
    s.busy += user + nice + system + irq + softirq + steal;
    any = true;
  }
  // /proc/self/stat: the command name in parentheses may hold spaces; utime and stime are the
  // 12th and 13th fields after it.
  std::ifstream self("/proc/self/stat");
  std::string text((std::istreambuf_iterator<char>(self)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');
  if (!any || close == std::string::npos) return std::nullopt;
  std::istringstream fields(text.substr(close + 1));
  std::string field;
  double utime = 0, stime = 0;
  for (int k = 1; k <= 13 && fields >> field; ++k) {
    if (k == 12) utime = std::atof(field.c_str());
    if (k == 13) stime = std::atof(field.c_str());
  }
  if (!fields) return std::nullopt;
  s.own = utime + stime;
  return s;
}

void ThreadGovernor::afterStep() {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  // The first look comes early, so that a short run or benchmark starts on the right team.
  const double wait = decided_ ? interval_ : std::min(interval_, kFirstLookSeconds);
  if (std::chrono::duration<double>(now - last_->at).count() < wait) return;
  const std::optional<Sample> s = sample();
  if (!s) return;
  const double ticks =
      std::chrono::duration<double>(s->at - last_->at).count() * double(sysconf(_SC_CLK_TCK));
  const int team =
      teamFor(freeCores(cores_, s->busy - last_->busy, s->own - last_->own, ticks), max_);
  last_ = s;
  decided_ = true;
  if (team == threads_) return;
  threads_ = team;
  fewest_ = std::min(fewest_, team);
  omp_set_num_threads(team);
}

}  // namespace lbdem::coupling
