#include "fluid_solver.h"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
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
#pragma GCC unroll 9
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
  solids_ = solids;
  ibParameters_ = parameters;
  spansVersion_ = -1;
  loads_.clear();
}

void FluidSolver::updateSpans() {
  const long version = solids_ ? solids_->version() : 0;
  if (version == spansVersion_ && !lines_.empty()) return;
  spansVersion_ = version;
  lines_.clear();
  rowLines_.assign(std::size_t(lattice_.ny()) + 1, 0);
  constexpr int kBlock = int(kLineDoubles);
  static const std::vector<SolidField::Cell> none;
  const auto& cells = solids_ ? solids_->cells() : none;
  std::size_t c = 0;
  for (int y = 0; y < lattice_.ny(); ++y) {
    rowLines_[y] = lines_.size();
    const std::ptrdiff_t rowBegin = lattice_.index(0, y), rowEnd = rowBegin + lattice_.nx();
    for (std::ptrdiff_t line = rowBegin / kBlock * kBlock; line < rowEnd; line += kBlock) {
      unsigned mask = 0;
      for (int l = 0; l < kBlock; ++l) {
        const std::ptrdiff_t k = line + l;
        if (k < rowBegin || k >= rowEnd) continue;
        while (c < cells.size() && cells[c].index < k) ++c;
        if (c < cells.size() && cells[c].index == k) continue;  // covered
        mask |= 1u << l;
      }
      if (mask) lines_.push_back({line, mask});
    }
  }
  rowLines_[lattice_.ny()] = lines_.size();

  interiorSpans_.clear();
  boundaryCells_.clear();
  rowInterior_.assign(std::size_t(lattice_.ny()) + 1, 0);
  rowBoundary_.assign(std::size_t(lattice_.ny()) + 1, 0);
  if (!solids_) return;
  const bool fastInterior = ibParameters_.solidOperator == SolidOperator::NobleTorczynski &&
                            solidWeight(ibParameters_.weighting, 1.0, parameters_.tau) == 1.0;
  const auto& entries = solids_->entries();
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const SolidField::Cell& cell = cells[k];
    if (!(fastInterior && cell.count == 1 && cell.eps == 1.0)) {
      boundaryCells_.push_back(int(k));
      continue;
    }
    const int disk = entries[std::size_t(cell.first)].disk;
    InteriorSpan* last = interiorSpans_.empty() ? nullptr : &interiorSpans_.back();
    if (last && last->end == cell.index && last->y == cell.y && last->disk == disk) {
      ++last->end;
    } else {
      interiorSpans_.push_back({cell.index, cell.index + 1, cell.x, cell.y, disk});
    }
  }
  // Row y's interior spans and boundary cells: [row*_[y], row*_[y + 1]) (cells are in row order).
  std::size_t a = 0, b = 0;
  for (int y = 0; y < lattice_.ny(); ++y) {
    rowInterior_[y] = a;
    rowBoundary_[y] = b;
    while (a < interiorSpans_.size() && interiorSpans_[a].y == y) ++a;
    while (b < boundaryCells_.size() && cells[std::size_t(boundaryCells_[b])].y == y) ++b;
  }
  rowInterior_[lattice_.ny()] = a;
  rowBoundary_[lattice_.ny()] = b;
}

// Pull: the population arriving at node k along c_i left node k - c_i, so node k reads
// in[i][k] and writes out[i][k]. Local restrict arrays let the compiler vectorise the loops.
void FluidSolver::pullPointers(const double* __restrict (&in)[d2q9::Q],
                               double* __restrict (&out)[d2q9::Q]) {
  for (int i = 0; i < d2q9::Q; ++i) {
    in[i] = lattice_.src(i) - lattice_.offset(i);
    out[i] = lattice_.dst(i);
  }
}

