#include "lattice_solver.h"

#include <omp.h>

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include "line_kernel.h"

namespace lbdem::lbm {

using detail::kBlock;
using detail::kFullLine;

template <class L, class S>
LatticeSolver<L, S>::LatticeSolver(const Decomposition& decomposition,
                                   const FluidParameters& parameters)
    : decomposition_(decomposition),
      parameters_(parameters),
      lattice_(decomposition.local().nx, decomposition.local().ny, decomposition.local().nz),
      halo_(decomposition, lattice_),
      boundaries_(decomposition, parameters.sides, parameters.equilibrium) {
  if (!(parameters.tau > 0.5)) throw std::invalid_argument("tau must exceed 1/2");
  initialiseEquilibrium(1.0, {0.0, 0.0, 0.0});
}

template <class L, class S>
std::array<double, L::D> LatticeSolver<L, S>::force() const {
  std::array<double, L::D> f{};
  for (int d = 0; d < L::D; ++d) f[d] = parameters_.force[d];
  return f;
}

template <class L, class S>
void LatticeSolver<L, S>::initialiseEquilibrium(double rho, const std::array<double, 3>& u) {
  // Every slot of every node, halo included: slot j holds f*_j, or f*_-j after an even step.
#pragma GCC unroll 19
  for (int j = 0; j < Q; ++j) {
    const int i = lattice_.oddNext() ? L::opposite[j] : j;
    const S feq = detail::narrow<S>(equilibrium<L>(parameters_.equilibrium, i, rho, u), L::w[i]);
    S* f = lattice_.slot(j);
    for (std::size_t k = 0; k < lattice_.cellsWithHalo(); ++k) f[k] = feq;
  }
  haloFresh_ = false;
}

template <class L, class S>
void LatticeSolver<L, S>::initialiseEquilibrium(const MacroscopicFields& m) {
  for (int z = 0; z < lattice_.nz(); ++z) {
    for (int y = 0; y < lattice_.ny(); ++y) {
      for (int x = 0; x < lattice_.nx(); ++x) {
        const std::size_t k = m.at(x, y, z);
        const std::array<double, 3> u = {m.ux[k], m.uy[k], L::D == 3 ? m.uz[k] : 0.0};
#pragma GCC unroll 19
        for (int i = 0; i < Q; ++i)
          lattice_.f(i, x, y, z) = equilibrium<L>(parameters_.equilibrium, i, m.rho[k], u);
      }
    }
  }
  haloFresh_ = false;
}

template <class L, class S>
void LatticeSolver<L, S>::prepareHalo() {
  if (haloFresh_) return;
  halo_.exchange(lattice_);
  boundaries_.apply(lattice_);
  haloFresh_ = true;
}

template <class L, class S>
void LatticeSolver<L, S>::setSolids(const SolidField* solids,
                                    const ImmersedBoundaryParameters& parameters) {
  if (solids && solids->dimension() != L::D)
    throw std::logic_error("setSolids: the solid field is not of the lattice's dimension");
  immersed_.set(solids, parameters);
  spansVersion_ = -1;
}

// The fluid lines of each row: its cache lines less the lanes the immersed boundary collides.
template <class L, class S>
void LatticeSolver<L, S>::updateSpans() {
  const long version = immersed_.version();
  if (version == spansVersion_ && !lines_.empty()) return;
  spansVersion_ = version;
  immersed_.build(lattice_, parameters_.tau);
  lines_.clear();
  const int rows = lattice_.rows();
  rowLines_.assign(std::size_t(rows) + 1, 0);
  for (int r = 0; r < rows; ++r) {
    rowLines_[r] = lines_.size();
    auto claims = immersed_.rowClaims(r);
    const std::ptrdiff_t rowBegin = lattice_.rowStart(r), rowEnd = rowBegin + lattice_.nx();
    for (std::ptrdiff_t start = rowBegin / kBlock * kBlock; start < rowEnd; start += kBlock) {
      unsigned mask = 0;
      for (int l = 0; l < kBlock; ++l) {
        if (start + l >= rowBegin && start + l < rowEnd) mask |= 1u << l;
      }
      mask &= ~claims.lanes(start);
      if (mask == kFullLine && rowLines_[r] < lines_.size() && lines_.back().mask == kFullLine &&
          lines_.back().start + kBlock * lines_.back().count == start) {
        ++lines_.back().count;  // a run of whole fluid lines
      } else if (mask) {
        lines_.push_back({start, 1, mask});
      }
    }
  }
  rowLines_[rows] = lines_.size();
}

namespace {

// Pull and relax one node: the populations arriving at k, collided in place.
template <class L, class Collision, bool Forced, class S>
inline void pullAndRelax(S* const __restrict* pops, std::ptrdiff_t k, const Collision& collision,
                         const std::array<double, L::D>& force, double (&f)[L::Q]) {
#pragma GCC unroll 19
  for (int i = 0; i < L::Q; ++i) f[i] = detail::widen(pops[i][k], L::w[i]);
  const LatticeMoments<L> m = moments<L, Collision::kEquilibrium>(f, force);
  collision.template relax<Forced, L>(f, m, force);
}

}  // namespace

// A row's fluid lines (8 nodes from a multiple of 8): a run of whole fluid lines as one SIMD
// loop, written straight out; a line with other nodes collided into a small tile and written
// with a masked store (the other lanes are computed and dropped: covered cells or the
// neighbouring row own them). No branch depends on a node's content. The stores are ordinary
// ones: in place, each line written was just read.
template <class L, class S>
template <class Collision, bool Forced>
void LatticeSolver<L, S>::fluidLines(const Collision& given, std::size_t first, std::size_t last) {
  // A copy of the operator in 2D, or with AVX-512 the caller's (line_kernel.h).
  constexpr bool copy = detail::kCopyFluidOperator && L::D == 2;
  using Held = std::conditional_t<copy, const Collision, const Collision&>;
  Held collision = given;
  const std::array<double, L::D> force = this->force();
  S* __restrict pops[Q];
  detail::streamPointers(lattice_, pops);
  if constexpr (kNodeVectors) {
    using detail::kVectorDoubles;
    using detail::NodeVector;
    for (std::size_t n = first; n < last; ++n) {
      const Line& line = lines_[n];
      const bool full = line.mask == kFullLine;
      for (std::ptrdiff_t start = line.start; start < line.start + kBlock * line.count;
           start += kBlock) {
        detail::prefetchStreams<Q>(pops, start);
        alignas(64) S tile[Q][kBlock];
        for (int h = 0; h < kBlock; h += kVectorDoubles) {
          // The stored values as they are (in single precision the deviations f_i - w_i:
          // collision.h, Shifted).
          NodeVector f[Q];
#pragma GCC unroll 19
          for (int i = 0; i < Q; ++i) f[i] = detail::loadStored(pops[i] + start + h);
          const LatticeMoments<L, NodeVector> m =
              moments<L, Collision::kEquilibrium, NodeVector, kShifted>(f, force);
          collision.template relax<Forced, L, NodeVector, kShifted>(f, m, force);
#pragma GCC unroll 19
          for (int i = 0; i < Q; ++i)
            detail::storeStored(full ? pops[L::opposite[i]] + start + h : tile[i] + h, f[i]);
        }
        if (!full) {
#pragma GCC unroll 19
          for (int i = 0; i < Q; ++i)
            detail::maskedLine(pops[L::opposite[i]] + start, tile[i], line.mask);
        }
      }
    }
    return;
  }
  for (std::size_t n = first; n < last; ++n) {
    const Line& line = lines_[n];
    if (line.mask == kFullLine) {
      for (std::ptrdiff_t start = line.start; start < line.start + kBlock * line.count;
           start += kBlock) {
        detail::prefetchStreams<Q>(pops, start);
#pragma omp simd
        for (int l = 0; l < kBlock; ++l) {
          double f[Q];
          pullAndRelax<L, Collision, Forced>(pops, start + l, collision, force, f);
#pragma GCC unroll 19
          for (int i = 0; i < Q; ++i)
            pops[L::opposite[i]][start + l] = detail::narrow<S>(f[i], L::w[i]);
        }
      }
      continue;
    }
    detail::prefetchStreams<Q>(pops, line.start);
    alignas(64) S tile[Q][kBlock];
#pragma omp simd
    for (int l = 0; l < kBlock; ++l) {
      double f[Q];
      pullAndRelax<L, Collision, Forced>(pops, line.start + l, collision, force, f);
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i) tile[i][l] = detail::narrow<S>(f[i], L::w[i]);
    }
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i)
      detail::maskedLine(pops[L::opposite[i]] + line.start, tile[i], line.mask);
  }
}

