#pragma once
// The progress lines a run prints on rank 0: the start, a line every run.progress_interval of
// wall-clock time (step, simulated time, MLUPS, residual, ETA), and the end.

#include <chrono>
#include <string>

namespace lbdem::coupling {

class Progress {
 public:
  // nodes: of the whole lattice; totalSteps: the run's last step; print: rank 0 and not quiet.
  Progress(double nodes, long totalSteps, double dt, double interval, bool print);

  // Times the stepping only (not the observers), for the MLUPS.
  void stepping(double seconds) { steppingSeconds_ += seconds; }
  void afterStep(long step, double residual);

  double wallSeconds() const;  // since construction
  double mlups(long steps) const;

 private:
  using Clock = std::chrono::steady_clock;
  double nodes_;
  long totalSteps_;
  double dt_, interval_;
  bool print_;
  Clock::time_point start_, last_;
  double steppingSeconds_ = 0.0;
};

// h:mm:ss, "?" for a negative or non-finite duration.
std::string formatDuration(double seconds);

}  // namespace lbdem::coupling
