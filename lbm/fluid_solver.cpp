#include "fluid_solver.h"

#include <stdexcept>

namespace lbdem::lbm {

void MacroscopicFields::resize(int nxLocal, int nyLocal) {
  nx = nxLocal;
  ny = nyLocal;
  const std::size_t n = std::size_t(nx) * std::size_t(ny);
  rho.assign(n, 0.0);
  ux.assign(n, 0.0);
  uy.assign(n, 0.0);
}

FluidSolver::FluidSolver(const Decomposition& decomposition, const FluidParameters& parameters)
    : decomposition_(decomposition),
      parameters_(parameters),
      lattice_(decomposition.local().nx, decomposition.local().ny),
      halo_(decomposition, lattice_),
      boundaries_(decomposition, parameters.sides) {
  if (!(parameters.tau > 0.5)) throw std::invalid_argument("tau must exceed 1/2");
  initialiseEquilibrium(1.0, 0.0, 0.0);
}

void FluidSolver::initialiseEquilibrium(double rho, double ux, double uy) {
  for (int i = 0; i < d2q9::Q; ++i) {
    const double feq = d2q9::equilibrium(i, rho, ux, uy);
    double* f = lattice_.src(i);
    for (std::size_t k = 0; k < lattice_.cellsWithHalo(); ++k) f[k] = feq;
  }
  haloFresh_ = false;
}

void FluidSolver::initialiseEquilibrium(const MacroscopicFields& m) {
  for (int y = 0; y < lattice_.ny(); ++y) {
    for (int x = 0; x < lattice_.nx(); ++x) {
      const std::size_t k = m.at(x, y);
      for (int i = 0; i < d2q9::Q; ++i) {
        lattice_.f(i, x, y) = d2q9::equilibrium(i, m.rho[k], m.ux[k], m.uy[k]);
      }
    }
  }
  haloFresh_ = false;
}

void FluidSolver::prepareHalo() {
  if (haloFresh_) return;
  halo_.exchange(lattice_);
  boundaries_.apply(lattice_);
  haloFresh_ = true;
}

template <class Collision, bool Forced>
void FluidSolver::sweep(const Collision& collision) {
  constexpr int Q = d2q9::Q;
  const int nx = lattice_.nx(), ny = lattice_.ny();
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  // Pull: the population arriving at node k along c_i left node k - c_i.
  const double* __restrict in[Q];
  double* __restrict out[Q];
  for (int i = 0; i < Q; ++i) {
    in[i] = lattice_.src(i) - lattice_.offset(i);
    out[i] = lattice_.dst(i);
  }
  for (int y = 0; y < ny; ++y) {
    const std::ptrdiff_t begin = lattice_.index(0, y);
    const std::ptrdiff_t end = begin + nx;
#pragma GCC ivdep
    for (std::ptrdiff_t k = begin; k < end; ++k) {
      double f[Q];
      for (int i = 0; i < Q; ++i) f[i] = in[i][k];
      const Moments m = moments(f, fx, fy);
      collision.template relax<Forced>(f, m, fx, fy);
      for (int i = 0; i < Q; ++i) out[i][k] = f[i];
    }
  }
}

void FluidSolver::step() {
  prepareHalo();
  const bool forced = parameters_.force[0] != 0.0 || parameters_.force[1] != 0.0;
  if (parameters_.collision == CollisionModel::Bgk) {
    const Bgk c(parameters_.tau);
    forced ? sweep<Bgk, true>(c) : sweep<Bgk, false>(c);
  } else {
    const Trt c(parameters_.tau, parameters_.magic);
    forced ? sweep<Trt, true>(c) : sweep<Trt, false>(c);
  }
  lattice_.swap();
  haloFresh_ = false;
  ++steps_;
}

void FluidSolver::computeMoments(MacroscopicFields& out) {
  prepareHalo();
  const int nx = lattice_.nx(), ny = lattice_.ny();
  if (out.nx != nx || out.ny != ny) out.resize(nx, ny);
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const auto k = lattice_.index(x, y);
      double f[d2q9::Q];
      for (int i = 0; i < d2q9::Q; ++i) f[i] = lattice_.src(i)[k - lattice_.offset(i)];
      const Moments m = moments(f, fx, fy);
      const std::size_t o = out.at(x, y);
      out.rho[o] = m.rho;
      out.ux[o] = m.ux;
      out.uy[o] = m.uy;
    }
  }
}

double FluidSolver::totalMass() const {
  double local = 0.0;
  for (int i = 0; i < d2q9::Q; ++i) {
    const double* f = lattice_.src(i);
    for (int y = 0; y < lattice_.ny(); ++y) {
      for (int x = 0; x < lattice_.nx(); ++x) local += f[lattice_.index(x, y)];
    }
  }
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_SUM, decomposition_.comm());
  return global;
}

}  // namespace lbdem::lbm