// One pass over the rows; each row's fluid lines and the immersed boundary's lines (eq. 10) in
// address order, then its cells shared by several disks. The rows go to the threads in bands,
// whose loads on the particles are summed band by band (particle_loads.h): the loads are the
// same on any team, and on any share of the bands among it. Each thread takes the bands of its
// own contiguous share in order, then helps with the ends of the others' (band_queue.h): the
// cores of a shared machine do not run alike (on this project's 2-core host one thread took
// 30-60 % longer for the same bands, an equal split waiting on it), a bed's bands do not cost
// alike, and bands handed out in turn from one count (both threads' rows interleaved) made the
// 600 x 200 bed's step 12 % slower on 2 threads than contiguous shares.
template <class L, class S>
template <class Collision, bool Forced, SolidOperator Op>
void LatticeSolver<L, S>::streamCollide(const Collision& collision) {
  const int rows = lattice_.rows();
  const int bands = LoadSums::bandCount(rows);
  const std::array<double, L::D> bodyForce = force();
  const bool solids = immersed_.active();
  const int team = omp_get_max_threads();
  immersed_.prepareLoads(team, rows);
  bands_.reset(bands, team);
#pragma omp parallel
  {
    const int thread = omp_get_thread_num();
    LoadAccumulator& loads = immersed_.threadLoads(thread);
    for (int band; (band = bands_.next(thread)) >= 0;) {
      const int bandEnd = std::min(rows, (band + 1) * LoadSums::kBandRows);
      for (int r = band * LoadSums::kBandRows; r < bandEnd; ++r) {
        if (!solids) {
          fluidLines<Collision, Forced>(collision, rowLines_[r], rowLines_[r + 1]);
          continue;
        }
        // In address order, so that the row's lines are one prefetched stream (the fluid lines
        // of a bed come in short runs between lines with covered cells: +15 % on the random 3D
        // bed; in 2D, with the prefetches, 48 % of the bandwidth limit to 71-93 % on the
        // 2400 x 800 bed, where a row's fluid lines and then its covered ones came to 48 %).
        std::size_t next = rowLines_[r];
        const std::size_t end = rowLines_[r + 1];
        const auto fluid = [&](std::ptrdiff_t limit) {
          std::size_t stop = next;
          while (stop < end && lines_[stop].start < limit) ++stop;
          if (stop > next) fluidLines<Collision, Forced>(collision, next, stop);
          next = stop;
        };
        immersed_.template collideRow<Collision, Forced, Op>(collision, lattice_, r, bodyForce,
                                                             loads, fluid);
      }
      immersed_.endBand(thread, band);
    }
  }
  immersed_.sumLoads();
}

