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
  solidLines_.clear();
  boundaryCells_.clear();
  const std::size_t rows = std::size_t(lattice_.ny()) + 1;
  rowLines_.assign(rows, 0);
  rowSolidLines_.assign(rows, 0);
  rowBoundary_.assign(rows, 0);
  constexpr int kBlock = int(kLineDoubles);
  static const std::vector<SolidField::Cell> none;
  const auto& cells = solids_ ? solids_->cells() : none;
  const bool nobleTorczynski = ibParameters_.solidOperator == SolidOperator::NobleTorczynski;
  std::size_t c = 0;
  for (int y = 0; y < lattice_.ny(); ++y) {
    rowLines_[y] = lines_.size();
    rowSolidLines_[y] = solidLines_.size();
    rowBoundary_[y] = boundaryCells_.size();
    const std::ptrdiff_t rowBegin = lattice_.index(0, y), rowEnd = rowBegin + lattice_.nx();
    for (std::ptrdiff_t start = rowBegin / kBlock * kBlock; start < rowEnd; start += kBlock) {
      SolidLine line{start, int(start - rowBegin), y, 0u, nobleTorczynski, -1, {}, {}};
      bool severalDisks = false;
      bool covered = false;
      for (int l = 0; l < kBlock; ++l) {
        line.entry[l] = -1;
        line.b[l] = 0.0;
        const std::ptrdiff_t k = start + l;
        if (k < rowBegin || k >= rowEnd) continue;
        while (c < cells.size() && cells[c].index < k) ++c;
        if (c < cells.size() && cells[c].index == k) {
          const SolidField::Cell& cell = cells[c];
          if (cell.count > 1) {
            boundaryCells_.push_back(int(c));
            continue;
          }
          line.entry[l] = cell.first;
          line.b[l] = solidWeight(ibParameters_.weighting, cell.eps, parameters_.tau);
          const int disk = solids_->entries()[std::size_t(cell.first)].disk;
          severalDisks = severalDisks || (covered && disk != line.disk);
          line.disk = disk;
          covered = true;
        }
        line.mask |= 1u << l;
        line.allSolid = line.allSolid && line.b[l] == 1.0;
      }
      constexpr unsigned full = (1u << kBlock) - 1;
      if (covered) {
        if (severalDisks) line.disk = -1;
        solidLines_.push_back(line);
      } else if (line.mask == full && rowLines_[y] < lines_.size() && lines_.back().mask == full &&
                 lines_.back().start + kBlock * lines_.back().count == start) {
        ++lines_.back().count;  // a run of whole fluid lines
      } else if (line.mask) {
        lines_.push_back({start, 1, line.mask});
      }
    }
  }
  rowLines_[lattice_.ny()] = lines_.size();
  rowSolidLines_[lattice_.ny()] = solidLines_.size();
  rowBoundary_[lattice_.ny()] = boundaryCells_.size();
}

