#include "steady_check.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "block_slabs.h"

namespace lbdem::coupling {

SteadyCheck::SteadyCheck(const CaseConfig& config, lbm::FluidSolver& solver, const Coupler& coupler,
                         const Irrigation& irrigation)
    : config_(config),
      solver_(solver),
      coupler_(coupler),
      irrigation_(irrigation),
      residual_(std::numeric_limits<double>::infinity()),
      components_(solver.dimension()) {
  // At least 2 steps: the check averages the last two.
  if (config.run.steadyWindow) {
    window_ = std::max(2L, long(std::lround(*config.run.steadyWindow / config.units.dt())));
  }
}

void SteadyCheck::afterStep(long step) {
  if ((step + 1) % window_ == 0) keepHalf();
  if (step % window_ != 0 || step < window_) return;
  residual_ = change();
  converged_ = config_.run.steadyTolerance > 0.0 && residual_ < config_.run.steadyTolerance &&
               irrigation_.settled();
}

void SteadyCheck::keepHalf() {
  const lbm::Box& box = solver_.decomposition().local();
  const int c = components_;
  half_.assign(std::size_t(c) * std::size_t(box.cells()), 0.0f);
  const bool first = previous_.empty();
  std::size_t n = 0;  // the node, x + nx (y + ny z)
  forEachSlab(solver_, [&](const lbm::MacroscopicFields& s, const lbm::Box&, std::size_t) {
    for (std::size_t k = 0; k < s.size(); ++k, ++n) {
      const double u[3] = {s.ux[k], s.uy[k], c == 3 ? s.uz[k] : 0.0};
      for (int d = 0; d < c; ++d) {
        const std::size_t j = std::size_t(c) * n + std::size_t(d);
        half_[j] = float(first ? u[d] : u[d] - previous_[j]);
      }
    }
  });
}

void SteadyCheck::slabWeights(const lbm::Box& slab) {
  weight_.resize(std::size_t(slab.cells()));
  const lbm::SolidField* solids = coupler_.solids();
  if (!solids) {
    std::fill(weight_.begin(), weight_.end(), 1.0);
    return;
  }
  solids->fractions(slab, weight_.data());
  for (double& w : weight_) w = 1.0 - w;
}

double SteadyCheck::change() {
  const int c = components_;
  const bool first = previous_.empty();
  const lbm::Box& box = solver_.decomposition().local();
  if (first) previous_.assign(std::size_t(c) * std::size_t(box.cells()), 0.0);
  const bool haveHalf = !half_.empty();
  double sums[2] = {0.0, 0.0};
  std::size_t n = 0;
  forEachSlab(solver_, [&](const lbm::MacroscopicFields& s, const lbm::Box& slab, std::size_t) {
    slabWeights(slab);
    for (std::size_t k = 0; k < s.size(); ++k, ++n) {
      const double u[3] = {s.ux[k], s.uy[k], c == 3 ? s.uz[k] : 0.0};
      double change = 0.0, size = 0.0;
      for (int d = 0; d < c; ++d) {
        const std::size_t j = std::size_t(c) * n + std::size_t(d);
        const double p = previous_[j];
        // The mean of the half-way step and this one.
        const double half = haveHalf ? (first ? 0.0 : p) + double(half_[j]) : u[d];
        const double mean = 0.5 * (u[d] + half);
        change += (mean - p) * (mean - p);
        size += mean * mean;
        previous_[j] = mean;
      }
      sums[0] += weight_[k] * change;
      sums[1] += weight_[k] * size;
    }
  });
  half_ = {};
  MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, solver_.decomposition().comm());
  return sums[1] > 0.0 ? std::sqrt(sums[0] / sums[1]) : (first ? 1.0 : 0.0);
}

void SteadyCheck::save(io::CheckpointContents& c) const {
  const int n = components_;
  if (!previous_.empty()) {
    c.arrays.push_back({"previous_velocity", n, previous_.data(), "lattice units"});
  }
  if (!half_.empty()) {
    // The half-way field less the last checked one, in single precision: exact as doubles.
    io::CellField f{"half_velocity_change", n, nullptr, "lattice units"};
    f.fill = [this, n](int d, double* values) {
      for (std::size_t k = 0; k < half_.size() / std::size_t(n); ++k)
        values[k] = double(half_[std::size_t(n) * k + std::size_t(d)]);
    };
    c.arrays.push_back(std::move(f));
  }
  c.numbers["residual"] = residual_;
}

void SteadyCheck::restore(const io::CheckpointReader& reader, int nx, int ny, int nz) {
  residual_ = reader.number("residual");
  previous_ = {};
  half_ = {};
  const int n = components_;
  const std::size_t values = std::size_t(n) * std::size_t(nx) * std::size_t(ny) * std::size_t(nz);
  if (reader.hasArray("previous_velocity")) {
    previous_ = reader.array("previous_velocity", n);
    if (previous_.size() != values) throw std::runtime_error("steady check: previous_velocity");
  }
  if (reader.hasArray("half_velocity_change")) {
    const std::vector<double> h = reader.array("half_velocity_change", n);
    half_.assign(h.begin(), h.end());
  } else if (reader.hasArray("half_velocity")) {
    // A checkpoint written before the half-way field was kept as a difference.
    const std::vector<double> h = reader.array("half_velocity", n);
    half_.resize(h.size());
    for (std::size_t j = 0; j < h.size(); ++j)
      half_[j] = float(previous_.empty() ? h[j] : h[j] - previous_[j]);
  }
}

}  // namespace lbdem::coupling