template <class L, class S>
template <class Collision, bool Forced>
void LatticeSolver<L, S>::collideAll(const Collision& collision) {
  if (immersed_.active() && immersed_.parameters().solidOperator == SolidOperator::Superposition) {
    streamCollide<Collision, Forced, SolidOperator::Superposition>(collision);
  } else {
    streamCollide<Collision, Forced, SolidOperator::NobleTorczynski>(collision);
  }
}

template <class L, class S>
void LatticeSolver<L, S>::step() {
  prepareHalo();
  updateSpans();
  bool forced = false;
  for (int d = 0; d < L::D; ++d) forced = forced || parameters_.force[d] != 0.0;
  const auto update = [&](const auto& c) {
    using Collision = std::decay_t<decltype(c)>;
    forced ? collideAll<Collision, true>(c) : collideAll<Collision, false>(c);
  };
  constexpr auto compressible = EquilibriumModel::Compressible;
  constexpr auto incompressible = EquilibriumModel::Incompressible;
  const bool standard = parameters_.equilibrium == compressible;
  const double tau = parameters_.tau;
  if (parameters_.collision == CollisionModel::Bgk) {
    standard ? update(Bgk<compressible>(tau)) : update(Bgk<incompressible>(tau));
  } else {
    standard ? update(Trt<compressible>(tau, parameters_.magic))
             : update(Trt<incompressible>(tau, parameters_.magic));
  }
  lattice_.flip();
  haloFresh_ = false;
  ++steps_;
}

template <class L, class S>
void LatticeSolver<L, S>::computeMoments(MacroscopicFields& out) {
  computeMoments(out, Box{0, 0, lattice_.nx(), lattice_.ny(), 0, lattice_.nz()});
}

