#include "fluid_solver.h"

#include <cmath>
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

void FluidSolver::setSolids(const SolidField* solids, const ImmersedBoundaryParameters& parameters) {
  solids_ = solids;
  ibParameters_ = parameters;
  spansVersion_ = -1;
  loads_.clear();
}

void FluidSolver::updateSpans() {
  const long version = solids_ ? solids_->version() : 0;
  if (version == spansVersion_ && !spans_.empty()) return;
  spansVersion_ = version;
  spans_.clear();
  const auto& cells = solids_ ? solids_->cells() : std::vector<SolidField::Cell>{};
  std::size_t c = 0;
  for (int y = 0; y < lattice_.ny(); ++y) {
    std::ptrdiff_t begin = lattice_.index(0, y);
    const std::ptrdiff_t rowEnd = begin + lattice_.nx();
    for (; c < cells.size() && cells[c].index < rowEnd; ++c) {
      if (cells[c].index > begin) spans_.push_back({begin, cells[c].index});
      begin = cells[c].index + 1;
    }
    if (begin < rowEnd) spans_.push_back({begin, rowEnd});
  }
}

template <class Collision, bool Forced>
void FluidSolver::sweep(const Collision& collision) {
  constexpr int Q = d2q9::Q;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  // Pull: the population arriving at node k along c_i left node k - c_i.
  const double* __restrict in[Q];
  double* __restrict out[Q];
  for (int i = 0; i < Q; ++i) {
    in[i] = lattice_.src(i) - lattice_.offset(i);
    out[i] = lattice_.dst(i);
  }
  for (const Span& span : spans_) {
#pragma GCC ivdep
    for (std::ptrdiff_t k = span.begin; k < span.end; ++k) {
      double f[Q];
      for (int i = 0; i < Q; ++i) f[i] = in[i][k];
      const Moments m = moments(f, fx, fy);
      collision.template relax<Forced>(f, m, fx, fy);
      for (int i = 0; i < Q; ++i) out[i][k] = f[i];
    }
  }
}

// The covered cells (eq. 10), one at a time, with the loads on their disks.
template <class Collision, bool Forced, SolidOperator Op>
void FluidSolver::solidSweep(const Collision& collision) {
  using namespace d2q9;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const auto& disks = solids_->disks();
  loads_.assign(disks.size(), DiskLoad{});
  const auto& entries = solids_->entries();
  const Box& box = decomposition_.local();
  const double period[2] = {double(decomposition_.globalNx()), double(decomposition_.globalNy())};
  const auto periodic = decomposition_.periodic();
  for (const SolidField::Cell& cell : solids_->cells()) {
    const std::ptrdiff_t k = cell.index;
    double f[Q];
    for (int i = 0; i < Q; ++i) f[i] = lattice_.src(i)[k - lattice_.offset(i)];
    // The fluid part carries the body force (Guo, with its half-force shift of u); the solid
    // term uses the unforced velocity j / rho, so that a fully covered cell leaves with exactly
    // the solid's momentum rho V_s and the body force acts on the fluid fraction (1 - B) only.
    const Moments m = moments(f, fx, fy);
    const Moments raw = Forced ? moments(f) : m;
    double fluid[Q], fluidRaw[Q];
    for (int i = 0; i < Q; ++i) fluid[i] = f[i];
    collision.template relax<Forced>(fluid, m, fx, fy);  // f + Omega^fluid + S
    if constexpr (Op == SolidOperator::Superposition) {
      for (int i = 0; i < Q; ++i) fluidRaw[i] = f[i];
      if constexpr (Forced) {
        collision.template relax<false>(fluidRaw, raw, 0.0, 0.0);
      } else {
        for (int i = 0; i < Q; ++i) fluidRaw[i] = fluid[i];
      }
    }
    const double b = solidWeight(ibParameters_.weighting, cell.eps, parameters_.tau);
    double eqFluid[Q];
    for (int i = 0; i < Q; ++i) eqFluid[i] = equilibrium(i, raw.rho, raw.ux, raw.uy);
    double post[Q];
    for (int i = 0; i < Q; ++i) post[i] = f[i] + (1.0 - b) * (fluid[i] - f[i]);
    const double xc = box.x0 + cell.x + 0.5, yc = box.y0 + cell.y + 0.5;
    for (int e = cell.first; e < cell.first + cell.count; ++e) {
      const SolidField::Entry& entry = entries[e];
      const double bp = b * entry.eps / cell.eps;
      double jx = 0.0, jy = 0.0;
      for (int i = 0; i < Q; ++i) {
        const double eqSolid = equilibrium(i, raw.rho, entry.ux, entry.uy);
        double omega;
        if constexpr (Op == SolidOperator::NobleTorczynski) {
          const int o = opposite[i];
          omega = (f[o] - eqFluid[o]) - (f[i] - eqSolid);
        } else {
          omega = (fluidRaw[i] - f[i]) + eqSolid - eqFluid[i];
        }
        post[i] += bp * omega;
        jx += bp * omega * cx[i];
        jy += bp * omega * cy[i];
      }
      // Lever arm to the disk centre, through the nearest periodic image.
      double rx = xc - disks[entry.disk].x, ry = yc - disks[entry.disk].y;
      if (periodic[0]) rx -= period[0] * std::round(rx / period[0]);
      if (periodic[1]) ry -= period[1] * std::round(ry / period[1]);
      DiskLoad& load = loads_[entry.disk];
      load.fx -= jx;
      load.fy -= jy;
      load.torque -= rx * jy - ry * jx;
    }
    for (int i = 0; i < Q; ++i) lattice_.dst(i)[k] = post[i];
  }
}

template <class Collision, bool Forced>
void FluidSolver::collideAll(const Collision& collision) {
  sweep<Collision, Forced>(collision);
  if (!solids_) return;
  if (ibParameters_.solidOperator == SolidOperator::NobleTorczynski) {
    solidSweep<Collision, Forced, SolidOperator::NobleTorczynski>(collision);
  } else {
    solidSweep<Collision, Forced, SolidOperator::Superposition>(collision);
  }
}

void FluidSolver::step() {
  prepareHalo();
  updateSpans();
  const bool forced = parameters_.force[0] != 0.0 || parameters_.force[1] != 0.0;
  if (parameters_.collision == CollisionModel::Bgk) {
    const Bgk c(parameters_.tau);
    forced ? collideAll<Bgk, true>(c) : collideAll<Bgk, false>(c);
  } else {
    const Trt c(parameters_.tau, parameters_.magic);
    forced ? collideAll<Trt, true>(c) : collideAll<Trt, false>(c);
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
