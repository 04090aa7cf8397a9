#include "steady_check.h"

#include <cmath>
#include <limits>

namespace lbdem::coupling {

namespace {

// Interleaves (ux, uy) of a field, for the checkpoint's 2-component arrays.
std::vector<double> velocityPairs(const lbm::MacroscopicFields& m) {
  std::vector<double> v(2 * m.ux.size());
  for (std::size_t k = 0; k < m.ux.size(); ++k) {
    v[2 * k] = m.ux[k];
    v[2 * k + 1] = m.uy[k];
  }
  return v;
}

void setVelocityPairs(lbm::MacroscopicFields& m, int nx, int ny, const std::vector<double>& v) {
  m.resize(nx, ny);
  for (std::size_t k = 0; k < m.ux.size(); ++k) {
    m.ux[k] = v[2 * k];
    m.uy[k] = v[2 * k + 1];
  }
}

}  // namespace

SteadyCheck::SteadyCheck(const CaseConfig& config, lbm::FluidSolver& solver, const Coupler& coupler,
                         const Irrigation& irrigation)
    : config_(config),
      solver_(solver),
      coupler_(coupler),
      irrigation_(irrigation),
      residual_(std::numeric_limits<double>::infinity()) {
  // At least 2 steps: the check averages the last two.
  if (config.run.steadyWindow) {
    window_ = std::max(2L, long(std::lround(*config.run.steadyWindow / config.units.dt())));
  }
}

void SteadyCheck::afterStep(long step) {
  if ((step + 1) % window_ == 0) solver_.computeMoments(half_);
  if (step % window_ != 0 || step < window_) return;
  residual_ = change();
  converged_ = config_.run.steadyTolerance > 0.0 && residual_ < config_.run.steadyTolerance &&
               irrigation_.settled();
}

double SteadyCheck::change() {
  solver_.computeMoments(m_);
  const lbm::SolidField* solids = coupler_.solids();
  if (solids && (fluidWeight_.empty() || coupler_.moves())) {
    fluidWeight_ = solids->fractionField();
    for (double& w : fluidWeight_) w = 1.0 - w;
  }
  for (std::size_t k = 0; k < m_.ux.size(); ++k) {
    m_.ux[k] = 0.5 * (m_.ux[k] + half_.ux[k]);
    m_.uy[k] = 0.5 * (m_.uy[k] + half_.uy[k]);
  }
  double sums[2] = {0.0, 0.0};
  const bool first = previous_.rho.empty();
  for (std::size_t k = 0; k < m_.ux.size(); ++k) {
    const double px = first ? 0.0 : previous_.ux[k], py = first ? 0.0 : previous_.uy[k];
    const double w = fluidWeight_.empty() ? 1.0 : fluidWeight_[k];
    sums[0] += w * ((m_.ux[k] - px) * (m_.ux[k] - px) + (m_.uy[k] - py) * (m_.uy[k] - py));
    sums[1] += w * (m_.ux[k] * m_.ux[k] + m_.uy[k] * m_.uy[k]);
  }
  MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, solver_.decomposition().comm());
  previous_ = m_;
  return sums[1] > 0.0 ? std::sqrt(sums[0] / sums[1]) : (first ? 1.0 : 0.0);
}

void SteadyCheck::save(io::CheckpointContents& c) const {
  savedPrevious_ = velocityPairs(previous_);
  savedHalf_ = velocityPairs(half_);
  if (!previous_.ux.empty()) {
    c.arrays.push_back({"previous_velocity", 2, savedPrevious_.data(), "lattice units"});
  }
  if (!half_.ux.empty())
    c.arrays.push_back({"half_velocity", 2, savedHalf_.data(), "lattice units"});
  c.numbers["residual"] = residual_;
}

void SteadyCheck::restore(const io::CheckpointReader& reader, int nx, int ny) {
  residual_ = reader.number("residual");
  previous_ = {};
  half_ = {};
  if (reader.hasArray("previous_velocity")) {
    setVelocityPairs(previous_, nx, ny, reader.array("previous_velocity", 2));
  }
  if (reader.hasArray("half_velocity")) {
    setVelocityPairs(half_, nx, ny, reader.array("half_velocity", 2));
  }
}

}  // namespace lbdem::coupling
