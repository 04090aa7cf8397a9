#include "fluid_solver.h"

#include <stdexcept>

namespace lbdem::lbm {

FluidSolver::FluidSolver(const Decomposition& decomposition, const FluidParameters& parameters)
    : decomposition_(decomposition) {
  if (decomposition.dimension() == 3) {
    d3_ = std::make_unique<LatticeSolver<D3Q19>>(decomposition, parameters);
  } else {
    d2_ = std::make_unique<LatticeSolver<D2Q9>>(decomposition, parameters);
  }
}

FluidSolver::~FluidSolver() = default;

Lattice& FluidSolver::lattice() { return solver<D2Q9>().lattice(); }
const Lattice& FluidSolver::lattice() const {
  if (!d2_) throw std::logic_error("FluidSolver::lattice(): the run's lattice is 3D");
  return d2_->lattice();
}

}  // namespace lbdem::lbm
