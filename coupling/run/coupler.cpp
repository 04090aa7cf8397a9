#include "coupler.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>

#include "particle_exchange.h"
#include "voxel_bed.h"

namespace lbdem::coupling {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

Coupler::Coupler(const CaseConfig& config, lbm::FluidSolver& solver)
    : config_(config), solver_(solver) {
  if (!config.hasSolids()) return;
  solids_ = std::make_unique<lbm::SolidField>(solver.decomposition(), solver.layout());
  solver_.setSolids(solids_.get(), {config.particles.solidOperator, config.particles.weighting});
  if (config.hasVoxelBed()) layVoxelBed();
  if (!config.hasParticles()) solids_->build(disks());  // the wall or the voxels alone
}

void Coupler::attach(std::unique_ptr<DemEngine> engine) {
  engine_ = std::move(engine);
  map();
}

void Coupler::attachRestored(std::unique_ptr<DemEngine> engine, std::vector<lbm::Disk> mapped) {
  engine_ = std::move(engine);
  gather();
  const std::vector<lbm::Disk> now = disks();
  if (mapped.size() != now.size()) {
    throw std::invalid_argument(fmt::format("solid_mapped.csv has {} disks, the bed and wall {}",
                                            mapped.size(), now.size()));
  }
  // The clumps a sphere belongs to are the bed's, which a run does not change.
  for (std::size_t k = 0; k < mapped.size(); ++k) mapped[k].body = now[k].body;
  solids_->restore(mapped, now);
}

std::map<long, ClumpCentre> clumpCentres(const std::vector<Particle>& bed, int dimension) {
  std::map<long, ClumpCentre> out;
  std::map<long, double> weight;
  for (std::size_t k = 0; k < bed.size(); ++k) {
    const Particle& q = bed[k];
    if (q.clump < 0) continue;
    const double w = dimension == 3 ? q.radius * q.radius * q.radius : q.radius * q.radius;
    auto [it, fresh] = out.try_emplace(q.clump);
    ClumpCentre& c = it->second;
    if (fresh) c.first = int(k);
    const double x[3] = {q.x, q.y, q.z}, v[3] = {q.vx, q.vy, q.vz};
    for (int a = 0; a < 3; ++a) {
      c.x[a] += w * x[a];
      c.v[a] += w * v[a];
    }
    weight[q.clump] += w;
    ++c.spheres;
  }
  for (auto& [id, c] : out) {
    for (int a = 0; a < 3; ++a) {
      c.x[a] /= weight[id];
      c.v[a] /= weight[id];
    }
  }
  return out;
}

// The bed every rank puts on its lattice: a prescribed bed as it is; LIGGGHTS' owned particles
// gathered from all ranks and sorted by id, so that every rank maps every disk that may cover
// its block and the loads can be summed over ranks by position in the list.
void Coupler::gather() { particles_ = gatherBed(*engine_, solver_.decomposition().comm()); }

// The bed, then the column's wall when the case has one (a resting cylindrical container about
// the box's axis, after the particles so that their loads keep their places). A clump's spheres
// are one body (lbm::Disk::body, numbered by the clump's first sphere) and shrink to R_h about
// the clump's centre (clumpCentres), not each about its own, so that the body keeps its shape:
// centre X + R_h (c - X), velocity V + R_h (v - V), the rigid motion there.
std::vector<lbm::Disk> Coupler::disks() const {
  const double dx = config_.domain.dx, rh = config_.particles.hydraulicRadiusRatio;
  const lbm::Units& u = config_.units;
  const std::map<long, ClumpCentre> clumps = clumpCentres(particles_, config_.domain.dimension);
  std::vector<lbm::Disk> out(particles_.size());
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    Particle q = particles_[k];
    int body = -1;
    if (q.clump >= 0) {
      const ClumpCentre& c = clumps.at(q.clump);
      body = c.first;
      double* at[3] = {&q.x, &q.y, &q.z};
      double* v[3] = {&q.vx, &q.vy, &q.vz};
      for (int a = 0; a < 3; ++a) {
        *at[a] = c.x[a] + rh * (*at[a] - c.x[a]);
        *v[a] = c.v[a] + rh * (*v[a] - c.v[a]);
      }
    }
    out[k] = {q.x / dx,
              q.y / dx,
              rh * q.radius / dx,
              u.velocityToLattice(q.vx),
              u.velocityToLattice(q.vy),
              q.omega * u.dt()};
    out[k].body = body;
    if (config_.domain.threeD()) {
      out[k].z = q.z / dx;
      out[k].vz = u.velocityToLattice(q.vz);
      out[k].omegaX = q.omegaX * u.dt();
      out[k].omegaY = q.omegaY * u.dt();
    }
  }
  if (const auto& diameter = config_.domain.cylinderDiameter) {
    lbm::Disk wall;
    wall.x = 0.5 * config_.domain.width / dx;
    wall.y = 0.5 * config_.domain.height / dx;
    wall.r = 0.5 * *diameter / dx;
    wall.container = lbm::Container::Cylinder;
    out.push_back(wall);
  }
  if (voxelBed_) {
    lbm::Disk voxels;  // its fractions are setFixedSolid's; the box's centre its lever arms'
    voxels.x = 0.5 * config_.domain.nx;
    voxels.y = 0.5 * config_.domain.ny;
    voxels.z = 0.5 * config_.domain.nz;
    voxels.r = 1.0;
    voxels.container = lbm::Container::Fixed;
    out.push_back(voxels);
  }
  return out;
}

