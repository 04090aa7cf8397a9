#include "steady_check.h"

#include <cmath>
#include <limits>

namespace lbdem::coupling {

namespace {

// Interleaves (ux, uy) or (ux, uy, uz) of a field, for the checkpoint's arrays.
std::vector<double> velocityComponents(const lbm::MacroscopicFields& m) {
  const std::size_t c = m.threeD() ? 3 : 2;
  std::vector<double> v(c * m.ux.size());
  for (std::size_t k = 0; k < m.ux.size(); ++k) {
    v[c * k] = m.ux[k];
    v[c * k + 1] = m.uy[k];
    if (c == 3) v[c * k + 2] = m.uz[k];
  }
  return v;
}

void setVelocityComponents(lbm::MacroscopicFields& m, int nx, int ny, int nz,
                           const std::vector<double>& v) {
  m.resize(nx, ny, nz);
  const std::size_t c = m.threeD() ? 3 : 2;
  for (std::size_t k = 0; k < m.ux.size(); ++k) {
    m.ux[k] = v[c * k];
    m.uy[k] = v[c * k + 1];
    if (c == 3) m.uz[k] = v[c * k + 2];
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
  const bool threeD = m_.threeD();
  for (std::size_t k = 0; k < m_.ux.size(); ++k) {
    m_.ux[k] = 0.5 * (m_.ux[k] + half_.ux[k]);
    m_.uy[k] = 0.5 * (m_.uy[k] + half_.uy[k]);
    if (threeD) m_.uz[k] = 0.5 * (m_.uz[k] + half_.uz[k]);
  }
  double sums[2] = {0.0, 0.0};
  const bool first = previous_.rho.empty();
  for (std::size_t k = 0; k < m_.ux.size(); ++k) {
    const double px = first ? 0.0 : previous_.ux[k], py = first ? 0.0 : previous_.uy[k];
    const double w = fluidWeight_.empty() ? 1.0 : fluidWeight_[k];
    double change = (m_.ux[k] - px) * (m_.ux[k] - px) + (m_.uy[k] - py) * (m_.uy[k] - py);
    double size = m_.ux[k] * m_.ux[k] + m_.uy[k] * m_.uy[k];
    if (threeD) {
      const double pz = first ? 0.0 : previous_.uz[k];
      change += (m_.uz[k] - pz) * (m_.uz[k] - pz);
      size += m_.uz[k] * m_.uz[k];
    }
    sums[0] += w * change;
    sums[1] += w * size;
  }
  MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, solver_.decomposition().comm());
  previous_ = m_;
  return sums[1] > 0.0 ? std::sqrt(sums[0] / sums[1]) : (first ? 1.0 : 0.0);
}

void SteadyCheck::save(io::CheckpointContents& c) const {
  savedPrevious_ = velocityComponents(previous_);
  savedHalf_ = velocityComponents(half_);
  const int components = config_.domain.threeD() ? 3 : 2;
  if (!previous_.ux.empty()) {
    c.arrays.push_back({"previous_velocity", components, savedPrevious_.data(), "lattice units"});
  }
  if (!half_.ux.empty())
    c.arrays.push_back({"half_velocity", components, savedHalf_.data(), "lattice units"});
  c.numbers["residual"] = residual_;
}

void SteadyCheck::restore(const io::CheckpointReader& reader, int nx, int ny, int nz) {
  residual_ = reader.number("residual");
  previous_ = {};
  half_ = {};
  const int components = nz > 1 ? 3 : 2;
  if (reader.hasArray("previous_velocity")) {
    setVelocityComponents(previous_, nx, ny, nz, reader.array("previous_velocity", components));
  }
  if (reader.hasArray("half_velocity")) {
    setVelocityComponents(half_, nx, ny, nz, reader.array("half_velocity", components));
  }
}

}  // namespace lbdem::coupling
