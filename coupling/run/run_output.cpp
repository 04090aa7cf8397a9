#include "run_output.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "block_slabs.h"
#include "mpi_text.h"

namespace lbdem::coupling {

RunOutput::RunOutput(const CaseConfig& config, lbm::FluidSolver& solver, const Coupler& coupler,
                     const std::filesystem::path& outDir, long restartStep)
    : config_(config), solver_(solver), coupler_(coupler) {
  const MPI_Comm comm = solver.decomposition().comm();
  const lbm::Box& box = solver.decomposition().local();
  io::GridGeometry grid{config.domain.nx, config.domain.ny, config.domain.dx};
  grid.nz = config.domain.nz;
  if (config.output.vtk) vtk_ = std::make_unique<io::VtkSeries>(comm, outDir, "fields", grid, box);
  if (config.output.hdf5) {
    hdf5_ = std::make_unique<io::Hdf5Fields>(comm, outDir, "fields", grid, box);
  }
  // The particle files are the only record of the particles' loads at the intermediate outputs:
  // written with either kind of field output (ParaView opens them beside the HDF5 fields too).
  if (isRoot(comm) && coupler.engine() && (config.output.vtk || config.output.hdf5)) {
    particles_ =
        std::make_unique<io::ParticleSeries>(outDir, "particles", config_.domain.dimension);
  }
  if (config.output.interval) {
    every_ = std::max(1L, long(std::lround(*config.output.interval / config.units.dt())));
  }
  if (restartStep >= 0) {  // the series go on listing what the run wrote before
    const double time = restartStep * config.units.dt();
    if (vtk_) vtk_->resume(time);
    if (particles_) particles_->resume(time);
  }
}

RunOutput::~RunOutput() = default;

void RunOutput::slabVelocity(const lbm::MacroscopicFields& m, const lbm::Box& region,
                             std::vector<double>& velocity) const {
  const lbm::Units& u = config_.units;
  const std::size_t n = m.size();
  const bool threeD = m.threeD();
  velocity.resize(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    velocity[3 * k] = u.velocityToSI(m.ux[k]);
    velocity[3 * k + 1] = u.velocityToSI(m.uy[k]);
    velocity[3 * k + 2] = threeD ? u.velocityToSI(m.uz[k]) : 0.0;
  }
  const lbm::SolidField* solids = coupler_.solids();
  if (!solids) return;
  // A cell wholly inside the solid (eps = 1, so B = 1 for either weighting) is solid: its
  // populations keep a reversed non-equilibrium part that is no flow, so the velocity written
  // there is the solid's own, V + omega x r at the cell centre (the sum over the particles that
  // share the cell, by their fractions). A partly covered cell keeps the fluid's velocity, the
  // moment of its populations: the statistics and the report weight it by its fluid fraction
  // 1 - eps, and that part is fluid.
  const auto [first, last] =
      threeD ? solids->layerCells(region.z0, region.nz) : solids->layerCells(region.y0, region.ny);
  for (auto cell = first; cell != last; ++cell) {
    if (cell->eps < 1.0 - 1e-12) continue;
    double sum[3] = {0.0, 0.0, 0.0}, eps = 0.0;
    for (int e = cell->first; e < cell->first + cell->count; ++e) {
      const lbm::SolidField::Entry& entry = solids->entries()[std::size_t(e)];
      sum[0] += entry.eps * entry.ux;
      sum[1] += entry.eps * entry.uy;
      sum[2] += entry.eps * entry.uz;
      eps += entry.eps;
    }
    const std::size_t k = m.at(cell->x, cell->y - region.y0, threeD ? cell->z - region.z0 : 0);
    for (int d = 0; d < 3; ++d) velocity[3 * k + d] = u.velocityToSI(sum[d] / eps);
    if (!threeD) velocity[3 * k + 2] = 0.0;
  }
}

void RunOutput::write(long step) {
  const lbm::Units& u = config_.units;
  const double time = step * u.dt();
  // The halo exchange, on every rank before any writer asks for a field: the slabs are local
  // then, as they must be where a rank fills its VTK piece on its own.
  lbm::MacroscopicFields none;
  solver_.computeMoments(none, lbm::Box{0, 0, 0, 0, 0, 0});
  const bool threeD = solver_.dimension() == 3;
  using Slab = lbm::MacroscopicFields;
  // Each field is computed when a writer asks for it, a slab at a time; what a slab needs
  // (moments, velocities) is all that is held beside the writer's own array.
  const auto velocity = [this](int c, double* values) {
    std::vector<double> v;
    forEachSlab(solver_, [&](const Slab& m, const lbm::Box& region, std::size_t offset) {
      slabVelocity(m, region, v);
      for (std::size_t k = 0; k < m.size(); ++k) values[offset + k] = v[3 * k + std::size_t(c)];
    });
  };
  // The speed of the velocity written (the solid's in a covered cell).
  const auto speed = [this, threeD](int, double* values) {
    std::vector<double> v;
    forEachSlab(solver_, [&](const Slab& m, const lbm::Box& region, std::size_t offset) {
      slabVelocity(m, region, v);
      for (std::size_t k = 0; k < m.size(); ++k) {
        const double* w = &v[3 * k];
        values[offset + k] = threeD ? std::hypot(w[0], w[1], w[2]) : std::hypot(w[0], w[1]);
      }
    });
  };
  const auto pressure = [this, &u](int, double* values) {
    forEachSlab(solver_, [&](const Slab& m, const lbm::Box&, std::size_t offset) {
      for (std::size_t k = 0; k < m.size(); ++k) values[offset + k] = u.pressureToSI(m.rho[k]);
    });
  };
  const auto density = [this, &u](int, double* values) {
    forEachSlab(solver_, [&](const Slab& m, const lbm::Box&, std::size_t offset) {
      for (std::size_t k = 0; k < m.size(); ++k) values[offset + k] = u.densityToSI(m.rho[k]);
    });
  };
  // The solid fractions straight into the writer's array.
  const auto solidFraction = [this](int, double* values) {
    const lbm::Box& b = solver_.decomposition().local();
    const lbm::Box block{0, 0, b.nx, b.ny, 0, b.nz};
    if (coupler_.solids()) {
      coupler_.solids()->fractions(block, values);
    } else {
      std::fill(values, values + block.cells(), 0.0);
    }
  };
  const std::vector<io::CellField> fields = {{"velocity", 3, nullptr, "m/s", velocity},
                                             {"speed", 1, nullptr, "m/s", speed},
                                             {"pressure", 1, nullptr, "Pa (gauge)", pressure},
                                             {"density", 1, nullptr, "kg/m^3", density},
                                             {"solid_fraction", 1, nullptr, "1", solidFraction}};
  if (vtk_) vtk_->write(step, time, fields);
  if (coupler_.engine()) {
    const auto loads = coupler_.loads();  // collective
    if (particles_) {
      const auto& bed = coupler_.particles();
      const double rh = config_.particles.hydraulicRadiusRatio;
      std::vector<io::ParticleRow> rows;
      for (std::size_t k = 0; k < bed.size(); ++k) {
        const Particle& q = bed[k];
        const HydrodynamicLoad& l = loads[k];
        rows.push_back({q.id, q.x, q.y, q.radius, q.radius * rh, q.vx, q.vy, q.omega, l.fx, l.fy,
                        l.torque, q.z, q.vz, q.omegaX, q.omegaY, l.fz, l.torqueX, l.torqueY});
      }
      particles_->write(step, time, rows);
    }
  }
  if (hdf5_) hdf5_->write(step, time, fields, {{"dt", u.dt()}, {"tau", u.tau()}, {"nu", u.nu()}});
}

}  // namespace lbdem::coupling
