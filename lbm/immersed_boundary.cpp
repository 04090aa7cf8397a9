#include "immersed_boundary.h"

#include <immintrin.h>

#include <cmath>
#include <type_traits>

#include "line_kernel.h"

namespace lbdem::lbm {

using detail::kBlock;
namespace {
// The vectors of a line (AVX2: two; AVX-512: one), each marked in build() when it holds fluid
// lanes only or inside lanes only, and collided one by one in collideLine.
constexpr int kChunks = kBlock / detail::kVectorDoubles;
}  // namespace

void ImmersedBoundary::set(const SolidField* solids, const ImmersedBoundaryParameters& parameters) {
  solids_ = solids;
  parameters_ = parameters;
  loads_.clear();
}

void ImmersedBoundary::build(const LatticeLayout& lattice, double tau) {
  tau_ = tau;
  solidLines_.clear();
  boundaryCells_.clear();
  const std::size_t rows = std::size_t(lattice.ny()) + 1;
  rowSolidLines_.assign(rows, 0);
  rowBoundary_.assign(rows, 0);
  if (!solids_) return;
  const auto& cells = solids_->cells();
  const bool nobleTorczynski = parameters_.solidOperator == SolidOperator::NobleTorczynski;
  std::size_t c = 0;
  for (int y = 0; y < lattice.ny(); ++y) {
    rowSolidLines_[y] = solidLines_.size();
    rowBoundary_[y] = boundaryCells_.size();
    const std::ptrdiff_t rowBegin = lattice.index(0, y), rowEnd = rowBegin + lattice.nx();
    // The row's last entry of one disk, and its lane 0's x arm to the disk.
    int lastDisk = -1, lastX = 0;
    double lastArm = 0.0;
    for (std::ptrdiff_t start = rowBegin / kBlock * kBlock; start < rowEnd; start += kBlock) {
      SolidLine line{start, int(start - rowBegin), y, 1, 0u, nobleTorczynski, false, 0, 0, -1, {},
                     {}};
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
          line.b[l] = solidWeight(parameters_.weighting, cell.eps, tau);
          const int disk = solids_->entries()[std::size_t(cell.first)].disk;
          severalDisks = severalDisks || (covered && disk != line.disk);
          line.disk = disk;
          covered = true;
        }
        line.mask |= 1u << l;
        line.allSolid = line.allSolid && line.b[l] == 1.0;
      }
      if (!covered) continue;
      if (severalDisks) line.disk = -1;
      for (int c = 0; c < kChunks; ++c) {
        bool fluid = true, inside = nobleTorczynski;
        for (int l = c * detail::kVectorDoubles; l < (c + 1) * detail::kVectorDoubles; ++l) {
          fluid = fluid && line.b[l] == 0.0;
          inside = inside && line.b[l] == 1.0;
        }
        line.fluidChunks |= (fluid ? 1u : 0u) << c;
        line.insideChunks |= (inside ? 1u : 0u) << c;
      }
      const auto inside = [](const SolidLine& l) {
        return l.allSolid && l.mask == detail::kFullLine && l.disk >= 0;
      };
      if (inside(line) && solidLines_.size() > rowSolidLines_[y] && inside(solidLines_.back()) &&
          solidLines_.back().disk == line.disk &&
          solidLines_.back().start + kBlock * solidLines_.back().count == start) {
        ++solidLines_.back().count;
        continue;
      }
      if (line.disk >= 0) {
        // The same disk as the row's last entry of one disk, and its same image (not the lanes
        // of a disk across the period at the row's two ends).
        const Disk& d = solids_->disks()[std::size_t(line.disk)];
        const double arm = solids_->leverArm(d, line.x, y)[0];
        line.continues =
            lastDisk == line.disk && std::abs(arm - (lastArm + (line.x - lastX))) < 0.5;
        lastDisk = line.disk;
        lastX = line.x;
        lastArm = arm;
      }
      solidLines_.push_back(line);
    }
  }
  rowSolidLines_[lattice.ny()] = solidLines_.size();
  rowBoundary_[lattice.ny()] = boundaryCells_.size();
}

