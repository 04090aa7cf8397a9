#include "health_check.h"

#include <fmt/format.h>

#include <cmath>

namespace lbdem::coupling {

HealthCheck::HealthCheck(const CaseConfig& config, lbm::FluidSolver& solver,
                         std::function<std::string(long)> onFailure)
    : config_(config),
      solver_(solver),
      onFailure_(std::move(onFailure)),
      lastGoodStep_(solver.stepCount()),
      lastGoodSides_(solver.parameters().sides) {
  solver_.populations(lastGood_);
}

void HealthCheck::check() {
  solver_.computeMoments(m_);
  const std::string problem = divergence();
  if (problem.empty()) {
    solver_.populations(lastGood_);
    lastGoodStep_ = solver_.stepCount();
    lastGoodSides_ = solver_.parameters().sides;
    return;
  }
  solver_.restorePopulations(lastGood_, lastGoodStep_);
  for (int side = 0; side < 2 * config_.domain.dimension; ++side) {
    solver_.setSide(lbm::Side(side), lastGoodSides_[side]);
  }
  const std::string where = onFailure_(lastGoodStep_);
  throw RunFailure(
      fmt::format("{}; the last good state (step {}, t = {:.6g} s) is in {}; a "
                  "smaller time step (fluid.dt), a larger tau or a lower speed may "
                  "help",
                  problem, lastGoodStep_, lastGoodStep_ * config_.units.dt(), where));
}

std::string HealthCheck::divergence() const {
  const lbm::Decomposition& d = solver_.decomposition();
  const lbm::Box& box = d.local();
  const int nx = config_.domain.nx, ny = config_.domain.ny;
  const bool threeD = m_.threeD();
  // This rank's first bad node: (global index, rho, ux, uy, uz), -1 when none.
  double bad[5] = {-1.0, 0.0, 0.0, 0.0, 0.0};
  for (int z = 0; z < m_.nz && bad[0] < 0; ++z) {
    for (int y = 0; y < m_.ny && bad[0] < 0; ++y) {
      for (int x = 0; x < m_.nx; ++x) {
        const std::size_t k = m_.at(x, y, z);
        const double rho = m_.rho[k], ux = m_.ux[k], uy = m_.uy[k];
        const double uz = threeD ? m_.uz[k] : 0.0;
        if (!(std::isfinite(rho) && std::isfinite(ux) && std::isfinite(uy) && std::isfinite(uz) &&
              rho > 0.0 && ux * ux + uy * uy + uz * uz <= 0.09)) {
          bad[0] = double(box.x0 + x) +
                   double(nx) * (double(box.y0 + y) + double(ny) * double(box.z0 + z));
          bad[1] = rho;
          bad[2] = ux;
          bad[3] = uy;
          bad[4] = uz;
          break;
        }
      }
    }
  }
  const int size = d.size();
  std::vector<double> all(5 * std::size_t(size));
  MPI_Allgather(bad, 5, MPI_DOUBLE, all.data(), 5, MPI_DOUBLE, d.comm());
  for (int r = 0; r < size; ++r) {
    const double* b = &all[5 * std::size_t(r)];
    if (b[0] < 0) continue;
    const long node = long(b[0]);
    const int gx = int(node % nx), gy = int(node / nx % ny), gz = int(node / nx / ny);
    const double rho = b[1], speed = std::hypot(b[2], b[3], b[4]);
    std::string what;
    if (!std::isfinite(rho) || !std::isfinite(speed)) {
      what = fmt::format("the {} is not a number ({})", std::isfinite(rho) ? "velocity" : "density",
                         std::isfinite(rho)
                             ? (threeD ? fmt::format("u = ({}, {}, {})", b[2], b[3], b[4])
                                       : fmt::format("u = ({}, {})", b[2], b[3]))
                             : fmt::format("rho = {}", rho));
    } else if (!(rho > 0.0)) {
      what = fmt::format("the density is {:.6g} (lattice units), not positive", rho);
    } else {
      what = fmt::format("the lattice speed is {:.4g} ({:.4g} m/s), above 0.3", speed,
                         config_.units.velocityToSI(speed));
    }
    const long step = solver_.stepCount();
    const double dx = config_.domain.dx;
    if (threeD) {
      return fmt::format(
          "the run diverged at step {} (t = {:.6g} s): {} at node ({}, {}, {}) (x = {:.6g} m, y = "
          "{:.6g} m, z = {:.6g} m)",
          step, step * config_.units.dt(), what, gx, gy, gz, (gx + 0.5) * dx, (gy + 0.5) * dx,
          (gz + 0.5) * dx);
    }
    return fmt::format(
        "the run diverged at step {} (t = {:.6g} s): {} at node ({}, {}) (x = "
        "{:.6g} m, y = {:.6g} m)",
        step, step * config_.units.dt(), what, gx, gy, (gx + 0.5) * dx, (gy + 0.5) * dx);
  }
  return {};
}

}  // namespace lbdem::coupling
