#pragma once
// One coupling step of the paper's section 2.4: the particles put on the lattice (disks, or in
// 3D spheres, of R_h times the contact radius, remapped only where they moved), the fluid collided
// and streamed with the immersed boundary (eq. 10), the hydrodynamic loads summed over ranks,
// handed to the DEM, and its sub-steps run. A bed that does not move is mapped once and given no
// loads.

#include <mpi.h>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "case_config.h"
#include "dem_engine.h"
#include "fluid_solver.h"
#include "solid_field.h"

namespace lbdem::coupling {

// A bed of voxels as the lattice holds it (packing.source = "voxels"; voxel_bed.h).
struct VoxelBedFigures {
  std::array<int, 3> size{};        // voxels along x, y, z
  std::array<double, 3> spacing{};  // [m]
  std::string format;
  double level = -1;        // the grey level that split solid from pore; -1: fractions
  double scanPorosity = 0;  // 1 - the voxels' solid volume / the stack's volume
  double latticeSolid = 0;  // [m^3] the solid the lattice holds of it (all ranks)
  double stackVolume = 0;   // [m^3] the stack's volume within the lattice
};

// A clump's centre and the rigid body's velocity there: the means of its spheres' centres and
// velocities weighted by their volumes (r^3; r^2 in 2D), the centre of mass where the spheres
// overlap symmetrically; `first` is the index in the bed of its first sphere, the body's number.
struct ClumpCentre {
  double x[3] = {0, 0, 0};
  double v[3] = {0, 0, 0};
  int first = -1;
  int spheres = 0;
};
std::map<long, ClumpCentre> clumpCentres(const std::vector<Particle>& bed, int dimension);

class Coupler {
 public:
  // Without particles in the case the step is the fluid's alone. With them the solid field is
  // made and put on the solver, empty until an engine is attached.
  Coupler(const CaseConfig& config, lbm::FluidSolver& solver);

  // The DEM side of the run; maps its particles (collective).
  void attach(std::unique_ptr<DemEngine> engine);
  // The same, with the solid field as a checkpoint recorded it: `mapped` gives where each disk
  // was when its cells were computed (collective). Throws std::invalid_argument when `mapped`
  // does not have a disk for each particle.
  void attachRestored(std::unique_ptr<DemEngine> engine, std::vector<lbm::Disk> mapped);

  // One lattice step and, for a moving bed, the loads handed to the DEM, its sub-steps and the
  // remapping (collective).
  void step();

  bool hasParticles() const { return config_.hasParticles(); }
  const DemEngine* engine() const { return engine_.get(); }
  DemEngine* engine() { return engine_.get(); }
  // Whether the particles move (and are remapped every step).
  bool moves() const { return engine_ && engine_->moves(); }
  // The bed on the lattice now, by id, SI (every rank holds all of it).
  const std::vector<Particle>& particles() const { return particles_; }
  // The particles and the column's wall on the lattice (none without either).
  const lbm::SolidField* solids() const { return solids_.get(); }
  // The bed of voxels the lattice holds (cases with packing.source = "voxels"), else nullptr.
  const VoxelBedFigures* voxelBed() const { return voxelBed_ ? &*voxelBed_ : nullptr; }
  // Loads of the last step on each particle, summed over ranks (collective), SI (per unit depth
  // in 2D).
  std::vector<HydrodynamicLoad> loads() const;

  // Wall time of each part so far, this rank's [s].
  double lbmSeconds() const { return lbmSeconds_; }
  double mapSeconds() const { return mapSeconds_; }
  double demSeconds() const { return demSeconds_; }

 private:
  void gather();
  std::vector<lbm::Disk> disks() const;  // the bed in lattice units, radius R_h r
  void map();
  void layVoxelBed();

  const CaseConfig& config_;
  lbm::FluidSolver& solver_;
  std::unique_ptr<lbm::SolidField> solids_;
  std::unique_ptr<DemEngine> engine_;
  std::vector<Particle> particles_;
  std::optional<VoxelBedFigures> voxelBed_;
  double lbmSeconds_ = 0, mapSeconds_ = 0, demSeconds_ = 0;
};

}  // namespace lbdem::coupling