namespace {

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

// What the lanes of a call to collideSolidLanes hold: B per lane (Blend); B = 1 under the NT
// operator on every lane, which drops the fluid collision (Inside); B = 0 on every lane, which
// drops the solid term (Fluid). Each lane's arithmetic is that of Blend at its B, to the bit:
// at B = 0, fluid + 0 (covered - fluid) is fluid; at B = 1, covered - fluid is exact (the two
// lie within a factor 2 of each other, Sterbenz), so fluid + (covered - fluid) is covered.
enum class LaneKind { Blend, Inside, Fluid };
template <LaneKind K>
using KindTag = std::integral_constant<LaneKind, K>;

// Eq. 10 on the lanes of a line, B per lane (0: a fluid node, which then leaves exactly as
// from the fluid collision), and the momentum each lane's solid term gives the fluid.
// Eq. 10 as post = fluid + B (covered - fluid), covered = f + Omega^s the result at B = 1. The NT
// operator in pairs (i, -i): Omega_i = (f_-i - f_i) + (even_s - even_f) + (odd_s + odd_f),
// Omega_-i = -(f_-i - f_i) + (even_s - even_f) - (odd_s + odd_f), with the even and odd parts of
// the equilibria at the solid velocity (s) and the fluid's (f), so covered_i = f_-i + even + odd
// and covered_-i = f_i + even - odd.
// Direct: the lanes are written straight to the lattice (every lane stored), else to the tile.
// Resting: the solid is at rest (a fixed bed), so u_s = 0 on every lane.
// The lanes' momenta are added to jx and jy, and n times their y components to jyRun (line n of
// the row's lines of one disk: the torque's lever arm grows by kBlock per line).
// Lanes: how many lanes from `start` (a line, or one vector of it: the chunks of collideLine).
// S: the populations' storage (BasicLattice), widened to double on loading.
template <class Collision, bool Forced, SolidOperator Op, LaneKind Kind, bool Direct,
          bool Resting = false, int Lanes = kBlock, class S>
[[gnu::always_inline]] inline void collideSolidLanes(
    S* const __restrict* pops, std::ptrdiff_t start, const Collision& collision, double fx,
    double fy, const double* __restrict b, const double* __restrict usx,
    const double* __restrict usy, S (*__restrict tile)[kBlock], double* __restrict jxOut,
    double* __restrict jyOut, double* __restrict jyRun, double n) {
  using namespace d2q9;
  constexpr bool WithFluid = Kind != LaneKind::Inside;
#pragma omp simd
  for (int l = 0; l < Lanes; ++l) {
    double f[Q];
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) f[i] = lbm::detail::widen(pops[i][start + l], w[i]);
    constexpr EquilibriumModel E = Collision::kEquilibrium;
    const Moments m = moments<E>(f, fx, fy);
    const Moments raw = Forced ? moments<E>(f) : m;
    double fluid[Q];
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) fluid[i] = f[i];
    if constexpr (WithFluid || Op == SolidOperator::Superposition) {
      collision.template relax<Forced>(fluid, m, fx, fy);
    }
    if constexpr (Kind == LaneKind::Fluid) {
      // B = 0 on every lane: the fluid line's update, no solid term and no load.
#pragma GCC unroll 9
      for (int i = 0; i < Q; ++i) {
        if constexpr (Direct) {
          pops[opposite[i]][start + l] = lbm::detail::narrow<S>(fluid[i], w[i]);
        } else {
          tile[i][l] = lbm::detail::narrow<S>(fluid[i], w[i]);
        }
      }
      continue;
    }
    const double bl = WithFluid ? b[l] : 1.0;
    const double sx = Resting ? 0.0 : usx[l], sy = Resting ? 0.0 : usy[l];
    double covered[Q];
    // Momentum of the solid term, sum_i c_i Omega_i, before the factor B.
    double jx = 0.0, jy = 0.0;
    if constexpr (Op == SolidOperator::NobleTorczynski) {
      const double baseF = 1.0 - 1.5 * (raw.ux * raw.ux + raw.uy * raw.uy);
      const double baseS = 1.0 - 1.5 * (sx * sx + sy * sy);
      const double rho = momentumDensity<E>(raw.rho);
      covered[0] = f[0] + w[0] * rho * (baseS - baseF);
      constexpr int pairs[4] = {1, 2, 5, 6};
#pragma GCC unroll 4
      for (int p = 0; p < 4; ++p) {
        const int i = pairs[p], o = opposite[i];
        const double wr = w[i] * rho;
        const double cuF = velocityDot<D2Q9, double>(i, {raw.ux, raw.uy});
        const double cuS = velocityDot<D2Q9, double>(i, {sx, sy});
        const double even = wr * ((baseS + 4.5 * cuS * cuS) - (baseF + 4.5 * cuF * cuF));
        const double odd = wr * 3.0 * (cuS + cuF);
        covered[i] = f[o] + (even + odd);
        covered[o] = f[i] + (even - odd);
        const double d = f[o] - f[i];
        // (Omega_i - Omega_-i) c_i, its components -1, 0 or 1 (see velocityDot)
        const double pairMomentum = 2.0 * (d + odd);
        if (cx[i] != 0) jx += cx[i] > 0 ? pairMomentum : -pairMomentum;
        if (cy[i] != 0) jy += cy[i] > 0 ? pairMomentum : -pairMomentum;
      }
    } else {
      double fluidRaw[Q];
      relaxUnforced<Collision, Forced>(collision, f, raw, fluid, fluidRaw);
#pragma GCC unroll 9
      for (int i = 0; i < Q; ++i) {
        const double omega = (fluidRaw[i] - f[i]) + equilibrium<E>(i, raw.rho, sx, sy) -
                             equilibrium<E>(i, raw.rho, raw.ux, raw.uy);
        covered[i] = f[i] + omega;
        if (cx[i] != 0) jx += cx[i] > 0 ? omega : -omega;
        if (cy[i] != 0) jy += cy[i] > 0 ? omega : -omega;
      }
    }
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) {
      double post;
      if constexpr (WithFluid || Op == SolidOperator::Superposition) {
        post = fluid[i] + bl * (covered[i] - fluid[i]);
      } else {
        post = covered[i];
      }
      if constexpr (Direct) {
        pops[opposite[i]][start + l] = lbm::detail::narrow<S>(post, w[i]);
      } else {
        tile[i][l] = lbm::detail::narrow<S>(post, w[i]);
      }
    }
    jxOut[l] += bl * jx;
    jyOut[l] += bl * jy;
    jyRun[l] += n * (bl * jy);
  }
}

}  // namespace

