#pragma once
// The immersed moving boundary (eq. 10 and 11, immersed_boundary.h) for any descriptor: what
// the 3D lattice uses for spheres. The 2D update keeps ImmersedBoundary, its hand-written form
// for D2Q9, whose results the 2D suite was verified with; on D2Q9 this class computes the same
// collision (tests/lbm/test_cell_boundary.cpp compares the two to round-off).
//
// Structure as in 2D: per row, the cache lines (kBlock nodes) that hold cells covered by one
// particle each are claimed whole from the fluid lines and collide here as vector values
// (solid_collision.h with B per lane: 0 on the line's fluid lanes, which then leave exactly as
// from the fluid collision), interleaved with the row's fluid lines in address order; the
// solid velocities of a line's particles are computed as vectors from their rigid motion and
// their loads summed over the line's lanes, so no lane is visited on its own. The cells shared
// by several particles are claimed one by one and collide cell by cell, eq. 10 with each
// particle's share B_p = B eps_p / eps. The momentum of each solid term is taken from its
// particle with the torque r x j.

#include <array>
#include <cstddef>
#include <vector>

#include "collision.h"
#include "immersed_boundary.h"
#include "lattice.h"
#include "line_kernel.h"
#include "particle_loads.h"
#include "solid_collision.h"
#include "solid_field.h"

namespace lbdem::lbm {

template <class L>
class CellBoundary {
 public:
  static constexpr int Q = L::Q;
  using Force = std::array<double, L::D>;

  void set(const SolidField* solids, const ImmersedBoundaryParameters& parameters) {
    solids_ = solids;
    parameters_ = parameters;
    loads_.clear();
  }
  bool active() const { return solids_ != nullptr; }
  const ImmersedBoundaryParameters& parameters() const { return parameters_; }
  long version() const { return solids_ ? solids_->version() : 0; }

  // Per row of the lattice: its lines with cells covered by one particle each (B per lane) and
  // its cells shared by several, from the field as it is now.
  void build(const LatticeLayout& lattice, double tau) {
    const int rows = lattice.rows();
    lines_.clear();
    shared_.clear();
    rowLines_.assign(std::size_t(rows) + 1, 0);
    rowShared_.assign(std::size_t(rows) + 1, 0);
    if (!solids_) return;
    const auto& cells = solids_->cells();
    const bool nobleTorczynski = parameters_.solidOperator == SolidOperator::NobleTorczynski;
    std::size_t c = 0;
    for (int r = 0; r < rows; ++r) {
      rowLines_[std::size_t(r)] = lines_.size();
      rowShared_[std::size_t(r)] = shared_.size();
      const std::ptrdiff_t rowBegin = lattice.rowStart(r), rowEnd = rowBegin + lattice.nx();
      const int y = r % lattice.ny(), z = r / lattice.ny();
      for (std::ptrdiff_t start = rowBegin / kBlock * kBlock; start < rowEnd; start += kBlock) {
        if (c == cells.size() || cells[c].index >= start + kBlock) continue;  // fluid only
        SolidLine line{};
        line.start = start;
        line.x = int(start - rowBegin);
        line.y = y;
        line.z = z;
        line.allSolid = nobleTorczynski;
        line.count = 0;
        for (int l = 0; l < kBlock; ++l) {
          line.slot[l] = -1.0;
          line.b[l] = 0.0;
          const std::ptrdiff_t k = start + l;
          if (k < rowBegin || k >= rowEnd) continue;
          if (c < cells.size() && cells[c].index == k) {
            const SolidField::Cell& cell = cells[c];
            if (cell.count > 1) {
              shared_.push_back({cell, solidWeight(parameters_.weighting, cell.eps, tau)});
              ++c;
              continue;
            }
            line.b[l] = solidWeight(parameters_.weighting, cell.eps, tau);
            const int particle = solids_->entries()[std::size_t(cell.first)].disk;
            int slot = 0;
            while (slot < line.count && line.particle[slot] != particle) ++slot;
            if (slot == line.count) line.particle[line.count++] = particle;
            line.slot[l] = slot;
            ++c;
          }
          line.mask |= 1u << l;
          line.allSolid = line.allSolid && line.b[l] == 1.0;
        }
        if (line.count > 0) lines_.push_back(line);
      }
    }
    rowLines_[std::size_t(rows)] = lines_.size();
    rowShared_[std::size_t(rows)] = shared_.size();
  }

  // Walks row r's cache lines in increasing start: lanes(start) is the mask of the lanes of the
  // line from `start` that collideRow() writes (all of a line with covered cells, the shared
  // cells in another).
  class RowClaims {
   public:
    unsigned lanes(std::ptrdiff_t start) {
      while (line_ != lineEnd_ && line_->start < start) ++line_;
      while (shared_ != sharedEnd_ && shared_->cell.index < start) ++shared_;
      if (line_ != lineEnd_ && line_->start == start) return detail::kFullLine;
      unsigned mask = 0;
      for (; shared_ != sharedEnd_ && shared_->cell.index < start + kBlock; ++shared_)
        mask |= 1u << (shared_->cell.index - start);
      return mask;
    }