template <class L, class S>
void LatticeSolver<L, S>::computeMoments(MacroscopicFields& out, const Box& region) {
  prepareHalo();
  const Box& r = region;
  if (r.x0 < 0 || r.y0 < 0 || r.z0 < 0 || r.nx < 0 || r.ny < 0 || r.nz < 0 ||
      r.x0 + r.nx > lattice_.nx() || r.y0 + r.ny > lattice_.ny() || r.z0 + r.nz > lattice_.nz()) {
    throw std::invalid_argument("computeMoments: the region is not inside the block");
  }
  if (out.nx != r.nx || out.ny != r.ny || out.nz != r.nz || out.rho.size() != out.size() ||
      out.threeD() != (L::D == 3)) {
    out.resize(r.nx, r.ny, r.nz, L::D == 3);
  }
  const std::array<double, L::D> force = this->force();
  for (int z = 0; z < r.nz; ++z) {
    for (int y = 0; y < r.ny; ++y) {
      for (int x = 0; x < r.nx; ++x) {
        const auto k = lattice_.index(r.x0 + x, r.y0 + y, r.z0 + z);
        double f[Q];
#pragma GCC unroll 19
        for (int i = 0; i < Q; ++i) f[i] = lattice_.incoming(i, k);
        const LatticeMoments<L> m = parameters_.equilibrium == EquilibriumModel::Compressible
                                        ? moments<L, EquilibriumModel::Compressible>(f, force)
                                        : moments<L, EquilibriumModel::Incompressible>(f, force);
        const std::size_t o = out.at(x, y, z);
        out.rho[o] = m.rho;
        out.ux[o] = m.u[0];
        out.uy[o] = m.u[1];
        if constexpr (L::D == 3) out.uz[o] = m.u[2];
      }
    }
  }
}

template <class L, class S>
void LatticeSolver<L, S>::populations(std::vector<double>& f) const {
  const int nx = lattice_.nx(), ny = lattice_.ny(), nz = lattice_.nz();
  f.resize(std::size_t(Q) * std::size_t(nx) * std::size_t(ny) * std::size_t(nz));
  std::size_t n = 0;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        for (int i = 0; i < Q; ++i) f[n++] = lattice_.f(i, x, y, z);
      }
    }
  }
}

template <class L, class S>
void LatticeSolver<L, S>::restorePopulations(const std::vector<double>& f, long stepCount) {
  const int nx = lattice_.nx(), ny = lattice_.ny(), nz = lattice_.nz();
  if (f.size() != std::size_t(Q) * std::size_t(nx) * std::size_t(ny) * std::size_t(nz)) {
    throw std::invalid_argument("restorePopulations: not the size of the block");
  }
  std::size_t n = 0;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        for (int i = 0; i < Q; ++i) lattice_.f(i, x, y, z) = f[n++];
      }
    }
  }
  steps_ = stepCount;
  haloFresh_ = false;
}

template <class L, class S>
void LatticeSolver<L, S>::population(int i, double* values) const {
  if (i < 0 || i >= Q) throw std::invalid_argument("population: no such direction");
  const S* f = lattice_.outgoingBase(i);
  std::size_t n = 0;
  for (int z = 0; z < lattice_.nz(); ++z) {
    for (int y = 0; y < lattice_.ny(); ++y) {
      const S* row = f + lattice_.index(0, y, z);
      for (int x = 0; x < lattice_.nx(); ++x) values[n++] = row[x];
    }
  }
}

template <class L, class S>
void LatticeSolver<L, S>::restorePopulations(long stepCount,
                                             const std::function<void(int, double*)>& fill) {
  const int nx = lattice_.nx(), ny = lattice_.ny(), nz = lattice_.nz();
  std::vector<double> values(std::size_t(nx) * std::size_t(ny) * std::size_t(nz));
  for (int i = 0; i < Q; ++i) {
    fill(i, values.data());
    S* f = lattice_.outgoingBase(i);
    std::size_t n = 0;
    for (int z = 0; z < nz; ++z) {
      for (int y = 0; y < ny; ++y) {
        S* row = f + lattice_.index(0, y, z);
        for (int x = 0; x < nx; ++x) row[x] = S(values[n++]);
      }
    }
  }
  steps_ = stepCount;
  haloFresh_ = false;
}

template <class L, class S>
double LatticeSolver<L, S>::totalMass() const {
  // In single precision the stored deviations are summed, and the nodes' rest mass added.
  const double nodes = double(lattice_.nx()) * lattice_.ny() * lattice_.nz();
  double local = 0.0;
#pragma GCC unroll 19
  for (int i = 0; i < Q; ++i) {
    const S* f = lattice_.outgoingBase(i);
    for (int z = 0; z < lattice_.nz(); ++z) {
      for (int y = 0; y < lattice_.ny(); ++y) {
        for (int x = 0; x < lattice_.nx(); ++x) local += f[lattice_.index(x, y, z)];
      }
    }
    if constexpr (BasicLattice<L, S>::kShifted) local += L::w[i] * nodes;
  }
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_SUM, decomposition_.comm());
  return global;
}

template class LatticeSolver<D2Q9, double>;
template class LatticeSolver<D3Q19, double>;
template class LatticeSolver<D2Q9, float>;
template class LatticeSolver<D3Q19, float>;

}  // namespace lbdem::lbm