// Inline: collideLine, below, is its only caller.
inline void ImmersedBoundary::beginDisk(DiskLanes& lanes, const SolidLine& line,
                                        LoadAccumulator& loads) const {
  endDisk(lanes, loads);
  const Disk& d = solids_->disks()[std::size_t(line.disk)];
  const auto arm = solids_->leverArm(d, line.x, line.y);
  lanes.disk = line.disk;
  lanes.start = line.start;
  lanes.rx0 = arm[0];
  lanes.ry = arm[1];
  lanes.resting = d.vx == 0.0 && d.vy == 0.0 && d.omega == 0.0;
  for (int l = 0; l < kBlock; ++l) lanes.jx[l] = lanes.jy[l] = lanes.jyRun[l] = 0.0;
}

void ImmersedBoundary::endDisk(DiskLanes& lanes, LoadAccumulator& loads) const {
  if (lanes.disk < 0) return;
  // Torque sum_n,l (rx0 + kBlock n + l) jy_nl - ry jx_nl
  //      = rx0 Jy + sum_l l (sum_n jy_nl) + kBlock sum_l (sum_n n jy_nl) - ry Jx.
  const double sfx = laneSum(lanes.jx), sfy = laneSum(lanes.jy);
  const double moment = laneMoment(lanes.jy) + double(kBlock) * laneSum(lanes.jyRun);
  DiskLoad& load = loads[std::size_t(lanes.disk)];
  load.fx -= sfx;
  load.fy -= sfy;
  load.torque -= lanes.rx0 * sfy + moment - lanes.ry * sfx;
  lanes.disk = -1;
}

