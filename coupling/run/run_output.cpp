#include "run_output.h"

#include <cmath>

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

// A cell wholly inside the solid (eps = 1, so B = 1 for either weighting) is solid: its
// populations keep a reversed non-equilibrium part that is no flow, so the velocity written
// there is the solid's own, V + omega x r at the cell centre (the sum over the particles that
// share the cell, by their fractions). A partly covered cell keeps the fluid's velocity, the
// moment of its populations: the statistics and the report weight it by its fluid fraction
// 1 - eps, and that part is fluid.
void RunOutput::writeSolidVelocity(const lbm::SolidField& solids) {
  const lbm::Units& u = config_.units;
  for (const lbm::SolidField::Cell& cell : solids.cells()) {
    if (cell.eps < 1.0 - 1e-12) continue;
    double sum[3] = {0.0, 0.0, 0.0}, eps = 0.0;
    for (int e = cell.first; e < cell.first + cell.count; ++e) {
      const lbm::SolidField::Entry& entry = solids.entries()[std::size_t(e)];
      sum[0] += entry.eps * entry.ux;
      sum[1] += entry.eps * entry.uy;
      sum[2] += entry.eps * entry.uz;
      eps += entry.eps;
    }
    const std::size_t k = m_.at(cell.x, cell.y, m_.threeD() ? cell.z : 0);
    for (int d = 0; d < 3; ++d) velocity_[3 * k + d] = u.velocityToSI(sum[d] / eps);
    if (!m_.threeD()) velocity_[3 * k + 2] = 0.0;
  }
}

void RunOutput::write(long step) {
  const lbm::Units& u = config_.units;
  const double time = step * u.dt();
  solver_.computeMoments(m_);
  const std::size_t n = m_.rho.size();
  solid_ = coupler_.solids() ? coupler_.solids()->fractionField() : std::vector<double>(n, 0.0);
  velocity_.resize(3 * n);
  speed_.resize(n);
  pressure_.resize(n);
  density_.resize(n);
  const bool threeD = m_.threeD();
  for (std::size_t k = 0; k < n; ++k) {
    const double ux = u.velocityToSI(m_.ux[k]), uy = u.velocityToSI(m_.uy[k]);
    const double uz = threeD ? u.velocityToSI(m_.uz[k]) : 0.0;
    velocity_[3 * k] = ux;
    velocity_[3 * k + 1] = uy;
    velocity_[3 * k + 2] = uz;
    pressure_[k] = u.pressureToSI(m_.rho[k]);
    density_[k] = u.densityToSI(m_.rho[k]);
  }
  if (coupler_.solids()) writeSolidVelocity(*coupler_.solids());
  for (std::size_t k = 0; k < n; ++k) {
    const double* v = &velocity_[3 * k];
    speed_[k] = threeD ? std::hypot(v[0], v[1], v[2]) : std::hypot(v[0], v[1]);
  }
  const std::vector<io::CellField> fields = {{"velocity", 3, velocity_.data(), "m/s"},
                                             {"speed", 1, speed_.data(), "m/s"},
                                             {"pressure", 1, pressure_.data(), "Pa (gauge)"},
                                             {"density", 1, density_.data(), "kg/m^3"},
                                             {"solid_fraction", 1, solid_.data(), "1"}};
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