// Node k reads the population arriving along c_i at in[i][k] and writes its post-collision
// f*_i to out[i][k] (where the AA pattern puts them in this step: see Lattice). Each location
// is read and written by one node only, so the restrict promise holds between nodes. Local
// restrict arrays let the compiler vectorise the loops.
[[gnu::always_inline]] inline void FluidSolver::pullPointers(const double* __restrict (&in)[d2q9::Q],
                               double* __restrict (&out)[d2q9::Q]) {
  for (int i = 0; i < d2q9::Q; ++i) {
    in[i] = lattice_.incomingBase(i);
    out[i] = lattice_.nextOutgoingBase(i);
  }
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

// Sum of a line's 8 lanes, and sum of l times lane l (horizontal adds in registers: read back
// as scalars, the lanes just stored as a vector would wait on the store).
#if defined(__AVX__)
inline double horizontalSum(__m256d lo, __m256d hi) {
  const __m256d quad = _mm256_add_pd(lo, hi);
  const __m128d pair = _mm_add_pd(_mm256_castpd256_pd128(quad), _mm256_extractf128_pd(quad, 1));
  return _mm_cvtsd_f64(_mm_add_sd(pair, _mm_unpackhi_pd(pair, pair)));
}
#endif
inline double laneSum(const double* __restrict v) {
#if defined(__AVX__)
  return horizontalSum(_mm256_load_pd(v), _mm256_load_pd(v + 4));
#else
  double s = 0.0;
  for (int l = 0; l < kBlock; ++l) s += v[l];
  return s;
#endif
}
inline double laneMoment(const double* __restrict v) {
#if defined(__AVX__)
  return horizontalSum(_mm256_mul_pd(_mm256_set_pd(3.0, 2.0, 1.0, 0.0), _mm256_load_pd(v)),
                       _mm256_mul_pd(_mm256_set_pd(7.0, 6.0, 5.0, 4.0), _mm256_load_pd(v + 4)));
#else
  double s = 0.0;
  for (int l = 0; l < kBlock; ++l) s += l * v[l];
  return s;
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

// The fluid collision without the body force, which the superposition operator's solid term
// takes: f relaxed at the unforced moments, or without a force the forced result itself.
template <class Collision, bool Forced>
[[gnu::always_inline]] inline void relaxUnforced(const Collision& collision,
                                                 const double (&f)[d2q9::Q], const Moments& raw,
                                                 const double (&fluid)[d2q9::Q],
                                                 double (&out)[d2q9::Q]) {
  if constexpr (Forced) {
#pragma GCC unroll 9
    for (int i = 0; i < d2q9::Q; ++i) out[i] = f[i];
    collision.template relax<false>(out, raw, 0.0, 0.0);
  } else {
#pragma GCC unroll 9
    for (int i = 0; i < d2q9::Q; ++i) out[i] = fluid[i];
  }
}

// Eq. 10 on the 8 lanes of a line, B per lane (0: a fluid node, which then leaves exactly as
// from the fluid collision), and the momentum each lane's solid term gives the fluid.
// WithFluid false: every lane has B = 1 under the NT operator, which drops the fluid collision.
// The NT operator in pairs (i, -i): Omega_i = (f_-i - f_i) + (even_s - even_f) + (odd_s + odd_f),
// Omega_-i = -(f_-i - f_i) + (even_s - even_f) - (odd_s + odd_f), with the even and odd parts of
// the equilibria at the solid velocity (s) and the fluid's (f).
// Direct: the lanes are written straight to the lattice (every lane stored), else to the tile.
// Resting: the solid is at rest (a fixed bed), so u_s = 0 on every lane.
template <class Collision, bool Forced, SolidOperator Op, bool WithFluid, bool Direct,
          bool Resting = false>
[[gnu::always_inline]] inline void collideSolidLanes(
    const double* const __restrict* in, double* const __restrict* out, std::ptrdiff_t start,
    const Collision& collision, double fx, double fy, const double* __restrict b,
    const double* __restrict usx, const double* __restrict usy, double (*__restrict tile)[kBlock],
    double* __restrict jxOut, double* __restrict jyOut) {
  using namespace d2q9;
#pragma omp simd
  for (int l = 0; l < kBlock; ++l) {
    double f[Q];
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) f[i] = in[i][start + l];
    const Moments m = moments(f, fx, fy);
    const Moments raw = Forced ? moments(f) : m;
    double fluid[Q];
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) fluid[i] = f[i];
    if constexpr (WithFluid || Op == SolidOperator::Superposition) {
      collision.template relax<Forced>(fluid, m, fx, fy);
    }
    const double bl = WithFluid ? b[l] : 1.0;
    const double sx = Resting ? 0.0 : usx[l], sy = Resting ? 0.0 : usy[l];
    double omega[Q];
    // Momentum of the solid term, sum_i c_i Omega_i, before the factor B.
    double jx = 0.0, jy = 0.0;
    if constexpr (Op == SolidOperator::NobleTorczynski) {
      const double baseF = 1.0 - 1.5 * (raw.ux * raw.ux + raw.uy * raw.uy);
      const double baseS = 1.0 - 1.5 * (sx * sx + sy * sy);
      omega[0] = w[0] * raw.rho * (baseS - baseF);
      constexpr int pairs[4] = {1, 2, 5, 6};
#pragma GCC unroll 4
      for (int p = 0; p < 4; ++p) {
        const int i = pairs[p], o = opposite[i];
        const double wr = w[i] * raw.rho;
        const double cuF = cx[i] * raw.ux + cy[i] * raw.uy, cuS = cx[i] * sx + cy[i] * sy;
        const double even = wr * ((baseS + 4.5 * cuS * cuS) - (baseF + 4.5 * cuF * cuF));
        const double odd = wr * 3.0 * (cuS + cuF);
        const double d = f[o] - f[i];
        omega[i] = d + even + odd;
        omega[o] = -d + even - odd;
        jx += 2.0 * cx[i] * (d + odd);  // (Omega_i - Omega_-i) c_i
        jy += 2.0 * cy[i] * (d + odd);
      }
    } else {
      double fluidRaw[Q];
      relaxUnforced<Collision, Forced>(collision, f, raw, fluid, fluidRaw);
#pragma GCC unroll 9
      for (int i = 0; i < Q; ++i) {
        omega[i] = (fluidRaw[i] - f[i]) + equilibrium(i, raw.rho, sx, sy) -
                   equilibrium(i, raw.rho, raw.ux, raw.uy);
        jx += omega[i] * cx[i];
        jy += omega[i] * cy[i];
      }
    }
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) {
      const double solid = bl * omega[i];
      double post;
      if constexpr (WithFluid || Op == SolidOperator::Superposition) {
        post = fluid[i] + bl * (f[i] - fluid[i]) + solid;
      } else {
        post = f[i] + solid;
      }
      if constexpr (Direct) {
        out[i][start + l] = post;
      } else {
        tile[i][l] = post;
      }
    }
    jxOut[l] = bl * jx;
    jyOut[l] = bl * jy;
  }
}

}  // namespace