// A line with covered cells (or a run of lines inside one disk): the lanes' solid velocities
// from the disk's rigid motion or the solid field, eq. 10 as one SIMD loop per line, a masked
// store where the line is not whole, and the covered lanes' momenta added to the row's sums for
// their disk (one disk) or taken from their disks (several).
template <class Collision, bool Forced, SolidOperator Op, class S>
void ImmersedBoundary::collideLine(const Collision& given, const SolidLine& line,
                                   S* const __restrict* pops, double fx, double fy,
                                   DiskLanes& lanes, LoadAccumulator& loads) const {
  constexpr int Q = d2q9::Q;
  const Collision collision = given;  // a copy of the operator (line_kernel.h)
  const auto& entries = solids_->entries();
  const auto& disks = solids_->disks();
  alignas(64) double usx[kBlock], usy[kBlock];
  // A line of several disks: its own sums (zeroed below), taken from each lane's disk after.
  alignas(64) double jx[kBlock], jy[kBlock], jyRun[kBlock];
  const bool one = line.disk >= 0;
  if (one && !line.continues) beginDisk(lanes, line, loads);
  if (!one) {
    for (int l = 0; l < kBlock; ++l) {
      jx[l] = jy[l] = jyRun[l] = 0.0;
      const int e = line.entry[l];
      usx[l] = e >= 0 ? entries[std::size_t(e)].ux : 0.0;
      usy[l] = e >= 0 ? entries[std::size_t(e)].uy : 0.0;
    }
  }
  // Line n counts from the first of the row's lines of this disk, whose lane 0 has the arm
  // (rx0, ry): lane l of line n has the x arm rx0 + kBlock n + l (build() ends the group where
  // the nearest image changes).
  const std::ptrdiff_t first = one ? (line.start - lanes.start) / kBlock : 0;
  double* const sumX = one ? lanes.jx : jx;
  double* const sumY = one ? lanes.jy : jy;
  double* const sumRun = one ? lanes.jyRun : jyRun;
  alignas(64) S tile[Q][kBlock];
  // Line n of the entry, with the variant of collideSolidLanes given by the flags' types.
  // Inlined by force: the AVX-512 build called the five variants out of line, its captures
  // read through memory (the 600 x 200 bed 7 % slower than with the lines one call each).
  const auto collideLines = [&](auto kind, auto direct, auto rest) __attribute__((always_inline)) {
    constexpr LaneKind Kind = decltype(kind)::value;
    constexpr bool Direct = decltype(direct)::value, Resting = decltype(rest)::value;
    for (int k = 0; k < line.count; ++k) {
      const std::ptrdiff_t start = line.start + std::ptrdiff_t(kBlock) * k;
      const double n = double(first + k);
      detail::prefetchStreams<Q>(pops, start);
      if (!Resting && one) {
        // One disk: its rigid motion V + omega x r on every lane (fluid lanes have B = 0).
        const Disk& d = disks[std::size_t(line.disk)];
        const double x0 = lanes.rx0 + double(kBlock) * n;
#pragma omp simd
        for (int l = 0; l < kBlock; ++l) {
          usx[l] = d.vx - d.omega * lanes.ry;
          usy[l] = d.vy + d.omega * (x0 + l);
        }
      }
      if constexpr (kChunks == 1 || Kind != LaneKind::Blend || !Direct) {
        collideSolidLanes<Collision, Forced, Op, Kind, Direct, Resting>(
            pops, start, collision, fx, fy, line.b, usx, usy, tile, sumX, sumY, sumRun, n);
      } else {
        // A whole line of mixed lanes, vector by vector (AVX2: two per line): a vector of fluid
        // lanes or of inside lanes skips the other's half of the work.
        const auto chunk = [&](int c, auto chunkKind) __attribute__((always_inline)) {
          constexpr int V = detail::kVectorDoubles;
          collideSolidLanes<Collision, Forced, Op, decltype(chunkKind)::value, true, Resting, V>(
              pops, start + c * V, collision, fx, fy, line.b + c * V, usx + c * V, usy + c * V,
              tile, sumX + c * V, sumY + c * V, sumRun + c * V, n);
        };
        for (int c = 0; c < kChunks; ++c) {
          if (line.fluidChunks >> c & 1u) {
            chunk(c, KindTag<LaneKind::Fluid>{});
          } else if (line.insideChunks >> c & 1u) {
            chunk(c, KindTag<LaneKind::Inside>{});
          } else {
            chunk(c, KindTag<LaneKind::Blend>{});
          }
        }
      }
    }
  };
  using Yes = std::true_type;
  using No = std::false_type;
  constexpr KindTag<LaneKind::Blend> blend;
  constexpr KindTag<LaneKind::Inside> inside;
  const bool whole = line.mask == detail::kFullLine;
  const bool resting = one && lanes.resting;
  if (line.allSolid && whole && resting) {
    collideLines(inside, Yes{}, Yes{});
  } else if (line.allSolid && whole) {
    collideLines(inside, Yes{}, No{});
  } else if (whole && resting) {
    collideLines(blend, Yes{}, Yes{});
  } else if (whole) {
    collideLines(blend, Yes{}, No{});
  } else {
    // Part of a line: computed into the tile, the row's lanes stored under the mask.
    collideLines(blend, No{}, No{});
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i)
      detail::maskedLine(pops[d2q9::opposite[i]] + line.start, tile[i], line.mask);
  }
  if (one) return;
  // Several disks: summed in registers over each run of lanes of one disk.
  int disk = -1;
  double sfx = 0.0, sfy = 0.0, storque = 0.0, rx0 = 0.0, ry = 0.0;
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

