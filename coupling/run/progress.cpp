#include "progress.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

namespace lbdem::coupling {

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = long(seconds + 0.5);
  return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
}

Progress::Progress(double nodes, long totalSteps, double dt, double interval, bool print,
                   long firstStep)
    : nodes_(nodes),
      totalSteps_(totalSteps),
      firstStep_(firstStep),
      dt_(dt),
      interval_(interval),
      print_(print),
      start_(Clock::now()),
      last_(start_) {}

double Progress::wallSeconds() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

double Progress::mlups(long step) const {
  return steppingSeconds_ > 0 ? nodes_ * double(step - firstStep_) / steppingSeconds_ / 1e6 : 0.0;
}

double Progress::etaSeconds(long step, double elapsed) const {
  const long taken = step - firstStep_;
  if (taken <= 0) return -1.0;
  return elapsed / double(taken) * double(totalSteps_ - step);
}

void Progress::afterStep(long step, double residual) {
  if (!print_) return;
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_).count() < interval_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  fmt::print("step {:>9}/{}  t = {:.6g} s  {:.1f} MLUPS  residual {:.3g}  ETA {}\n", step,
             totalSteps_, step * dt_, mlups(step), residual,
             formatDuration(etaSeconds(step, elapsed)));
  std::fflush(stdout);
}

}  // namespace lbdem::coupling