// A line with covered cells: the lanes' solid velocities gathered from the solid field, eq. 10
// as one SIMD loop, a masked store, and each covered lane's momentum taken from its disk.
template <class Collision, bool Forced, SolidOperator Op>
void FluidSolver::solidLines(const Collision& collision, std::size_t first, std::size_t last,
                             std::vector<DiskLoad>& loads) {
  const double* __restrict in[d2q9::Q];
  double* __restrict out[d2q9::Q];
  pullPointers(in, out);
  for (std::size_t s = first; s < last; ++s) solidLine<Collision, Forced, Op>(collision, solidLines_[s], in, out, loads);
}

template <class Collision, bool Forced, SolidOperator Op>
inline void FluidSolver::solidLine(const Collision& collision, const SolidLine& line,
                                   const double* const __restrict* in, double* const __restrict* out,
                                   std::vector<DiskLoad>& loads) {
  constexpr int Q = d2q9::Q;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const auto& entries = solids_->entries();
  const auto& disks = solids_->disks();
  alignas(64) double usx[kBlock], usy[kBlock], jx[kBlock], jy[kBlock];
  // Lever arm of lane 0 to the disk (lane l's x arm is rx0 + l: a disk is far smaller than a
  // period, so the lanes of a line share its nearest image).
  double rx0 = 0.0, ry = 0.0;
  if (line.disk >= 0) {
    // One disk: its rigid motion V + omega x r on every lane (fluid lanes have B = 0).
    const Disk& d = disks[std::size_t(line.disk)];
    const auto arm = solids_->leverArm(d, line.x, line.y);
    rx0 = arm[0];
    ry = arm[1];
#pragma omp simd
    for (int l = 0; l < kBlock; ++l) {
      usx[l] = d.vx - d.omega * ry;
      usy[l] = d.vy + d.omega * (rx0 + l);
    }
  } else {
    for (int l = 0; l < kBlock; ++l) {
      const int e = line.entry[l];
      usx[l] = e >= 0 ? entries[std::size_t(e)].ux : 0.0;
      usy[l] = e >= 0 ? entries[std::size_t(e)].uy : 0.0;
    }
  }
  alignas(64) double tile[Q][kBlock];
  const bool whole = line.mask == (1u << kBlock) - 1;
  const bool resting = line.disk >= 0 && disks[std::size_t(line.disk)].vx == 0.0 &&
                       disks[std::size_t(line.disk)].vy == 0.0 &&
                       disks[std::size_t(line.disk)].omega == 0.0;
  if (line.allSolid && whole && resting) {
    collideSolidLanes<Collision, Forced, Op, false, true, true>(in, out, line.start, collision, fx,
                                                               fy, line.b, usx, usy, tile, jx, jy);
  } else if (line.allSolid && whole) {
    collideSolidLanes<Collision, Forced, Op, false, true>(in, out, line.start, collision, fx, fy,
                                                         line.b, usx, usy, tile, jx, jy);
  } else if (whole && resting) {
    collideSolidLanes<Collision, Forced, Op, true, true, true>(in, out, line.start, collision, fx,
                                                              fy, line.b, usx, usy, tile, jx, jy);
  } else if (whole) {
    collideSolidLanes<Collision, Forced, Op, true, true>(in, out, line.start, collision, fx, fy,
                                                        line.b, usx, usy, tile, jx, jy);
  } else {
    // Part of a line: computed into the tile, the row's lanes stored under the mask.
    collideSolidLanes<Collision, Forced, Op, true, false>(in, out, line.start, collision, fx, fy,
                                                         line.b, usx, usy, tile, jx, jy);
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) maskedLine(out[i] + line.start, tile[i], line.mask);
  }
  // Loads: the lanes' momenta (0 on fluid lanes) taken from the disk, with their torque.
  if (line.disk >= 0) {
    // Torque sum_l (rx0 + l) jy_l - ry jx_l = rx0 Jy + sum_l l jy_l - ry Jx.
    const double sfx = laneSum(jx), sfy = laneSum(jy), moment = laneMoment(jy);
    DiskLoad& load = loads[std::size_t(line.disk)];
    load.fx -= sfx;
    load.fy -= sfy;
    load.torque -= rx0 * sfy + moment - ry * sfx;
    return;
  }
  // Several disks: summed in registers over each run of lanes of one disk.
  int disk = -1;
  double sfx = 0.0, sfy = 0.0, storque = 0.0;
  auto flush = [&] {
    if (disk < 0) return;
    DiskLoad& load = loads[std::size_t(disk)];
    load.fx += sfx;
    load.fy += sfy;
    load.torque += storque;
    sfx = sfy = storque = 0.0;
  };
  for (int l = 0; l < kBlock; ++l) {
    const int e = line.entry[l];
    if (e < 0) continue;
    if (entries[std::size_t(e)].disk != disk) {
      flush();
      disk = entries[std::size_t(e)].disk;
      const auto arm = solids_->leverArm(disks[std::size_t(disk)], line.x, line.y);
      rx0 = arm[0];
      ry = arm[1];
    }
    const double rx = rx0 + l;
    sfx -= jx[l];
    sfy -= jy[l];
    storque -= rx * jy[l] - ry * jx[l];
  }
  flush();
}

