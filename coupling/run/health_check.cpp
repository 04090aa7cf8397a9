#include "health_check.h"

#include <fmt/format.h>

#include <cmath>

#include "block_slabs.h"

namespace lbdem::coupling {

HealthCheck::HealthCheck(const CaseConfig& config, lbm::FluidSolver& solver,
                         std::function<std::string()> lastGood)
    : config_(config), solver_(solver), lastGood_(std::move(lastGood)) {}

void HealthCheck::check() {
  const std::string problem = divergence();
  if (problem.empty()) return;
  throw RunFailure(
      fmt::format("{}; {}; a smaller time step (fluid.dt), a larger tau or a lower speed may help",
                  problem, lastGood_()));
}

std::string HealthCheck::divergence() {
  const lbm::Decomposition& d = solver_.decomposition();
  const lbm::Box& box = d.local();
  const int nx = config_.domain.nx, ny = config_.domain.ny;
  const bool threeD = solver_.dimension() == 3;
  // This rank's first bad node: (global index, rho, ux, uy, uz), -1 when none.
  double bad[5] = {-1.0, 0.0, 0.0, 0.0, 0.0};
  forEachSlab(solver_, [&](const lbm::MacroscopicFields& s, const lbm::Box& slab, std::size_t) {
    for (int z = 0; z < s.nz && bad[0] < 0; ++z) {
      for (int y = 0; y < s.ny && bad[0] < 0; ++y) {
        for (int x = 0; x < s.nx; ++x) {
          const std::size_t k = s.at(x, y, z);
          const double rho = s.rho[k], ux = s.ux[k], uy = s.uy[k];
          const double uz = threeD ? s.uz[k] : 0.0;
          if (!(std::isfinite(rho) && std::isfinite(ux) && std::isfinite(uy) && std::isfinite(uz) &&
                rho > 0.0 && ux * ux + uy * uy + uz * uz <= 0.09)) {
            const int gx = box.x0 + slab.x0 + x, gy = box.y0 + slab.y0 + y;
            const int gz = box.z0 + slab.z0 + z;
            bad[0] = double(gx) + double(nx) * (double(gy) + double(ny) * double(gz));
            bad[1] = rho;
            bad[2] = ux;
            bad[3] = uy;
            bad[4] = uz;
            break;
          }
        }
      }
    }
  });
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
