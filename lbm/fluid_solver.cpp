#include "fluid_solver.h"

#include <omp.h>

#include <stdexcept>

#include "line_kernel.h"

namespace lbdem::lbm {

using detail::kBlock;
using detail::kFullLine;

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
  // Every slot of every node, halo included: slot j holds f*_j, or f*_-j after an even step.
#pragma GCC unroll 9
  for (int j = 0; j < d2q9::Q; ++j) {
    const int i = lattice_.oddNext() ? d2q9::opposite[j] : j;
    const double feq = d2q9::equilibrium(i, rho, ux, uy);
    double* f = lattice_.slot(j);
    for (std::size_t k = 0; k < lattice_.cellsWithHalo(); ++k) f[k] = feq;
  }
  haloFresh_ = false;
}

void FluidSolver::initialiseEquilibrium(const MacroscopicFields& m) {
  for (int y = 0; y < lattice_.ny(); ++y) {
    for (int x = 0; x < lattice_.nx(); ++x) {
      const std::size_t k = m.at(x, y);
#pragma GCC unroll 9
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

void FluidSolver::setSolids(const SolidField* solids,
                            const ImmersedBoundaryParameters& parameters) {
  immersed_.set(solids, parameters);
  spansVersion_ = -1;
}

// The fluid lines of each row: its cache lines less the lanes the immersed boundary collides.
void FluidSolver::updateSpans() {
  const long version = immersed_.version();
  if (version == spansVersion_ && !lines_.empty()) return;
  spansVersion_ = version;
  immersed_.build(lattice_, parameters_.tau);
  lines_.clear();
  rowLines_.assign(std::size_t(lattice_.ny()) + 1, 0);
  for (int y = 0; y < lattice_.ny(); ++y) {
    rowLines_[y] = lines_.size();
    ImmersedBoundary::RowClaims claims = immersed_.rowClaims(y);
    const std::ptrdiff_t rowBegin = lattice_.index(0, y), rowEnd = rowBegin + lattice_.nx();
    for (std::ptrdiff_t start = rowBegin / kBlock * kBlock; start < rowEnd; start += kBlock) {
      unsigned mask = 0;
      for (int l = 0; l < kBlock; ++l) {
        if (start + l >= rowBegin && start + l < rowEnd) mask |= 1u << l;
      }
      mask &= ~claims.lanes(start);
      if (mask == kFullLine && rowLines_[y] < lines_.size() && lines_.back().mask == kFullLine &&
          lines_.back().start + kBlock * lines_.back().count == start) {
        ++lines_.back().count;  // a run of whole fluid lines
      } else if (mask) {
        lines_.push_back({start, 1, mask});
      }
    }
  }
  rowLines_[lattice_.ny()] = lines_.size();
}

namespace {

// Pull and relax one node: the populations arriving at k, collided in place.
template <class Collision, bool Forced>
inline void pullAndRelax(const double* const __restrict* in, std::ptrdiff_t k,
                         const Collision& collision, double fx, double fy, double (&f)[d2q9::Q]) {
#pragma GCC unroll 9
  for (int i = 0; i < d2q9::Q; ++i) f[i] = in[i][k];
  const Moments m = moments(f, fx, fy);
  collision.template relax<Forced>(f, m, fx, fy);
}

}  // namespace

// A row's fluid lines (8 nodes from a multiple of 8): a run of whole fluid lines as one SIMD
// loop, written straight out; a line with other nodes collided into a small tile and written
// with a masked store (the other lanes are computed and dropped: covered cells or the
// neighbouring row own them). No branch depends on a node's content. The stores are ordinary
// ones: in place, each line written was just read.
template <class Collision, bool Forced>
void FluidSolver::fluidLines(const Collision& collision, std::size_t first, std::size_t last) {
  constexpr int Q = d2q9::Q;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const double* __restrict in[d2q9::Q];
  double* __restrict out[d2q9::Q];
  detail::pullPointers(lattice_, in, out);
  for (std::size_t n = first; n < last; ++n) {
    const Line& line = lines_[n];
    if (line.mask == kFullLine) {
      for (std::ptrdiff_t start = line.start; start < line.start + kBlock * line.count;
           start += kBlock) {
#pragma omp simd
        for (int l = 0; l < kBlock; ++l) {
          double f[Q];
          pullAndRelax<Collision, Forced>(in, start + l, collision, fx, fy, f);
#pragma GCC unroll 9
          for (int i = 0; i < Q; ++i) out[i][start + l] = f[i];
        }
      }
      continue;
    }
    alignas(64) double tile[Q][kBlock];
#pragma omp simd
    for (int l = 0; l < kBlock; ++l) {
      double f[Q];
      pullAndRelax<Collision, Forced>(in, line.start + l, collision, fx, fy, f);
#pragma GCC unroll 9
      for (int i = 0; i < Q; ++i) tile[i][l] = f[i];
    }
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) detail::maskedLine(out[i] + line.start, tile[i], line.mask);
  }
}

// One pass over the rows; in each row the fluid lines, then the immersed boundary's lines and
// cells (eq. 10), so that the lines a row reads are still in cache when its covered cells need
// them. Each thread sums the loads of its rows on the disks; the sums are added in thread order
// (the same order at every step).
template <class Collision, bool Forced, SolidOperator Op>
void FluidSolver::streamCollide(const Collision& collision) {
  const int ny = lattice_.ny();
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const bool solids = immersed_.active();
  immersed_.prepareLoads(omp_get_max_threads());
  int threads = 1;
#pragma omp parallel
  {
#pragma omp master
    threads = omp_get_num_threads();
    std::vector<DiskLoad>& loads = immersed_.threadLoads(omp_get_thread_num());
#pragma omp for schedule(static) nowait
    for (int y = 0; y < ny; ++y) {
      fluidLines<Collision, Forced>(collision, rowLines_[y], rowLines_[y + 1]);
      if (solids)
        immersed_.collideRow<Collision, Forced, Op>(collision, lattice_, y, fx, fy, loads);
    }
  }
  immersed_.sumLoads(threads);
}

template <class Collision, bool Forced>
void FluidSolver::collideAll(const Collision& collision) {
  if (immersed_.active() && immersed_.parameters().solidOperator == SolidOperator::Superposition) {
    streamCollide<Collision, Forced, SolidOperator::Superposition>(collision);
  } else {
    streamCollide<Collision, Forced, SolidOperator::NobleTorczynski>(collision);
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
  lattice_.flip();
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
#pragma GCC unroll 9
      for (int i = 0; i < d2q9::Q; ++i) f[i] = lattice_.incoming(i, k);
      const Moments m = moments(f, fx, fy);
      const std::size_t o = out.at(x, y);
      out.rho[o] = m.rho;
      out.ux[o] = m.ux;
      out.uy[o] = m.uy;
    }
  }
}

void FluidSolver::populations(std::vector<double>& f) const {
  const int nx = lattice_.nx(), ny = lattice_.ny();
  f.resize(std::size_t(d2q9::Q) * std::size_t(nx) * std::size_t(ny));
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      for (int i = 0; i < d2q9::Q; ++i)
        f[std::size_t(i + d2q9::Q * (x + nx * y))] = lattice_.f(i, x, y);
    }
  }
}

void FluidSolver::restorePopulations(const std::vector<double>& f, long stepCount) {
  const int nx = lattice_.nx(), ny = lattice_.ny();
  if (f.size() != std::size_t(d2q9::Q) * std::size_t(nx) * std::size_t(ny)) {
    throw std::invalid_argument("restorePopulations: not the size of the block");
  }
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      for (int i = 0; i < d2q9::Q; ++i)
        lattice_.f(i, x, y) = f[std::size_t(i + d2q9::Q * (x + nx * y))];
    }
  }
  steps_ = stepCount;
  haloFresh_ = false;
}

double FluidSolver::totalMass() const {
  double local = 0.0;
#pragma GCC unroll 9
  for (int i = 0; i < d2q9::Q; ++i) {
    const double* f = lattice_.outgoingBase(i);
    for (int y = 0; y < lattice_.ny(); ++y) {
      for (int x = 0; x < lattice_.nx(); ++x) local += f[lattice_.index(x, y)];
    }
  }
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_SUM, decomposition_.comm());
  return global;
}

}  // namespace lbdem::lbm
