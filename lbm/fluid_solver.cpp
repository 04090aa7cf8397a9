#include "fluid_solver.h"

#include <stdexcept>

namespace lbdem::lbm {

FluidSolver::FluidSolver(const Decomposition& decomposition, const FluidParameters& parameters)
    : decomposition_(decomposition) {
  const bool single = parameters.precision == Precision::Single;
  if (decomposition.dimension() == 3) {
    if (single) {
      d3Single_ = std::make_unique<LatticeSolver<D3Q19, float>>(decomposition, parameters);
    } else {
      d3_ = std::make_unique<LatticeSolver<D3Q19, double>>(decomposition, parameters);
    }
  } else if (single) {
    d2Single_ = std::make_unique<LatticeSolver<D2Q9, float>>(decomposition, parameters);
  } else {
    d2_ = std::make_unique<LatticeSolver<D2Q9, double>>(decomposition, parameters);
  }
}

FluidSolver::~FluidSolver() = default;

Lattice& FluidSolver::lattice() { return solver<D2Q9>().lattice(); }
const Lattice& FluidSolver::lattice() const {
  if (!d2_) throw std::logic_error("FluidSolver::lattice(): the run's lattice is not D2Q9 double");
  return d2_->lattice();
}

}  // namespace lbdem::lbm