// A row's fluid lines (8 nodes from a multiple of 8): a run of whole fluid lines as one SIMD
// loop, written straight out; a line with other nodes collided into a small tile and written
// with a masked store (the other lanes are computed and dropped: covered cells or the
// neighbouring row own them). No branch depends on a node's content. The stores are ordinary
// ones: in place, each line written was just read.
template <class Collision, bool Forced>
void FluidSolver::fluidLines(const Collision& collision, std::size_t first, std::size_t last) {
  constexpr int Q = d2q9::Q;
  constexpr unsigned full = (1u << kBlock) - 1;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const double* __restrict in[d2q9::Q];
  double* __restrict out[d2q9::Q];
  pullPointers(in, out);
  for (std::size_t n = first; n < last; ++n) {
    const Line& line = lines_[n];
    if (line.mask == full) {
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
    for (int i = 0; i < Q; ++i) maskedLine(out[i] + line.start, tile[i], line.mask);
  }
}

// One sweep over the rows; in each row the fluid lines, then the lines with covered cells,
// then the cells shared by several disks (eq. 10), so that the lines a row reads are still in
// cache when its covered cells need them. Each thread sums the loads of its rows on the disks; the sums are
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
      fluidLines<Collision, Forced>(collision, rowLines_[y], rowLines_[y + 1]);
      if (!solids_) continue;
      solidLines<Collision, Forced, Op>(collision, rowSolidLines_[y], rowSolidLines_[y + 1], loads);
      for (std::size_t c = rowBoundary_[y]; c < rowBoundary_[y + 1]; ++c) {
        solidCell<Collision, Forced, Op>(collision,
                                         solids_->cells()[std::size_t(boundaryCells_[c])], loads);
      }
    }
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

// One cell shared by several disks: eq. 10 with each disk's share, and the loads on those disks.
template <class Collision, bool Forced, SolidOperator Op>
void FluidSolver::solidCell(const Collision& collision, const SolidField::Cell& cell,
                            std::vector<DiskLoad>& loads) {
  using namespace d2q9;
  const double fx = parameters_.force[0], fy = parameters_.force[1];
  const auto& disks = solids_->disks();
  const auto& entries = solids_->entries();
  const std::ptrdiff_t k = cell.index;
  const double* __restrict in[d2q9::Q];
  double* __restrict out[d2q9::Q];
  pullPointers(in, out);
  double f[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) f[i] = in[i][k];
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
    relaxUnforced<Collision, Forced>(collision, f, raw, fluid, fluidRaw);
  }
  double eqFluid[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) eqFluid[i] = equilibrium(i, raw.rho, raw.ux, raw.uy);
  double post[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) post[i] = f[i] + (1.0 - b) * (fluid[i] - f[i]);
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
    const auto [rx, ry] = solids_->leverArm(disks[entry.disk], cell.x, cell.y);
    DiskLoad& load = loads[entry.disk];
    load.fx -= jx;
    load.fy -= jy;
    load.torque -= rx * jy - ry * jx;
  }
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) out[i][k] = post[i];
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