   private:
    friend class CellBoundary;
    const typename CellBoundary::SolidLine *line_ = nullptr, *lineEnd_ = nullptr;
    const typename CellBoundary::SharedCell *shared_ = nullptr, *sharedEnd_ = nullptr;
  };
  RowClaims rowClaims(int r) const {
    RowClaims claims;
    if (!solids_) return claims;
    claims.line_ = lines_.data() + rowLines_[std::size_t(r)];
    claims.lineEnd_ = lines_.data() + rowLines_[std::size_t(r) + 1];
    claims.shared_ = shared_.data() + rowShared_[std::size_t(r)];
    claims.sharedEnd_ = shared_.data() + rowShared_[std::size_t(r) + 1];
    return claims;
  }

  // Eq. 10 on row r in address order: its lines with covered cells here, and before each of
  // them fluid(start), which collides the row's fluid lines that begin before `start`
  // (fluid(end of the row) after the last); then the row's shared cells. Their solid terms'
  // momentum is taken from the particles into `loads`. Every line here prefetches the lattice
  // ahead, as the fluid lines do (detail::prefetchStreams), so that the row is one stream.
  template <class Collision, bool Forced, SolidOperator Op, class S, class Fluid>
  void collideRow(const Collision& collision, BasicLattice<L, S>& lattice, int r,
                  const Force& force, LoadAccumulator& loads, Fluid&& fluid) const {
    S* __restrict pops[Q];
    detail::streamPointers(lattice, pops);
    const std::size_t first = rowLines_[std::size_t(r)], last = rowLines_[std::size_t(r) + 1];
    for (std::size_t n = first; n < last; ++n) {
      const SolidLine& line = lines_[n];
      if (n + detail::kPrefetchEntries < last)
        detail::prefetchEntry(lines_[n + detail::kPrefetchEntries]);
      fluid(line.start);
      detail::prefetchStreams<Q>(pops, line.start);
      // One particle (most lines): its load sums stay in registers.
      if (line.count == 1) {
        if (line.allSolid) {
          collideLine<Collision, Forced, Op, false, 1>(collision, line, pops, force, loads);
        } else {
          collideLine<Collision, Forced, Op, true, 1>(collision, line, pops, force, loads);
        }
      } else if (line.allSolid) {
        collideLine<Collision, Forced, Op, false>(collision, line, pops, force, loads);
      } else {
        collideLine<Collision, Forced, Op, true>(collision, line, pops, force, loads);
      }
    }
    fluid(lattice.rowStart(r) + lattice.nx());
    const std::size_t sharedEnd = rowShared_[std::size_t(r) + 1];
    for (std::size_t c = rowShared_[std::size_t(r)]; c < sharedEnd; ++c) {
      // The next shared cell's entries (few and scattered: not in cache).
      if (c + 1 < sharedEnd)
        __builtin_prefetch(&solids_->entries()[std::size_t(shared_[c + 1].cell.first)], 0, 3);
      collideCell<Collision, Forced, Op>(collision, shared_[c], pops, force, loads);
    }
  }

  // The memory of the lists the update walks (built by build()), in bytes.
  std::size_t listBytes() const {
    return lines_.capacity() * sizeof(SolidLine) + shared_.capacity() * sizeof(SharedCell) +
           (rowLines_.capacity() + rowShared_.capacity()) * sizeof(std::size_t);
  }

  // The same without fluid lines (the tests' use).
  template <class Collision, bool Forced, SolidOperator Op, class S>
  void collideRow(const Collision& collision, BasicLattice<L, S>& lattice, int r,
                  const Force& force, LoadAccumulator& loads) const {
    collideRow<Collision, Forced, Op>(collision, lattice, r, force, loads, [](std::ptrdiff_t) {});
  }

  void prepareLoads(int maxThreads, int rows) { loads_.prepare(maxThreads, rows, count()); }
  LoadAccumulator& threadLoads(int thread) { return loads_.thread(thread); }
  void endBand(int thread, int band) { loads_.endBand(thread, band); }
  void sumLoads() { loads_.sum(); }
  const std::vector<DiskLoad>& loads() const { return loads_.loads(); }

 private:
  static constexpr int kBlock = detail::kBlock;
  using NodeVector = detail::NodeVector;
  std::size_t count() const { return solids_ ? solids_->disks().size() : 0; }