// One run of fully covered cells of one disk (NT, B = 1), with its load.
void FluidSolver::interiorSweep(const InteriorSpan& span, DiskLoad& load) {
  using namespace d2q9;
  const double* __restrict in[d2q9::Q];
  double* __restrict out[d2q9::Q];
  pullPointers(in, out);
  const Disk& d = solids_->disks()[std::size_t(span.disk)];
  const Box& box = decomposition_.local();
  const auto periodic = decomposition_.periodic();
  // Lever arm of the span's first cell, through the nearest periodic image of the centre.
  double rx0 = box.x0 + span.x + 0.5 - d.x, ry = box.y0 + span.y + 0.5 - d.y;
  const double px = decomposition_.globalNx(), py = decomposition_.globalNy();
  if (periodic[0]) rx0 -= px * std::round(rx0 / px);
  if (periodic[1]) ry -= py * std::round(ry / py);
  const double usx = d.vx - d.omega * ry;  // the solid's u_x is constant along a row
  double fx = 0.0, fy = 0.0, torque = 0.0;
  const std::ptrdiff_t n = span.end - span.begin;
#pragma omp simd reduction(+ : fx, fy, torque)
  for (std::ptrdiff_t j = 0; j < n; ++j) {
    const std::ptrdiff_t k = span.begin + j;
    double f[Q];
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) f[i] = in[i][k];
    const Moments m = moments(f);
    const double rx = rx0 + double(j);
    const double usy = d.vy + d.omega * rx;
    double jx = 0.0, jy = 0.0;
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) {
      const int o = opposite[i];
      const double post =
          f[o] - equilibrium(o, m.rho, m.ux, m.uy) + equilibrium(i, m.rho, usx, usy);
      out[i][k] = post;
      jx += (post - f[i]) * cx[i];
      jy += (post - f[i]) * cy[i];
    }
    fx -= jx;
    fy -= jy;
    torque -= rx * jy - ry * jx;
  }
  load.fx += fx;
  load.fy += fy;
  load.torque += torque;
}

namespace {

// Nodes per block of the fluid sweep: one 64-byte cache line of each direction's array.
constexpr int kBlock = int(kLineDoubles);

// Writes the lanes of `mask` of a tile row to a cache line (the others keep their values).
inline void maskedLine(double* __restrict dst, const double* __restrict src, unsigned mask) {
#if defined(__AVX512F__)
  _mm512_mask_storeu_pd(dst, __mmask8(mask), _mm512_loadu_pd(src));
#else
  for (int l = 0; l < kBlock; ++l) {
    if (mask >> l & 1u) dst[l] = src[l];
  }
#endif
}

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

// The fluid nodes of one cache line: the line's nodes collided as one SIMD loop into a small
// tile, then written out, with streaming stores where every node is fluid and a masked store
// otherwise (the other lanes are computed and dropped: covered cells or the neighbouring row
// own them). No branch depends on the node's content.
template <class Collision, bool Forced>
void FluidSolver::sweepLine(const Collision& collision, std::ptrdiff_t line, unsigned mask) {
  constexpr int Q = d2q9::Q;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const double* __restrict in[d2q9::Q];
  double* __restrict out[d2q9::Q];
  pullPointers(in, out);
  alignas(64) double tile[Q][kBlock];
#pragma omp simd
  for (int l = 0; l < kBlock; ++l) {
    double f[Q];
    pullAndRelax<Collision, Forced>(in, line + l, collision, fx, fy, f);
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) tile[i][l] = f[i];
  }
  if (mask == (1u << kBlock) - 1) {
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) streamLine(out[i] + line, tile[i]);
  } else {
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) maskedLine(out[i] + line, tile[i], mask);
  }
}

// One sweep over the rows; in each row the fluid spans, then the runs of fully covered cells,
// then the other covered cells (eq. 10), so that the lines a row reads are still in cache when
// its covered cells need them. Each thread sums the loads of its rows on the disks; the sums are
// added in thread order (the same order at every step).
template <class Collision, bool Forced, SolidOperator Op>
void FluidSolver::sweep(const Collision& collision) {
  const int ny = lattice_.ny();
  const std::size_t diskCount = solids_ ? solids_->disks().size() : 0;
  threadLoads_.resize(std::size_t(omp_get_max_threads()));
  int threads = 1;
#pragma omp parallel
  {
#pragma omp master
    threads = omp_get_num_threads();
    std::vector<DiskLoad>& loads = threadLoads_[std::size_t(omp_get_thread_num())];
    loads.assign(diskCount, DiskLoad{});
#pragma omp for schedule(static) nowait
    for (int y = 0; y < ny; ++y) {
      for (std::size_t l = rowLines_[y]; l < rowLines_[y + 1]; ++l) {
        sweepLine<Collision, Forced>(collision, lines_[l].start, lines_[l].mask);
      }
      if (!solids_) continue;
      for (std::size_t s = rowInterior_[y]; s < rowInterior_[y + 1]; ++s) {
        interiorSweep(interiorSpans_[s], loads[std::size_t(interiorSpans_[s].disk)]);
      }
      for (std::size_t c = rowBoundary_[y]; c < rowBoundary_[y + 1]; ++c) {
        solidCell<Collision, Forced, Op>(collision,
                                         solids_->cells()[std::size_t(boundaryCells_[c])], loads);
      }
    }
    // Streaming stores are weakly ordered: each thread fences its own before the barrier.
    _mm_sfence();
  }
  loads_.assign(diskCount, DiskLoad{});
  for (int t = 0; t < threads; ++t) {
    const std::vector<DiskLoad>& partial = threadLoads_[std::size_t(t)];
    for (std::size_t d = 0; d < diskCount; ++d) {
      loads_[d].fx += partial[d].fx;
      loads_[d].fy += partial[d].fy;
      loads_[d].torque += partial[d].torque;
    }
  }
}

