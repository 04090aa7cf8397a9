#pragma once
// The progress lines a run prints on rank 0: the start, a line every run.progress_interval of
// wall-clock time (step, simulated time, MLUPS, residual, ETA), and the end.

#include <chrono>
#include <string>

namespace lbdem::coupling {

class Progress {
 public:
  // nodes: of the whole lattice; totalSteps: the run's last step; print: rank 0 and not quiet;
  // firstStep: the step the run starts from (a restart's checkpoint step, else 0): the MLUPS and
  // the ETA count the steps taken since, against the time since.
  Progress(double nodes, long totalSteps, double dt, double interval, bool print,
           long firstStep = 0);

  // Times the stepping only (not the observers), for the MLUPS.
  void stepping(double seconds) { steppingSeconds_ += seconds; }
  void afterStep(long step, double residual);

  double wallSeconds() const;  // since construction
  // Million lattice updates per second of stepping, over the steps from firstStep to `step`.
  double mlups(long step) const;
  // The wall time left to totalSteps at the rate of the steps from firstStep to `step`, taken in
  // `elapsed` seconds ("?" in formatDuration when none was taken yet).
  double etaSeconds(long step, double elapsed) const;

 private:
  using Clock = std::chrono::steady_clock;
  double nodes_;
  long totalSteps_, firstStep_;
  double dt_, interval_;
  bool print_;
  Clock::time_point start_, last_;
  double steppingSeconds_ = 0.0;
};

// h:mm:ss, "?" for a negative or non-finite duration.
std::string formatDuration(double seconds);

}  // namespace lbdem::coupling