  // A cache line of a row with cells covered by one particle each, and the row's fluid nodes in
  // it (B = 0): the particles of its covered lanes (count of them) and each lane's slot in that
  // list (-1 on a fluid lane). mask: the lanes written (the row's, less its shared cells).
  // allSolid: every written lane has B = 1 under the NT operator.
  struct SolidLine {
    std::ptrdiff_t start;
    int x, y, z;  // local coordinates of lane 0
    unsigned mask;
    bool allSolid;
    int count;
    int particle[kBlock];
    alignas(64) double slot[kBlock];
    alignas(64) double b[kBlock];
  };
  // A cell shared by several particles (a copy of the field's cell, read with the row, not
  // from the field's list) and its B.
  struct SharedCell {
    SolidField::Cell cell;
    double b;
  };

  // Eq. 10 on a line, with its particles' rigid velocities V + omega x r (r = r_0 + l x along
  // the line, r_0 lane 0's arm to the particle's nearest image) computed as vectors and put on
  // their lanes, and each particle's load from the line's sums over its lanes,
  // F = -sum_l j_l and T = -(r_0 x sum_l j_l + x x sum_l l j_l) (fluid lanes have B = 0 and give
  // j = 0). No lane is visited one by one.
  template <class Collision, bool Forced, SolidOperator Op, bool WithFluid, int Count = 0, class S>
  void collideLine(const Collision& collision, const SolidLine& line, S* const __restrict* pops,
                   const Force& force, LoadAccumulator& loads) const {
    const auto& particles = solids_->disks();
    const int count = Count > 0 ? Count : line.count;
    std::array<double, 3> arm[kBlock];
    bool resting = true;
    for (int k = 0; k < count; ++k) {
      const Disk& p = particles[std::size_t(line.particle[k])];
      arm[k] = solids_->leverArm(p, line.x, line.y, line.z);
      resting = resting && p.vx == 0.0 && p.vy == 0.0 && p.vz == 0.0 && p.omega == 0.0 &&
                p.omegaX == 0.0 && p.omegaY == 0.0;
    }
    NodeVector lane;
    for (int l = 0; l < detail::kVectorDoubles; ++l) lane[l] = l;
    std::array<NodeVector, L::D> sum[kBlock], moment[kBlock];
    for (int k = 0; k < count; ++k) {
      for (int d = 0; d < L::D; ++d) sum[k][d] = moment[k][d] = NodeVector{};
    }
    const auto momentum = [&](int h, const std::array<NodeVector, L::D>& jv) {
      const NodeVector slot = detail::loadNodes(line.slot + h);
      for (int k = 0; k < count; ++k) {
        for (int d = 0; d < L::D; ++d) {
          const NodeVector jk = count == 1 ? jv[d] : (slot == double(k) ? jv[d] : NodeVector{});
          sum[k][d] += jk;
          moment[k][d] += (lane + h) * jk;
        }
      }
    };
    if (resting) {
      // Particles at rest (a fixed bed): u_s = 0, and the solid equilibria's velocity terms
      // drop out at compile time.
      collideLanes<Collision, Forced, Op, WithFluid>(
          collision, line, pops, force,
          [](int, std::array<NodeVector, L::D>& u) {
            for (int d = 0; d < L::D; ++d) u[d] = NodeVector{};
          },
          momentum);
    } else {
      const auto solid = [&](int h, std::array<NodeVector, L::D>& u) {
        const NodeVector slot = detail::loadNodes(line.slot + h);
        for (int k = 0; k < count; ++k) {
          const Disk& p = particles[std::size_t(line.particle[k])];
          const NodeVector rx = (arm[k][0] + h) + lane;
          const double ry = arm[k][1], rz = arm[k][2];
          std::array<NodeVector, L::D> uk;
          if constexpr (L::D == 3) {
            uk[0] = NodeVector{} + (p.vx + (p.omegaY * rz - p.omega * ry));
            uk[1] = p.vy + (p.omega * rx - p.omegaX * rz);
            uk[2] = p.vz + (p.omegaX * ry - p.omegaY * rx);
          } else {
            uk[0] = NodeVector{} + (p.vx - p.omega * ry);
            uk[1] = p.vy + p.omega * rx;
          }
          for (int d = 0; d < L::D; ++d) u[d] = k == 0 ? uk[d] : (slot == double(k) ? uk[d] : u[d]);
        }
      };
      collideLanes<Collision, Forced, Op, WithFluid>(collision, line, pops, force, solid, momentum);
    }
    for (int k = 0; k < count; ++k) {
      std::array<double, 3> j{0.0, 0.0, 0.0}, lj{0.0, 0.0, 0.0};
      for (int d = 0; d < L::D; ++d) {
        for (int l = 0; l < detail::kVectorDoubles; ++l) {
          j[d] += sum[k][d][l];
          lj[d] += moment[k][d][l];
        }
      }
      const std::array<double, 3>& r = arm[k];
      DiskLoad& load = loads[std::size_t(line.particle[k])];
      load.fx -= j[0];
      load.fy -= j[1];
      load.torque -= (r[0] * j[1] + lj[1]) - r[1] * j[0];
      if constexpr (L::D == 3) {
        load.fz -= j[2];
        load.torqueX -= r[1] * j[2] - r[2] * j[1];
        load.torqueY -= r[2] * j[0] - (r[0] * j[2] + lj[2]);
      }
    }
  }