// Every rank reads the stack and lays the solid of its own block (collective: the solid summed).
void Coupler::layVoxelBed() {
  const VoxelBed bed = readVoxelBed(config_);
  const lbm::Box& box = solver_.decomposition().local();
  const std::vector<float> eps = voxelCellFractions(
      bed, config_.domain.dx, {box.x0, box.y0, box.z0}, {box.nx, box.ny, box.nz});
  solids_->setFixedSolid(eps);
  double local = 0.0;
  for (const float e : eps) local += e;
  double cells = 0.0;
  MPI_Allreduce(&local, &cells, 1, MPI_DOUBLE, MPI_SUM, solver_.decomposition().comm());
  const double dx = config_.domain.dx, cell = dx * dx * dx;
  VoxelBedFigures f;
  f.size = bed.size;
  f.spacing = bed.spacing;
  f.format = bed.format;
  f.level = bed.level;
  f.scanPorosity = bed.porosity();
  f.latticeSolid = cells * cell;
  const std::array<double, 3> extent = bed.extent();
  const int n[3] = {config_.domain.nx, config_.domain.ny, config_.domain.nz};
  f.stackVolume = 1.0;
  for (int a = 0; a < 3; ++a) f.stackVolume *= std::min(extent[a], n[a] * dx);
  voxelBed_ = f;
}

void Coupler::map() {
  gather();
  const double remap =
      config_.particles.remapDistance ? *config_.particles.remapDistance / config_.domain.dx : 1e-3;
  solids_->build(disks(), remap);
}

void Coupler::step() {
  const auto t0 = Clock::now();
  solver_.step();
  lbmSeconds_ += since(t0);
  if (!moves()) return;
  const auto t1 = Clock::now();
  engine_->setHydrodynamicLoads(loadsForEngine(*engine_, particles_, loads()));
  engine_->advance(config_.dem.subSteps);
  demSeconds_ += since(t1);
  const auto t2 = Clock::now();
  map();
  mapSeconds_ += since(t2);
}

// The sums over ranks of each particle's load: fx, fy, torque (2D), and fz, torque about x and y
// (3D), converted to SI (per unit depth in 2D).
std::vector<HydrodynamicLoad> Coupler::loads() const {
  const auto& local = solver_.diskLoads();
  const bool threeD = config_.domain.threeD();
  const std::size_t n = threeD ? 6 : 3;
  std::vector<double> sums(n * particles_.size(), 0.0);
  for (std::size_t k = 0; k < local.size() && k < particles_.size(); ++k) {
    const lbm::DiskLoad& l = local[k];
    double* s = &sums[n * k];
    s[0] = l.fx;
    s[1] = l.fy;
    s[2] = l.torque;
    if (threeD) {
      s[3] = l.fz;
      s[4] = l.torqueX;
      s[5] = l.torqueY;
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, sums.data(), int(sums.size()), MPI_DOUBLE, MPI_SUM,
                solver_.decomposition().comm());
  const lbm::Units& u = config_.units;
  std::vector<HydrodynamicLoad> out(particles_.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double* s = &sums[n * k];
    if (threeD) {
      out[k] = {u.forceToSI(s[0]), u.forceToSI(s[1]),  u.torqueToSI(s[2]),
                u.forceToSI(s[3]), u.torqueToSI(s[4]), u.torqueToSI(s[5])};
    } else {
      out[k] = {u.forcePerDepthToSI(s[0]), u.forcePerDepthToSI(s[1]), u.torquePerDepthToSI(s[2])};
    }
  }
  return out;
}

}  // namespace lbdem::coupling