// One cell shared by several disks: eq. 10 with each disk's share, and the loads on those disks.
template <class Collision, bool Forced, SolidOperator Op, class S>
void ImmersedBoundary::collideSharedCell(const Collision& given, const SolidField::Cell& cell,
                                         S* const __restrict* pops, double fx, double fy,
                                         LoadAccumulator& loads) const {
  using namespace d2q9;
  const Collision collision = given;  // a copy of the operator (line_kernel.h)
  const auto& disks = solids_->disks();
  const auto& entries = solids_->entries();
  const std::ptrdiff_t k = cell.index;
  double f[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) f[i] = lbm::detail::widen(pops[i][k], w[i]);
  // The fluid part carries the body force (Guo, with its half-force shift of u); the solid
  // term uses the unforced velocity j / rho, so that a fully covered cell leaves with exactly
  // the solid's momentum rho V_s and the body force acts on the fluid fraction (1 - B) only.
  constexpr EquilibriumModel E = Collision::kEquilibrium;
  const Moments m = moments<E>(f, fx, fy);
  const Moments raw = Forced ? moments<E>(f) : m;
  const double b = solidWeight(parameters_.weighting, cell.eps, tau_);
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
  for (int i = 0; i < Q; ++i) eqFluid[i] = equilibrium<E>(i, raw.rho, raw.ux, raw.uy);
  double post[Q];
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) post[i] = f[i] + (1.0 - b) * (fluid[i] - f[i]);
  for (int e = cell.first; e < cell.first + cell.count; ++e) {
    const SolidField::Entry& entry = entries[e];
    const double bp = b * entry.eps / cell.eps;
    double jx = 0.0, jy = 0.0;
#pragma GCC unroll 9
    for (int i = 0; i < Q; ++i) {
      const double eqSolid = equilibrium<E>(i, raw.rho, entry.ux, entry.uy);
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
    const auto arm = solids_->leverArm(disks[entry.disk], cell.x, cell.y);
    const double rx = arm[0], ry = arm[1];
    DiskLoad& load = loads[entry.disk];
    load.fx -= jx;
    load.fy -= jy;
    load.torque -= rx * jy - ry * jx;
  }
#pragma GCC unroll 9
  for (int i = 0; i < Q; ++i) pops[opposite[i]][k] = lbm::detail::narrow<S>(post[i], w[i]);
}

// Every collision operator and equilibrium, forced or not, with both solid operators.
#define LBDEM_COLLIDE_ROW_S(C, FORCED, OP, S)                                                    \
  template void ImmersedBoundary::collideLine<C, FORCED, SolidOperator::OP, S>(                  \
      const C&, const SolidLine&, S* const __restrict*, double, double, DiskLanes&,              \
      LoadAccumulator&) const;                                                                   \
  template void ImmersedBoundary::collideSharedCell<C, FORCED, SolidOperator::OP, S>(            \
      const C&, const SolidField::Cell&, S* const __restrict*, double, double, LoadAccumulator&) \
      const;
#define LBDEM_COLLIDE_ROW(C, FORCED, OP)     \
  LBDEM_COLLIDE_ROW_S(C, FORCED, OP, double) \
  LBDEM_COLLIDE_ROW_S(C, FORCED, OP, float)
#define LBDEM_COLLIDE_ROWS(C)                  \
  LBDEM_COLLIDE_ROW(C, false, NobleTorczynski) \
  LBDEM_COLLIDE_ROW(C, true, NobleTorczynski)  \
  LBDEM_COLLIDE_ROW(C, false, Superposition)   \
  LBDEM_COLLIDE_ROW(C, true, Superposition)
LBDEM_COLLIDE_ROWS(Bgk<EquilibriumModel::Compressible>)
LBDEM_COLLIDE_ROWS(Bgk<EquilibriumModel::Incompressible>)
LBDEM_COLLIDE_ROWS(Trt<EquilibriumModel::Compressible>)
LBDEM_COLLIDE_ROWS(Trt<EquilibriumModel::Incompressible>)
#undef LBDEM_COLLIDE_ROWS
#undef LBDEM_COLLIDE_ROW
#undef LBDEM_COLLIDE_ROW_S

}  // namespace lbdem::lbm