  // Eq. 10 on the line's lanes as vector values: solid(h, u) gives the solid velocity of the
  // lanes from h, momentum(h, j) takes their solid terms' momentum.
  template <class Collision, bool Forced, SolidOperator Op, bool WithFluid, class S, class Solid,
            class Momentum>
  [[gnu::always_inline]] inline void collideLanes(const Collision& collision, const SolidLine& line,
                                                  S* const __restrict* pops, const Force& force,
                                                  Solid&& solid, Momentum&& momentum) const {
    const bool whole = line.mask == detail::kFullLine;
    alignas(64) S tile[Q][kBlock];
    for (int h = 0; h < kBlock; h += detail::kVectorDoubles) {
      NodeVector f[Q];
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i) f[i] = detail::loadStored(pops[i] + line.start + h);
      std::array<NodeVector, L::D> uSolid{}, jv;
      solid(h, uSolid);
      const NodeVector b = detail::loadNodes(line.b + h);
      // The stored values as they are: in single precision the deviations f_i - w_i.
      constexpr bool shifted = BasicLattice<L, S>::kShifted;
      collideSolid<L, Collision, Forced, Op, WithFluid, NodeVector, shifted>(collision, f, b,
                                                                             uSolid, force, jv);
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i)
        detail::storeStored(whole ? pops[L::opposite[i]] + line.start + h : tile[i] + h, f[i]);
      momentum(h, jv);
    }
    if (!whole) {
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i)
        detail::maskedLine(pops[L::opposite[i]] + line.start, tile[i], line.mask);
    }
  }

  template <class Collision, bool Forced, SolidOperator Op, class S>
  void collideCell(const Collision& collision, const SharedCell& shared, S* const __restrict* pops,
                   const Force& force, LoadAccumulator& loads) const {
    const SolidField::Cell& cell = shared.cell;
    const auto& entries = solids_->entries();
    const auto& particles = solids_->disks();
    const std::ptrdiff_t k = cell.index;
    double f[Q];
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) f[i] = detail::widen(pops[i][k], L::w[i]);
    // The fluid part is shared by the cell's particles (its collision skipped where B = 1 under
    // the NT operator); each particle's share B_p = B eps_p / eps of its solid term is added.
    const double b = shared.b;
    FluidSide<L, double> s;
    fluidSide<L, Collision, Forced, Op>(collision, f, force, b < 1.0, s);
    double post[Q];
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) post[i] = f[i] + (1.0 - b) * (s.fluid[i] - f[i]);
    for (int e = cell.first; e < cell.first + cell.count; ++e) {
      const SolidField::Entry& entry = entries[std::size_t(e)];
      const double bp = b * entry.eps / cell.eps;
      double omega[Q];
      std::array<double, L::D> j{};
      solidTerm<L, Collision::kEquilibrium, Op>(f, s, solidVelocity(entry), bp, omega, j);
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i) post[i] += bp * omega[i];
      const Disk& particle = particles[std::size_t(entry.disk)];
      const std::array<double, 3> arm = solids_->leverArm(particle, cell.x, cell.y, cell.z);
      DiskLoad& load = loads[std::size_t(entry.disk)];
      load.fx -= j[0];
      load.fy -= j[1];
      load.torque -= arm[0] * j[1] - arm[1] * j[0];
      if constexpr (L::D == 3) {
        load.fz -= j[2];
        load.torqueX -= arm[1] * j[2] - arm[2] * j[1];
        load.torqueY -= arm[2] * j[0] - arm[0] * j[2];
      }
    }
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) pops[L::opposite[i]][k] = detail::narrow<S>(post[i], L::w[i]);
  }

  static std::array<double, L::D> solidVelocity(const SolidField::Entry& e) {
    if constexpr (L::D == 3) {
      return {e.ux, e.uy, e.uz};
    } else {
      return {e.ux, e.uy};
    }
  }

  const SolidField* solids_ = nullptr;
  ImmersedBoundaryParameters parameters_;
  std::vector<SolidLine> lines_;
  std::vector<SharedCell> shared_;
  // Row r's entries of lines_ and shared_ are [row...[r], row...[r + 1]).
  std::vector<std::size_t> rowLines_, rowShared_;
  LoadSums loads_;
};

}  // namespace lbdem::lbm
