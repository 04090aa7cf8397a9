#pragma once
// The fields and particles a run writes, in SI: VTK series (fields.pvd, particles.pvd) for
// ParaView and HDF5 snapshots, every output.interval of simulated time and at the end.

#include <mpi.h>

#include <filesystem>
#include <memory>
#include <vector>

#include "case_config.h"
#include "coupler.h"
#include "field_output.h"
#include "fluid_solver.h"
#include "particle_output.h"

namespace lbdem::coupling {

class RunOutput {
 public:
  // Collective. A restarted run (restartStep >= 0) keeps the series' entries written before.
  RunOutput(const CaseConfig& config, lbm::FluidSolver& solver, const Coupler& coupler,
            const std::filesystem::path& outDir, long restartStep);
  ~RunOutput();

  long every() const { return every_; }  // [steps], 0: the final fields only
  bool due(long step) const { return every_ > 0 && step % every_ == 0; }  // afterStep writes
  void afterStep(long step) {
    if (due(step)) write(step);
  }
  // The fields (and particles) of the current state, as step `step` (collective).
  void write(long step);

 private:
  // The written velocity, SI, of the slab `region` of the local block whose moments are m:
  // velocity[3 k + d] for node k of m (z = 0 in 2D), the solid's own in the cells wholly inside
  // a particle.
  void slabVelocity(const lbm::MacroscopicFields& m, const lbm::Box& region,
                    std::vector<double>& velocity) const;

  const CaseConfig& config_;
  lbm::FluidSolver& solver_;
  const Coupler& coupler_;
  long every_ = 0;
  std::unique_ptr<io::VtkSeries> vtk_;
  std::unique_ptr<io::Hdf5Fields> hdf5_;
  std::unique_ptr<io::ParticleSeries> particles_;
  // No fields of the whole block are kept: write() gives the writers functions that compute
  // each field a slab at a time from the lattice when the writer asks for it.
};

}  // namespace lbdem::coupling
