#pragma once
// The OpenMP team of a run whose thread count is automatic (parallel.threads = 0 and no
// OMP_NUM_THREADS): one thread per core that the other processes on the machine leave free.
//
// Why: a lattice step is one parallel loop over the rows, statically shared, so it ends when
// its slowest thread does. A thread that shares its core with a busy process is parked by the
// scheduler for whole time slices (milliseconds, against a step of a fraction of one), and the
// team waits for it at every step: on 2 cores beside one busy process, 2 threads ran at a
// quarter of 1 thread's speed (issue 15), whatever the runtime's wait policy. No
// synchronisation helps a thread that is not running; the team has to leave that core alone.
//
// How: every few seconds of wall time the governor reads the time the CPUs of this process's
// affinity mask spent busy (/proc/stat) less this process's own (/proc/self/stat), so the
// others' share of those cores, and sets the team to the cores left (at least 1, at most the
// run's thread count); the first look comes a quarter of a second after the start. Each rank
// governs its own threads. Nothing a run computes depends on the team's size: every node is
// updated alike, and the particles' loads are summed band by band in a fixed order
// (lbm/particle_loads.h), so a moving bed is governed too.

#include <mpi.h>

#include <chrono>
#include <optional>

namespace lbdem::coupling {

// OpenMP threads per rank: `requested` (a case's parallel.threads) when positive, else
// OMP_NUM_THREADS, else the cores of the node shared among the ranks on it (so that ranks x
// threads fills the node, no more), the last one automatic (the governor may use fewer).
struct TeamChoice {
  int count;
  bool automatic;
};
TeamChoice chooseTeam(int requested, MPI_Comm comm);

class ThreadGovernor {
 public:
  // maxThreads: the run's team; active: whether it may shrink it (automatic thread count).
  ThreadGovernor(int maxThreads, bool active, double intervalSeconds = 2.0);

  // After each step: every interval, looks at the machine and sets the team size for the next
  // steps (omp_set_num_threads).
  void afterStep();

  int threads() const { return threads_; }
  // The fewest threads it has used (the most the others took), for the closing line.
  int fewest() const { return fewest_; }
  bool active() const { return active_; }

  // The cores the other processes left free over an interval: the mask's cores less their busy
  // time (clock ticks of all the mask's CPUs, less this process's own) per tick of one core.
  // Pure: the arithmetic the governor applies to what it reads.
  static double freeCores(int cores, double busyTicks, double ownTicks, double elapsedTicks);
  // The team for that many free cores: floor(free + 0.3), between 1 and maxThreads.
  static int teamFor(double freeCores, int maxThreads);

 private:
  struct Sample {
    double busy = 0.0, own = 0.0;  // clock ticks
    std::chrono::steady_clock::time_point at;
  };
  std::optional<Sample> sample() const;

  static constexpr double kFirstLookSeconds = 0.25;

  int max_, threads_, fewest_;
  bool active_;
  bool decided_ = false;  // whether it has looked at the machine once
  double interval_;
  int cores_ = 0;  // CPUs in the affinity mask
  std::optional<Sample> last_;
};

}  // namespace lbdem::coupling