// One partially covered cell (or one shared by several disks): eq. 10 with each disk's share,
// and the loads on those disks.
template <class Collision, bool Forced, SolidOperator Op>
void FluidSolver::solidCell(const Collision& collision, const SolidField::Cell& cell,
                            std::vector<DiskLoad>& loads) {
  using namespace d2q9;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const auto& disks = solids_->disks();
  const auto& entries = solids_->entries();
  const Box& box = decomposition_.local();
  const double period[2] = {double(decomposition_.globalNx()), double(decomposition_.globalNy())};
  const auto periodic = decomposition_.periodic();
  const std::ptrdiff_t k = cell.index;
  double f[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) f[i] = lattice_.src(i)[k - lattice_.offset(i)];
  // The fluid part carries the body force (Guo, with its half-force shift of u); the solid
  // term uses the unforced velocity j / rho, so that a fully covered cell leaves with exactly
  // the solid's momentum rho V_s and the body force acts on the fluid fraction (1 - B) only.
  const Moments m = moments(f, fx, fy);
  const Moments raw = Forced ? moments(f) : m;
  const double b = solidWeight(ibParameters_.weighting, cell.eps, parameters_.tau);
  double fluid[Q], fluidRaw[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) fluid[i] = f[i];
  // f + Omega^fluid + S, which a fully solid cell (B = 1) of the NT operator does not use.
  if (Op == SolidOperator::Superposition || b < 1.0)
    collision.template relax<Forced>(fluid, m, fx, fy);
  if constexpr (Op == SolidOperator::Superposition) {
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) fluidRaw[i] = f[i];
    if constexpr (Forced) {
      collision.template relax<false>(fluidRaw, raw, 0.0, 0.0);
    } else {
#pragma GCC unroll 9
      for (int i = 0; i < Q; ++i) fluidRaw[i] = fluid[i];
    }
  }
  double eqFluid[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) eqFluid[i] = equilibrium(i, raw.rho, raw.ux, raw.uy);
  double post[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) post[i] = f[i] + (1.0 - b) * (fluid[i] - f[i]);
  const double xc = box.x0 + cell.x + 0.5, yc = box.y0 + cell.y + 0.5;
  for (int e = cell.first; e < cell.first + cell.count; ++e) {
    const SolidField::Entry& entry = entries[e];
    const double bp = b * entry.eps / cell.eps;
    double jx = 0.0, jy = 0.0;
#pragma GCC unroll 9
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
    DiskLoad& load = loads[entry.disk];
    load.fx -= jx;
    load.fy -= jy;
    load.torque -= rx * jy - ry * jx;
  }
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) lattice_.dst(i)[k] = post[i];
}

template <class Collision, bool Forced>
void FluidSolver::collideAll(const Collision& collision) {
  if (solids_ && ibParameters_.solidOperator == SolidOperator::Superposition) {
    sweep<Collision, Forced, SolidOperator::Superposition>(collision);
  } else {
    sweep<Collision, Forced, SolidOperator::NobleTorczynski>(collision);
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
#pragma GCC unroll 9
      for (int i = 0; i < d2q9::Q; ++i) f[i] = lattice_.src(i)[k - lattice_.offset(i)];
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
